/* test_body.c - the platform's rigid-body dynamics: torque-free motion conserves energy and
 * angular momentum, a constant force gives the parabola, a small rotation obeys the linear
 * model, and poses convert both ways. */
#include <string.h>

#include "maglev/body.h"
#include "testlib.h"

static void no_wrench(void *ctx, const struct body_state *s, double f[3], double t[3])
{
	(void)ctx;
	(void)s;
	memset(f, 0, 3 * sizeof(double));
	memset(t, 0, 3 * sizeof(double));
}

TEST(torque_free_tumbling_conserves_energy_and_momentum)
{
	struct body b;
	struct body_state s = {{0, 0, 0}, {0, 0, 0, 1}, {0, 0, 0}, {0.2, 8.0, 0.3}};
	const double I[3][3] = {{1e-4, 0, 0}, {0, 2e-4, 0}, {0, 0, 3e-4}};
	double L0[3], L1[3];

	CHECK(body_init(&b, 0.22, I) == 0);
	double e0 = body_kinetic_energy(&b, &s);
	body_angular_momentum(&b, &s, L0);
	/* spinning about the intermediate axis: it tumbles, the invariants must not move */
	double wy_min = 1e9;
	for (int k = 0; k < 20000; k++) {
		body_step(&b, &s, 1e-4, no_wrench, NULL);
		if (fabs(s.w_rad_s[1]) < wy_min)
			wy_min = fabs(s.w_rad_s[1]);
	}
	body_angular_momentum(&b, &s, L1);
	CHECK_NEAR(body_kinetic_energy(&b, &s) / e0, 1.0, 1e-8);
	for (int i = 0; i < 3; i++)
		CHECK_NEAR(L1[i], L0[i], 1e-8 * 1.6e-3);
	CHECK(wy_min < 1.0); /* it did tumble: the spin left the intermediate axis */
	double n = sqrt(s.q[0] * s.q[0] + s.q[1] * s.q[1] + s.q[2] * s.q[2] + s.q[3] * s.q[3]);
	CHECK_NEAR(n, 1.0, 1e-14);
}

static void push(void *ctx, const struct body_state *s, double f[3], double t[3])
{
	(void)s;
	memcpy(f, ctx, 3 * sizeof(double));
	memset(t, 0, 3 * sizeof(double));
}

TEST(constant_force_gives_the_parabola)
{
	struct body b;
	struct body_state s = {{0, 0, 0}, {0, 0, 0, 1}, {1e-3, 0, 0}, {0, 0, 0}};
	const double I[3][3] = {{3.25e-4, 0, 0}, {0, 3.31e-4, 0}, {0, 0, 3.24e-4}};
	double f[3] = {0, 0, -0.22 * 9.80665};

	CHECK(body_init(&b, 0.22, I) == 0);
	for (int k = 0; k < 1000; k++)
		body_step(&b, &s, 1e-4, push, f);
	CHECK_NEAR(s.p_m[2], -0.5 * 9.80665 * 0.01, 1e-15);
	CHECK_NEAR(s.p_m[0], 1e-3 * 0.1, 1e-16);
	CHECK_NEAR(s.v_m_s[2], -9.80665 * 0.1, 1e-13);
}

struct spring {
	double k_n_m_rad;
};

static void twist_spring(void *ctx, const struct body_state *s, double f[3], double t[3])
{
	const struct spring *sp = ctx;
	double pose[AX_COUNT];

	body_to_pose(s, pose, NULL);
	memset(f, 0, 3 * sizeof(double));
	t[0] = t[1] = 0.0;
	t[2] = -sp->k_n_m_rad * pose[AX_THETA];
}

TEST(small_rotation_obeys_the_linear_model)
{
	struct body b;
	struct body_state s;
	const double I[3][3] = {{3.25e-4, 0, 0}, {0, 3.31e-4, 0}, {0, 0, 3.24e-4}};
	struct spring sp = {0.3};
	double pose[AX_COUNT] = {0, 0, 0, 0, 0, 1e-5}, got[AX_COUNT];

	CHECK(body_init(&b, 0.22, I) == 0);
	body_from_pose(&s, pose, NULL);
	double w = sqrt(sp.k_n_m_rad / 3.24e-4), t_end = 0.3;
	int n = (int)lround(t_end / 1e-5);
	for (int k = 0; k < n; k++)
		body_step(&b, &s, 1e-5, twist_spring, &sp);
	body_to_pose(&s, got, NULL);
	CHECK_NEAR(got[AX_THETA], 1e-5 * cos(w * n * 1e-5), 1e-5 * 1e-6);
	CHECK_NEAR(got[AX_PSI], 0.0, 1e-15);
}

TEST(poses_convert_both_ways)
{
	struct body_state s;
	double pose[AX_COUNT] = {1e-3, -2e-3, 0.5e-3, 0.01, -0.02, 0.03};
	double rate[AX_COUNT] = {1e-3, 2e-3, -3e-3, 0.1, -0.2, 0.3}, p2[AX_COUNT], r2[AX_COUNT];

	body_from_pose(&s, pose, rate);
	body_to_pose(&s, p2, r2);
	for (int a = 0; a < AX_COUNT; a++) {
		CHECK_NEAR(p2[a], pose[a], 1e-15);
		CHECK_NEAR(r2[a], rate[a], 1e-15);
	}
}

static void world_torque(void *ctx, const struct body_state *s, double f[3], double t[3])
{
	(void)s;
	memset(f, 0, 3 * sizeof(double));
	memcpy(t, ctx, 3 * sizeof(double));
}

/* A torque given in maglev_base at a large attitude: the world angular momentum grows by
 * exactly tau t (a body-frame slip, R tau for R^T tau, would turn it). */
TEST(world_torque_at_a_large_attitude)
{
	struct body b;
	struct body_state s;
	const double I[3][3] = {{1e-4, 0, 0}, {0, 2e-4, 0}, {0, 0, 3e-4}};
	double pose[AX_COUNT] = {0, 0, 0, 0.7, -0.4, 1.1}, rate[AX_COUNT] = {0, 0, 0, 1, -2, 3};
	double tau[3] = {2e-4, -1e-4, 3e-4}, L0[3], L1[3];

	CHECK(body_init(&b, 0.22, I) == 0);
	body_from_pose(&s, pose, rate);
	body_angular_momentum(&b, &s, L0);
	for (int k = 0; k < 5000; k++)
		body_step(&b, &s, 1e-4, world_torque, tau);
	body_angular_momentum(&b, &s, L1);
	for (int i = 0; i < 3; i++)
		CHECK_NEAR(L1[i] - L0[i], tau[i] * 0.5, 1e-12);
}

static const struct test_case cases[] = {
	{"torque_free_tumbling_conserves_energy_and_momentum",
	 test_torque_free_tumbling_conserves_energy_and_momentum},
	{"constant_force_gives_the_parabola", test_constant_force_gives_the_parabola},
	{"small_rotation_obeys_the_linear_model", test_small_rotation_obeys_the_linear_model},
	{"poses_convert_both_ways", test_poses_convert_both_ways},
	{"world_torque_at_a_large_attitude", test_world_torque_at_a_large_attitude},
};
TEST_MAIN(cases)
