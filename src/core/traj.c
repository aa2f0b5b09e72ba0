/* traj.c - jerk-limited brakes and quintic moves inside a box (see traj.h; the proof
 * sketch of the invariant is in docs/control.md). */
#include "maglev/traj.h"

#include <math.h>
#include <string.h>

/* Rounding allowances of the admissibility test: relative on the limits, absolute on the
 * box (positions are of order 1e-3, their rounding of order 1e-19). */
#define LIM_TOL 1e-9
#define BOX_TOL 1e-15

void traj_hold(struct traj *tr, double t_s, const double p[AX_COUNT])
{
	memset(tr, 0, sizeof(*tr));
	tr->t0_s = t_s;
	memcpy(tr->goal, p, sizeof(tr->goal));
	for (int a = 0; a < AX_COUNT; a++)
		tr->brake[a].stop = p[a];
}

static double clamp(double x, double lo, double hi)
{
	return x < lo ? lo : (x > hi ? hi : x);
}

/* The state after t of constant jerk j from (p, v, a). */
static void advance(double t, double j, double *p, double *v, double *a)
{
	*p += t * (*v + t * (*a / 2.0 + t * j / 6.0));
	*v += t * (*a + t * j / 2.0);
	*a += t * j;
}

void traj_brake_plan(struct traj_brake *b, double p, double v, double a, double A, double J)
{
	/* s: the way the axis goes once its acceleration is brought to zero as fast as the
	 * jerk allows; in those coordinates (v, a scaled by s) the stop decelerates */
	double s = v + a * fabs(a) / (2.0 * J) >= 0.0 ? 1.0 : -1.0;
	double vs = s * v, as = s * a;
	double dur[3], jerk[3];
	int n = 0;

	memset(b, 0, sizeof(*b));
	if (v == 0.0 && a == 0.0) {
		b->stop = p;
		return;
	}
	/* the deepest deceleration a_p from which +J ends at v = a = 0:
	 * vs + (as^2 - a_p^2) / 2J - a_p^2 / 2J = 0 (>= 0 by the choice of s) */
	double ap2 = fmax(J * vs + 0.5 * as * as, 0.0);
	double ap = sqrt(ap2);
	if (ap <= A) {
		dur[n] = fmax((as + ap) / J, 0.0), jerk[n++] = -J;
		dur[n] = ap / J, jerk[n++] = J;
	} else {
		double v1 = vs + (as * as - A * A) / (2.0 * J); /* at a = -A */
		dur[n] = fmax((as + A) / J, 0.0), jerk[n++] = -J;
		dur[n] = fmax((v1 - A * A / (2.0 * J)) / A, 0.0), jerk[n++] = 0.0;
		dur[n] = A / J, jerk[n++] = J;
	}
	double t = 0.0, pp = p, vv = v, aa = a;
	for (int k = 0; k < n; k++) {
		b->p[k] = pp, b->v[k] = vv, b->a[k] = aa, b->j[k] = s * jerk[k];
		t += dur[k];
		b->t_end_s[k] = t;
		advance(dur[k], s * jerk[k], &pp, &vv, &aa);
	}
	b->n_phases = n;
	b->stop = pp;
}

void traj_brake_extent(const struct traj_brake *b, double *lo, double *hi, double *vmax)
{
	double t0 = 0.0;

	*lo = *hi = b->stop;
	*vmax = 0.0;
	for (int k = 0; k < b->n_phases; k++) {
		double d = b->t_end_s[k] - t0, jk = b->j[k];
		/* candidates: the phase's start, the zeros of v (position extremes) and of a
		 * (speed extremes) inside it; its end is the next start or the stop */
		double ts[4] = {0.0, -1.0, -1.0, -1.0};
		if (jk != 0.0) {
			double disc = b->a[k] * b->a[k] - 2.0 * jk * b->v[k];
			if (disc >= 0.0) {
				ts[1] = (-b->a[k] + sqrt(disc)) / jk;
				ts[2] = (-b->a[k] - sqrt(disc)) / jk;
			}
			ts[3] = -b->a[k] / jk;
		} else if (b->a[k] != 0.0) {
			ts[1] = -b->v[k] / b->a[k];
		}
		for (int c = 0; c < 4; c++) {
			if (!(ts[c] >= 0.0 && ts[c] <= d))
				continue;
			double p = b->p[k], v = b->v[k], a = b->a[k];
			advance(ts[c], jk, &p, &v, &a);
			*lo = fmin(*lo, p);
			*hi = fmax(*hi, p);
			*vmax = fmax(*vmax, fabs(v));
		}
		t0 = b->t_end_s[k];
	}
}

/* Is (p, v, a) admissible for limits V, A, J and the box [lo, hi]? Its brake into *b. */
static bool admissible(struct traj_brake *b, double p, double v, double a, double V, double A,
		       double J, double lo, double hi, double tol)
{
	double blo, bhi, bv;

	if (!(p >= lo - tol * BOX_TOL && p <= hi + tol * BOX_TOL &&
	      fabs(v) <= V * (1.0 + tol * LIM_TOL) && fabs(a) <= A * (1.0 + tol * LIM_TOL)))
		return false;
	/* a state that cannot stop without turning back (decelerating so hard that the speed
	 * reaches zero before the acceleration can): no plan makes one, and its brake would
	 * not move one way, nor stay admissible under larger limits */
	if (v != 0.0 && v * (v + a * fabs(a) / (2.0 * J)) < -tol * LIM_TOL * V * V)
		return false;
	traj_brake_plan(b, p, v, a, A, J);
	traj_brake_extent(b, &blo, &bhi, &bv);
	return blo >= lo - tol * BOX_TOL && bhi <= hi + tol * BOX_TOL &&
	       bv <= V * (1.0 + tol * LIM_TOL);
}

/* The brake of one axis from (p, v, a); a state that is not admissible is made so first:
 * position into the box, speed and acceleration to their limits, then the acceleration
 * zeroed and the speed scaled down to the largest from which the brake stays inside.
 * Returns whether it had to. */
static bool brake_axis(struct traj_brake *b, double p, double v, double a, double V, double A,
		       double J, double lo, double hi)
{
	if (admissible(b, p, v, a, V, A, J, lo, hi, 1.0)) /* with the rounding allowance */
		return false;
	p = isfinite(p) ? clamp(p, lo, hi) : clamp(0.0, lo, hi);
	v = isfinite(v) ? clamp(v, -V, V) : 0.0;
	a = isfinite(a) ? clamp(a, -A, A) : 0.0;
	if (!admissible(b, p, v, a, V, A, J, lo, hi, 0.0)) { /* strictly, from here on */
		double f_ok = 0.0, f_bad = 1.0;
		a = 0.0;
		if (!admissible(b, p, v, a, V, A, J, lo, hi, 0.0)) {
			for (int k = 0; k < 60; k++) { /* the brake's reach grows with the speed */
				double f = 0.5 * (f_ok + f_bad);
				if (admissible(b, p, f * v, 0.0, V, A, J, lo, hi, 0.0))
					f_ok = f;
				else
					f_bad = f;
			}
			traj_brake_plan(b, p, f_ok * v, 0.0, A, J);
		}
	}
	return true;
}

/* The quintic from (p, 0, 0) to goal at rest in T. */
static void fit(struct traj_segment *sg, double T, const double p[AX_COUNT],
		const double goal[AX_COUNT])
{
	double T3 = T * T * T;

	sg->duration_s = T;
	for (int a = 0; a < AX_COUNT; a++) {
		double h = goal[a] - p[a];
		double *c = sg->c[a];
		c[0] = p[a];
		c[1] = 0.0;
		c[2] = 0.0;
		c[3] = 10.0 * h / T3;
		c[4] = -15.0 * h / (T3 * T);
		c[5] = 6.0 * h / (T3 * T * T);
	}
}

void traj_start(struct traj *tr, double t_s, const double p[AX_COUNT],
		const double v[AX_COUNT], const double acc[AX_COUNT], const double goal[AX_COUNT],
		const struct traj_limits *lim)
{
	/* the limits the present state was planned with: the old brake's or its move's */
	const struct traj_limits *old =
		t_s - tr->t0_s < tr->brake_s ? &tr->brake_lim : &tr->lim;
	struct traj_limits bl = *lim;
	double stop[AX_COUNT], g[AX_COUNT], Tb = 0.0, T = lim->min_duration_s;
	bool norm = false;

	for (int a = 0; a < AX_COUNT; a++) {
		bl.speed[a] = fmax(lim->speed[a], old->speed[a]);
		bl.accel[a] = fmax(lim->accel[a], old->accel[a]);
		bl.jerk[a] = fmax(lim->jerk[a], old->jerk[a]);
		norm |= brake_axis(&tr->brake[a], p[a], v[a], acc[a], bl.speed[a], bl.accel[a],
				   bl.jerk[a], lim->pos_min[a], lim->pos_max[a]);
		struct traj_brake *b = &tr->brake[a];
		stop[a] = clamp(b->stop, lim->pos_min[a], lim->pos_max[a]);
		b->stop = stop[a];
		if (b->n_phases)
			Tb = fmax(Tb, b->t_end_s[b->n_phases - 1]);
		g[a] = isfinite(goal[a]) ? clamp(goal[a], lim->pos_min[a], lim->pos_max[a]) : stop[a];
	}
	/* Rest-to-rest quintic: peak speed 15/8 d / T, peak acceleration 10/sqrt(3) d / T^2,
	 * peak jerk 60 d / T^3 (at both ends). */
	for (int a = 0; a < AX_COUNT; a++) {
		double d = fabs(g[a] - stop[a]);
		double t_v = 1.875 * d / lim->speed[a];
		double t_a = sqrt(10.0 / sqrt(3.0) * d / lim->accel[a]);
		double t_j = cbrt(60.0 * d / lim->jerk[a]);
		T = fmax(T, fmax(t_v, fmax(t_a, t_j)));
	}
	tr->t0_s = t_s;
	tr->brake_s = Tb;
	tr->duration_s = Tb + T;
	fit(&tr->move, T, stop, g);
	memcpy(tr->goal, g, sizeof(tr->goal));
	tr->lim = *lim;
	tr->brake_lim = bl;
	tr->normalised += norm;
}

static void eval(const struct traj_segment *sg, double t, double p[AX_COUNT],
		 double v[AX_COUNT], double acc[AX_COUNT])
{
	for (int a = 0; a < AX_COUNT; a++) {
		const double *c = sg->c[a];
		p[a] = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
		v[a] = c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])));
		acc[a] = 2 * c[2] + t * (6 * c[3] + t * (12 * c[4] + t * 20 * c[5]));
	}
}

/* One axis of the brake at t since the plan's start. */
static void eval_brake(const struct traj_brake *b, double t, double *p, double *v, double *a)
{
	double t0 = 0.0;

	for (int k = 0; k < b->n_phases; k++) {
		if (t < b->t_end_s[k]) {
			*p = b->p[k], *v = b->v[k], *a = b->a[k];
			advance(t - t0, b->j[k], p, v, a);
			return;
		}
		t0 = b->t_end_s[k];
	}
	*p = b->stop, *v = 0.0, *a = 0.0;
}

void traj_sample(const struct traj *tr, double t_s, double p[AX_COUNT], double v[AX_COUNT],
		 double acc[AX_COUNT])
{
	double t = t_s - tr->t0_s;

	if (t < 0.0)
		t = 0.0;
	if (t >= tr->duration_s - 1e-12) { /* as traj_done() */
		for (int a = 0; a < AX_COUNT; a++) {
			p[a] = tr->goal[a];
			v[a] = 0.0;
			acc[a] = 0.0;
		}
	} else if (t < tr->brake_s) {
		for (int a = 0; a < AX_COUNT; a++)
			eval_brake(&tr->brake[a], t, &p[a], &v[a], &acc[a]);
	} else {
		eval(&tr->move, t - tr->brake_s, p, v, acc);
	}
}

bool traj_done(const struct traj *tr, double t_s)
{
	/* with a tolerance for the rounding of t0 + duration - t0 */
	return t_s - tr->t0_s >= tr->duration_s - 1e-12;
}
