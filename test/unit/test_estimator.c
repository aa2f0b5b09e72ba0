/* test_estimator.c - pose from the gap sensors: exact geometry, redundancy, lost sensors,
 * and the observer's velocity. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "maglev/estimator.h"
#include "maglev/linalg.h"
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
	/* Gauss-Newton stops once its step is below 1 um (20 urad): the error left is about
	 * 30/m x the step squared, under 1e-10 m (1/2000 of a reading's noise) */
	for (int a = 0; a < AX_COUNT; a++)
		CHECK_NEAR(q[a], q0[a], 1e-10);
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

/* The degraded correction with five readings (three vertical sensors lost): what the five
 * see follows them, what they do not see stays at the prediction. */
TEST(degraded_update_follows_what_is_seen_and_keeps_the_rest)
{
	double truth[AX_COUNT] = {2e-6, -1e-6, 0, 0, 0, 20e-6}, pred[AX_COUNT] = {0};
	double gap[MAGLEV_MAX_SENSORS], dq[AX_COUNT];

	test_load_rig(&rig);
	gaps_at(truth, gap);
	/* the lateral sensors (5..8) see X, Y and theta; one vertical sensor sees a mixture
	 * of Z, psi and phi */
	CHECK(est_degraded_update(&rig, gap, 0xF8, pred, dq) == 5);
	/* within 10 %: the prior pulls a little (theta by 6 %, its lever is short) */
	CHECK_NEAR(dq[AX_X], truth[AX_X], 0.1 * fabs(truth[AX_X]));
	CHECK_NEAR(dq[AX_Y], truth[AX_Y], 0.1 * fabs(truth[AX_Y]));
	CHECK_NEAR(dq[AX_THETA], truth[AX_THETA], 0.1 * fabs(truth[AX_THETA]));
	for (int a = AX_Z; a <= AX_PHI; a++)
		CHECK(fabs(dq[a]) < 1e-8); /* truth 0, nothing to pull them */
	/* a reading of the unseen directions moves them only by what the one vertical
	 * sensor says, spread by the prior: never a jump */
	double up[AX_COUNT] = {0, 0, 1e-6, 0, 0, 0};
	gaps_at(up, gap);
	CHECK(est_degraded_update(&rig, gap, 0xF8, pred, dq) == 5);
	CHECK(dq[AX_Z] > 0.0 && dq[AX_Z] <= 1e-6);
	/* no reading: no correction */
	CHECK(est_degraded_update(&rig, gap, 0, pred, dq) == 0);
	for (int a = 0; a < AX_COUNT; a++)
		CHECK(dq[a] == 0.0);
	/* non-finite readings are not used */
	gap[7] = NAN;
	CHECK(est_degraded_update(&rig, gap, 0xF8, pred, dq) == 4);
}

/* The analytic row of every sensor against central differences of the exact gap (a
 * different computation: the gap function alone, evaluated twice per axis), at random
 * poses across the platform's whole range (2 mm, 2 degrees, and up to 0.1 rad where the
 * angles couple strongly). */
TEST(the_analytic_jacobian_matches_central_differences)
{
	test_load_rig(&rig);
	srand(11);
	double worst = 0.0;
	for (int n = 0; n < 300; n++) {
		double q[AX_COUNT];
		for (int a = 0; a < AX_COUNT; a++)
			q[a] = (a < 3 ? 2e-3 : (n < 150 ? 0.035 : 0.1)) * (2.0 * rand() / RAND_MAX - 1.0);
		double R[3][3], w[3][3];
		la_pose_rotation(q, R);
		rig_angle_axes(q, w);
		for (int k = 0; k < rig.n_sensors; k++) {
			double row[AX_COUNT];
			const double g = rig_sensor_gap_jac(&rig.sensor[k], q, R, w, row);
			CHECK_NEAR(g, rig_sensor_gap_m(&rig.sensor[k], q), 1e-15);
			for (int a = 0; a < AX_COUNT; a++) {
				const double h = 1e-6;
				double qp[AX_COUNT], qm[AX_COUNT];
				memcpy(qp, q, sizeof(qp));
				memcpy(qm, q, sizeof(qm));
				qp[a] += h;
				qm[a] -= h;
				const double num = (rig_sensor_gap_m(&rig.sensor[k], qp) -
						    rig_sensor_gap_m(&rig.sensor[k], qm)) / (2.0 * h);
				/* (rows are O(1) on translations, O(50 mm) on angles) */
				worst = fmax(worst, fabs(row[a] - num) / (a < 3 ? 1.0 : 0.05));
			}
		}
	}
	printf("largest difference from central differences: %.2e (relative)\n", worst);
	CHECK(worst < 1e-7);
}

static const struct test_case cases[] = {
	{"the_analytic_jacobian_matches_central_differences",
	 test_the_analytic_jacobian_matches_central_differences},
	{"degraded_update_follows_what_is_seen_and_keeps_the_rest",
	 test_degraded_update_follows_what_is_seen_and_keeps_the_rest},
	{"recovers_large_poses_exactly", test_recovers_large_poses_exactly},
	{"the_sensors_read_their_nominal_gap", test_the_sensors_read_their_nominal_gap},
	{"works_without_one_redundant_sensor_and_refuses_with_five",
	 test_works_without_one_redundant_sensor_and_refuses_with_five},
	{"observer_tracks_a_ramp_with_its_velocity", test_observer_tracks_a_ramp_with_its_velocity},
};
TEST_MAIN(cases)
