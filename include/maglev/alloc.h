/* alloc.h - current allocation: a commanded wrench becomes coil currents.
 *
 * currents = gain * (bias + P w), with P the minimum-norm right inverse of the model's
 * wrench-per-ampere matrix B (so B P = I), then clamped to every coil's limit. gain ramps
 * the whole set on lift-off and off after landing. Clamping is reported so the controller
 * can stop integrating.
 */
#ifndef MAGLEV_ALLOC_H
#define MAGLEV_ALLOC_H

#include "maglev/model.h"

struct alloc {
	int n_coils;
	double P[MAGLEV_MAX_COILS][AX_COUNT];
	double bias_a[MAGLEV_MAX_COILS];
	double limit_a[MAGLEV_MAX_COILS];
};

/* Start-up only. */
int alloc_init(struct alloc *al, const struct lin_model *m);

/* RT: every cycle. Returns true when at least one current was clamped. Non-finite inputs
 * give zero currents and count as clamped. */
bool alloc_currents(const struct alloc *al, const double w[AX_COUNT], double gain,
		    double current_a[]);

#endif
