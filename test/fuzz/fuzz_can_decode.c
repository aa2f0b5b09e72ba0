/* fuzz_can_decode.c - libFuzzer target for the CAN decoders (can_decode_rx, the host's;
 * can_decode_host, the rig's): any sequence of frames, in either layout.
 *
 * Input: byte 0 picks the layout (bit 0) and the host's SYNC counter; then frames of
 * [id low, id high (bits 3-7: SocketCAN flag bits set in the id), len, fd flag, data...].
 * Checked on every frame: a refused frame changes nothing but its counter; an accepted one
 * leaves every taken value within its signal's range; counts only grow. A crash, a
 * sanitizer report or a failed check is a finding.
 *
 *   build/fuzz/fuzz_can_decode [-max_total_time=S] NEW_CORPUS_DIR test/fuzz/corpus/can_decode
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "maglev/proto/can_proto.h"

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct can_rx rx, before;
	static struct can_host_rx hrx, hbefore;

	if (size < 1)
		return 0;
	int layout = data[0] & 1;
	can_rx_init(&rx, layout);
	can_host_rx_init(&hrx, layout);
	rx.sync_counter = data[0];
	size_t at = 1;
	while (at + 4 <= size) {
		struct can_raw f;
		memset(&f, 0, sizeof(f));
		f.id = (uint32_t)data[at] | (uint32_t)(data[at + 1] & 0x07) << 8;
		f.id |= (uint32_t)(data[at + 1] >> 5) << 29; /* EFF/RTR/ERR flag bits */
		f.len = data[at + 2];
		f.fd = data[at + 3] & 1;
		at += 4;
		size_t n = f.len <= CAN_MAX_DATA ? f.len : CAN_MAX_DATA;
		if (n > size - at)
			n = size - at;
		memcpy(f.data, data + at, n);
		at += n;

		memcpy(&before, &rx, sizeof(rx));
		int rc = can_decode_rx(&f, &rx);
		REQUIRE(rc >= 0 && rc < CAN_E_COUNT);
		if (rc != CAN_OK) {
			REQUIRE(rx.rejected[rc] == before.rejected[rc] + 1);
			memcpy(before.rejected, rx.rejected, sizeof(rx.rejected));
			/* a heartbeat's counter is the one resynchronisation point */
			before.amp_hb_counter = rx.amp_hb_counter;
			REQUIRE(memcmp(&before, &rx, sizeof(rx)) == 0);
		} else {
			REQUIRE(rx.accepted == before.accepted + 1);
			REQUIRE(rx.gap_complete_count >= before.gap_complete_count);
			for (int k = 0; k < CAN_GAPS; k++)
				if (rx.gap_complete_valid_mask & (1u << k))
					REQUIRE(rx.gap_complete_m[k] >= 0.0 && rx.gap_complete_m[k] <= 0.010);
			for (int j = 0; j < CAN_COILS; j++)
				REQUIRE(rx.current_meas_a[j] >= -3.2768 && rx.current_meas_a[j] <= 3.2767);
		}

		memcpy(&hbefore, &hrx, sizeof(hrx));
		int msg = -1;
		rc = can_decode_host(&f, &hrx, &msg);
		REQUIRE(rc >= 0 && rc < CAN_E_COUNT);
		if (rc != CAN_OK) {
			REQUIRE(hrx.rejected[rc] == hbefore.rejected[rc] + 1);
			memcpy(hbefore.rejected, hrx.rejected, sizeof(hrx.rejected));
			hbefore.host_hb_counter = hrx.host_hb_counter;
			REQUIRE(memcmp(&hbefore, &hrx, sizeof(hrx)) == 0);
		} else {
			REQUIRE(msg >= 0 && msg < CANM_COUNT);
			for (int j = 0; j < CAN_COILS; j++)
				REQUIRE(hrx.setpoint_complete_a[j] >= -2.048 &&
					hrx.setpoint_complete_a[j] <= 2.047);
		}
	}
	return 0;
}
