/* can_proto.c - the rig's CAN message table and codec (see can_proto.h). */
#include "maglev/proto/can_proto.h"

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

/* CAN FD: one frame per message, the same signals packed one after the other. */
#define SPF(i) {"current", i, (uint16_t)(12 * (i)), 12, 1, 1e-3, -2.048, 2.047, "A"}
static const struct can_signal setpoint_fd_sig[] = {
	SPF(0), SPF(1), SPF(2), SPF(3), SPF(4), SPF(5), SPF(6), SPF(7), SPF(8), SPF(9), SPF(10),
	SPF(11), SPF(12), SPF(13),
	{"counter", -1, 168, 8, 0, 1.0, 0, 255, ""},
	{"enable", -1, 176, 1, 0, 1.0, 0, 1, ""},
};
#undef SPF
#define GF(i) {"gap", i, (uint16_t)(24 * (i)), 24, 0, 1e-9, 0, 0.010, "m"}
#define VF(i) {"valid", i, (uint16_t)(200 + (i)), 1, 0, 1.0, 0, 1, ""}
static const struct can_signal gap_fd_sig[] = {
	GF(0), GF(1), GF(2), GF(3), GF(4), GF(5), GF(6), GF(7),
	{"counter", -1, 192, 8, 0, 1.0, 0, 255, ""},
	VF(0), VF(1), VF(2), VF(3), VF(4), VF(5), VF(6), VF(7),
};
#undef GF
#undef VF
static const struct can_signal amp_fd_sig[] = {AMP(0),  AMP(1), AMP(2),  AMP(3), AMP(4),
					       AMP(5),  AMP(6), AMP(7),  AMP(8), AMP(9),
					       AMP(10), AMP(11), AMP(12), AMP(13)};
#undef AMP

static const struct can_signal hb_sig[] = {
	{"counter", -1, 0, 8, 0, 1.0, 0, 255, ""},
	{"state", -1, 8, 8, 0, 1.0, 0, 255, ""},
};

#define BOTH (CAN_IN_CLASSIC | CAN_IN_FD)
#define SIGS(a) a, (int)MAGLEV_ARRAY_SIZE(a)
const struct can_message can_messages[CANM_COUNT] = {
	[CANM_SYNC] = {"SYNC", 0x010, 1, 1, 0, BOTH, CAN_KIND_SYNC, CAN_FROM_HOST, 0, 0, "", 1.0,
		       0.0, SIGS(sync_sig),
		       "every exchange: the cycle counter; the sensors sample on it"},
	[CANM_SETPOINT] = {"SETPOINT", 0x100, 4, 8, 0, CAN_IN_CLASSIC, CAN_KIND_SETPOINT,
			   CAN_FROM_HOST, 4, CAN_COILS, "coil", 1.0, 0.0, SIGS(setpoint_sig),
			   "every exchange: coil current setpoints, four per frame"},
	[CANM_GAP] = {"GAP", 0x180, 4, 8, 0, CAN_IN_CLASSIC, CAN_KIND_GAP, CAN_FROM_RIG, 2,
		      CAN_GAPS, "sensor", 1.0, 0.0, SIGS(gap_sig),
		      "every exchange: gap readings answering a SYNC, two per frame"},
	[CANM_AMP_STATUS] = {"AMP_STATUS", 0x200, 7, 8, 0, CAN_IN_CLASSIC, CAN_KIND_AMP,
			     CAN_FROM_RIG, 2, CAN_COILS, "coil", 0.1, 0.0, SIGS(amp_sig),
			     "every tenth exchange: measured current, temperature, faults"},
	[CANM_SETPOINT_FD] = {"SETPOINT_FD", 0x110, 1, 24, 1, CAN_IN_FD, CAN_KIND_SETPOINT,
			      CAN_FROM_HOST, CAN_COILS, CAN_COILS, "coil", 1.0, 0.0,
			      SIGS(setpoint_fd_sig),
			      "CAN FD, every exchange: the 14 coil current setpoints"},
	[CANM_GAP_FD] = {"GAP_FD", 0x190, 1, 32, 1, CAN_IN_FD, CAN_KIND_GAP, CAN_FROM_RIG,
			 CAN_GAPS, CAN_GAPS, "sensor", 1.0, 0.0, SIGS(gap_fd_sig),
			 "CAN FD, every exchange: the 8 gap readings answering a SYNC"},
	[CANM_AMP_STATUS_FD] = {"AMP_STATUS_FD", 0x210, 1, 64, 1, CAN_IN_FD, CAN_KIND_AMP,
				CAN_FROM_RIG, CAN_COILS, CAN_COILS, "coil", 0.1, 0.0,
				SIGS(amp_fd_sig),
				"CAN FD, every tenth exchange: measured current, temperature, "
				"faults of the 14 coils"},
	[CANM_HOST_HB] = {"HOST_HB", 0x700, 1, 2, 0, BOTH, CAN_KIND_HB, CAN_FROM_HOST, 0, 0, "",
			  0.0, 100.0, SIGS(hb_sig), "100 Hz: the host is alive"},
	[CANM_AMP_HB] = {"AMP_HB", 0x701, 1, 2, 0, BOTH, CAN_KIND_HB, CAN_FROM_RIG, 0, 0, "", 0.0,
			 100.0, SIGS(hb_sig), "100 Hz: the amplifiers are alive"},
};
#undef SIGS
#undef BOTH

const char *can_layout_name(int layout)
{
	return layout == CAN_LAYOUT_FD ? "fd" : layout == CAN_LAYOUT_CLASSIC ? "classic" : "?";
}

const char *can_error_name(int code)
{
	static const char *const names[CAN_E_COUNT] = {"ok",	      "unknown id",
						       "wrong length", "bad counter",
						       "out of range", "wrong format"};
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

const struct can_message *can_message_for(int layout, int kind, int sender)
{
	for (int m = 0; m < CANM_COUNT; m++) {
		const struct can_message *msg = &can_messages[m];
		if (msg->kind == kind && msg->sender == sender &&
		    (msg->layouts & (1u << layout)))
			return msg;
	}
	return NULL;
}

static void frame_init(struct can_raw *f, const struct can_message *m, int frame)
{
	memset(f, 0, sizeof(*f));
	f->id = m->id + (uint32_t)frame;
	f->len = m->len;
	f->fd = m->fd;
}

void can_encode_sync(uint8_t counter, struct can_raw *out)
{
	const struct can_message *m = &can_messages[CANM_SYNC];

	frame_init(out, m, 0);
	can_signal_put(&m->signals[0], out->data, counter);
}

void can_encode_heartbeat(int msg, uint8_t counter, uint8_t state, struct can_raw *out)
{
	const struct can_message *m = &can_messages[msg == CANM_AMP_HB ? CANM_AMP_HB : CANM_HOST_HB];

	frame_init(out, m, 0);
	can_signal_put(&m->signals[0], out->data, counter);
	can_signal_put(&m->signals[1], out->data, state);
}

/* Put item values (and zero for items past n) and the frame-level signals (the counter,
 * and flag for the other one). item_flag: the GAP's valid bits. */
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

int can_encode_setpoints(int layout, const double current_a[], int n, uint8_t counter,
			 int enable, struct can_raw out[])
{
	return encode_items(can_message_for(layout, CAN_KIND_SETPOINT, CAN_FROM_HOST), current_a,
			    NULL, n < CAN_COILS ? n : CAN_COILS, counter, enable != 0, out);
}

int can_encode_gaps(int layout, const double gap_m[], uint32_t valid_mask, uint8_t counter,
		    struct can_raw out[])
{
	return encode_items(can_message_for(layout, CAN_KIND_GAP, CAN_FROM_RIG), gap_m,
			    &valid_mask, CAN_GAPS, counter, 0, out);
}

int can_encode_amp_status(int layout, const double current_a[], const double temperature_c[],
			  const uint8_t faults[], struct can_raw out[])
{
	const struct can_message *m = can_message_for(layout, CAN_KIND_AMP, CAN_FROM_RIG);

	for (int f = 0; f < m->n_frames; f++) {
		frame_init(&out[f], m, f);
		for (int i = 0; i < m->items_per_frame; i++) {
			int item = f * m->items_per_frame + i;
			if (item >= CAN_COILS)
				break;
			can_signal_put(&m->signals[3 * i], out[f].data, current_a[item]);
			can_signal_put(&m->signals[3 * i + 1], out[f].data, temperature_c[item]);
			can_signal_put(&m->signals[3 * i + 2], out[f].data, faults[item]);
		}
	}
	return m->n_frames;
}

/* The id, sender, layout, format and length of a frame, and every signal in its range
 * (for a GAP, a gap marked invalid may carry anything: it is not checked, not taken).
 * Returns the message or NULL with *code set. */
static const struct can_message *check_frame(const struct can_raw *f, int sender, int layout,
					     int *frame, int *code)
{
	const struct can_message *m = can_message_of(f->id, frame);

	*code = CAN_OK;
	if (!m || m->sender != sender)
		*code = CAN_E_UNKNOWN_ID;
	else if (!(m->layouts & (1u << layout)) || f->fd != m->fd)
		*code = CAN_E_FORMAT;
	else if (f->len != m->len)
		*code = CAN_E_LENGTH;
	if (*code)
		return NULL;
	const int k = m->items_per_frame;
	for (int i = 0; i < m->n_signals; i++) {
		const struct can_signal *sg = &m->signals[i];
		if (m->kind == CAN_KIND_GAP && i < k &&
		    can_signal_get(&m->signals[k + 1 + i], f->data) < 0.5)
			continue;
		double v = can_signal_get(sg, f->data);
		if (!(v >= sg->min - 1e-12 && v <= sg->max + 1e-12)) {
			*code = CAN_E_RANGE;
			return NULL;
		}
	}
	return m;
}

void can_rx_init(struct can_rx *rx, int layout)
{
	memset(rx, 0, sizeof(*rx));
	rx->layout = layout;
}

void can_host_rx_init(struct can_host_rx *rx, int layout)
{
	memset(rx, 0, sizeof(*rx));
	rx->layout = layout;
}

/* A heartbeat's counter must be the last one + 1; a rejected one becomes the point the next
 * must follow (one lost heartbeat costs one rejection, not all that follow). */
static int take_heartbeat(const struct can_message *m, const struct can_raw *f, int *started,
			  uint8_t *counter, uint8_t *state, uint64_t *count)
{
	uint8_t c = (uint8_t)can_signal_get(&m->signals[0], f->data);

	if (*started && c != (uint8_t)(*counter + 1)) {
		*counter = c;
		return CAN_E_COUNTER;
	}
	*started = 1;
	*counter = c;
	*state = (uint8_t)can_signal_get(&m->signals[1], f->data);
	(*count)++;
	return CAN_OK;
}

int can_decode_rx(const struct can_raw *f, struct can_rx *rx)
{
	int frame = 0, code;
	const struct can_message *m = check_frame(f, CAN_FROM_RIG, rx->layout, &frame, &code);

	if (!m) {
		rx->rejected[code]++;
		return code;
	}
	const int k = m->items_per_frame;
	if (m->kind == CAN_KIND_GAP) {
		uint8_t c = (uint8_t)can_signal_get(&m->signals[k], f->data);
		if ((uint8_t)(rx->sync_counter - c) > CAN_GAP_WINDOW) {
			rx->rejected[CAN_E_COUNTER]++; /* answers no recent SYNC */
			return CAN_E_COUNTER;
		}
		if (rx->gap_started && c != rx->gap_counter) {
			if ((uint8_t)(c - rx->gap_counter) > 127) {
				rx->rejected[CAN_E_COUNTER]++; /* older than the group */
				return CAN_E_COUNTER;
			}
			rx->gap_frame_mask = 0; /* a newer exchange starts */
			rx->gap_valid_mask = 0;
		}
		rx->gap_started = 1;
		rx->gap_counter = c;
		for (int i = 0; i < k; i++) {
			int item = frame * k + i;
			if (can_signal_get(&m->signals[k + 1 + i], f->data) > 0.5) {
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
	} else if (m->kind == CAN_KIND_AMP) {
		for (int i = 0; i < k; i++) {
			int item = frame * k + i;
			if (item >= CAN_COILS)
				break;
			rx->current_meas_a[item] = can_signal_get(&m->signals[3 * i], f->data);
			rx->temperature_c[item] = can_signal_get(&m->signals[3 * i + 1], f->data);
			rx->amp_faults[item] = (uint8_t)can_signal_get(&m->signals[3 * i + 2], f->data);
		}
	} else { /* AMP_HB */
		code = take_heartbeat(m, f, &rx->amp_hb_started, &rx->amp_hb_counter,
				      &rx->amp_hb_state, &rx->amp_hb_count);
		if (code) {
			rx->rejected[code]++;
			return code;
		}
	}
	rx->accepted++;
	return CAN_OK;
}

int can_decode_host(const struct can_raw *f, struct can_host_rx *rx, int *msg)
{
	int frame = 0, code;
	const struct can_message *m = check_frame(f, CAN_FROM_HOST, rx->layout, &frame, &code);

	if (!m) {
		rx->rejected[code]++;
		return code;
	}
	const int k = m->items_per_frame;
	if (m->kind == CAN_KIND_SYNC) {
		rx->sync_counter = (uint8_t)can_signal_get(&m->signals[0], f->data);
		rx->sync_count++;
	} else if (m->kind == CAN_KIND_SETPOINT) {
		uint8_t c = (uint8_t)can_signal_get(&m->signals[k], f->data);
		if (rx->setpoint_started && c != rx->setpoint_counter) {
			if ((uint8_t)(c - rx->setpoint_counter) > 127) {
				rx->rejected[CAN_E_COUNTER]++; /* older than the group */
				return CAN_E_COUNTER;
			}
			rx->setpoint_frame_mask = 0;
		}
		rx->setpoint_started = 1;
		rx->setpoint_counter = c;
		for (int i = 0; i < k; i++) {
			int item = frame * k + i;
			if (item < CAN_COILS)
				rx->setpoint_a[item] = can_signal_get(&m->signals[i], f->data);
		}
		/* all frames of a group must agree on enable: any frame saying off turns it off */
		uint8_t en = (uint8_t)(can_signal_get(&m->signals[k + 1], f->data) > 0.5);
		rx->setpoint_enable = rx->setpoint_frame_mask ? (uint8_t)(rx->setpoint_enable & en) : en;
		rx->setpoint_frame_mask |= 1u << frame;
		if (rx->setpoint_frame_mask == (1u << m->n_frames) - 1) {
			memcpy(rx->setpoint_complete_a, rx->setpoint_a,
			       sizeof(rx->setpoint_complete_a));
			rx->setpoint_complete_enable = rx->setpoint_enable;
			rx->setpoint_complete_counter = c;
			rx->setpoint_complete_count++;
		}
	} else if (m->kind == CAN_KIND_HB) {
		code = take_heartbeat(m, f, &rx->host_hb_started, &rx->host_hb_counter,
				      &rx->host_hb_state, &rx->host_hb_count);
		if (code) {
			rx->rejected[code]++;
			return code;
		}
	}
	if (msg)
		*msg = (int)(m - can_messages);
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

void can_fd_frame_bits(int len, int *nominal_bits, int *data_bits)
{
	/* ISO 11898-1:2015, base format. Arbitration phase: SOF, 11-bit id, RRS, IDE, FDF,
	 * res, BRS (17 bits, dynamic stuffing), and after the data phase the CRC delimiter,
	 * ACK slot and delimiter, 7-bit EOF, 3-bit interframe space (14). */
	int arb = 17;
	*nominal_bits = arb + (arb - 1) / 4 + 14;
	/* Data phase: ESI, 4-bit DLC and the data (dynamic stuffing, worst case one bit per
	 * four), the 4-bit stuff count and the CRC (17 bits up to 16 data bytes, else 21)
	 * with their fixed stuff bits (one before and one after every 4 bits). */
	int dyn = 1 + 4 + 8 * len;
	int crc = len <= 16 ? 17 : 21;
	int fixed = (4 + crc + 3) / 4;
	*data_bits = dyn + dyn / 4 + 4 + crc + fixed;
}

double can_frame_time_s(const struct can_message *m, double nominal_bps, double data_bps)
{
	if (!m->fd)
		return can_frame_bits(m->len) / nominal_bps;
	int nb, db;
	can_fd_frame_bits(m->len, &nb, &db);
	return nb / nominal_bps + db / data_bps;
}

double can_bus_load(int layout, double exchange_hz, double nominal_bps, double data_bps)
{
	double busy_s = 0.0; /* per second */

	for (int m = 0; m < CANM_COUNT; m++) {
		const struct can_message *msg = &can_messages[m];
		if (!(msg->layouts & (1u << layout)))
			continue;
		double groups_s = msg->per_cycle > 0.0 ? msg->per_cycle * exchange_hz : msg->rate_hz;
		busy_s += groups_s * msg->n_frames * can_frame_time_s(msg, nominal_bps, data_bps);
	}
	return busy_s;
}
