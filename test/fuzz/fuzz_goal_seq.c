/* fuzz_goal_seq.c - libFuzzer over goal sequences, values and timing together: the input
 * is a run of records (limits, then goals with the cycles to wait before each), fed to the
 * trajectory module as the controller feeds it; every cycle the reference must stay in its
 * box and within its speed, acceleration and jerk limits, and continuous at each goal, or
 * the target aborts. A record's doubles are taken as they are: NaN, infinities and
 * extremes included (the module clamps the goal into its box). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "maglev/traj.h"

static double take(const uint8_t **p, size_t *n)
{
	double d = 0.0;
	if (*n >= sizeof(d)) {
		memcpy(&d, *p, sizeof(d));
		*p += sizeof(d);
		*n -= sizeof(d);
	} else {
		*n = 0;
	}
	return d;
}

static unsigned take_u8(const uint8_t **p, size_t *n)
{
	unsigned v = 0;
	if (*n) {
		v = **p;
		(*p)++;
		(*n)--;
	}
	return v;
}

/* a limit from a byte: log-spaced across the tuning's safe range */
static double limit_from(unsigned byte, double lo, double hi)
{
	return lo * pow(hi / lo, byte / 255.0);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct traj tr;
	struct traj_limits l;
	double p[AX_COUNT] = {0}, v[AX_COUNT], a[AX_COUNT], a_prev[AX_COUNT] = {0};
	double goal[AX_COUNT], dt = 5e-4, t = 0.0;

	for (int ax = 0; ax < AX_COUNT; ax++) {
		bool tr_ax = ax < 3;
		l.speed[ax] = limit_from(take_u8(&data, &size), tr_ax ? 1e-4 : 1e-3, tr_ax ? 0.05 : 1.0);
		l.accel[ax] = limit_from(take_u8(&data, &size), tr_ax ? 0.01 : 0.1, tr_ax ? 2.0 : 40.0);
		l.jerk[ax] = limit_from(take_u8(&data, &size), tr_ax ? 1.0 : 10.0, tr_ax ? 200.0 : 4000.0);
		l.pos_min[ax] = tr_ax ? -1e-3 : -0.017453292519943295;
		l.pos_max[ax] = -l.pos_min[ax];
	}
	l.min_duration_s = 0.05;
	traj_hold(&tr, 0.0, p);
	for (int g = 0; g < 64 && size > 0; g++) {
		unsigned wait = take_u8(&data, &size); /* cycles before this goal: 0 = the same cycle */
		for (unsigned k = 0; k < wait; k++) {
			t += dt;
			traj_sample(&tr, t, p, v, a);
			for (int ax = 0; ax < AX_COUNT; ax++) {
				if (!(p[ax] >= l.pos_min[ax] - 1e-15 && p[ax] <= l.pos_max[ax] + 1e-15))
					abort();
				if (!(fabs(v[ax]) <= l.speed[ax] * (1 + 1e-9)) ||
				    !(fabs(a[ax]) <= l.accel[ax] * (1 + 1e-9)) ||
				    !(fabs(a[ax] - a_prev[ax]) <= l.jerk[ax] * dt * (1 + 1e-6)))
					abort();
				a_prev[ax] = a[ax];
			}
		}
		for (int ax = 0; ax < AX_COUNT; ax++)
			goal[ax] = take(&data, &size);
		double p0[AX_COUNT], v0[AX_COUNT], a0[AX_COUNT];
		traj_sample(&tr, t, p0, v0, a0);
		traj_start(&tr, t, p0, v0, a0, goal, &l);
		traj_sample(&tr, t, p, v, a);
		for (int ax = 0; ax < AX_COUNT; ax++)
			if (!(fabs(p[ax] - p0[ax]) <= 1e-16 + 1e-13 * fabs(l.pos_max[ax])) ||
			    !(fabs(v[ax] - v0[ax]) <= 1e-9 * l.speed[ax]))
				abort();
	}
	if (tr.normalised)
		abort(); /* a state of its own plans was never inadmissible */
	return 0;
}
