/* test_estimator.c - pose from the gap sensors: exact geometry, redundancy, lost sensors,
 * and the observer's velocity. */
#include <string.h>

#include "maglev/estimator.h"
#include "testlib.h"

static struct rig rig;

static void gaps_at(const double q[AX_COUNT], double gap[])
{
	for (int k = 0; k < rig.n_sensors; k++)
		gap[k] = rig_sensor_gap_m(&rig.sensor[k], q);
}

TEST(recovers_large_poses_exactly)
{
	const double poses[][AX_COUNT] = {
		{1e-3, -1e-3, 1e-3, 0.0175, -0.0175, 0.0175},
		{-1e-3, 0.5e-3, -1.5e-3, -0.0175, 0.01, -0.0175},
		{0, 0, 0, 0, 0, 0.0175},
	};
	double gap[MAGLEV_MAX_SENSORS], q[AX_COUNT], rms, zero[AX_COUNT] = {0};
	uint32_t all = (1u << 8) - 1;

	test_load_rig(&rig);
	CHECK(rig.n_sensors == 8);
	for (size_t p = 0; p < sizeof(poses) / sizeof(poses[0]); p++) {
		gaps_at(poses[p], gap);
		CHECK(est_solve_pose(&rig, gap, all, zero, q, &rms) == 8);
		for (int a = 0; a < AX_COUNT; a++)
			CHECK_NEAR(q[a], poses[p][a], 1e-12);
		CHECK(rms < 1e-12);
	}
}

TEST(the_sensors_read_their_nominal_gap)
{
	double zero[AX_COUNT] = {0};

	test_load_rig(&rig);
	for (int k = 0; k < rig.n_sensors; k++) {
		CHECK_NEAR(rig.sensor[k].nominal_gap_m, 0.002, 1e-12);
		CHECK_NEAR(rig_sensor_gap_m(&rig.sensor[k], zero), 0.002, 1e-12);
	}
}

TEST(works_without_one_redundant_sensor_and_refuses_with_five)
{
	double q0[AX_COUNT] = {2e-4, -3e-4, 1e-4, 0.002, -0.003, 0.004};
	double gap[MAGLEV_MAX_SENSORS], q[AX_COUNT], zero[AX_COUNT] = {0};

	test_load_rig(&rig);
	gaps_at(q0, gap);
	gap[0] = 1.0; /* garbage in a reading marked invalid must not matter */
	uint32_t mask = 0xFE;
	CHECK(est_solve_pose(&rig, gap, mask, zero, q, NULL) == 7);
	for (int a = 0; a < AX_COUNT; a++)
		CHECK_NEAR(q[a], q0[a], 1e-12);
	CHECK(est_solve_pose(&rig, gap, 0xF8, zero, q, NULL) < 0);
}

TEST(observer_tracks_a_ramp_with_its_velocity)
{
	struct estimator e;
	struct hw_sample s;
	const double dt = 1e-3, vx = 2e-3;

	test_load_rig(&rig);
	CHECK(est_init(&e, &rig, dt, 120.0) == 0);
	memset(&s, 0, sizeof(s));
	s.n_sensors = rig.n_sensors;
	s.gap_valid_mask = 0xFF;
	for (int k = 0; k < 500; k++) {
		double q[AX_COUNT] = {vx * k * dt, 0, 0, 0, 0, 0};
		gaps_at(q, s.gap_m);
		est_step(&e, &s, NULL);
	}
	CHECK(e.out.valid);
	CHECK_NEAR(e.out.v[AX_X], vx, 1e-9);
	CHECK_NEAR(e.out.q[AX_X], vx * 499 * dt, 1e-9);
	/* all readings lost: invalid, counted */
	s.gap_valid_mask = 0;
	est_step(&e, &s, NULL);
	CHECK(!e.out.valid);
	CHECK(e.out.invalid_cycles == 1);
}

static const struct test_case cases[] = {
	{"recovers_large_poses_exactly", test_recovers_large_poses_exactly},
	{"the_sensors_read_their_nominal_gap", test_the_sensors_read_their_nominal_gap},
	{"works_without_one_redundant_sensor_and_refuses_with_five",
	 test_works_without_one_redundant_sensor_and_refuses_with_five},
	{"observer_tracks_a_ramp_with_its_velocity", test_observer_tracks_a_ramp_with_its_velocity},
};
TEST_MAIN(cases)
