/* alloc.h - current allocation: a commanded wrench becomes coil currents.
 *
 * currents = gain * (bias + P w), with P the weighted minimum-norm right inverse of the
 * model's wrench-per-ampere matrix B at the present pose (B P = I; it minimises
 * sum (i_j / limit_j)^2, so coils with more room take more), then kept within every coil's
 * limit. When the limits bind, the wrench is split into the stabilising axes (those the
 * model says are open-loop unstable, which must never lose their feedback) and the rest:
 * the rest is scaled down first, by the largest factor in [0, 1] that fits; only if the
 * stabilising part alone does not fit is it scaled too; only if the bias alone does not
 * fit is anything clamped. gain ramps the whole set on lift-off and off after landing.
 * Every call is RT-safe; a current above its limit never leaves alloc_currents().
 */
#ifndef MAGLEV_ALLOC_H
#define MAGLEV_ALLOC_H

#include "maglev/model.h"

struct alloc {
	int n_coils;
	double P[MAGLEV_MAX_COILS][AX_COUNT];
	double bias_a[MAGLEV_MAX_COILS];
	double limit_a[MAGLEV_MAX_COILS];
	uint32_t priority_mask;  /* 1 << axis: the stabilising axes */
	/* of the last call: the scale of the non-stabilising part (1: all of it), of the
	 * stabilising part, and whether anything had to be clamped */
	double scale_rest, scale_priority;
};

/* P from m->B; priority_mask from the model unless given (0: the axes whose diagonal
 * stiffness m->K[a][a] is negative). Start-up only. */
int alloc_init(struct alloc *al, const struct lin_model *m, uint32_t priority_mask);

/* P again from B at the present pose (6 x n, stride MAGLEV_MAX_COILS). Keeps the old P and
 * returns nonzero when B has lost rank. RT-safe. */
int alloc_update(struct alloc *al, const double B[AX_COUNT][MAGLEV_MAX_COILS]);

/* RT: every cycle. Returns true when the wrench could not be produced whole (a part
 * scaled or a current clamped). Non-finite inputs give zero currents. */
bool alloc_currents(struct alloc *al, const double w[AX_COUNT], double gain,
		    double current_a[]);

#endif
