/* test_traj.c - quintic moves: end points, speed, acceleration and jerk limits, and
 * preemption without a jump. */
#include <string.h>

#include "maglev/traj.h"
#include "testlib.h"

static struct traj_limits limits(void)
{
	struct traj_limits l;

	for (int a = 0; a < AX_COUNT; a++) {
		l.speed[a] = a < 3 ? 0.01 : 0.2;
		l.accel[a] = a < 3 ? 0.5 : 10.0;
		l.jerk[a] = a < 3 ? 5.0 : 400.0;
	}
	l.min_duration_s = 0.05;
	return l;
}

TEST(rest_to_rest_within_limits)
{
	struct traj tr;
	struct traj_limits l = limits();
	double p0[AX_COUNT] = {0}, z[AX_COUNT] = {0};
	double g[AX_COUNT] = {1e-3, -1e-3, 0.5e-3, 0.0175, 0, -0.0175};
	double p[AX_COUNT], v[AX_COUNT], a[AX_COUNT];
	double vmax[AX_COUNT] = {0}, amax[AX_COUNT] = {0}, jmax[AX_COUNT] = {0};
	double a_prev[AX_COUNT] = {0};

	traj_start(&tr, 1.0, p0, z, z, g, &l);
	for (double t = 1.0; t <= 1.0 + tr.duration_s + 0.01; t += 1e-4) {
		traj_sample(&tr, t, p, v, a);
		for (int k = 0; k < AX_COUNT; k++) {
			if (fabs(v[k]) > vmax[k])
				vmax[k] = fabs(v[k]);
			if (fabs(a[k]) > amax[k])
				amax[k] = fabs(a[k]);
			if (t > 1.0 && fabs(a[k] - a_prev[k]) / 1e-4 > jmax[k])
				jmax[k] = fabs(a[k] - a_prev[k]) / 1e-4;
			a_prev[k] = a[k];
		}
	}
	traj_sample(&tr, 1.0 + tr.duration_s, p, v, a);
	for (int k = 0; k < AX_COUNT; k++) {
		CHECK_NEAR(p[k], g[k], 1e-15);
		CHECK_NEAR(v[k], 0.0, 0.0);
		CHECK(vmax[k] <= l.speed[k] * (1 + 1e-6));
		CHECK(amax[k] <= l.accel[k] * (1 + 1e-3));
		CHECK(jmax[k] <= l.jerk[k] * (1 + 1e-3));
	}
	/* the 1 mm axes are jerk-limited here: the duration is cbrt(60 d / j) */
	CHECK_NEAR(tr.duration_s, cbrt(60.0 * 1e-3 / 5.0), 1e-12);
	traj_sample(&tr, 1.0, p, v, a);
	CHECK_NEAR(p[AX_X], 0.0, 1e-18);
	CHECK(traj_done(&tr, 1.0 + tr.duration_s));
}

TEST(preemption_is_continuous)
{
	struct traj tr;
	struct traj_limits l = limits();
	double z[AX_COUNT] = {0}, g1[AX_COUNT] = {1e-3, 0, 0, 0, 0, 0};
	double g2[AX_COUNT] = {-1e-3, 0.5e-3, 0, 0, 0, 0.01};
	double p[AX_COUNT], v[AX_COUNT], a[AX_COUNT];
	double p2[AX_COUNT], v2[AX_COUNT], a2[AX_COUNT];

	traj_start(&tr, 0.0, z, z, z, g1, &l);
	double tc = 0.4 * tr.duration_s;
	traj_sample(&tr, tc, p, v, a);
	CHECK(fabs(v[AX_X]) > 1e-3); /* preempted while moving fast */
	traj_start(&tr, tc, p, v, a, g2, &l);
	traj_sample(&tr, tc, p2, v2, a2);
	for (int k = 0; k < AX_COUNT; k++) {
		CHECK_NEAR(p2[k], p[k], 1e-15);
		CHECK_NEAR(v2[k], v[k], 1e-15);
		CHECK_NEAR(a2[k], a[k], 1e-12);
	}
	traj_sample(&tr, tc + tr.duration_s, p2, v2, a2);
	for (int k = 0; k < AX_COUNT; k++)
		CHECK_NEAR(p2[k], g2[k], 1e-15);
	/* the braking never runs past the old goal, and the limits hold throughout */
	double a_prev[AX_COUNT];
	memcpy(a_prev, a, sizeof(a_prev));
	for (double t = tc + 1e-4; t <= tc + tr.duration_s; t += 1e-4) {
		traj_sample(&tr, t, p2, v2, a2);
		CHECK(p2[AX_X] <= g1[AX_X] + 1e-12);
		for (int k = 0; k < AX_COUNT; k++) {
			CHECK(fabs(v2[k]) <= l.speed[k] * 1.01);
			CHECK(fabs(a2[k]) <= l.accel[k] * 1.01);
			CHECK(fabs(a2[k] - a_prev[k]) / 1e-4 <= l.jerk[k] * 1.01);
			a_prev[k] = a2[k];
		}
	}
}

static const struct test_case cases[] = {
	{"rest_to_rest_within_limits", test_rest_to_rest_within_limits},
	{"preemption_is_continuous", test_preemption_is_continuous},
};
TEST_MAIN(cases)
