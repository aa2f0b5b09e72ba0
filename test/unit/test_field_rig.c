/* test_field_rig.c - the whole rig from first principles (all 14 x 14 coil-magnet pairs):
 * Earnshaw for the rig, the linearisation against finite differences of the full model,
 * symmetry, weight balance, and more unstable modes than the paper's one. */
#include <string.h>

#include "maglev/field_rig.h"
#include "maglev/linalg.h"
#include "testlib.h"

static struct rig rig;
static struct field_rig fr;
static struct lin_model fm;
static bool built;

static void setup(void)
{
	char err[256];
	double q0[AX_COUNT] = {0};

	if (built)
		return;
	test_load_rig(&rig);
	/* the paper's operating point (centering coils at their configured 1 A, levitating
	 * ones solved): what the independent program and the paper describe; the
	 * bench's own, the least dissipation, is tested below */
	rig.params.operating_point = RIG_OP_CONFIGURED;
	CHECK(field_rig_init(&fr, &rig, FIELD_RIG_COIL_NR, FIELD_RIG_COIL_NZ, FIELD_MAGNET_DIPOLE_LINE, 8, err, sizeof(err)) == 0);
	CHECK(field_rig_linearise(&fr, q0, 1e-6, &fm, err, sizeof(err)) == 0);
	built = true;
}

static int coil(const char *name)
{
	return test_coil(&rig, name);
}

static double kmax(const double K[AX_COUNT][AX_COUNT])
{
	double m = 0.0;
	for (int a = 0; a < 3; a++)
		m = fabs(K[a][a]) > m ? fabs(K[a][a]) : m;
	return m;
}

TEST(earnshaw_for_the_whole_rig)
{
	char err[256];
	static struct lin_model off;
	double q1[AX_COUNT] = {0.4e-3, -0.3e-3, 0.5e-3, 0.005, -0.008, 0.01};

	setup();
	/* at fixed currents the translational stiffnesses of the rigid platform sum to zero */
	double tr = fm.K[0][0] + fm.K[1][1] + fm.K[2][2];
	printf("nominal: K_xx %.4f K_yy %.4f K_zz %.4f N/m, sum %.2e\n", fm.K[0][0], fm.K[1][1],
	       fm.K[2][2], tr);
	CHECK(fabs(tr) < 1e-4 * kmax(fm.K));
	CHECK(field_rig_linearise(&fr, q1, 1e-6, &off, err, sizeof(err)) == 0);
	tr = off.K[0][0] + off.K[1][1] + off.K[2][2];
	CHECK(fabs(tr) < 1e-4 * kmax(off.K));
}

/* K is built with 1 um / 1 urad central differences; here the full model is differenced
 * over 20 um / 0.2 mrad, where truncation and round-off are quite different: the two agree
 * if the linearisation is right. (One-sided, the second-order terms of this rig are a few
 * percent of the first-order ones already at 20 um: Z's stiffness is a near-cancellation of
 * the levitating pairs' +200 N/m and the centering pairs' -200 N/m.) */
TEST(linearisation_matches_finite_differences_of_the_full_model)
{
	static double Wp[AX_COUNT][MAGLEV_MAX_COILS], Wm[AX_COUNT][MAGLEV_MAX_COILS];

	setup();
	for (int b = 0; b < AX_COUNT; b++) {
		double qp[AX_COUNT] = {0}, qm[AX_COUNT] = {0}, dw[AX_COUNT], scale = 0.0;
		double step = b < 3 ? 2e-5 : 2e-4;
		qp[b] = step;
		qm[b] = -step;
		field_rig_wrench_matrix(&fr, qp, Wp);
		field_rig_wrench_matrix(&fr, qm, Wm);
		for (int a = 0; a < AX_COUNT; a++) {
			dw[a] = 0.0;
			for (int j = 0; j < rig.n_coils; j++)
				dw[a] += 0.5 * (Wp[a][j] - Wm[a][j]) * fm.bias_a[j];
			scale += fabs(fm.K[a][b] * step);
		}
		for (int a = 0; a < AX_COUNT; a++)
			CHECK_NEAR(dw[a], -fm.K[a][b] * step, 1e-3 * scale);
	}
}

TEST(opposite_coils_mirror_each_other)
{
	setup();
	int A = coil("coil_centering_A"), C = coil("coil_centering_C");
	int B = coil("coil_centering_B"), D = coil("coil_centering_D");
	int G = coil("coil_levitating_G"), I = coil("coil_levitating_I");
	CHECK(fm.B[AX_Y][A] < 0.0); /* push: coil A at +y pushes toward -y */
	CHECK_NEAR(fm.B[AX_Y][A], -fm.B[AX_Y][C], 1e-9);
	CHECK_NEAR(fm.B[AX_X][B], -fm.B[AX_X][D], 1e-9);
	CHECK_NEAR(fm.B[AX_Z][G], fm.B[AX_Z][I], 1e-9);
	CHECK_NEAR(fm.B[AX_PSI][G], -fm.B[AX_PSI][I], 1e-9);
	CHECK(fm.B[AX_Z][G] > 0.0); /* levitating coils lift */
}

/* The model's modes, each named by the axis of its largest component: those in
 * `unstable` (a mask of axes) must grow, the others vibrate. Returns the unstable count. */
static int check_unstable_modes(const struct lin_model *m, const char *name, unsigned unstable)
{
	double lam[AX_COUNT], V[AX_COUNT][AX_COUNT];
	int n = 0;
	model_mode_eigenvalues(m, lam, V);
	for (int i = 0; i < AX_COUNT; i++) {
		int big = 0;
		for (int k = 1; k < AX_COUNT; k++)
			if (fabs(V[k][i]) > fabs(V[big][i]))
				big = k;
		printf("%s mode %d (%s): %s %.3f %s\n", name, i, maglev_axis_name(big),
		       lam[i] < 0 ? "grows at" : "vibrates at",
		       lam[i] < 0 ? sqrt(-lam[i]) : sqrt(lam[i]) / (2 * MAGLEV_PI),
		       lam[i] < 0 ? "/s" : "Hz");
		n += lam[i] < 0.0;
		CHECK((lam[i] < 0.0) == ((unstable >> big) & 1u));
	}
	return n;
}

/* Rodrigues: the rotation taking +z to the unit axis n (the test's own coil frame,
 * independent of field_rig_init's). Columns are the frame's axes. */
static void frame_of_axis(const double n[3], double R[3][3])
{
	const double c = n[2], vx = -n[1], vy = n[0]; /* v = z x n, |v| = sin */
	if (c < -1.0 + 1e-12) { /* -z: a half turn about x */
		const double F[3][3] = {{1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
		memcpy(R, F, sizeof(F));
		return;
	}
	const double k = 1.0 / (1.0 + c);
	const double V[3][3] = {{0, 0, vy}, {0, 0, -vx}, {-vy, vx, 0}};
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++) {
			double v2 = 0;
			for (int m = 0; m < 3; m++)
				v2 += V[i][m] * V[m][j];
			R[i][j] = (i == j) + V[i][j] + k * v2;
		}
}

/* The weight carried, by an assembly of the test's own: at the nominal pose every coil on
 * every magnet (field_magnet_wrench in a coil frame built by Rodrigues' formula), at the
 * linearisation's bias currents, sums with the weight to the linearisation's residual:
 * zero in Z (the levitating current is solved for it), the small theta torque the
 * feedforward carries. The dipole line's modes: theta, psi, phi and Z unstable (the
 * paper's "only theta" cannot hold; solid magnets make Z stable, below). */
TEST(the_weight_is_carried_and_four_modes_are_unstable)
{
	char err[256];
	static struct lin_model pm;

	setup();
	double F[3] = {0}, T[3] = {0};
	for (int c = 0; c < rig.n_coils; c++) {
		double Rc[3][3];
		frame_of_axis(rig.coil[c].axis, Rc);
		for (int j = 0; j < rig.n_coils; j++) {
			const struct rig_coil *mj = &rig.coil[j];
			const struct field_magnet *mg =
				c == j ? &fr.magnet[mj->kind] : &fr.far[mj->kind];
			double d[3], pl[3], ul[3], fl[3], tl[3], fw[3], tw[3], tf[3];
			for (int i = 0; i < 3; i++)
				d[i] = mj->magnet_pos_m[i] - rig.coil[c].pos_m[i];
			for (int i = 0; i < 3; i++) { /* world -> coil: R^T */
				pl[i] = Rc[0][i] * d[0] + Rc[1][i] * d[1] + Rc[2][i] * d[2];
				ul[i] = Rc[0][i] * mj->magnet_axis[0] + Rc[1][i] * mj->magnet_axis[1] +
					Rc[2][i] * mj->magnet_axis[2];
			}
			field_magnet_wrench(&fr.coil[rig.coil[c].kind], fm.bias_a[c], mg, pl, ul, fl,
					    tl);
			for (int i = 0; i < 3; i++) {
				fw[i] = Rc[i][0] * fl[0] + Rc[i][1] * fl[1] + Rc[i][2] * fl[2];
				tw[i] = Rc[i][0] * tl[0] + Rc[i][1] * tl[1] + Rc[i][2] * tl[2];
			}
			la_cross(mj->magnet_pos_m, fw, tf);
			for (int i = 0; i < 3; i++) {
				F[i] += fw[i];
				T[i] += tw[i] + tf[i];
			}
		}
	}
	printf("own assembly at the bias: F (%.3e %.3e %.6f) N, T (%.3e %.3e %.3e) N m; weight "
	       "%.6f N; residuals F_z %.2e, T_z %.2e\n",
	       F[0], F[1], F[2], T[0], T[1], T[2], -fm.gravity_w[AX_Z], fm.bias_residual_w[AX_Z],
	       fm.bias_residual_w[AX_THETA]);
	CHECK_NEAR(F[2] + fm.gravity_w[AX_Z], 0.0, 1e-9);
	CHECK_NEAR(fm.bias_residual_w[AX_Z], 0.0, 1e-12);
	for (int i = 0; i < 3; i++) {
		CHECK_NEAR(F[i] + fm.gravity_w[i], fm.bias_residual_w[i], 1e-9);
		CHECK_NEAR(T[i] + fm.gravity_w[3 + i], fm.bias_residual_w[3 + i], 1e-10);
	}
	int G = coil("coil_levitating_G");
	printf("levitating bias %.4f A (paper: 0.9 A)\n", fm.bias_a[G]);
	/* theta, psi, phi and Z unstable, X and Y stable */
	CHECK(check_unstable_modes(&fm, "dipole line", 1u << AX_THETA | 1u << AX_PSI |
							       1u << AX_PHI | 1u << AX_Z) == 4);
	CHECK(model_paper_build(&rig, &pm, err, sizeof(err)) == 0);
	CHECK(check_unstable_modes(&pm, "paper", 1u << AX_THETA) == 1);
}

/* The fast wrench (tables; far magnets as one dipole) against the direct model over the
 * workspace, at the bias currents with a spread added. */
TEST(fast_wrench_matches_the_direct_model)
{
	char err[256];
	static double W[AX_COUNT][MAGLEV_MAX_COILS];
	const double poses[][AX_COUNT] = {{0, 0, 0, 0, 0, 0},
					  {1e-3, -1e-3, 0.8e-3, 0.017, -0.017, 0.017},
					  {-0.7e-3, 0.4e-3, -1e-3, -0.01, 0.012, -0.017}};
	double cur[MAGLEV_MAX_COILS];

	setup();
	CHECK(field_rig_build_tables(&fr, err, sizeof(err)) == 0);
	for (int j = 0; j < rig.n_coils; j++)
		cur[j] = fm.bias_a[j] + 0.2 * sin(1.7 * j + 0.3);
	for (size_t k = 0; k < sizeof(poses) / sizeof(poses[0]); k++) {
		double R[3][3], f[3], t[3], fe[3] = {0}, te[3] = {0};
		la_pose_rotation(poses[k], R);
		field_rig_wrench_fast(&fr, poses[k], R, cur, f, t);
		field_rig_wrench_matrix(&fr, poses[k], W);
		for (int j = 0; j < rig.n_coils; j++)
			for (int i = 0; i < 3; i++) {
				fe[i] += W[i][j] * cur[j];
				te[i] += W[3 + i][j] * cur[j];
			}
		double fs = la_norm3(fe), ts = la_norm3(te);
		printf("pose %zu: |F| %.4f N, error %.2e N; |T| %.3e N m, error %.2e N m\n", k, fs,
		       sqrt((f[0] - fe[0]) * (f[0] - fe[0]) + (f[1] - fe[1]) * (f[1] - fe[1]) +
			    (f[2] - fe[2]) * (f[2] - fe[2])),
		       ts,
		       sqrt((t[0] - te[0]) * (t[0] - te[0]) + (t[1] - te[1]) * (t[1] - te[1]) +
			    (t[2] - te[2]) * (t[2] - te[2])));
		for (int i = 0; i < 3; i++) {
			CHECK_NEAR(f[i], fe[i], 2e-3 * fs);
			CHECK_NEAR(t[i], te[i], 3e-3 * ts); /* measured: ~2e-3 of |T| */
		}
	}
	CHECK(fr.table_misses == 0);
	field_rig_free(&fr);
}

/* The bench's own operating point (rig/operating_point: least_dissipation, solid magnets):
 * the centering and stabilizing coils carry (almost) nothing, so the stiffness is the four
 * vertical levitating pairs'. An axisymmetric pair pushing along its axis is stable along it
 * and, by Earnshaw (div B = 0, curl B = 0), unstable across it with half that stiffness: so
 * K_xx = K_yy = -K_zz / 2 up to the coils that carry next to nothing. Z, psi and phi vibrate
 * (the tilts on the pairs' axial springs), X, Y and theta (the yaw turns the magnets
 * across their coils) grow. The bias is model_least_dissipation_bias() of the same B with
 * the windings' resistances. */
TEST(least_dissipation_point_rests_on_the_levitating_pairs)
{
	char err[256];
	static struct rig rl;
	static struct field_rig frl;
	static struct lin_model lm;
	double q0[AX_COUNT] = {0}, r[MAGLEV_MAX_COILS], i[MAGLEV_MAX_COILS];

	test_load_rig(&rl);
	CHECK(rl.params.operating_point == RIG_OP_LEAST_DISSIPATION); /* config/rig.yaml */
	CHECK(field_rig_init(&frl, &rl, FIELD_RIG_COIL_NR, FIELD_RIG_COIL_NZ, FIELD_MAGNET_SOLID,
			     5, err, sizeof(err)) == 0);
	CHECK(field_rig_linearise(&frl, q0, 1e-6, &lm, err, sizeof(err)) == 0);
	for (int j = 0; j < rl.n_coils; j++)
		r[j] = rl.winding[rl.coil[j].kind].r20_ohm;
	CHECK(model_least_dissipation_bias(&rl, &lm, r, i, err, sizeof(err)) == 0);
	double lev_min = INFINITY, other_max = 0.0;
	for (int j = 0; j < rl.n_coils; j++) {
		CHECK_NEAR(lm.bias_a[j], i[j], 1e-12);
		if (rl.coil[j].kind == RIG_LEVITATING)
			lev_min = fmin(lev_min, lm.bias_a[j]);
		else
			other_max = fmax(other_max, fabs(lm.bias_a[j]));
	}
	for (int a = 0; a < AX_COUNT; a++)
		CHECK_NEAR(lm.bias_residual_w[a], 0.0, 1e-12);
	printf("least dissipation: levitating >= %.4f A, the others <= %.2e A; K_xx %.3f K_yy "
	       "%.3f K_zz %.3f N/m\n",
	       lev_min, other_max, lm.K[0][0], lm.K[1][1], lm.K[2][2]);
	CHECK(lev_min > 0.7 && other_max < 1e-2 * lev_min);
	CHECK_NEAR(lm.K[0][0], -0.5 * lm.K[2][2], 5e-3 * lm.K[2][2]);
	CHECK_NEAR(lm.K[1][1], -0.5 * lm.K[2][2], 5e-3 * lm.K[2][2]);
	CHECK(check_unstable_modes(&lm, "least dissipation",
				   1u << AX_THETA | 1u << AX_X | 1u << AX_Y) == 3);
	field_rig_free(&frl);
}

/* Each magnet a solid cylinder (field.h, FIELD_MAGNET_SOLID): Earnshaw for the whole rig to
 * 1e-5 of its largest stiffness, the tables' fast path against the direct model, and the
 * modes at the paper's operating point (centering coils at their 1 A bias, the levitating
 * ones solved for the weight) as the independent program found them: Z stable
 * (with the dipole line it is unstable: an artefact of ignoring the magnets' radius),
 * theta, psi and phi unstable. */
TEST(solid_magnets_rig_earnshaw_fast_path_and_modes)
{
	char err[256];
	static struct field_rig frs;
	static struct lin_model sm;
	static double W[AX_COUNT][MAGLEV_MAX_COILS];
	double q0[AX_COUNT] = {0};

	setup();
	CHECK(field_rig_init(&frs, &rig, FIELD_RIG_COIL_NR, FIELD_RIG_COIL_NZ, FIELD_MAGNET_SOLID, 5, err, sizeof(err)) == 0);
	CHECK(field_rig_linearise(&frs, q0, 1e-6, &sm, err, sizeof(err)) == 0);
	const double tr = sm.K[0][0] + sm.K[1][1] + sm.K[2][2];
	printf("solid: K_xx %.4f K_yy %.4f K_zz %.4f N/m, sum %.2e\n", sm.K[0][0], sm.K[1][1],
	       sm.K[2][2], tr);
	CHECK(fabs(tr) < 1e-5 * kmax(sm.K));
	/* theta, psi and phi unstable; Z, X and Y stable */
	CHECK(check_unstable_modes(&sm, "solid", 1u << AX_THETA | 1u << AX_PSI | 1u << AX_PHI) ==
	      3);
	CHECK_NEAR(sm.bias_residual_w[AX_Z], 0.0, 1e-12);
	/* the direct model's far pairs with FIELD_SOLID_FAR_NODES radial nodes against all
	 * pairs with the full quadrature */
	{
		static double Wf[AX_COUNT][MAGLEV_MAX_COILS];
		static struct field_rig full;
		const double q[AX_COUNT] = {0.5e-3, 0.3e-3, -0.4e-3, 0.01, 0.008, -0.012};
		full = frs;
		for (int k = 0; k < RIG_KIND_COUNT; k++)
			full.far[k] = full.magnet[k];
		field_rig_wrench_matrix(&frs, q, W);
		field_rig_wrench_matrix(&full, q, Wf);
		double worst = 0;
		for (int a = 0; a < AX_COUNT; a++) {
			double scale = 0;
			for (int j = 0; j < rig.n_coils; j++)
				scale = fmax(scale, fabs(Wf[a][j]));
			for (int j = 0; j < rig.n_coils; j++)
				worst = fmax(worst, fabs(W[a][j] - Wf[a][j]) / scale);
		}
		printf("solid, far pairs with %d radial nodes: W within %.2e of the full "
		       "quadrature\n",
		       FIELD_SOLID_FAR_NODES, worst);
		CHECK(worst < 1e-6);
	}
	/* the fast path (the faces' charges in the tables' field) against the direct model */
	CHECK(field_rig_build_tables(&frs, err, sizeof(err)) == 0);
	const double pose[AX_COUNT] = {0.8e-3, -0.6e-3, 0.5e-3, 0.012, -0.015, 0.01};
	double cur[MAGLEV_MAX_COILS], R[3][3], f[3], t[3], fe[3] = {0}, te[3] = {0};
	for (int j = 0; j < rig.n_coils; j++)
		cur[j] = sm.bias_a[j] + 0.2 * sin(1.7 * j + 0.3);
	la_pose_rotation(pose, R);
	field_rig_wrench_fast(&frs, pose, R, cur, f, t);
	field_rig_wrench_matrix(&frs, pose, W);
	for (int j = 0; j < rig.n_coils; j++)
		for (int i = 0; i < 3; i++) {
			fe[i] += W[i][j] * cur[j];
			te[i] += W[3 + i][j] * cur[j];
		}
	const double fs = la_norm3(fe), ts = la_norm3(te);
	printf("solid, fast path: F (%.6f %.6f %.6f) direct (%.6f %.6f %.6f) N\n", f[0], f[1],
	       f[2], fe[0], fe[1], fe[2]);
	for (int i = 0; i < 3; i++) {
		CHECK_NEAR(f[i], fe[i], 2e-3 * fs);
		CHECK_NEAR(t[i], te[i], 3e-3 * ts);
	}
	CHECK(frs.table_misses == 0);
	field_rig_free(&frs);
}

static const struct test_case cases[] = {
	{"earnshaw_for_the_whole_rig", test_earnshaw_for_the_whole_rig},
	{"linearisation_matches_finite_differences_of_the_full_model",
	 test_linearisation_matches_finite_differences_of_the_full_model},
	{"opposite_coils_mirror_each_other", test_opposite_coils_mirror_each_other},
	{"the_weight_is_carried_and_four_modes_are_unstable",
	 test_the_weight_is_carried_and_four_modes_are_unstable},
	{"fast_wrench_matches_the_direct_model", test_fast_wrench_matches_the_direct_model},
	{"least_dissipation_point_rests_on_the_levitating_pairs",
	 test_least_dissipation_point_rests_on_the_levitating_pairs},
	{"solid_magnets_rig_earnshaw_fast_path_and_modes",
	 test_solid_magnets_rig_earnshaw_fast_path_and_modes},
};
TEST_MAIN(cases)
