/* thermal.h - the coils' temperatures as the core knows them (issue 15): each winding's
 * lumped heat equation (winding.h) stepped every cycle from the measured currents, from
 * rig/winding/start_c at start-up. On the real rig this estimate is what the controller
 * knows of the coils' heat; on the simulated one, the rig's own truth is hw_sim's (the
 * same law, stepped every substep from the currents in the coils).
 *
 * A coil predicted above the insulation class less a margin lands the bench: the
 * prediction is the present temperature plus the present heating rate over a horizon
 * (about a landing's length), so that a coil heating fast lands early enough (controller.h,
 * CTL_FAULT_OVERTEMP). */
#ifndef MAGLEV_THERMAL_H
#define MAGLEV_THERMAL_H

#include "maglev/rig.h"

struct thermal_est {
	int n_coils;
	const struct rig *rig;
	double temp_c[MAGLEV_MAX_COILS];
	double rate_k_per_s[MAGLEV_MAX_COILS]; /* heating at the last step's currents */
};

/* Every coil at rig/winding/start_c. Start-up only. */
void thermal_init(struct thermal_est *t, const struct rig *rig);

/* dt_s at the coils' currents (held over the step; one that is not finite or beyond its
 * kind's limit counts as the limit). RT. */
void thermal_step(struct thermal_est *t, const double current_a[], double dt_s);

/* The hottest coil horizon_s ahead at its present heating rate (never below its present
 * temperature), and which it is (NaN if any is: the controller lands on it). RT. */
double thermal_predicted_max_c(const struct thermal_est *t, double horizon_s, int *coil);

/* The hottest coil now (NaN if any is). RT. */
double thermal_max_c(const struct thermal_est *t);

#endif
