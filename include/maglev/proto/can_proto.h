/* can_proto.h - the rig's CAN protocol: one message table from which the codec, the DBC
 * file (maglev_can_dbc, config/maglev.dbc) and docs/can-protocol.md derive.
 *
 * Two layouts of the same content: classic CAN (8-byte frames; a 1 Mbit/s bus carries an
 * exchange at up to 500 Hz) and CAN FD (one frame per message; 2 kHz at 1 / 5 Mbit/s).
 * SYNC and the heartbeats are classic frames in both.
 *
 * Every signal is little-endian ("Intel", DBC @1+ / @1-), physical = raw * scale; signed
 * signals are two's complement. A message is a group of frames with consecutive ids; each
 * frame carries items_per_frame items (coils or sensors: item i of frame f is number
 * f * items_per_frame + i) and frame-level signals (counters, flags). The codec is pure
 * functions over struct can_raw (no socket, no Linux header): the SocketCAN backend and the
 * rig emulator wrap it. A frame with an unknown id, the wrong length, a counter that does
 * not follow, or a value outside its signal's range is rejected with a code and counted,
 * and changes no data (a heartbeat's resynchronisation point excepted, see
 * can_decode_rx()); unused bits are not checked. The caller passes the id as received:
 * extended-id, RTR and error frames, whose flag bits are part of a SocketCAN can_id, then
 * match nothing and are rejected as unknown.
 */
#ifndef MAGLEV_CAN_PROTO_H
#define MAGLEV_CAN_PROTO_H

#include <stddef.h>
#include <stdint.h>

#include "maglev/common.h"

#define CAN_MAX_DATA 64
#define CAN_GAPS 8
#define CAN_COILS 14 /* the rig's: the layout has room for 16 setpoints, 14 statuses */

struct can_raw {
	uint32_t id;   /* 11-bit standard id (SocketCAN's flag bits make it unknown) */
	uint8_t len;   /* data bytes */
	uint8_t fd;    /* 1: a CAN FD frame */
	uint8_t data[CAN_MAX_DATA];
};

enum can_layout { CAN_LAYOUT_CLASSIC = 0, CAN_LAYOUT_FD = 1 };
#define CAN_IN_CLASSIC (1u << CAN_LAYOUT_CLASSIC)
#define CAN_IN_FD (1u << CAN_LAYOUT_FD)
const char *can_layout_name(int layout);

struct can_signal {
	const char *name;   /* with item >= 0: "<item_name>_<n>_<name>" in the DBC */
	int8_t item;        /* index of the item within the frame, -1: of the frame */
	uint16_t start_bit;
	uint8_t bits;
	uint8_t is_signed;
	double scale;
	double min, max;    /* physical range; outside it a received frame is rejected */
	const char *unit;
};

enum can_sender { CAN_FROM_HOST = 0, CAN_FROM_RIG = 1 };

/* What a message carries. The signals of a message with items are in this order:
 *   CAN_KIND_SETPOINT: current_0 .. current_{k-1}, counter, enable
 *   CAN_KIND_GAP:      gap_0 .. gap_{k-1}, counter, valid_0 .. valid_{k-1}
 *   CAN_KIND_AMP:      (current_meas_i, temperature_i, faults_i) for i < k
 * with k = items_per_frame; SYNC: counter; heartbeats: counter, state. */
enum can_kind { CAN_KIND_SYNC, CAN_KIND_SETPOINT, CAN_KIND_GAP, CAN_KIND_AMP, CAN_KIND_HB };

/* AMP_STATUS fault flags */
enum {
	CAN_AMP_OVERTEMP = 1u << 0,
	CAN_AMP_OVERCURRENT = 1u << 1,
	CAN_AMP_SUPPLY = 1u << 2,
	CAN_AMP_WATCHDOG = 1u << 3, /* no setpoint in time: the amplifier switched off */
};

struct can_message {
	const char *name;
	uint32_t id;          /* of the first frame */
	uint8_t n_frames;
	uint8_t len;          /* data bytes of each frame */
	uint8_t fd;           /* 1: a CAN FD frame */
	uint8_t layouts;      /* CAN_IN_CLASSIC | CAN_IN_FD: the layouts it belongs to */
	uint8_t kind;         /* enum can_kind */
	uint8_t sender;       /* enum can_sender */
	uint8_t items_per_frame, n_items;
	const char *item_name;
	double per_cycle;     /* groups per loop cycle (0: at rate_hz) */
	double rate_hz;
	const struct can_signal *signals;
	int n_signals;
	const char *comment;
};

enum can_msg_index {
	CANM_SYNC = 0,
	CANM_SETPOINT,
	CANM_GAP,
	CANM_AMP_STATUS,
	CANM_SETPOINT_FD,
	CANM_GAP_FD,
	CANM_AMP_STATUS_FD,
	CANM_HOST_HB,
	CANM_AMP_HB,
	CANM_COUNT
};

extern const struct can_message can_messages[CANM_COUNT];

enum can_error {
	CAN_OK = 0,
	CAN_E_UNKNOWN_ID = 1,
	CAN_E_LENGTH = 2,
	CAN_E_COUNTER = 3,
	CAN_E_RANGE = 4,
	CAN_E_FORMAT = 5, /* an FD frame where a classic one belongs, or the other layout's */
	CAN_E_COUNT
};
const char *can_error_name(int code);

/* Raw bits, little-endian order (bit b is bit b % 8 of byte b / 8). RT-safe. */
uint64_t can_get_bits(const uint8_t *data, int start_bit, int bits);
void can_put_bits(uint8_t *data, int start_bit, int bits, uint64_t value);

/* A signal's physical value in a frame, and the raw value for a physical one (rounded,
 * clamped to the signal's range and raw width; NaN gives 0). RT-safe. */
double can_signal_get(const struct can_signal *s, const uint8_t *data);
void can_signal_put(const struct can_signal *s, uint8_t *data, double value);

/* The message of an id and its frame index; NULL when the id is not in the table. */
const struct can_message *can_message_of(uint32_t id, int *frame);
/* The layout's message of a kind (SETPOINT, GAP, AMP; SYNC and the heartbeats: the one). */
const struct can_message *can_message_for(int layout, int kind, int sender);

/* ---- host side --------------------------------------------------------------------- */

void can_encode_sync(uint8_t counter, struct can_raw *out);
/* The cycle's SETPOINT frames of the layout for n currents (out[0 .. n_frames-1], at most
 * CAN_MAX_FRAMES); returns the count. */
#define CAN_MAX_FRAMES 8
int can_encode_setpoints(int layout, const double current_a[], int n, uint8_t counter,
			 int enable, struct can_raw out[]);
/* A heartbeat (CANM_HOST_HB or CANM_AMP_HB). */
void can_encode_heartbeat(int msg, uint8_t counter, uint8_t state, struct can_raw *out);

/* What the host has received from the rig, and what it rejected. */
#define CAN_GAP_WINDOW 2 /* GAP frames may answer the last SYNC or the two before it */
struct can_rx {
	int layout;                  /* enum can_layout: the other layout's frames are refused */
	uint8_t sync_counter;        /* the host sets it to the last SYNC it sent */
	double gap_m[CAN_GAPS];      /* the group being received */
	uint32_t gap_valid_mask;     /* as the sensors sent them, for gap_counter */
	uint32_t gap_frame_mask;     /* GAP frames received for gap_counter */
	uint8_t gap_counter;         /* the SYNC counter these gaps answer */
	int gap_started;
	/* the newest complete group: what the backend hands to the loop */
	double gap_complete_m[CAN_GAPS];
	uint32_t gap_complete_valid_mask;
	uint8_t gap_complete_counter;
	uint64_t gap_complete_count;
	double current_meas_a[MAGLEV_MAX_COILS];
	double temperature_c[MAGLEV_MAX_COILS];
	uint8_t amp_faults[MAGLEV_MAX_COILS];
	uint8_t amp_hb_counter, amp_hb_state;
	int amp_hb_started;
	uint64_t amp_hb_count;
	uint64_t accepted;
	uint64_t rejected[CAN_E_COUNT]; /* by code */
};

/* Decode one frame from the rig into rx. Returns CAN_OK or the code it was rejected with
 * (counted in rx->rejected; no data in rx changes). GAP frames must answer sync_counter or
 * one of the CAN_GAP_WINDOW SYNCs before it (else bad counter); a newer counter than the
 * group's starts a new group; a group with all its frames becomes the complete one. A
 * gap whose valid bit is clear is not range-checked (a failed sensor may send anything)
 * and its value is not taken. An AMP_HB counter must be the last one + 1; a rejected one
 * still becomes the point the next must follow (so that one lost heartbeat costs one
 * rejection, not all that follow). RT-safe. */
int can_decode_rx(const struct can_raw *f, struct can_rx *rx);

/* Start receiving in a layout (everything else zero). */
void can_rx_init(struct can_rx *rx, int layout);

/* ---- rig side (the emulator; tests) -------------------------------------------------- */

int can_encode_gaps(int layout, const double gap_m[], uint32_t valid_mask, uint8_t counter,
		    struct can_raw out[]);
int can_encode_amp_status(int layout, const double current_a[], const double temperature_c[],
			  const uint8_t faults[], struct can_raw out[]);

/* What the rig has received from the host. */
struct can_host_rx {
	int layout;
	uint8_t sync_counter;        /* of the last SYNC */
	uint64_t sync_count;
	double setpoint_a[CAN_COILS];          /* the group being received */
	uint8_t setpoint_enable, setpoint_counter;
	uint32_t setpoint_frame_mask;
	int setpoint_started;
	double setpoint_complete_a[CAN_COILS]; /* the newest complete group */
	uint8_t setpoint_complete_enable, setpoint_complete_counter;
	uint64_t setpoint_complete_count;
	uint8_t host_hb_counter, host_hb_state;
	int host_hb_started;
	uint64_t host_hb_count;
	uint64_t accepted;
	uint64_t rejected[CAN_E_COUNT];
};
void can_host_rx_init(struct can_host_rx *rx, int layout);
/* Decode one frame from the host; *msg is set to its message index (CANM_*) when
 * accepted. A SETPOINT frame of an older exchange than the group being received is a bad
 * counter; a group with all its frames becomes the complete one. Same rules as
 * can_decode_rx() otherwise. RT-safe. */
int can_decode_host(const struct can_raw *f, struct can_host_rx *rx, int *msg);

/* ---- bus load ---------------------------------------------------------------------------- */

/* Bits on the bus of one classic data frame with a standard id and len data bytes, with
 * worst-case bit stuffing and the 3-bit interframe space. */
int can_frame_bits(int len);
/* One CAN FD frame (standard id, bit-rate switch) of len bytes, worst-case stuffing: bits
 * at the nominal (arbitration) rate and at the data rate. */
void can_fd_frame_bits(int len, int *nominal_bits, int *data_bits);
/* Seconds on the bus of one frame of message m. */
double can_frame_time_s(const struct can_message *m, double nominal_bps, double data_bps);

/* Fraction of the bus that a layout's traffic takes with the loop exchanging frames at
 * exchange_hz (worst-case stuffing; data_bps is used by CAN FD frames only). */
double can_bus_load(int layout, double exchange_hz, double nominal_bps, double data_bps);

#endif
