/* can_proto.c - the rig's CAN message table and codec (see can_proto.h). */
#include "maglev/can_proto.h"

#include <math.h>
#include <string.h>

/* SYNC: the loop's cycle counter; the sensors sample when it arrives and answer with it. */
static const struct can_signal sync_sig[] = {
	{"counter", -1, 0, 8, 0, 1.0, 0, 255, ""},
};

/* SETPOINT: four coils per frame, 12 bits of 1 mA (-2.048 .. +2.047 A: the coils' 2 A
 * limit fits, a bigger one does not), the cycle's counter and the enable bit. */
#define SP(i) {"current", i, (uint16_t)(12 * (i)), 12, 1, 1e-3, -2.048, 2.047, "A"}
static const struct can_signal setpoint_sig[] = {
	SP(0), SP(1), SP(2), SP(3),
	{"counter", -1, 48, 8, 0, 1.0, 0, 255, ""},
	{"enable", -1, 56, 1, 0, 1.0, 0, 1, ""},
};
#undef SP

/* GAP: two sensors per frame, 24 bits of 1 nm (0 .. 16.7 mm; readings above 10 mm are
 * rejected), the SYNC counter they answer, a valid bit each (in range, sensor healthy). */
static const struct can_signal gap_sig[] = {
	{"gap", 0, 0, 24, 0, 1e-9, 0, 0.010, "m"},
	{"gap", 1, 24, 24, 0, 1e-9, 0, 0.010, "m"},
	{"counter", -1, 48, 8, 0, 1.0, 0, 255, ""},
	{"valid", 0, 56, 1, 0, 1.0, 0, 1, ""},
	{"valid", 1, 57, 1, 0, 1.0, 0, 1, ""},
};

/* AMP_STATUS: two coils per frame: measured current (16 bits of 0.1 mA), temperature
 * (0.5 C, 0 .. 127.5 C), fault flags (bit 0 over-temperature, 1 over-current, 2 supply,
 * 3 watchdog: no setpoint in time). */
#define AMP(i)                                                                     \
	{"current_meas", i, (uint16_t)(32 * (i)), 16, 1, 1e-4, -3.2768, 3.2767, "A"}, \
	{"temperature", i, (uint16_t)(32 * (i) + 16), 8, 0, 0.5, 0, 127.5, "degC"},    \
	{"faults", i, (uint16_t)(32 * (i) + 24), 8, 0, 1.0, 0, 255, ""}
static const struct can_signal amp_sig[] = {AMP(0), AMP(1)};
#undef AMP

static const struct can_signal hb_sig[] = {
	{"counter", -1, 0, 8, 0, 1.0, 0, 255, ""},
	{"state", -1, 8, 8, 0, 1.0, 0, 255, ""},
};

const struct can_message can_messages[CANM_COUNT] = {
	[CANM_SYNC] = {"SYNC", 0x010, 1, 1, 0, CAN_FROM_HOST, 0, 0, "", 1.0, 0.0, sync_sig,
		       (int)MAGLEV_ARRAY_SIZE(sync_sig),
		       "every exchange: the cycle counter; the sensors sample on it"},
	[CANM_SETPOINT] = {"SETPOINT", 0x100, 4, 8, 0, CAN_FROM_HOST, 4, CAN_COILS, "coil",
			   1.0, 0.0, setpoint_sig, (int)MAGLEV_ARRAY_SIZE(setpoint_sig),
			   "every exchange: coil current setpoints, four per frame"},
	[CANM_GAP] = {"GAP", 0x180, 4, 8, 0, CAN_FROM_RIG, 2, CAN_GAPS, "sensor", 1.0, 0.0,
		      gap_sig, (int)MAGLEV_ARRAY_SIZE(gap_sig),
		      "every exchange: gap readings answering a SYNC, two per frame"},
	[CANM_AMP_STATUS] = {"AMP_STATUS", 0x200, 7, 8, 0, CAN_FROM_RIG, 2, CAN_COILS,
			     "coil", 0.1, 0.0, amp_sig, (int)MAGLEV_ARRAY_SIZE(amp_sig),
			     "every tenth exchange: measured current, temperature, faults"},
	[CANM_HOST_HB] = {"HOST_HB", 0x700, 1, 2, 0, CAN_FROM_HOST, 0, 0, "", 0.0, 100.0, hb_sig,
			  (int)MAGLEV_ARRAY_SIZE(hb_sig), "100 Hz: the host is alive"},
	[CANM_AMP_HB] = {"AMP_HB", 0x701, 1, 2, 0, CAN_FROM_RIG, 0, 0, "", 0.0, 100.0, hb_sig,
			 (int)MAGLEV_ARRAY_SIZE(hb_sig), "100 Hz: the amplifiers are alive"},
};

const char *can_error_name(int code)
{
	static const char *const names[CAN_E_COUNT] = {"ok", "unknown id", "wrong length",
						       "bad counter", "out of range"};
	return code >= 0 && code < CAN_E_COUNT ? names[code] : "?";
}

uint64_t can_get_bits(const uint8_t *data, int start_bit, int bits)
{
	uint64_t v = 0;

	for (int b = 0; b < bits; b++) {
		int at = start_bit + b;
		v |= (uint64_t)((data[at / 8] >> (at % 8)) & 1u) << b;
	}
	return v;
}

void can_put_bits(uint8_t *data, int start_bit, int bits, uint64_t value)
{
	for (int b = 0; b < bits; b++) {
		int at = start_bit + b;
		uint8_t m = (uint8_t)(1u << (at % 8));
		if ((value >> b) & 1u)
			data[at / 8] |= m;
		else
			data[at / 8] &= (uint8_t)~m;
	}
}

double can_signal_get(const struct can_signal *s, const uint8_t *data)
{
	uint64_t raw = can_get_bits(data, s->start_bit, s->bits);
	int64_t v = (int64_t)raw;

	if (s->is_signed && s->bits < 64 && (raw >> (s->bits - 1)) & 1u)
		v = (int64_t)(raw | (~(uint64_t)0 << s->bits)); /* sign-extend */
	return (double)v * s->scale;
}

void can_signal_put(const struct can_signal *s, uint8_t *data, double value)
{
	if (!isfinite(value))
		value = 0.0;
	if (value < s->min)
		value = s->min;
	if (value > s->max)
		value = s->max;
	double r = nearbyint(value / s->scale);
	double lo = s->is_signed ? -ldexp(1.0, s->bits - 1) : 0.0;
	double hi = s->is_signed ? ldexp(1.0, s->bits - 1) - 1.0 : ldexp(1.0, s->bits) - 1.0;
	if (r < lo)
		r = lo;
	if (r > hi)
		r = hi;
	int64_t v = (int64_t)r;
	can_put_bits(data, s->start_bit, s->bits, (uint64_t)v);
}

const struct can_message *can_message_of(uint32_t id, int *frame)
{
	for (int m = 0; m < CANM_COUNT; m++) {
		const struct can_message *msg = &can_messages[m];
		if (id >= msg->id && id < msg->id + msg->n_frames) {
			if (frame)
				*frame = (int)(id - msg->id);
			return msg;
		}
	}
	return NULL;
}

static void frame_init(struct can_raw *f, const struct can_message *m, int frame)
{
	memset(f, 0, sizeof(*f));
	f->id = m->id + (uint32_t)frame;
	f->len = m->len;
}

void can_encode_sync(uint8_t counter, struct can_raw *out)
{
	const struct can_message *m = &can_messages[CANM_SYNC];

	frame_init(out, m, 0);
	can_signal_put(&m->signals[0], out->data, counter);
}

/* Put item values (and zero for items past n) and the frame-level signals. */
static int encode_items(const struct can_message *m, const double *item_value,
			const uint32_t *item_flag, int n, uint8_t counter, int flag,
			struct can_raw out[])
{
	for (int f = 0; f < m->n_frames; f++) {
		frame_init(&out[f], m, f);
		for (int k = 0; k < m->n_signals; k++) {
			const struct can_signal *s = &m->signals[k];
			int item = f * m->items_per_frame + s->item;
			double v;
			if (s->item < 0)
				v = !strcmp(s->name, "counter") ? counter : flag;
			else if (item_flag && !strcmp(s->name, "valid"))
				/* a value that had to be clamped is not a valid reading */
				v = item < n && ((*item_flag >> item) & 1u) &&
				    item_value[item] >= m->signals[s->item].min &&
				    item_value[item] <= m->signals[s->item].max;
			else
				v = item < n ? item_value[item] : 0.0;
			can_signal_put(s, out[f].data, v);
		}
	}
	return m->n_frames;
}

int can_encode_setpoints(const double current_a[], int n, uint8_t counter, int enable,
			 struct can_raw out[])
{
	return encode_items(&can_messages[CANM_SETPOINT], current_a, NULL,
			    n < CAN_COILS ? n : CAN_COILS, counter, enable != 0, out);
}

int can_encode_gaps(const double gap_m[], uint32_t valid_mask, uint8_t counter,
		    struct can_raw out[])
{
	return encode_items(&can_messages[CANM_GAP], gap_m, &valid_mask, CAN_GAPS, counter, 0,
			    out);
}

static int reject(struct can_rx *rx, int code)
{
	rx->rejected[code]++;
	return code;
}

int can_decode_rx(const struct can_raw *f, struct can_rx *rx)
{
	int frame = 0;
	const struct can_message *m = can_message_of(f->id, &frame);

	if (!m || m->sender != CAN_FROM_RIG)
		return reject(rx, CAN_E_UNKNOWN_ID);
	if (f->len != m->len)
		return reject(rx, CAN_E_LENGTH);
	const int is_gap = m == &can_messages[CANM_GAP];
	/* every signal within its range before anything is taken (a gap marked invalid may
	 * carry anything: it is not taken) */
	for (int k = 0; k < m->n_signals; k++) {
		const struct can_signal *sg = &m->signals[k];
		if (is_gap && sg->item >= 0 && !strcmp(sg->name, "gap") &&
		    can_signal_get(&m->signals[3 + sg->item], f->data) < 0.5)
			continue;
		double v = can_signal_get(sg, f->data);
		if (!(v >= sg->min - 1e-12 && v <= sg->max + 1e-12))
			return reject(rx, CAN_E_RANGE);
	}
	if (is_gap) {
		uint8_t c = (uint8_t)can_signal_get(&m->signals[2], f->data);
		if ((uint8_t)(rx->sync_counter - c) > CAN_GAP_WINDOW)
			return reject(rx, CAN_E_COUNTER); /* answers no recent SYNC */
		if (rx->gap_started && c != rx->gap_counter) {
			if ((uint8_t)(c - rx->gap_counter) > 127)
				return reject(rx, CAN_E_COUNTER); /* older than the group */
			rx->gap_frame_mask = 0; /* a newer exchange starts */
			rx->gap_valid_mask = 0;
		}
		rx->gap_started = 1;
		rx->gap_counter = c;
		for (int i = 0; i < m->items_per_frame; i++) {
			int item = frame * m->items_per_frame + i;
			if (can_signal_get(&m->signals[3 + i], f->data) > 0.5) {
				rx->gap_m[item] = can_signal_get(&m->signals[i], f->data);
				rx->gap_valid_mask |= 1u << item;
			} else {
				rx->gap_valid_mask &= ~(1u << item);
			}
		}
		rx->gap_frame_mask |= 1u << frame;
		if (rx->gap_frame_mask == (1u << m->n_frames) - 1) {
			memcpy(rx->gap_complete_m, rx->gap_m, sizeof(rx->gap_complete_m));
			rx->gap_complete_valid_mask = rx->gap_valid_mask;
			rx->gap_complete_counter = c;
			rx->gap_complete_count++;
		}
	} else if (m == &can_messages[CANM_AMP_STATUS]) {
		for (int i = 0; i < m->items_per_frame; i++) {
			int item = frame * m->items_per_frame + i;
			rx->current_meas_a[item] = can_signal_get(&m->signals[3 * i], f->data);
			rx->temperature_c[item] = can_signal_get(&m->signals[3 * i + 1], f->data);
			rx->amp_faults[item] = (uint8_t)can_signal_get(&m->signals[3 * i + 2], f->data);
		}
	} else { /* AMP_HB */
		uint8_t c = (uint8_t)can_signal_get(&m->signals[0], f->data);
		if (rx->amp_hb_started && c != (uint8_t)(rx->amp_hb_counter + 1)) {
			rx->amp_hb_counter = c; /* resynchronise on the next one */
			return reject(rx, CAN_E_COUNTER);
		}
		rx->amp_hb_started = 1;
		rx->amp_hb_counter = c;
		rx->amp_hb_state = (uint8_t)can_signal_get(&m->signals[1], f->data);
		rx->amp_hb_count++;
	}
	rx->accepted++;
	return CAN_OK;
}

int can_frame_bits(int len)
{
	/* SOF, 11-bit id, RTR, IDE, r0, 4-bit DLC, data, 15-bit CRC: the stuffed part */
	int stuffed = 1 + 11 + 3 + 4 + 8 * len + 15;
	int stuff = (stuffed - 1) / 4; /* worst case: a stuff bit after every 4 */
	/* CRC delimiter, ACK slot and delimiter, 7-bit EOF, 3-bit interframe space */
	return stuffed + stuff + 1 + 2 + 7 + 3;
}

double can_bus_load(double exchange_hz, double bitrate_bps)
{
	double bits_s = 0.0;

	for (int m = 0; m < CANM_COUNT; m++) {
		const struct can_message *msg = &can_messages[m];
		double groups_s = msg->per_cycle > 0.0 ? msg->per_cycle * exchange_hz : msg->rate_hz;
		bits_s += groups_s * msg->n_frames * can_frame_bits(msg->len);
	}
	return bits_s / bitrate_bps;
}
