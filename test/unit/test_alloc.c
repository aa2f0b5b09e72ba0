/* test_alloc.c - current allocation: the weighted minimum-norm inverse, the stabilising
 * axes first when limits bind, and no current above its limit whatever the input. */
#include <string.h>

#include "maglev/alloc.h"
#include "testlib.h"

static struct rig rig;
static struct lin_model m;
static struct alloc al;

static void setup(void)
{
	char err[256];

	test_load_rig(&rig);
	CHECK(model_paper_build(&rig, &m, err, sizeof(err)) == 0);
	CHECK(alloc_init(&al, &m, 0) == 0);
}

/* the wrench that currents i produce on the linear model, less the bias's */
static void produced(const double i[], double w[AX_COUNT])
{
	for (int a = 0; a < AX_COUNT; a++) {
		w[a] = 0.0;
		for (int j = 0; j < m.n_coils; j++)
			w[a] += m.B[a][j] * (i[j] - m.bias_a[j]);
	}
}

static bool within_limits(const double i[])
{
	for (int j = 0; j < m.n_coils; j++)
		if (!(fabs(i[j]) <= m.limit_a[j]))
			return false;
	return true;
}

TEST(the_inverse_is_exact_and_weighted_by_the_limits)
{
	double w[AX_COUNT] = {0.01, -0.02, 0.05, 1e-4, -2e-4, 3e-4}, i[MAGLEV_MAX_COILS], p[AX_COUNT];

	setup();
	/* the paper model: theta is the one unstable axis, so the one with priority */
	CHECK(al.priority_mask == 1u << AX_THETA);
	CHECK(!alloc_currents(&al, w, 1.0, i));
	produced(i, p);
	for (int a = 0; a < AX_COUNT; a++)
		CHECK_NEAR(p[a], w[a], 1e-12 + 1e-9 * fabs(w[a]));
	/* with a smaller limit on one coil, that coil takes less of the same wrench, and the
	 * weighted norm is the least: any change in B's null space makes it larger */
	int e = test_coil(&rig, "coil_stabilizing_E"); /* no bias: its current is all wrench */
	double before = fabs(i[e]);
	CHECK(before > 1e-4);
	m.limit_a[e] = 1.0;
	CHECK(alloc_init(&al, &m, 0) == 0);
	CHECK(!alloc_currents(&al, w, 1.0, i));
	CHECK(fabs(i[e]) < 0.9 * before);
	double di[MAGLEV_MAX_COILS], cost = 0.0;
	for (int j = 0; j < m.n_coils; j++) {
		di[j] = i[j] - m.bias_a[j];
		cost += di[j] * di[j] / (m.limit_a[j] * m.limit_a[j]);
	}
	/* a null-space direction: (I - P B) e_k */
	for (int k = 0; k < m.n_coils; k++) {
		double n[MAGLEV_MAX_COILS], c2 = 0.0;
		for (int j = 0; j < m.n_coils; j++) {
			double pb = 0.0;
			for (int a = 0; a < AX_COUNT; a++)
				pb += al.P[j][a] * m.B[a][k];
			n[j] = (j == k) - pb;
		}
		for (int j = 0; j < m.n_coils; j++) {
			double x = di[j] + 0.01 * n[j];
			c2 += x * x / (m.limit_a[j] * m.limit_a[j]);
		}
		CHECK(c2 >= cost - 1e-15);
	}
}

TEST(when_limits_bind_the_stabilising_axes_keep_their_wrench)
{
	double w[AX_COUNT] = {5.0, 0, 0, 0, 0, 0.002}, i[MAGLEV_MAX_COILS], p[AX_COUNT];

	setup();
	/* 5 N in X is far beyond the coils; theta's 2 mN m is not */
	CHECK(alloc_currents(&al, w, 1.0, i));
	CHECK(within_limits(i));
	CHECK(al.scale_priority == 1.0);
	CHECK(al.scale_rest < 0.5 && al.scale_rest > 0.0);
	produced(i, p);
	CHECK_NEAR(p[AX_THETA], 0.002, 1e-9);             /* the stabilising axis, whole */
	CHECK_NEAR(p[AX_X], 5.0 * al.scale_rest, 1e-9);   /* the rest, scaled */
	/* the rest is scaled as little as possible: some coil is at its limit */
	double worst = 0.0;
	for (int j = 0; j < m.n_coils; j++)
		worst = fmax(worst, fabs(i[j]) / m.limit_a[j]);
	CHECK_NEAR(worst, 1.0, 1e-9);
	/* the stabilising part alone too much: it is scaled, the rest gets nothing */
	double w2[AX_COUNT] = {0.01, 0, 0, 0, 0, 1.0};
	CHECK(alloc_currents(&al, w2, 1.0, i));
	CHECK(within_limits(i));
	CHECK(al.scale_priority < 1.0 && al.scale_rest == 0.0);
}

TEST(no_current_above_its_limit_whatever_arrives)
{
	double i[MAGLEV_MAX_COILS];
	unsigned long long s = 7;

	setup();
	for (int k = 0; k < 2000; k++) {
		double w[AX_COUNT], gain;
		for (int a = 0; a < AX_COUNT; a++) {
			s = s * 6364136223846793005ULL + 1442695040888963407ULL;
			double u = (double)(s >> 11) / 9007199254740992.0 - 0.5;
			w[a] = u * pow(10.0, (double)(k % 9) - 4.0); /* 1e-4 .. 1e4 */
		}
		gain = (k % 5) / 4.0;
		alloc_currents(&al, w, gain, i);
		CHECK(within_limits(i));
	}
	double bad[AX_COUNT] = {NAN, 0, 0, 0, 0, 0};
	CHECK(alloc_currents(&al, bad, 1.0, i));
	for (int j = 0; j < m.n_coils; j++)
		CHECK(i[j] == 0.0);
	double w0[AX_COUNT] = {0};
	CHECK(alloc_currents(&al, w0, INFINITY, i));
	for (int j = 0; j < m.n_coils; j++)
		CHECK(i[j] == 0.0);
}

static const struct test_case cases[] = {
	{"the_inverse_is_exact_and_weighted_by_the_limits",
	 test_the_inverse_is_exact_and_weighted_by_the_limits},
	{"when_limits_bind_the_stabilising_axes_keep_their_wrench",
	 test_when_limits_bind_the_stabilising_axes_keep_their_wrench},
	{"no_current_above_its_limit_whatever_arrives",
	 test_no_current_above_its_limit_whatever_arrives},
};
TEST_MAIN(cases)
