/* test_freevib.c - the logarithmic-decrement estimator on free vibrations whose frequency
 * and damping are known in closed form. */
#include <math.h>

#include "maglev/freevib.h"
#include "testlib.h"

#define N 4000

/* x = offset + A exp(-zeta wn t) cos(wd t + phase), sampled at 1 kHz for 4 s */
static void damped(double f_n, double zeta, double offset, double *t, double *x)
{
	double wn = 2 * 3.141592653589793 * f_n, wd = wn * sqrt(1 - zeta * zeta);

	for (int k = 0; k < N; k++) {
		t[k] = k * 1e-3;
		x[k] = offset + 5e-4 * exp(-zeta * wn * t[k]) * cos(wd * t[k] + 0.3);
	}
}

TEST(recovers_frequency_and_damping_of_the_paper_z_mode)
{
	static double t[N], x[N];
	struct freevib_result r;

	/* the paper's Z: 4.11 Hz, 0.66 N s/m on 0.22 kg: zeta = c / (2 m wn) */
	double fn = 4.1112, m = 0.22, c = 0.66, zeta = c / (2 * m * 2 * 3.141592653589793 * fn);
	damped(fn, zeta, 0.0, t, x);
	CHECK(freevib_estimate(t, x, N, m, 0.0, &r) == 0);
	CHECK(r.n_extrema > 20);
	CHECK_NEAR(r.f_natural_hz, fn, 1e-3 * fn);
	CHECK_NEAR(r.zeta, zeta, 1e-3 * zeta);
	CHECK_NEAR(r.damping, c, 2e-3 * c);
}

TEST(an_offset_does_not_change_the_estimate)
{
	static double t[N], x[N];
	struct freevib_result r0, r1;

	damped(3.2, 0.05, 0.0, t, x);
	CHECK(freevib_estimate(t, x, N, 1.0, 0.0, &r0) == 0);
	damped(3.2, 0.05, 2e-3, t, x); /* an offset four times the amplitude */
	CHECK(freevib_estimate(t, x, N, 1.0, 0.0, &r1) == 0);
	CHECK_NEAR(r1.f_natural_hz, r0.f_natural_hz, 1e-9);
	CHECK_NEAR(r1.zeta, r0.zeta, 1e-9);
	CHECK_NEAR(r1.zeta, 0.05, 1e-4);
}

/* Gap-sensor noise (0.2 um against a 0.5 mm swing decaying to ~20 um) would make a turning
 * point of every wiggle; with a hysteresis of a few sigma the estimate stays. */
TEST(noise_below_the_hysteresis_makes_no_turning_points)
{
	static double t[N], x[N];
	struct freevib_result clean, noisy;
	unsigned long long s = 42;

	damped(4.1112, 0.058, 0.0, t, x);
	CHECK(freevib_estimate(t, x, N, 0.22, 0.0, &clean) == 0);
	for (int k = 0; k < N; k++) {
		s = s * 6364136223846793005ULL + 1442695040888963407ULL;
		x[k] += 0.4e-6 * ((double)(s >> 11) / 9007199254740992.0 - 0.5); /* +-0.2 um */
	}
	CHECK(freevib_estimate(t, x, N, 0.22, 0.0, &noisy) == 0);
	printf("turning points: clean %d, noisy without hysteresis %d\n", clean.n_extrema,
	       noisy.n_extrema);
	CHECK(noisy.n_extrema > 2 * clean.n_extrema); /* the wiggles count */
	CHECK(freevib_estimate(t, x, N, 0.22, 2e-6, &noisy) == 0);
	CHECK(noisy.n_extrema <= clean.n_extrema);
	CHECK_NEAR(noisy.f_natural_hz, clean.f_natural_hz, 0.01 * clean.f_natural_hz);
	CHECK_NEAR(noisy.zeta, clean.zeta, 0.05 * clean.zeta);
}

TEST(too_few_turning_points_is_an_error)
{
	static double t[N], x[N];
	struct freevib_result r;

	for (int k = 0; k < N; k++) {
		t[k] = k * 1e-3;
		x[k] = exp(-t[k]); /* a creep, no vibration */
	}
	CHECK(freevib_estimate(t, x, N, 1.0, 0.0, &r) == -1);
}

static const struct test_case cases[] = {
	{"recovers_frequency_and_damping_of_the_paper_z_mode",
	 test_recovers_frequency_and_damping_of_the_paper_z_mode},
	{"an_offset_does_not_change_the_estimate", test_an_offset_does_not_change_the_estimate},
	{"noise_below_the_hysteresis_makes_no_turning_points",
	 test_noise_below_the_hysteresis_makes_no_turning_points},
	{"too_few_turning_points_is_an_error", test_too_few_turning_points_is_an_error},
};
TEST_MAIN(cases)
