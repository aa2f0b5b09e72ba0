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
#include "maglev/hw_io.h"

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
