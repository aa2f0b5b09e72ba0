/* hw_socketcan.h - the rig's backend over SocketCAN: coil amplifiers and gap sensors on a
 * CAN bus, speaking the protocol of can_proto.h (docs/can-protocol.md).
 *
 * Each exchange (every exchange_divider loop cycles) hw_write() sends SYNC and the
 * setpoints; the sensors sample on SYNC and answer with GAP frames, which the next
 * hw_read() drains from the non-blocking socket (kernel filters pass only the rig's ids
 * and error frames) and hands on as one complete group. The host heartbeat goes out at
 * 100 Hz. Faults are latched into hw_sample.faults, and the controller lands:
 *   HW_FAULT_SENSOR_TIMEOUT  no complete GAP group for sensor_timeout_exchanges exchanges
 *                            (the gaps are then reported invalid: no stale pose is used)
 *   HW_FAULT_AMP_TIMEOUT     no AMP_HB for amp_timeout_s
 *   HW_FAULT_AMP             an amplifier reports a fault (over-temperature, over-current,
 *                            supply, watchdog)
 *   HW_FAULT_BUS             bus-off, controller restarted, TX timeout, or sends failing
 *   HW_FAULT_LINK            the interface went away or down
 * Lost arbitration, protocol, transceiver and other error frames are counted.
 * hw_socketcan_recover() re-opens the socket and clears the latched faults without
 * stopping the loop.
 */
#ifndef MAGLEV_HW_SOCKETCAN_H
#define MAGLEV_HW_SOCKETCAN_H

#include "maglev/proto/can_proto.h"
#include "maglev/cansock.h"
#include "maglev/hw.h"
#include "maglev/params.h"

struct hw_socketcan_config {
	char interface[16];            /* can/interface (a string) */
	int layout;                    /* can/layout: enum can_layout, "classic" or "fd" */
	double nominal_bitrate_bps;    /* the bus's, for the load check at start-up */
	double data_bitrate_bps;       /* CAN FD's data phase */
	int exchange_divider;          /* one exchange every this many loop cycles */
	double max_bus_load;           /* start-up refuses a heavier configuration */
	int sensor_timeout_exchanges;
	double amp_timeout_s;
	double startup_timeout_s;      /* the rig must answer within it at open */
	int status_every;              /* AMP_STATUS groups expected every this many exchanges */
};
extern const struct param_table hw_socketcan_param_table;
/* The table (can/layout a name) and the string can/interface. */
int hw_socketcan_load_config(struct hw_socketcan_config *cfg, const struct param_source *src,
			     char *err, size_t errlen);

struct hw_socketcan_stats {
	uint64_t exchanges;
	uint64_t frames_rx, frames_tx;
	uint64_t tx_dropped;                       /* the queue was full */
	uint64_t gap_groups;                       /* complete GAP groups taken */
	uint64_t gap_missed;                       /* exchanges without a new group */
	uint64_t rejected[CAN_E_COUNT];            /* frames the decoder refused, by code */
	uint64_t error_frames[CANSOCK_ERR_CLASSES]; /* by class */
	uint64_t recoveries;
	uint32_t faults;                           /* latched HW_FAULT_* */
	double bus_load;                           /* of the configuration, computed */
	double temperature_c[MAGLEV_MAX_COILS];
	uint8_t amp_faults[MAGLEV_MAX_COILS];
};

/* The backend's state (opaque: it holds a socket and C11 atomics). */
struct hw_socketcan;

/* Open the interface (checks: it exists, is CAN, is up, has CAN FD for the fd layout; the
 * configuration's bus load is under max_bus_load) and wait up to startup_timeout_s for
 * the rig to answer (an AMP_HB). Nothing is energised: the amplifiers get enable = 0
 * until the controller lifts off. Start-up only. */
int hw_socketcan_open(struct hw_socketcan **out, const struct hw_socketcan_config *cfg,
		      int n_coils, const double limit_a[], double loop_period_s, char *err,
		      size_t errlen);
/* Its struct hw, for the loop (hw_read/hw_write/hw_close). */
struct hw *hw_socketcan_hw(struct hw_socketcan *b);
/* hw_close() and free. Shutdown only. */
void hw_socketcan_destroy(struct hw_socketcan *b);
/* The bus load of the configuration (fraction), as computed at open. */
double hw_socketcan_bus_load(const struct hw_socketcan *b);

/* Re-open the socket and, at the next cycle, swap it in and clear the latched faults.
 * Waits up to timeout_s for the loop to take it. Not RT: a service thread. */
int hw_socketcan_recover(struct hw_socketcan *b, double timeout_s, char *err, size_t errlen);

/* The counters as the last cycle published them; false when none yet. Any thread. */
bool hw_socketcan_stats(struct hw_socketcan *b, struct hw_socketcan_stats *out);

#endif
