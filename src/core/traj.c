/* traj.c - quintic reference trajectories (see traj.h). */
#include "maglev/traj.h"

#include <math.h>
#include <string.h>

void traj_hold(struct traj *tr, double t_s, const double p[AX_COUNT])
{
	memset(tr, 0, sizeof(*tr));
	tr->t0_s = t_s;
	memcpy(tr->goal, p, sizeof(tr->goal));
}

/* The quintic from (p, v, acc) to goal at rest in T. */
static void fit(struct traj_segment *sg, double T, const double p[AX_COUNT],
		const double v[AX_COUNT], const double acc[AX_COUNT], const double goal[AX_COUNT])
{
	double T2 = T * T, T3 = T2 * T;

	sg->duration_s = T;
	for (int a = 0; a < AX_COUNT; a++) {
		double h = goal[a] - p[a];
		double *c = sg->c[a];
		c[0] = p[a];
		c[1] = v[a];
		c[2] = 0.5 * acc[a];
		c[3] = (20.0 * h - 12.0 * v[a] * T - 3.0 * acc[a] * T2) / (2.0 * T3);
		c[4] = (-30.0 * h + 16.0 * v[a] * T + 3.0 * acc[a] * T2) / (2.0 * T3 * T);
		c[5] = (12.0 * h - 6.0 * v[a] * T - acc[a] * T2) / (2.0 * T3 * T2);
	}
}

void traj_start(struct traj *tr, double t_s, const double p[AX_COUNT],
		const double v[AX_COUNT], const double acc[AX_COUNT], const double goal[AX_COUNT],
		const struct traj_limits *lim)
{
	double T = lim->min_duration_s, Tb = 0.0;
	double stop[AX_COUNT];
	bool moving = false;

	for (int a = 0; a < AX_COUNT; a++)
		moving = moving || fabs(v[a]) > 1e-3 * lim->speed[a] ||
			 fabs(acc[a]) > 1e-3 * lim->accel[a];
	/* Preempting a move: first brake to rest along the way it was going (at most at the
	 * acceleration limit, never past the old goal), then go to the new goal from rest. */
	if (moving) {
		Tb = lim->min_duration_s;
		for (int a = 0; a < AX_COUNT; a++) {
			/* the braking quintic's peak deceleration is 1.875 v / Tb: 0.94 a_max; its
			 * jerk at the start is -(6 v / Tb^2 + 4 acc / Tb): half the limit each */
			double t_b = 2.0 * fabs(v[a]) / lim->accel[a];
			double t_jv = sqrt(12.0 * fabs(v[a]) / lim->jerk[a]);
			double t_ja = 8.0 * fabs(acc[a]) / lim->jerk[a];
			t_b = fmax(t_b, fmax(t_jv, t_ja));
			if (t_b > Tb)
				Tb = t_b;
		}
		for (int a = 0; a < AX_COUNT; a++) {
			double d = 0.5 * v[a] * Tb + acc[a] * Tb * Tb / 12.0;
			double room = tr->goal[a] - p[a]; /* what the old move had left */
			if (d * room > 0.0 && fabs(d) > fabs(room))
				d = room;
			stop[a] = p[a] + d;
		}
		fit(&tr->brake, Tb, p, v, acc, stop);
	} else {
		memcpy(stop, p, sizeof(stop));
	}
	/* Rest-to-rest quintic: peak speed 1.875 d / T, peak acceleration 5.7735 d / T^2, peak
	 * jerk 60 d / T^3 (at both ends). */
	for (int a = 0; a < AX_COUNT; a++) {
		double d = fabs(goal[a] - stop[a]);
		double t_v = 1.875 * d / lim->speed[a];
		double t_a = sqrt(5.7735 * d / lim->accel[a]);
		double t_j = cbrt(60.0 * d / lim->jerk[a]);
		T = fmax(T, fmax(t_v, fmax(t_a, t_j)));
	}
	tr->t0_s = t_s;
	tr->brake_s = Tb;
	tr->duration_s = Tb + T;
	fit(&tr->move, T, stop, (const double[AX_COUNT]){0}, (const double[AX_COUNT]){0}, goal);
	memcpy(tr->goal, goal, sizeof(tr->goal));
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
		eval(&tr->brake, t, p, v, acc);
	} else {
		eval(&tr->move, t - tr->brake_s, p, v, acc);
	}
}

bool traj_done(const struct traj *tr, double t_s)
{
	/* with a tolerance for the rounding of t0 + duration - t0 */
	return t_s - tr->t0_s >= tr->duration_s - 1e-12;
}
