/* freevib.h - natural frequency and damping of a free vibration by logarithmic decrement,
 * as the paper estimates them from Fig. 10 (issue 3; the running server's experiment of
 * issue 6 uses the same estimator). Pure functions, no allocation.
 */
#ifndef MAGLEV_FREEVIB_H
#define MAGLEV_FREEVIB_H

#include <stddef.h>

struct freevib_result {
	int n_extrema;        /* turning points used */
	double period_s;      /* damped period, from the times of alternate extrema */
	double decrement;     /* logarithmic decrement per period */
	double zeta;          /* damping ratio */
	double f_damped_hz;
	double f_natural_hz;  /* f_damped / sqrt(1 - zeta^2) */
	double damping;       /* 2 zeta omega_n inertia: N s/m or N m s, for the given inertia */
};

/* x[k] at t[k] (n samples, t increasing): a decaying oscillation about a constant offset.
 * The turning points are found with a hysteresis of min_swing (a turning point counts only
 * once the signal has gone back by more than that; set it to a few times the noise of a
 * measured signal, 0 for a clean one), refined by a parabola, the half peak-to-peak
 * amplitudes between successive ones taken (which removes the offset), and the decrement
 * fitted by least squares to their logarithms against time. inertia (kg or kg m^2) turns
 * zeta into a damping coefficient. Returns 0, or -1 with fewer than 4 turning points or
 * two equal ones in a row. */
int freevib_estimate(const double *t_s, const double *x, size_t n, double inertia,
		     double min_swing, struct freevib_result *out);

#endif
