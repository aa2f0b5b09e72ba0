/* test_can_proto.c - the CAN protocol's table and codec: bit order, scaling and clamping,
 * round trips, every kind of rejection (counted, nothing changed), and the bus load. */
#include <string.h>

#include "maglev/proto/can_proto.h"
#include "testlib.h"

TEST(bits_are_little_endian_and_signed_values_sign_extend)
{
	uint8_t d[8] = {0};
	const struct can_signal s12 = {"x", 0, 12, 12, 1, 1e-3, -2.048, 2.047, "A"};

	can_put_bits(d, 4, 12, 0xABC);
	CHECK(d[0] == 0xC0 && d[1] == 0xAB);
	CHECK(can_get_bits(d, 4, 12) == 0xABC);
	memset(d, 0, sizeof(d));
	can_signal_put(&s12, d, -1.5);
	CHECK_NEAR(can_signal_get(&s12, d), -1.5, 1e-12);
	can_signal_put(&s12, d, 5.0); /* beyond the range: clamped, never wrapped */
	CHECK_NEAR(can_signal_get(&s12, d), 2.047, 1e-12);
	can_signal_put(&s12, d, NAN);
	CHECK_NEAR(can_signal_get(&s12, d), 0.0, 0.0);
	/* neighbours are untouched */
	CHECK(can_get_bits(d, 0, 12) == 0 && can_get_bits(d, 24, 40) == 0);
}

TEST(the_table_is_consistent)
{
	for (int m = 0; m < CANM_COUNT; m++) {
		const struct can_message *msg = &can_messages[m];
		uint8_t used[CAN_MAX_DATA * 8] = {0};
		for (int k = 0; k < msg->n_signals; k++) {
			const struct can_signal *s = &msg->signals[k];
			CHECK(s->start_bit + s->bits <= 8 * msg->len); /* inside the frame */
			for (int b = s->start_bit; b < s->start_bit + s->bits; b++) {
				CHECK(!used[b]); /* no two signals share a bit */
				used[b] = 1;
			}
			CHECK(s->item < msg->items_per_frame);
			CHECK(s->bits >= 1 && s->bits <= 63); /* what the bit access supports */
			/* the range fits the raw width */
			double lo = s->is_signed ? -ldexp(1.0, s->bits - 1) : 0.0;
			double hi = s->is_signed ? ldexp(1.0, s->bits - 1) - 1 : ldexp(1.0, s->bits) - 1;
			CHECK(s->min >= lo * s->scale - 1e-12 && s->max <= hi * s->scale + 1e-12);
		}
		CHECK(msg->n_items <= msg->n_frames * msg->items_per_frame);
		/* a classic frame has up to 8 bytes; an FD frame one of FD's lengths */
		if (msg->fd)
			CHECK(msg->len == 12 || msg->len == 16 || msg->len == 20 || msg->len == 24 ||
			      msg->len == 32 || msg->len == 48 || msg->len == 64);
		else
			CHECK(msg->len <= 8);
		CHECK(msg->layouts != 0 && msg->n_frames <= CAN_MAX_FRAMES);
		for (int o = m + 1; o < CANM_COUNT; o++) /* id ranges do not overlap */
			CHECK(msg->id + msg->n_frames <= can_messages[o].id ||
			      can_messages[o].id + can_messages[o].n_frames <= msg->id);
	}
}

TEST(setpoints_round_trip_within_one_step)
{
	double i[MAGLEV_MAX_COILS];
	struct can_raw f[8];
	const struct can_message *m = &can_messages[CANM_SETPOINT];

	for (int j = 0; j < MAGLEV_MAX_COILS; j++)
		i[j] = 1.9 * sin(1.3 * j + 0.2);
	/* more than the rig's 14 are cut at 14: the last frame's two spare items stay 0 */
	CHECK(can_encode_setpoints(CAN_LAYOUT_CLASSIC, i, MAGLEV_MAX_COILS, 42, 1, f) == 4);
	for (int fr = 0; fr < 4; fr++) {
		CHECK(f[fr].id == 0x100u + (uint32_t)fr && f[fr].len == 8);
		CHECK_NEAR(can_signal_get(&m->signals[4], f[fr].data), 42, 0);
		CHECK_NEAR(can_signal_get(&m->signals[5], f[fr].data), 1, 0);
		for (int k = 0; k < 4; k++) {
			int j = 4 * fr + k;
			double got = can_signal_get(&m->signals[k], f[fr].data);
			CHECK_NEAR(got, j < CAN_COILS ? i[j] : 0.0, 0.5e-3 + 1e-12);
		}
	}
}

TEST(gaps_round_trip_and_make_one_group)
{
	double g[CAN_GAPS];
	struct can_raw f[4];
	struct can_rx rx;

	can_rx_init(&rx, CAN_LAYOUT_CLASSIC);
	for (int k = 0; k < CAN_GAPS; k++)
		g[k] = 0.002 + 1.234567e-6 * k;
	rx.sync_counter = 9; /* the host sent SYNC 9 */
	CHECK(can_encode_gaps(CAN_LAYOUT_CLASSIC, g, 0xB7, 9, f) == 4);
	for (int fr = 0; fr < 4; fr++)
		CHECK(can_decode_rx(&f[fr], &rx) == CAN_OK);
	CHECK(rx.gap_counter == 9 && rx.gap_frame_mask == 0xF);
	CHECK(rx.gap_complete_count == 1 && rx.gap_complete_counter == 9);
	CHECK(rx.gap_complete_valid_mask == 0xB7);
	for (int k = 0; k < CAN_GAPS; k++)
		if (0xB7 & (1u << k)) /* invalid ones are not taken */
			CHECK_NEAR(rx.gap_complete_m[k], g[k], 0.5e-9 + 1e-15); /* 1 nm steps */
	/* the next exchange starts a new group; the complete one stays until it completes */
	rx.sync_counter = 10;
	CHECK(can_encode_gaps(CAN_LAYOUT_CLASSIC, g, 0xFF, 10, f) == 4);
	CHECK(can_decode_rx(&f[1], &rx) == CAN_OK);
	CHECK(rx.gap_counter == 10 && rx.gap_frame_mask == 0x2);
	CHECK(rx.gap_complete_counter == 9 && rx.gap_complete_count == 1);
	CHECK(rx.accepted == 5);
	/* a sensor's reading beyond the range goes out invalid, and is not taken */
	double g2[CAN_GAPS];
	memcpy(g2, g, sizeof(g2));
	g2[0] = 0.02;
	rx.sync_counter = 11;
	can_encode_gaps(CAN_LAYOUT_CLASSIC, g2, 0xFF, 11, f);
	CHECK(can_decode_rx(&f[0], &rx) == CAN_OK);
	CHECK(!(rx.gap_valid_mask & 1u) && (rx.gap_valid_mask & 2u));
}

TEST(malformed_frames_are_rejected_counted_and_change_nothing)
{
	double g[CAN_GAPS] = {0.002, 0.002, 0.002, 0.002, 0.002, 0.002, 0.002, 0.002};
	struct can_raw f[4], old[4], bad;
	struct can_rx rx, before;

	can_rx_init(&rx, CAN_LAYOUT_CLASSIC);
	rx.sync_counter = 100;
	can_encode_gaps(CAN_LAYOUT_CLASSIC, g, 0xFF, 100, f);
	CHECK(can_decode_rx(&f[0], &rx) == CAN_OK);
	memcpy(&before, &rx, sizeof(rx));

	bad = f[0];
	bad.id = 0x555; /* unknown */
	CHECK(can_decode_rx(&bad, &rx) == CAN_E_UNKNOWN_ID);
	bad = f[0];
	bad.id = 0x100; /* a host frame coming from the rig */
	CHECK(can_decode_rx(&bad, &rx) == CAN_E_UNKNOWN_ID);
	bad = f[0];
	bad.id |= 0x80000000u; /* SocketCAN's extended-id flag: not a frame of the table */
	CHECK(can_decode_rx(&bad, &rx) == CAN_E_UNKNOWN_ID);
	bad = f[0];
	bad.len = 7;
	CHECK(can_decode_rx(&bad, &rx) == CAN_E_LENGTH);
	can_encode_gaps(CAN_LAYOUT_CLASSIC, g, 0xFF, 97, old); /* answers a SYNC three before the last */
	CHECK(can_decode_rx(&old[1], &rx) == CAN_E_COUNTER);
	can_encode_gaps(CAN_LAYOUT_CLASSIC, g, 0xFF, 101, old); /* answers a SYNC not yet sent */
	CHECK(can_decode_rx(&old[1], &rx) == CAN_E_COUNTER);
	bad = f[1];
	can_put_bits(bad.data, 0, 24, 0xFFFFFF); /* 16.7 mm, marked valid: beyond 10 mm */
	CHECK(can_decode_rx(&bad, &rx) == CAN_E_RANGE);

	CHECK(rx.rejected[CAN_E_UNKNOWN_ID] == 3 && rx.rejected[CAN_E_LENGTH] == 1 &&
	      rx.rejected[CAN_E_COUNTER] == 2 && rx.rejected[CAN_E_RANGE] == 1);
	/* apart from the counts, rx is as it was */
	memcpy(before.rejected, rx.rejected, sizeof(rx.rejected));
	CHECK(memcmp(&before, &rx, sizeof(rx)) == 0);
}

TEST(amplifier_heartbeats_must_follow_each_other)
{
	struct can_rx rx;
	struct can_raw hb = {0x701, 2, 0, {0}};

	can_rx_init(&rx, CAN_LAYOUT_CLASSIC);
	for (int c = 250; c < 260; c++) { /* through the wrap at 255 */
		hb.data[0] = (uint8_t)c;
		hb.data[1] = 1;
		CHECK(can_decode_rx(&hb, &rx) == CAN_OK);
	}
	CHECK(rx.amp_hb_count == 10 && rx.amp_hb_state == 1);
	hb.data[0] = 10; /* 4 skipped: rejected, and the next one follows it again */
	hb.data[1] = 7;
	CHECK(can_decode_rx(&hb, &rx) == CAN_E_COUNTER);
	CHECK(rx.amp_hb_count == 10 && rx.amp_hb_state == 1); /* its state not taken */
	hb.data[0] = 11;
	CHECK(can_decode_rx(&hb, &rx) == CAN_OK);
	CHECK(rx.amp_hb_count == 11);
}

TEST(amplifier_status_decodes_current_temperature_and_faults)
{
	const struct can_message *m = &can_messages[CANM_AMP_STATUS];
	struct can_raw f = {0x203, 8, 0, {0}};
	struct can_rx rx;

	can_rx_init(&rx, CAN_LAYOUT_CLASSIC);
	can_signal_put(&m->signals[0], f.data, -1.2345);
	can_signal_put(&m->signals[1], f.data, 41.5);
	can_signal_put(&m->signals[2], f.data, 2);
	can_signal_put(&m->signals[3], f.data, 0.5);
	CHECK(can_decode_rx(&f, &rx) == CAN_OK);
	CHECK_NEAR(rx.current_meas_a[6], -1.2345, 0.5e-4);
	CHECK_NEAR(rx.temperature_c[6], 41.5, 0);
	CHECK(rx.amp_faults[6] == 2);
	CHECK_NEAR(rx.current_meas_a[7], 0.5, 0.5e-4);
}

/* docs/can-protocol.md's figures: worst-case stuffed frames, 1 Mbit/s classic CAN */
TEST(bus_load_of_the_classic_layout)
{
	CHECK(can_frame_bits(8) == 135);
	CHECK(can_frame_bits(1) == 65);
	CHECK(can_frame_bits(2) == 75);
	double l500 = can_bus_load(CAN_LAYOUT_CLASSIC, 500.0, 1e6, 5e6),
	       l1k = can_bus_load(CAN_LAYOUT_CLASSIC, 1000.0, 1e6, 5e6);
	printf("classic CAN at 1 Mbit/s: %.1f %% at a 500 Hz exchange, %.1f %% at 1 kHz\n",
	       100 * l500, 100 * l1k);
	CHECK(l500 < 0.70); /* the bound */
	CHECK(l1k > 1.0);   /* a 1 kHz exchange does not fit: CAN FD or a slower exchange */
	CHECK_NEAR(l500, (500.0 * (65 + 8 * 135) + 50.0 * 7 * 135 + 200.0 * 75) / 1e6, 1e-12);
}

/* both layouts carry the same content: setpoints from the host, decoded by the rig */
TEST(setpoints_reach_the_rig_in_both_layouts)
{
	for (int layout = CAN_LAYOUT_CLASSIC; layout <= CAN_LAYOUT_FD; layout++) {
		double i[CAN_COILS];
		struct can_raw f[CAN_MAX_FRAMES];
		struct can_host_rx rx;
		int msg = -1;

		can_host_rx_init(&rx, layout);
		for (int j = 0; j < CAN_COILS; j++)
			i[j] = -1.95 + 0.3 * j;
		int n = can_encode_setpoints(layout, i, CAN_COILS, 200, 1, f);
		CHECK(n == (layout == CAN_LAYOUT_FD ? 1 : 4));
		CHECK(f[0].fd == (layout == CAN_LAYOUT_FD));
		for (int k = 0; k < n; k++) {
			CHECK(rx.setpoint_complete_count == 0); /* only a whole group counts */
			CHECK(can_decode_host(&f[k], &rx, &msg) == CAN_OK);
		}
		CHECK(msg == (layout == CAN_LAYOUT_FD ? CANM_SETPOINT_FD : CANM_SETPOINT));
		CHECK(rx.setpoint_complete_count == 1 && rx.setpoint_complete_counter == 200);
		CHECK(rx.setpoint_complete_enable == 1);
		for (int j = 0; j < CAN_COILS; j++)
			CHECK_NEAR(rx.setpoint_complete_a[j], i[j], 0.5e-3 + 1e-12);
		/* an older exchange's setpoints are refused; a newer one, disabled, is taken */
		can_encode_setpoints(layout, i, CAN_COILS, 199, 1, f);
		CHECK(can_decode_host(&f[0], &rx, &msg) == CAN_E_COUNTER);
		can_encode_setpoints(layout, i, CAN_COILS, 201, 0, f);
		for (int k = 0; k < n; k++)
			CHECK(can_decode_host(&f[k], &rx, &msg) == CAN_OK);
		CHECK(rx.setpoint_complete_enable == 0 && rx.setpoint_complete_count == 2);
		/* SYNC and the host's heartbeat */
		can_encode_sync(77, &f[0]);
		CHECK(can_decode_host(&f[0], &rx, &msg) == CAN_OK && msg == CANM_SYNC);
		CHECK(rx.sync_counter == 77 && rx.sync_count == 1);
		can_encode_heartbeat(CANM_HOST_HB, 5, 2, &f[0]);
		CHECK(can_decode_host(&f[0], &rx, &msg) == CAN_OK && msg == CANM_HOST_HB);
		CHECK(rx.host_hb_state == 2 && rx.host_hb_count == 1);
		/* the rig's own frames are not the host's */
		can_encode_heartbeat(CANM_AMP_HB, 5, 2, &f[0]);
		CHECK(can_decode_host(&f[0], &rx, &msg) == CAN_E_UNKNOWN_ID);
	}
}

TEST(gaps_and_amplifier_status_in_the_fd_layout)
{
	double g[CAN_GAPS], cur[CAN_COILS], temp[CAN_COILS];
	uint8_t faults[CAN_COILS];
	struct can_raw f[CAN_MAX_FRAMES];
	struct can_rx rx;

	can_rx_init(&rx, CAN_LAYOUT_FD);
	for (int k = 0; k < CAN_GAPS; k++)
		g[k] = 0.001 + 1e-4 * k + 3e-9;
	rx.sync_counter = 3;
	CHECK(can_encode_gaps(CAN_LAYOUT_FD, g, 0x7F, 3, f) == 1);
	CHECK(f[0].fd == 1 && f[0].len == 32 && f[0].id == 0x190);
	CHECK(can_decode_rx(&f[0], &rx) == CAN_OK);
	CHECK(rx.gap_complete_count == 1 && rx.gap_complete_valid_mask == 0x7F);
	for (int k = 0; k < 7; k++)
		CHECK_NEAR(rx.gap_complete_m[k], g[k], 0.5e-9 + 1e-15);
	for (int j = 0; j < CAN_COILS; j++) {
		cur[j] = 0.1 * j - 0.7;
		temp[j] = 20 + j;
		faults[j] = (uint8_t)(j == 5 ? CAN_AMP_OVERTEMP : 0);
	}
	CHECK(can_encode_amp_status(CAN_LAYOUT_FD, cur, temp, faults, f) == 1);
	CHECK(f[0].len == 64);
	CHECK(can_decode_rx(&f[0], &rx) == CAN_OK);
	for (int j = 0; j < CAN_COILS; j++) {
		CHECK_NEAR(rx.current_meas_a[j], cur[j], 0.5e-4 + 1e-12);
		CHECK_NEAR(rx.temperature_c[j], temp[j], 0.25);
		CHECK(rx.amp_faults[j] == faults[j]);
	}
	/* the classic layout's status, 7 frames of two coils */
	can_rx_init(&rx, CAN_LAYOUT_CLASSIC);
	CHECK(can_encode_amp_status(CAN_LAYOUT_CLASSIC, cur, temp, faults, f) == 7);
	for (int k = 0; k < 7; k++)
		CHECK(can_decode_rx(&f[k], &rx) == CAN_OK);
	CHECK(rx.amp_faults[5] == CAN_AMP_OVERTEMP && rx.amp_faults[4] == 0);
}

/* a frame of the other layout, or with the wrong FD flag, is refused */
TEST(frames_of_the_other_layout_or_format_are_refused)
{
	double g[CAN_GAPS] = {0.002, 0.002, 0.002, 0.002, 0.002, 0.002, 0.002, 0.002};
	struct can_raw f[CAN_MAX_FRAMES];
	struct can_rx rx, before;

	can_rx_init(&rx, CAN_LAYOUT_CLASSIC);
	memcpy(&before, &rx, sizeof(rx));
	can_encode_gaps(CAN_LAYOUT_FD, g, 0xFF, 0, f);
	CHECK(can_decode_rx(&f[0], &rx) == CAN_E_FORMAT);
	can_encode_gaps(CAN_LAYOUT_CLASSIC, g, 0xFF, 0, f);
	f[0].fd = 1; /* the classic layout's frame sent as an FD frame */
	CHECK(can_decode_rx(&f[0], &rx) == CAN_E_FORMAT);
	CHECK(rx.rejected[CAN_E_FORMAT] == 2);
	memcpy(before.rejected, rx.rejected, sizeof(rx.rejected));
	CHECK(memcmp(&before, &rx, sizeof(rx)) == 0);
	can_rx_init(&rx, CAN_LAYOUT_FD);
	can_encode_gaps(CAN_LAYOUT_CLASSIC, g, 0xFF, 0, f);
	CHECK(can_decode_rx(&f[0], &rx) == CAN_E_FORMAT);
	can_encode_gaps(CAN_LAYOUT_FD, g, 0xFF, 0, f);
	f[0].len = 24;
	CHECK(can_decode_rx(&f[0], &rx) == CAN_E_LENGTH);
}

/* docs/can-protocol.md's CAN FD figures: 1 Mbit/s arbitration, 5 Mbit/s data */
TEST(bus_load_of_the_fd_layout)
{
	int nb, db;
	can_fd_frame_bits(32, &nb, &db);
	/* 35 nominal bits; data: 261 + 65 stuff + 4 + 21 CRC + 7 fixed stuff bits */
	CHECK(nb == 35 && db == 358);
	can_fd_frame_bits(8, &nb, &db);
	CHECK(db == 69 + 17 + 4 + 17 + 6);
	double l1k = can_bus_load(CAN_LAYOUT_FD, 1000.0, 1e6, 5e6);
	double l2k = can_bus_load(CAN_LAYOUT_FD, 2000.0, 1e6, 5e6);
	double l5k = can_bus_load(CAN_LAYOUT_FD, 5000.0, 1e6, 5e6);
	printf("CAN FD 1/5 Mbit/s: %.1f %% at 1 kHz, %.1f %% at 2 kHz, %.1f %% at 5 kHz\n",
	       100 * l1k, 100 * l2k, 100 * l5k);
	CHECK(l2k < 0.70 && l5k > 1.0);
	/* per exchange: SYNC (classic), SETPOINT_FD, GAP_FD; a tenth of AMP_STATUS_FD */
	const struct can_message *sp = &can_messages[CANM_SETPOINT_FD];
	double per_ex = 65e-6 + can_frame_time_s(sp, 1e6, 5e6) + (35 / 1e6 + 358 / 5e6) +
			0.1 * can_frame_time_s(&can_messages[CANM_AMP_STATUS_FD], 1e6, 5e6);
	CHECK_NEAR(l1k, 1000.0 * per_ex + 200.0 * 75e-6, 1e-12);
}

static const struct test_case cases[] = {
	{"bits_are_little_endian_and_signed_values_sign_extend",
	 test_bits_are_little_endian_and_signed_values_sign_extend},
	{"the_table_is_consistent", test_the_table_is_consistent},
	{"setpoints_round_trip_within_one_step", test_setpoints_round_trip_within_one_step},
	{"gaps_round_trip_and_make_one_group", test_gaps_round_trip_and_make_one_group},
	{"malformed_frames_are_rejected_counted_and_change_nothing",
	 test_malformed_frames_are_rejected_counted_and_change_nothing},
	{"amplifier_heartbeats_must_follow_each_other",
	 test_amplifier_heartbeats_must_follow_each_other},
	{"amplifier_status_decodes_current_temperature_and_faults",
	 test_amplifier_status_decodes_current_temperature_and_faults},
	{"bus_load_of_the_classic_layout", test_bus_load_of_the_classic_layout},
	{"setpoints_reach_the_rig_in_both_layouts", test_setpoints_reach_the_rig_in_both_layouts},
	{"gaps_and_amplifier_status_in_the_fd_layout",
	 test_gaps_and_amplifier_status_in_the_fd_layout},
	{"frames_of_the_other_layout_or_format_are_refused",
	 test_frames_of_the_other_layout_or_format_are_refused},
	{"bus_load_of_the_fd_layout", test_bus_load_of_the_fd_layout},
};
TEST_MAIN(cases)
