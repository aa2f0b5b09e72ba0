/* traj.c - quintic reference trajectories (see traj.h). */
#include "maglev/traj.h"

#include <math.h>
#include <string.h>

void traj_hold(struct traj *tr, double t_s, const double p[AX_COUNT])
{
	memset(tr, 0, sizeof(*tr));
	tr->t0_s = t_s;
	for (int a = 0; a < AX_COUNT; a++) {
		tr->c[a][0] = p[a];
		tr->goal[a] = p[a];
	}
}

void traj_start(struct traj *tr, double t_s, const double p[AX_COUNT],
		const double v[AX_COUNT], const double acc[AX_COUNT], const double goal[AX_COUNT],
		const struct traj_limits *lim)
{
	double T = lim->min_duration_s;

	/* Rest-to-rest quintic: peak speed 1.875 d / T, peak acceleration 5.7735 d / T^2. An
	 * initial velocity needs time to be taken out: at least 2 |v| / a_max. */
	for (int a = 0; a < AX_COUNT; a++) {
		double d = fabs(goal[a] - p[a]);
		double t_v = 1.875 * d / lim->speed[a];
		double t_a = sqrt(5.7735 * d / lim->accel[a]);
		double t_0 = 2.0 * fabs(v[a]) / lim->accel[a];
		if (t_v > T)
			T = t_v;
		if (t_a > T)
			T = t_a;
		if (t_0 > T)
			T = t_0;
	}
	tr->t0_s = t_s;
	tr->duration_s = T;
	for (int a = 0; a < AX_COUNT; a++) {
		double h = goal[a] - p[a];
		double T2 = T * T, T3 = T2 * T;
		tr->goal[a] = goal[a];
		tr->c[a][0] = p[a];
		tr->c[a][1] = v[a];
		tr->c[a][2] = 0.5 * acc[a];
		tr->c[a][3] = (20.0 * h - 12.0 * v[a] * T - 3.0 * acc[a] * T2) / (2.0 * T3);
		tr->c[a][4] = (-30.0 * h + 16.0 * v[a] * T + 3.0 * acc[a] * T2) / (2.0 * T3 * T);
		tr->c[a][5] = (12.0 * h - 6.0 * v[a] * T - acc[a] * T2) / (2.0 * T3 * T2);
	}
}

void traj_sample(const struct traj *tr, double t_s, double p[AX_COUNT], double v[AX_COUNT],
		 double acc[AX_COUNT])
{
	double t = t_s - tr->t0_s;

	if (t < 0.0)
		t = 0.0;
	if (t >= tr->duration_s) {
		for (int a = 0; a < AX_COUNT; a++) {
			p[a] = tr->goal[a];
			v[a] = 0.0;
			acc[a] = 0.0;
		}
		return;
	}
	for (int a = 0; a < AX_COUNT; a++) {
		const double *c = tr->c[a];
		p[a] = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
		v[a] = c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])));
		acc[a] = 2 * c[2] + t * (6 * c[3] + t * (12 * c[4] + t * 20 * c[5]));
	}
}

bool traj_done(const struct traj *tr, double t_s)
{
	return t_s - tr->t0_s >= tr->duration_s;
}
