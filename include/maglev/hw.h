/* hw.h - the backend interface: what the real-time cycle reads from the rig (gap sensors,
 * measured coil currents) and writes to it (coil current setpoints).
 *
 * A backend is a small ops table (read, write, safe_stop, close); each implementation embeds
 * struct hw in its own state and reaches that state with maglev_container_of(). The cycle
 * calls hw_read() at its start and hw_write() at its end; both are RT-safe for every backend.
 * hw_write() is the last line of defence: it replaces a non-finite setpoint by zero and
 * clamps every setpoint to its coil's limit before the backend sees it.
 */
#ifndef MAGLEV_HW_H
#define MAGLEV_HW_H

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
	int n_coils;
	double current_a[MAGLEV_MAX_COILS];   /* measured (or, without measurement, applied) */
	/* ground truth, which only a simulated rig has: the platform's true pose and velocity
	 * now (for the recorder, the tests and the campaigns; the controller never sees it) */
	bool truth_valid;
	double truth_q[AX_COUNT], truth_v[AX_COUNT];
};

struct hw_command {
	int n_coils;
	bool enable;                          /* false: amplifiers off, every current zero */
	double current_a[MAGLEV_MAX_COILS];
};

struct hw;

struct hw_ops {
	const char *name;
	int (*read)(struct hw *hw, struct hw_sample *out);         /* RT */
	int (*write)(struct hw *hw, const struct hw_command *cmd); /* RT */
	void (*safe_stop)(struct hw *hw);                          /* RT: currents to zero */
	void (*close)(struct hw *hw);                              /* start-up/shutdown only */
};

struct hw {
	const struct hw_ops *ops;
	int n_coils;
	double limit_a[MAGLEV_MAX_COILS];
	uint64_t clamped_count;               /* setpoints hw_write() had to clamp or zero */
};

/* Common part of every backend's open: set the ops and the current limits. */
void hw_init(struct hw *hw, const struct hw_ops *ops, int n_coils, const double limit_a[]);

int hw_read(struct hw *hw, struct hw_sample *out);
int hw_write(struct hw *hw, const struct hw_command *cmd);
void hw_safe_stop(struct hw *hw);
void hw_close(struct hw *hw);

/* The name of fault bit (enum hw_fault_bits), for messages; "?" for none. */
const char *hw_fault_name(int bit);

#endif
