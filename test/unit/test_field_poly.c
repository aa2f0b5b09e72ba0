/* test_field_poly.c - the field plant's force polynomial (field_poly.h): its error against
 * the tables it was fitted to, on poses it has not seen; force and stiffness at the
 * reference pose; forces that are the gradient of the energy; the currents' change since
 * the bind; and the energy of the platform flying in the polynomial's field without
 * damping. */
#include <string.h>

#include "maglev/body.h"
#include "maglev/field_poly.h"
#include "maglev/linalg.h"
#include "testlib.h"

static struct rig rig;
static struct field_rig fr;
static struct field_poly fp;
static double bias[MAGLEV_MAX_COILS];
static const double q0[AX_COUNT] = {0};
static double lo[AX_COUNT], hi[AX_COUNT];
static bool built;

/* The plant's polynomial (hw_sim.c's box and degree), with 300 check poses. */
static void setup(void)
{
	char err[256];
	struct lin_model m;

	if (built)
		return;
	test_load_rig(&rig);
	/* the plant's magnets (config/sim.yaml's default: solid, 5 face nodes) */
	CHECK(field_rig_init(&fr, &rig, FIELD_RIG_COIL_NR, FIELD_RIG_COIL_NZ, FIELD_MAGNET_SOLID, 5, err, sizeof(err)) == 0);
	CHECK(field_rig_build_tables(&fr, err, sizeof(err)) == 0);
	CHECK(field_rig_linearise(&fr, q0, 1e-6, &m, err, sizeof(err)) == 0);
	memcpy(bias, m.bias_a, sizeof(bias));
	for (int v = 0; v < AX_COUNT; v++) {
		double h = v < 3 ? 1.2e-3 : 0.022;
		lo[v] = -h;
		hi[v] = h;
	}
	lo[AX_Z] = model_landed_z_m(&rig) - 3e-4;
	CHECK(field_poly_build(&fp, &fr, 4, q0, lo, hi, 0, 300, bias, err, sizeof(err)) == 0);
	built = true;
}

static void bias_wrench(const double W[AX_COUNT][MAGLEV_MAX_COILS], double w[AX_COUNT])
{
	for (int a = 0; a < AX_COUNT; a++) {
		w[a] = 0.0;
		for (int c = 0; c < rig.n_coils; c++)
			w[a] += W[a][c] * bias[c];
	}
}

TEST(fit_error_on_unseen_poses_is_bounded)
{
	setup();
	printf("degree %d, %d poses: RMS %.2e, largest %.2e N/A %.2e N m/A; at the bias "
	       "currents %.2e N %.2e N m\n",
	       fp.degree, fp.fit.n_fit, fp.fit.rms_rel, fp.fit.max_force_n_per_a,
	       fp.fit.max_torque_n_m_per_a, fp.fit.max_wrench_n, fp.fit.max_wrench_n_m);
	CHECK(fp.fit.n_check == 300);
	/* measured with solid magnets: RMS 2.11e-3, 1.61e-2 N/A, 8.7e-4 N m/A; 17.2 mN and
	 * 5.6e-4 N m at the bias, the largest at the box's corners (weight 2.16 N), where a
	 * centering magnet's face comes within a fraction of a millimetre of its coil (the
	 * dipole line, whose moments sit on the axis, fitted twice as well: 1.19e-3, 8.1e-3
	 * N/A, 8.1 mN); the bounds leave ~1.5 x */
	CHECK(fp.fit.rms_rel < 3.2e-3);
	CHECK(fp.fit.max_force_n_per_a < 0.025);
	CHECK(fp.fit.max_torque_n_m_per_a < 1.3e-3);
	CHECK(fp.fit.max_wrench_n < 0.026);
	CHECK(fp.fit.max_wrench_n_m < 8.5e-4);
	/* and an independent look: within 1 mm / 0.5 degree of the reference the errors are
	 * far smaller than at the corners */
	double worst = 0.0;
	for (int s = 0; s < 50; s++) {
		double q[AX_COUNT], W[AX_COUNT][MAGLEV_MAX_COILS], P[AX_COUNT][MAGLEV_MAX_COILS];
		double wt[AX_COUNT], wp[AX_COUNT];
		for (int v = 0; v < AX_COUNT; v++)
			q[v] = (v < 3 ? 0.5e-3 : 0.0087) * sin(1.7 * s + 2.3 * v);
		field_rig_wrench_matrix_fast(&fr, q, W);
		CHECK(field_poly_matrix(&fp, q, P));
		bias_wrench(W, wt);
		bias_wrench(P, wp);
		for (int a = 0; a < 3; a++)
			worst = fmax(worst, fabs(wp[a] - wt[a]));
	}
	printf("within 0.5 mm / 0.5 deg: largest force error at the bias %.2e N\n", worst);
	CHECK(worst < 2e-3);
}

TEST(force_and_stiffness_at_the_reference_are_the_tables)
{
	double W[AX_COUNT][MAGLEV_MAX_COILS], P[AX_COUNT][MAGLEV_MAX_COILS];

	setup();
	field_rig_wrench_matrix_fast(&fr, q0, W);
	CHECK(field_poly_matrix(&fp, q0, P));
	for (int a = 0; a < AX_COUNT; a++)
		for (int c = 0; c < rig.n_coils; c++)
			CHECK_NEAR(P[a][c], W[a][c], 1e-9 + 1e-9 * fabs(W[a][c]));
	/* stiffness at the bias by central differences of 20 um / 0.2 mrad of both */
	double trace_tables = 0.0, trace_poly = 0.0;
	for (int b = 0; b < AX_COUNT; b++) {
		double h = b < 3 ? 2e-5 : 2e-4, qp[AX_COUNT] = {0}, qm[AX_COUNT] = {0};
		double Wp[AX_COUNT][MAGLEV_MAX_COILS], Wm[AX_COUNT][MAGLEV_MAX_COILS];
		double Pp[AX_COUNT][MAGLEV_MAX_COILS], Pm[AX_COUNT][MAGLEV_MAX_COILS];
		double wp[AX_COUNT], wm[AX_COUNT], pp[AX_COUNT], pm[AX_COUNT];
		qp[b] = h;
		qm[b] = -h;
		field_rig_wrench_matrix_fast(&fr, qp, Wp);
		field_rig_wrench_matrix_fast(&fr, qm, Wm);
		field_poly_matrix(&fp, qp, Pp);
		field_poly_matrix(&fp, qm, Pm);
		bias_wrench(Wp, wp);
		bias_wrench(Wm, wm);
		bias_wrench(Pp, pp);
		bias_wrench(Pm, pm);
		for (int a = 0; a < AX_COUNT; a++) {
			double kt = -(wp[a] - wm[a]) / (2 * h), kp = -(pp[a] - pm[a]) / (2 * h);
			/* 0.05 N/m (N m/rad) or 1 %: the tables' own cell-scale roughness */
			CHECK_NEAR(kp, kt, 0.05 + 0.01 * fabs(kt));
			if (a == b && a < 3) {
				trace_tables += kt;
				trace_poly += kp;
			}
		}
	}
	/* Earnshaw through the tables: the direct model's sum of the translational
	 * stiffnesses is 1e-5 N/m; with solid magnets the tables and the polynomial leave
	 * 0.002 N/m (out of +-45 N/m per levitating pair; docs/physics.md). The dipole line's
	 * layers, which sit across table cells, left 0.3-0.4 N/m. */
	printf("sum of the translational stiffnesses at the bias: tables %.3f N/m, polynomial "
	       "%.3f N/m\n",
	       trace_tables, trace_poly);
	CHECK(fabs(trace_tables) < 0.02 && fabs(trace_poly) < 0.02);
}

/* Generalised forces from the wrench: Q_angles = E^T torque (E: Euler rates to world
 * angular velocity), by the same Euler convention as la_pose_rotation(). This restates
 * field_poly.c's E, so this test checks the polynomial's gradient, not E; E is checked by
 * the energy test below (a wrong E would not conserve energy). */
static void wrench_to_q(const double q[AX_COUNT], const double f[3], const double t[3],
			double Q[AX_COUNT])
{
	double cf = cos(q[AX_PHI]), sf = sin(q[AX_PHI]), ct = cos(q[AX_THETA]),
	       st = sin(q[AX_THETA]);
	Q[0] = f[0];
	Q[1] = f[1];
	Q[2] = f[2];
	Q[3] = ct * cf * t[0] + st * cf * t[1] - sf * t[2];
	Q[4] = -st * t[0] + ct * t[1];
	Q[5] = t[2];
}

TEST(forces_are_the_gradient_of_the_energy)
{
	double cur[MAGLEV_MAX_COILS];

	setup();
	for (int c = 0; c < rig.n_coils; c++)
		cur[c] = bias[c] + 0.3 * sin(1.3 * c);
	for (int s = 0; s < 10; s++) {
		double q[AX_COUNT], f[3], t[3], Q[AX_COUNT];
		for (int v = 0; v < AX_COUNT; v++)
			q[v] = (v < 3 ? 0.8e-3 : 0.015) * sin(0.9 * s + 1.1 * v);
		field_poly_bind(&fp, q, cur);
		CHECK(field_poly_wrench(&fp, q, cur, f, t));
		wrench_to_q(q, f, t, Q);
		for (int v = 0; v < AX_COUNT; v++) {
			double h = v < 3 ? 1e-7 : 1e-6, qp[AX_COUNT], qm[AX_COUNT];
			memcpy(qp, q, sizeof(qp));
			memcpy(qm, q, sizeof(qm));
			qp[v] += h;
			qm[v] -= h;
			double g = -(field_poly_energy(&fp, qp, cur) - field_poly_energy(&fp, qm, cur)) /
				   (2 * h);
			CHECK_NEAR(Q[v], g, 1e-6 * (1.0 + fabs(g)));
		}
	}
}

TEST(currents_changed_since_the_bind_enter_linearly)
{
	double ib[MAGLEV_MAX_COILS], i[MAGLEV_MAX_COILS], qb[AX_COUNT] = {0.3e-3, 0, -0.2e-3, 0, 0.004, 0};
	double q[AX_COUNT], f[3], t[3], W[AX_COUNT][MAGLEV_MAX_COILS], w[AX_COUNT];

	setup();
	for (int c = 0; c < rig.n_coils; c++) {
		ib[c] = bias[c];
		i[c] = bias[c] + 0.1 * cos(0.7 * c); /* 0.1 A: far more than in a millisecond */
	}
	memcpy(q, qb, sizeof(q));
	q[AX_X] += 2e-6; /* 2 um from the bind pose: 2 mm/s for 1 ms */
	q[AX_PSI] += 2e-5;
	field_poly_bind(&fp, qb, ib);
	CHECK(field_poly_wrench(&fp, q, i, f, t));
	CHECK(field_poly_matrix(&fp, q, W));
	for (int a = 0; a < AX_COUNT; a++) {
		w[a] = 0.0;
		for (int c = 0; c < rig.n_coils; c++)
			w[a] += W[a][c] * i[c];
	}
	/* the error bound of field_poly.h: ~50 N/m/A x 2 um x 0.1 A = 1e-5 N; for the torques
	 * ~1 N m/rad/A x 2e-5 rad x 0.1 A plus the lever of the 2 um (measured 1.1e-6 N m) */
	for (int a = 0; a < 3; a++)
		CHECK_NEAR(f[a], w[a], 2e-5);
	for (int a = 0; a < 3; a++)
		CHECK_NEAR(t[a], w[3 + a], 5e-6);
	/* and outside the box there is no answer: the plant falls back to the tables */
	q[AX_X] = 2e-3;
	CHECK(!field_poly_wrench(&fp, q, i, f, t));
}

struct fly {
	double cur[MAGLEV_MAX_COILS];
	double weight_n;
};

static void fly_wrench(void *ctx, const struct body_state *s, double f[3], double t[3])
{
	struct fly *fl = ctx;
	double pose[AX_COUNT], rate[AX_COUNT];

	body_to_pose(s, pose, rate);
	if (!field_poly_wrench(&fp, pose, fl->cur, f, t)) {
		memset(f, 0, 3 * sizeof(double));
		memset(t, 0, 3 * sizeof(double));
		test_failures++;
		fprintf(stderr, "left the box\n");
	}
	f[2] -= fl->weight_n;
}

TEST(energy_is_conserved_without_damping_at_fixed_currents)
{
	struct body bd;
	struct body_state st;
	struct fly fl;
	double pose[AX_COUNT] = {0.1e-3, -0.1e-3, 0.05e-3, 0.002, -0.001, 0.003};
	double rate[AX_COUNT] = {4e-3, -3e-3, 5e-3, 0.05, 0.04, -0.06};

	setup();
	CHECK(body_init(&bd, rig.body.mass_kg, rig.body.inertia_kg_m2) == 0);
	memcpy(fl.cur, bias, sizeof(fl.cur));
	fl.weight_n = rig.body.mass_kg * rig.params.gravity_m_s2;
	body_from_pose(&st, pose, rate);
	field_poly_bind(&fp, pose, fl.cur); /* fixed currents: the bind is exact */
	double e0 = 0.0, ke0 = body_kinetic_energy(&bd, &st), drift = 0.0;
	/* 50 ms at 10 kHz: the unstable modes (up to 52 /s) grow e^2.6 times, and the motion
	 * stays inside the box */
	for (int k = 0; k <= 500; k++) {
		double p[AX_COUNT], r[AX_COUNT];
		body_to_pose(&st, p, r);
		double e = body_kinetic_energy(&bd, &st) + field_poly_energy(&fp, p, fl.cur) +
			   fl.weight_n * p[AX_Z];
		if (k == 0)
			e0 = e;
		drift = fmax(drift, fabs(e - e0));
		body_step(&bd, &st, 1e-4, fly_wrench, &fl);
	}
	double pe_swing = fabs(body_kinetic_energy(&bd, &st) - ke0);
	printf("kinetic energy %.3e J -> changed by %.3e J; total energy drift %.2e J\n", ke0,
	       pe_swing, drift);
	CHECK(pe_swing > 1e-7);          /* energy did move between kinetic and potential */
	CHECK(drift < 1e-6 * pe_swing);  /* and the total stayed */
}

static const struct test_case cases[] = {
	{"fit_error_on_unseen_poses_is_bounded", test_fit_error_on_unseen_poses_is_bounded},
	{"force_and_stiffness_at_the_reference_are_the_tables",
	 test_force_and_stiffness_at_the_reference_are_the_tables},
	{"forces_are_the_gradient_of_the_energy", test_forces_are_the_gradient_of_the_energy},
	{"currents_changed_since_the_bind_enter_linearly",
	 test_currents_changed_since_the_bind_enter_linearly},
	{"energy_is_conserved_without_damping_at_fixed_currents",
	 test_energy_is_conserved_without_damping_at_fixed_currents},
};
TEST_MAIN(cases)
