/* alloc.c - weighted minimum-norm current allocation with priorities (see alloc.h). */
#include "maglev/alloc.h"

#include <math.h>
#include <string.h>

#include "maglev/linalg.h"

int alloc_update(struct alloc *al, const double B[AX_COUNT][MAGLEV_MAX_COILS])
{
	/* P = L^2 B^T (B L^2 B^T)^-1 with L = diag(limits): the plain right inverse of B L,
	 * scaled back by L */
	double BL[AX_COUNT * MAGLEV_MAX_COILS] = {0}, Q[MAGLEV_MAX_COILS * AX_COUNT];
	const int n = al->n_coils;

	for (int a = 0; a < AX_COUNT; a++)
		for (int j = 0; j < n; j++)
			BL[a * n + j] = B[a][j] * al->limit_a[j];
	int rc = la_pinv_right(AX_COUNT, n, BL, Q);
	if (rc)
		return rc;
	for (int j = 0; j < n; j++)
		for (int b = 0; b < AX_COUNT; b++)
			al->P[j][b] = al->limit_a[j] * Q[j * AX_COUNT + b];
	return 0;
}

int alloc_init(struct alloc *al, const struct lin_model *m, uint32_t priority_mask)
{
	memset(al, 0, sizeof(*al));
	al->n_coils = m->n_coils;
	for (int j = 0; j < m->n_coils; j++) {
		al->bias_a[j] = m->bias_a[j];
		al->limit_a[j] = m->limit_a[j];
		if (!(m->limit_a[j] > 0.0))
			return MAGLEV_EINVAL;
	}
	al->priority_mask = priority_mask;
	if (!priority_mask)
		for (int a = 0; a < AX_COUNT; a++)
			if (m->K[a][a] < 0.0)
				al->priority_mask |= 1u << a;
	al->scale_rest = al->scale_priority = 1.0;
	return alloc_update(al, m->B);
}

/* The largest s in [0, 1] with |base_j + s d_j| <= limit_j for every coil (base within
 * its limits). */
static double fit_scale(const struct alloc *al, const double *base, const double *d)
{
	double s = 1.0;

	for (int j = 0; j < al->n_coils; j++) {
		double L = al->limit_a[j];
		if (d[j] > 0.0 && base[j] + s * d[j] > L)
			s = (L - base[j]) / d[j];
		else if (d[j] < 0.0 && base[j] + s * d[j] < -L)
			s = (-L - base[j]) / d[j];
	}
	return s < 0.0 ? 0.0 : s;
}

static bool within(const struct alloc *al, const double *i)
{
	for (int j = 0; j < al->n_coils; j++)
		if (fabs(i[j]) > al->limit_a[j])
			return false;
	return true;
}

bool alloc_currents(struct alloc *al, const double w[AX_COUNT], double gain,
		    double current_a[])
{
	double base[MAGLEV_MAX_COILS] = {0}, pri[MAGLEV_MAX_COILS] = {0}, rest[MAGLEV_MAX_COILS] = {0};
	bool finite = isfinite(gain);
	const int n = al->n_coils;

	for (int a = 0; a < AX_COUNT; a++)
		finite = finite && isfinite(w[a]);
	al->scale_rest = al->scale_priority = 1.0;
	if (!finite) {
		memset(current_a, 0, sizeof(double) * (size_t)n);
		al->scale_rest = al->scale_priority = 0.0;
		return true;
	}
	for (int j = 0; j < n; j++) {
		double p = 0.0, r = 0.0;
		for (int a = 0; a < AX_COUNT; a++) {
			double x = al->P[j][a] * w[a];
			if (al->priority_mask & (1u << a))
				p += x;
			else
				r += x;
		}
		base[j] = gain * al->bias_a[j];
		pri[j] = gain * p;
		rest[j] = gain * r;
	}
	bool clamped = false;
	if (!within(al, base)) {
		/* the bias alone is over a limit (a limit below its bias): clamp what is left */
		al->scale_priority = al->scale_rest = 0.0;
		for (int j = 0; j < n; j++) {
			double L = al->limit_a[j];
			current_a[j] = base[j] > L ? L : base[j] < -L ? -L : base[j];
		}
		return true;
	}
	al->scale_priority = fit_scale(al, base, pri);
	for (int j = 0; j < n; j++)
		base[j] += al->scale_priority * pri[j];
	al->scale_rest = al->scale_priority < 1.0 ? 0.0 : fit_scale(al, base, rest);
	for (int j = 0; j < n; j++) {
		double i = base[j] + al->scale_rest * rest[j], L = al->limit_a[j];
		/* rounding can leave a hair above the limit: the limit is absolute */
		if (!isfinite(i)) {
			i = 0.0;
			clamped = true;
		} else if (i > L) {
			i = L;
		} else if (i < -L) {
			i = -L;
		}
		current_a[j] = i;
	}
	return clamped || al->scale_priority < 1.0 || al->scale_rest < 1.0;
}
