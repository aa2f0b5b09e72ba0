/* hw_io.h - what one cycle reads from the rig (struct hw_sample: gap sensors, measured
 * coil currents, latched faults) and writes to it (struct hw_command: coil current
 * setpoints). The data alone: the estimator and the controller take and give these, and
 * only the loop talks to a backend (hw.h).
 */
#ifndef MAGLEV_HW_IO_H
#define MAGLEV_HW_IO_H

#include "maglev/common.h"

/* Faults a backend latches (hw_sample.faults); any of them makes the controller land. */
enum hw_fault_bits {
	HW_FAULT_SENSOR_TIMEOUT = 1u << 0, /* no sensor readings in time */
	HW_FAULT_AMP_TIMEOUT = 1u << 1,    /* the amplifiers' heartbeat stopped */
	HW_FAULT_AMP = 1u << 2,            /* an amplifier reported a fault */
	HW_FAULT_BUS = 1u << 3,            /* bus-off, controller restart, TX timeout */
	HW_FAULT_LINK = 1u << 4,           /* the interface went away or down */
	HW_FAULT_BITS = 5
};

struct hw_sample {
	uint64_t seq;                         /* increments with every fresh sample */
	uint32_t faults;                      /* enum hw_fault_bits, latched by the backend */
	double t_s;                           /* backend time of the sample */
	int n_sensors;
	double gap_m[MAGLEV_MAX_SENSORS];
	uint32_t gap_valid_mask;              /* bit s: reading s is in range and fresh */
	uint32_t late_exchanges;              /* the readings answer the exchange this many
					       * before the last one sent (0: the last); a
					       * bus's rig that answered late (socketcan) */
	int n_coils;
	double current_a[MAGLEV_MAX_COILS];   /* measured (or, without measurement, applied) */
	/* ground truth, which only a simulated rig has: the platform's true pose and velocity
	 * now (for the recorder, the tests and the campaigns; the controller never sees it) */
	bool truth_valid;
	double truth_q[AX_COUNT], truth_v[AX_COUNT];
	double truth_coil_temp_c[MAGLEV_MAX_COILS]; /* the windings' temperatures */
};

struct hw_command {
	int n_coils;
	bool enable;                          /* false: amplifiers off, every current zero */
	double current_a[MAGLEV_MAX_COILS];
};

#endif
