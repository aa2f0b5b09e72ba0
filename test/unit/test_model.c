/* test_model.c - the paper's linear model built from the URDF geometry reproduces the
 * printed structure of eqs. (48)-(53) with Table 3 (as corrected in PAPER_NOTES.md). */
#include <string.h>

#include "maglev/model.h"
#include "testlib.h"

/* The paper's dimensions and constants, written here only to check the URDF and the model
 * against the publication. */
static const double a = 0.050, b = 0.041, c = 0.028, e = 0.025;
static const double Kca = 32.9, Kla = 57.1, Kcr = 10.2, Klr = 16.5;
static const double Kcai = 0.14, Ksai = 0.14, Klai = 0.79;

static struct rig rig;
static struct lin_model m;

static void setup(void)
{
	char err[256];

	test_load_rig(&rig);
	CHECK(model_paper_build(&rig, &m, err, sizeof(err)) == 0);
}

static int coil(const char *name)
{
	return test_coil(&rig, name);
}

TEST(stiffness_matches_eqs_48_53)
{
	setup();
	CHECK(rig.n_coils == 14);
	CHECK_NEAR(m.K[AX_X][AX_X], 4 * (Kca - Klr - Kcr), 1e-9);
	CHECK_NEAR(m.K[AX_Y][AX_Y], 4 * (Kca - Klr - Kcr), 1e-9);
	CHECK_NEAR(m.K[AX_Z][AX_Z], 4 * (Kla - 2 * Kcr), 1e-9);
	CHECK_NEAR(m.K[AX_PSI][AX_PSI], 4 * (e * e * Kca + c * c * Kla - (a * a + e * e) * Kcr),
		   1e-12);
	CHECK_NEAR(m.K[AX_PHI][AX_PHI], 4 * (e * e * Kca + c * c * Kla - (a * a + e * e) * Kcr),
		   1e-12);
	CHECK_NEAR(m.K[AX_THETA][AX_THETA], -8 * (a * a * Kcr + c * c * Klr), 1e-12);
	/* the paper's model is decoupled */
	for (int i = 0; i < AX_COUNT; i++)
		for (int j = 0; j < AX_COUNT; j++)
			if (i != j)
				CHECK_NEAR(m.K[i][j], 0.0, 1e-12);
}

/* Every entry of the 6 x 14 wrench-per-ampere matrix, read off the right-hand sides of
 * (48)-(53): each coil's coefficient on X, Y, Z, psi, phi, theta. */
TEST(force_constants_match_eqs_48_53)
{
	const struct {
		const char *coil;
		double w[AX_COUNT];
	} rhs[] = {
		{"coil_centering_A", {0, -Kcai, 0, e * Kcai, 0, 0}},
		{"coil_centering_Ap", {0, -Kcai, 0, -e * Kcai, 0, 0}},
		{"coil_centering_B", {-Kcai, 0, 0, 0, -e * Kcai, 0}},
		{"coil_centering_Bp", {-Kcai, 0, 0, 0, e * Kcai, 0}},
		{"coil_centering_C", {0, Kcai, 0, -e * Kcai, 0, 0}},
		{"coil_centering_Cp", {0, Kcai, 0, e * Kcai, 0, 0}},
		{"coil_centering_D", {Kcai, 0, 0, 0, e * Kcai, 0}},
		{"coil_centering_Dp", {Kcai, 0, 0, 0, -e * Kcai, 0}},
		{"coil_stabilizing_E", {0, -Ksai, 0, 0, 0, b * Ksai}},
		{"coil_stabilizing_F", {0, Ksai, 0, 0, 0, b * Ksai}},
		{"coil_levitating_G", {0, 0, Klai, c * Klai, -c * Klai, 0}},
		{"coil_levitating_H", {0, 0, Klai, -c * Klai, -c * Klai, 0}},
		{"coil_levitating_I", {0, 0, Klai, -c * Klai, c * Klai, 0}},
		{"coil_levitating_J", {0, 0, Klai, c * Klai, c * Klai, 0}},
	};

	setup();
	CHECK(rig.n_coils == (int)(sizeof(rhs) / sizeof(rhs[0])));
	for (size_t k = 0; k < sizeof(rhs) / sizeof(rhs[0]); k++) {
		int j = coil(rhs[k].coil);
		for (int ax = 0; ax < AX_COUNT; ax++)
			CHECK_NEAR(m.B[ax][j], rhs[k].w[ax], 1e-12);
	}
	/* the printed (57): psi'' + 400 psi = 68.1 (I_G - I_H - I_I + I_J) per ampere */
	CHECK_NEAR(m.B[AX_PSI][coil("coil_levitating_G")] / m.inertia[AX_PSI], 68.1, 0.1);
	/* (59): 17.7 (I_E + I_F) */
	CHECK_NEAR(m.B[AX_THETA][coil("coil_stabilizing_E")] / m.inertia[AX_THETA], 17.7, 0.05);
}

TEST(only_theta_is_unstable_and_rates_match_the_paper)
{
	setup();
	for (int ax = 0; ax < AX_COUNT; ax++) {
		double r = model_axis_rate(&m, ax);
		if (ax == AX_THETA)
			CHECK(r < 0.0);
		else
			CHECK(r > 0.0);
	}
	/* Table 3 in (50) and (51): 4.11 Hz and 3.23 Hz (the text's 4.2 and 3.1 Hz match
	 * neither exactly, PAPER_NOTES.md item 4); theta grows at 30.8 /s. */
	CHECK_NEAR(model_axis_rate(&m, AX_Z) / (2 * MAGLEV_PI), 4.1114, 1e-3);
	CHECK_NEAR(model_axis_rate(&m, AX_PSI) / (2 * MAGLEV_PI), 3.2297, 1e-3);
	CHECK_NEAR(-model_axis_rate(&m, AX_THETA), 30.806, 1e-2);
	/* the printed left-hand coefficients are within 5 % (item 4) */
	CHECK(fabs(m.K[AX_Z][AX_Z] / m.inertia[AX_Z] / 672.7 - 1.0) < 0.05);
	CHECK(fabs(m.K[AX_X][AX_X] / m.inertia[AX_X] / 118.2 - 1.0) < 0.05);
	CHECK(fabs(m.K[AX_PSI][AX_PSI] / m.inertia[AX_PSI] / 400.0 - 1.0) < 0.05);
	CHECK(fabs(-m.K[AX_THETA][AX_THETA] / m.inertia[AX_THETA] / 936.7 - 1.0) < 0.05);
}

TEST(bias_currents_carry_the_weight)
{
	setup();
	double i_lev = 0.22 * 9.80665 / (4 * Klai);
	CHECK_NEAR(m.bias_a[coil("coil_levitating_G")], i_lev, 1e-9);
	CHECK_NEAR(m.bias_a[coil("coil_centering_A")], 1.0, 0.0);
	CHECK_NEAR(m.bias_a[coil("coil_stabilizing_E")], 0.0, 0.0);
	for (int ax = 0; ax < AX_COUNT; ax++)
		CHECK_NEAR(m.bias_residual_w[ax], 0.0, 1e-12);
	/* the paper's 0.9 A would lift 4 x 0.79 x 0.9 / (0.22 x 9.80665) = 1.3182 times the
	 * weight (PAPER_NOTES.md: about 32 %); the model's force constants and weight, built
	 * from the URDF and config/rig.yaml, must say the same */
	double lift = 0.0;
	for (int j = 0; j < rig.n_coils; j++)
		if (rig.coil[j].kind == RIG_LEVITATING)
			lift += m.B[AX_Z][j] * 0.9;
	CHECK_NEAR(lift / -m.gravity_w[AX_Z], 4 * Klai * 0.9 / (0.22 * 9.80665), 1e-9);
	CHECK_NEAR(4 * Klai * 0.9 / (0.22 * 9.80665), 1.3182, 1e-4);
}

TEST(unpowered_coils_exert_nothing)
{
	double q[AX_COUNT] = {1e-3, -1e-3, 5e-4, 0.01, -0.01, 0.01}, v[AX_COUNT] = {0};
	double zero[MAGLEV_MAX_COILS] = {0}, w[AX_COUNT];

	setup();
	model_wrench(&m, q, v, zero, w);
	for (int ax = 0; ax < AX_COUNT; ax++)
		CHECK_NEAR(w[ax], m.gravity_w[ax], 1e-15);
	/* at the bias currents, the wrench is the linear model's -K q */
	model_wrench(&m, q, v, m.bias_a, w);
	for (int ax = 0; ax < AX_COUNT; ax++) {
		double kq = 0.0;
		for (int bx = 0; bx < AX_COUNT; bx++)
			kq += m.K[ax][bx] * q[bx];
		CHECK_NEAR(w[ax], -kq, 1e-12);
	}
}

TEST(pads_carry_a_resting_platform)
{
	double q[AX_COUNT] = {0}, v[AX_COUNT] = {0}, w[AX_COUNT];

	setup();
	CHECK(rig.n_pads == 4);
	q[AX_Z] = model_landed_z_m(&rig) - 0.22 * 9.80665 / (4 * rig.params.pad_stiffness_n_per_m);
	model_contact_wrench(&rig, q, v, w);
	CHECK_NEAR(w[AX_Z], 0.22 * 9.80665, 1e-9);
	CHECK_NEAR(w[AX_PSI], 0.0, 1e-12);
	CHECK_NEAR(w[AX_PHI], 0.0, 1e-12);
	/* off the pads: nothing */
	q[AX_Z] = 0.0;
	model_contact_wrench(&rig, q, v, w);
	CHECK_NEAR(w[AX_Z], 0.0, 0.0);
}

static const struct test_case cases[] = {
	{"stiffness_matches_eqs_48_53", test_stiffness_matches_eqs_48_53},
	{"force_constants_match_eqs_48_53", test_force_constants_match_eqs_48_53},
	{"only_theta_is_unstable_and_rates_match_the_paper",
	 test_only_theta_is_unstable_and_rates_match_the_paper},
	{"bias_currents_carry_the_weight", test_bias_currents_carry_the_weight},
	{"unpowered_coils_exert_nothing", test_unpowered_coils_exert_nothing},
	{"pads_carry_a_resting_platform", test_pads_carry_a_resting_platform},
};
TEST_MAIN(cases)
