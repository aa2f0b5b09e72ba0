/* freevib.c - logarithmic decrement of a free vibration (see freevib.h). */
#include "maglev/freevib.h"

#include <math.h>
#include <string.h>

#include "maglev/common.h"

#define FREEVIB_MAX_EXTREMA 512

/* Refine the turning point at sample k by the parabola through k-1, k, k+1. */
static void refine(const double *t, const double *x, size_t k, double *te, double *xe)
{
	double a = x[k - 1], b = x[k], c = x[k + 1];
	double den = a - 2.0 * b + c, s = 0.0;

	if (fabs(den) > 0.0)
		s = 0.5 * (a - c) / den;
	if (s > 0.5 || s < -0.5)
		s = 0.0;
	*te = t[k] + s * 0.5 * (t[k + 1] - t[k - 1]);
	*xe = b - 0.25 * (a - c) * s;
}

int freevib_estimate(const double *t, const double *x, size_t n, double inertia,
		     double min_swing, struct freevib_result *out)
{
	double te[FREEVIB_MAX_EXTREMA], xe[FREEVIB_MAX_EXTREMA];
	int ne = 0;

	memset(out, 0, sizeof(*out));
	if (n < 3)
		return -1;
	/* Turning points with hysteresis: a maximum counts once the signal has fallen
	 * min_swing below it (and a minimum once it has risen that much), so noise smaller
	 * than min_swing makes no turning points of its own. */
	int dir = x[1] >= x[0] ? 1 : -1; /* +1: looking for a maximum */
	size_t best = 0;
	for (size_t k = 1; k < n && ne < FREEVIB_MAX_EXTREMA; k++) {
		if ((dir > 0 && x[k] > x[best]) || (dir < 0 && x[k] < x[best]))
			best = k;
		else if (dir * (x[best] - x[k]) > min_swing) {
			if (best > 0 && best + 1 < n) {
				refine(t, x, best, &te[ne], &xe[ne]);
				ne++;
			}
			dir = -dir;
			best = k;
		}
	}
	out->n_extrema = ne;
	if (ne < 4)
		return -1;
	/* half peak-to-peak amplitudes at the midpoints between turning points */
	double sx = 0, sy = 0, sxx = 0, sxy = 0;
	int m = ne - 1;
	for (int k = 0; k < m; k++) {
		double amp = 0.5 * fabs(xe[k + 1] - xe[k]);
		double tm = 0.5 * (te[k] + te[k + 1]);
		if (!(amp > 0.0)) /* two equal turning points: no decay to measure */
			return -1;
		double y = log(amp);
		sx += tm;
		sy += y;
		sxx += tm * tm;
		sxy += tm * y;
	}
	double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx); /* -zeta omega_n */
	/* two turning points per period */
	out->period_s = 2.0 * (te[ne - 1] - te[0]) / (ne - 1);
	out->decrement = -slope * out->period_s;
	double d = out->decrement;
	out->zeta = d / sqrt(4.0 * MAGLEV_PI * MAGLEV_PI + d * d);
	out->f_damped_hz = 1.0 / out->period_s;
	out->f_natural_hz = out->f_damped_hz / sqrt(1.0 - out->zeta * out->zeta);
	out->damping = 2.0 * out->zeta * 2.0 * MAGLEV_PI * out->f_natural_hz * inertia;
	return 0;
}
