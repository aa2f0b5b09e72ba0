/* test_field_table.c - the interpolated per-ampere field tables against direct evaluation,
 * over everywhere a magnet's dipole layers can be: around each coil's own magnet across
 * the workspace, and at the far magnets of the other coils; plus the fallback outside. */
#include <string.h>

#include "maglev/field_table.h"
#include "testlib.h"

static uint64_t rng = 12345;

static double uniform(double lo, double hi)
{
	rng = rng * 6364136223846793005ULL + 1442695040888963407ULL;
	return lo + (hi - lo) * (double)(rng >> 11) / 9007199254740992.0;
}

/* Largest error of B and G over n random points of a (rho, z) box (angle random), relative
 * to |B| and |G| at each point. */
static void compare(const struct field_coil *c, const struct field_table *t, double r0,
		    double r1, double z0, double z1, int n, double *eb, double *eg)
{
	*eb = *eg = 0.0;
	for (int k = 0; k < n; k++) {
		double r = uniform(r0, r1), a = uniform(0, 2 * MAGLEV_PI);
		double p[3] = {r * cos(a), r * sin(a), uniform(z0, z1)};
		double b0[3], G0[3][3], b1[3], G1[3][3], nb = 0, ng = 0, db = 0, dg = 0;
		field_coil_grad(c, 1.0, p, 0.0, b0, G0);
		CHECK(field_table_eval(t, p, b1, G1));
		for (int i = 0; i < 3; i++) {
			nb += b0[i] * b0[i];
			db += (b1[i] - b0[i]) * (b1[i] - b0[i]);
			for (int j = 0; j < 3; j++) {
				ng += G0[i][j] * G0[i][j];
				dg += (G1[i][j] - G0[i][j]) * (G1[i][j] - G0[i][j]);
			}
		}
		if (sqrt(db / nb) > *eb)
			*eb = sqrt(db / nb);
		if (sqrt(dg / ng) > *eg)
			*eg = sqrt(dg / ng);
	}
}

TEST(tables_match_direct_evaluation_wherever_magnets_go)
{
	struct field_coil cen, lev;
	struct field_table tc, tl;
	double eb, eg;

	CHECK(field_coil_init(&cen, 0.008, 0.018, 0.010, 1000, 6, 16) == 0);
	CHECK(field_coil_init(&lev, 0.015, 0.030, 0.040, 960, 6, 16) == 0);
	CHECK(field_table_build(&tc, &cen, 0.025, 0.030, 2.5e-4, 0.2, 0.2, 2e-3) == 0);
	CHECK(field_table_build(&tl, &lev, 0.035, 0.045, 2.5e-4, 0.2, 0.2, 2e-3) == 0);

	/* a centering magnet's layers: 9 mm out on the axis, +-2 mm along it, +-1.5 mm off */
	compare(&cen, &tc, 0.0, 1.5e-3, 0.0055, 0.0125, 400, &eb, &eg);
	printf("centering, own magnet: B %.2e, grad B %.2e\n", eb, eg);
	CHECK(eb < 1e-6 && eg < 5e-5);
	/* a levitating magnet's layers: inside the bore, 15 mm below the centre, +-5 mm */
	compare(&lev, &tl, 0.0, 1.5e-3, -0.0215, -0.0085, 400, &eb, &eg);
	printf("levitating, own magnet: B %.2e, grad B %.2e\n", eb, eg);
	CHECK(eb < 1e-6 && eg < 5e-5);
	/* far magnets (every other pair of the rig is 35 mm to 150 mm apart) */
	compare(&cen, &tc, 0.030, 0.15, -0.15, 0.15, 400, &eb, &eg);
	printf("centering, far: B %.2e, grad B %.2e\n", eb, eg);
	CHECK(eb < 1e-4 && eg < 1e-3);
	compare(&lev, &tl, 0.040, 0.15, -0.15, 0.15, 400, &eb, &eg);
	printf("levitating, far: B %.2e, grad B %.2e\n", eb, eg);
	CHECK(eb < 1e-4 && eg < 1e-3);
	/* outside both grids: no answer, the caller evaluates directly */
	double p[3] = {0.3, 0, 0}, b[3], G[3][3];
	CHECK(!field_table_eval(&tc, p, b, G));
	field_table_free(&tc);
	field_table_free(&tl);
}

static const struct test_case cases[] = {
	{"tables_match_direct_evaluation_wherever_magnets_go",
	 test_tables_match_direct_evaluation_wherever_magnets_go},
};
TEST_MAIN(cases)
