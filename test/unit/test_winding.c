/* test_winding.c - windings from turns and window, their heat, and the least-dissipation
 * bias (issue 15), against laws and brute force: a window's dissipation at given
 * ampere-turns does not depend on the gauge; the closed-form steady state against the
 * heat equation integrated in time; the least-dissipation currents against random
 * currents that carry the same wrench. */
#include <string.h>

#include "maglev/field_rig.h"
#include "maglev/linalg.h"
#include "maglev/model.h"
#include "maglev/winding.h"
#include "testlib.h"

static const struct winding_params wp = {0.7, 130.0, 25.0, 12.0, 25.0};

/* The centering coil (Table 1: 1000 turns in (18 - 8) / 2 x 10 mm): 0.7 of 50 mm^2 is
 * 35 mm^2 of copper, 0.035 mm^2 a turn, a 0.2111 mm bare wire, 40.84 m of it: 20.07 ohm
 * at 20 C; the figures: "about 0.2 mm", "about 22 ohm", "about 20 W" at the paper's
 * 1 A. The 0.45 mm wire configured until 2026-12-22 needs 159 mm^2: 3.18 windows. */
TEST(centering_winding_from_its_window)
{
	struct winding w;
	char err[160];
	CHECK(winding_derive(1000, 0.008, 0.018, 0.010, &wp, &w, err, sizeof(err)) == 0);
	printf("centering: wire %.4f mm, %.2f m, R20 %.3f ohm, L %.3f mH, C %.3f J/K, R_th %.1f "
	       "K/W\n",
	       1e3 * w.wire_d_m, w.wire_length_m, w.r20_ohm, 1e3 * w.inductance_h,
	       w.heat_capacity_j_per_k, w.r_th_k_per_w);
	CHECK_NEAR(w.window_m2, 50e-6, 1e-15);
	CHECK_NEAR(w.wire_d_m, 0.2111e-3, 1e-7);
	CHECK_NEAR(w.r20_ohm, 20.07, 0.01); /* and so 20.07 W at 1 A */
	/* copper: 35 mm^2 x 40.84 m = 1.43 cm^3, 12.8 g, 4.93 J/K */
	CHECK_NEAR(w.heat_capacity_j_per_k, 385.0 * 8960.0 * 3.5e-8 * w.wire_length_m, 1e-9);
	CHECK_NEAR(winding_fill_of_wire(1000, 0.45e-3, 0.008, 0.018, 0.010), 3.181, 0.001);
	CHECK(winding_fill_of_wire(1000, 0.2e-3, 0.008, 0.018, 0.010) < WINDING_FILL_MAX);
	/* copper's 0.393 %/K */
	CHECK_NEAR(winding_resistance_ohm(&w, 130.0), w.r20_ohm * (1 + 0.00393 * 110), 1e-12);
}

/* At the same ampere-turns a window dissipates the same, whatever the number of turns:
 * P = rho (N I)^2 pi D_mean / (k A_w). */
TEST(dissipation_at_given_ampere_turns_does_not_depend_on_the_gauge)
{
	const double NI = 1000.0, D = 0.018, d = 0.008, l = 0.010;
	const double closed = WINDING_RHO_CU_20C_OHM_M * NI * NI * MAGLEV_PI * 0.5 * (D + d) /
			      (wp.fill_factor * 0.5 * (D - d) * l);
	const double turns[4] = {100, 400, 1000, 2500};
	for (int k = 0; k < 4; k++) {
		struct winding w;
		CHECK(winding_derive(turns[k], d, D, l, &wp, &w, NULL, 0) == 0);
		const double I = NI / turns[k], p = I * I * w.r20_ohm;
		printf("%4.0f turns: %.4f mm wire, %.3f ohm, %.3f A: %.4f W (closed form %.4f W)\n",
		       turns[k], 1e3 * w.wire_d_m, w.r20_ohm, I, p, closed);
		CHECK_NEAR(p, closed, 1e-9 * closed);
	}
	/* the eight centering coils at the paper's 1 A: 160 W */
	CHECK_NEAR(8 * closed, 160.6, 0.2);
}

/* The heat equation C dT/dt = I^2 R20 (1 + alpha (T - 20)) - (T - Ta) / R_th, stepped in
 * time, settles where the closed form says; above alpha I^2 R20 R_th = 1 it runs away. */
static double integrate_temp(const struct winding *w, double I, double t_end_s)
{
	double T = wp.ambient_c;
	const double dt = 1e-3 * w->heat_capacity_j_per_k * w->r_th_k_per_w; /* 1e-3 tau */
	for (double t = 0; t < t_end_s && T < 1e4; t += dt)
		T += dt / w->heat_capacity_j_per_k *
		     (I * I * winding_resistance_ohm(w, T) - (T - wp.ambient_c) / w->r_th_k_per_w);
	return T;
}

TEST(steady_state_is_where_the_heat_equation_settles)
{
	struct winding lev, cen;
	CHECK(winding_derive(960, 0.015, 0.030, 0.040, &wp, &lev, NULL, 0) == 0);
	CHECK(winding_derive(1000, 0.008, 0.018, 0.010, &wp, &cen, NULL, 0) == 0);
	const struct {
		const struct winding *w;
		double I;
	} cases[4] = {{&lev, 0.7675}, {&lev, 1.2}, {&cen, 0.15}, {&cen, 0.3}};
	for (int k = 0; k < 4; k++) {
		double T, P;
		CHECK(winding_steady_state(cases[k].w, &wp, cases[k].I, &T, &P) == 0);
		/* 60 time constants of the lump (C R_th): more than 20 of the hot one, which is
		 * longer by 1 / (1 - alpha I^2 R20 R_th), at most 2.6 times here */
		const double tau = cases[k].w->heat_capacity_j_per_k * cases[k].w->r_th_k_per_w;
		const double Tint = integrate_temp(cases[k].w, cases[k].I, 60 * tau);
		printf("%.4f A in %.2f ohm: steady %.3f C, %.3f W (integrated %.3f C, tau %.0f s)\n",
		       cases[k].I, cases[k].w->r20_ohm, T, P, Tint, tau);
		CHECK_NEAR(Tint, T, 0.01);
		CHECK_NEAR(P, (T - wp.ambient_c) / cases[k].w->r_th_k_per_w, 1e-9 * P); /* balance */
	}
	/* the centering coil at the paper's 1 A: alpha I^2 R20 R_th = 6.8 > 1, no steady state;
	 * integrated, it passes 1000 C within a few time constants */
	double T, P;
	CHECK(winding_steady_state(&cen, &wp, 1.0, &T, &P) == MAGLEV_ERANGE);
	CHECK(isinf(T));
	CHECK(integrate_temp(&cen, 1.0, 5 * cen.heat_capacity_j_per_k * cen.r_th_k_per_w) > 1e3);
}

/* One exact step of the heat equation (winding_thermal_step(), what the simulated rig and
 * the core's estimate run every cycle) against the test's own closed form: at a constant
 * current the temperature approaches the steady state T_s as
 *   T(t) = T_s + (T_0 - T_s) exp(-t / tau),  tau = C R_th / (1 - alpha I^2 R20 R_th),
 * and beyond the runaway (alpha I^2 R20 R_th > 1) it departs from T_s exponentially at
 * 1 / |tau|. Any step is exact, so steps compose (one of 2 dt is two of dt), and the
 * heating rate vanishes at the steady state and is the step's derivative. */
TEST(thermal_step_is_the_heat_equations_exact_solution)
{
	struct winding lev, cen;
	CHECK(winding_derive(960, 0.015, 0.030, 0.040, &wp, &lev, NULL, 0) == 0);
	CHECK(winding_derive(1000, 0.008, 0.018, 0.010, &wp, &cen, NULL, 0) == 0);
	const struct {
		const struct winding *w;
		double I, T0;
	} cases[] = {{&lev, 0.7675, 25.0}, {&lev, 1.2, 60.0}, {&cen, 0.15, 25.0},
		     {&cen, 0.3, 110.0}, {&cen, 1.0, 25.0}, {&lev, 0.0, 90.0}};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(cases); k++) {
		const struct winding *w = cases[k].w;
		const double I = cases[k].I, T0 = cases[k].T0;
		const double a = WINDING_ALPHA_CU_PER_K * I * I * w->r20_ohm * w->r_th_k_per_w;
		const double tau = w->heat_capacity_j_per_k * w->r_th_k_per_w / (1.0 - a);
		/* the steady state of the linear law, runaway or not */
		const double Ts = (wp.ambient_c + I * I * w->r20_ohm * w->r_th_k_per_w *
						  (1.0 - 20.0 * WINDING_ALPHA_CU_PER_K)) /
				  (1.0 - a);
		for (double t = 1.0; t <= 300.0; t *= 3.0) {
			const double want = Ts + (T0 - Ts) * exp(-t / tau);
			const double got = winding_thermal_step(w, &wp, T0, I, t);
			CHECK_NEAR(got, want, 1e-9 * fabs(want));
		}
		double T = T0;
		for (int n = 0; n < 1000; n++)
			T = winding_thermal_step(w, &wp, T, I, 0.01);
		CHECK_NEAR(T, winding_thermal_step(w, &wp, T0, I, 10.0), 1e-9 * fabs(T));
		/* the rate: the derivative of the step at 0, and 0 at a steady state */
		const double h = 1e-4;
		const double fd = (winding_thermal_step(w, &wp, T0, I, h) -
				   winding_thermal_step(w, &wp, T0, I, -h)) / (2 * h);
		CHECK_NEAR(winding_heating_k_per_s(w, &wp, T0, I), fd, 1e-6 * fmax(1.0, fabs(fd)));
		if (a < 1.0)
			CHECK_NEAR(winding_heating_k_per_s(w, &wp, Ts, I), 0.0, 1e-12);
	}
	/* the Euler-stepped heat equation of the test above (steps of 1e-3 tau: accurate
	 * where it settles), 60 time constants of a levitating coil at 1.2 A from ambient */
	const double tau_l = lev.heat_capacity_j_per_k * lev.r_th_k_per_w;
	CHECK_NEAR(winding_thermal_step(&lev, &wp, wp.ambient_c, 1.2, 60 * tau_l),
		   integrate_temp(&lev, 1.2, 60 * tau_l), 0.01);
	/* the centering coil at the paper's 1 A from 25 C: 4.2 K/s at first, past the
	 * insulation class within 30 s */
	CHECK_NEAR(winding_heating_k_per_s(&cen, &wp, 25.0, 1.0),
		   cen.r20_ohm * (1 + WINDING_ALPHA_CU_PER_K * 5) / cen.heat_capacity_j_per_k, 1e-12);
	CHECK(winding_thermal_step(&cen, &wp, 25.0, 1.0, 30.0) > wp.insulation_max_c);
}

TEST(winding_refuses_what_is_not_one)
{
	struct winding w;
	char err[200];
	struct winding_params bad = wp;
	CHECK(winding_derive(0, 0.008, 0.018, 0.01, &wp, &w, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(winding_derive(100, 0.018, 0.008, 0.01, &wp, &w, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(winding_derive(100, 0.008, 0.018, NAN, &wp, &w, err, sizeof(err)) == MAGLEV_EINVAL);
	bad.fill_factor = 0.95;
	CHECK(winding_derive(100, 0.008, 0.018, 0.01, &bad, &w, err, sizeof(err)) ==
	      MAGLEV_EINVAL);
	CHECK(strstr(err, "fill_factor") != NULL);
	/* a wire thicker than the winding is deep, though it fills little of it: 3 turns of
	 * 8 mm in a 7.5 mm deep window (0.50 of its area) */
	CHECK(winding_of_wire(3, 0.015, 0.030, 0.040, 0.008, &wp, &w, err, sizeof(err)) ==
	      MAGLEV_ERANGE);
	CHECK(strstr(err, "8.000 mm is thicker than the winding (7.500 mm deep") != NULL);
	CHECK(winding_of_wire(3, 0.015, 0.030, 0.040, -1e-4, &wp, &w, err, sizeof(err)) ==
	      MAGLEV_EINVAL);
	bad = wp;
	bad.insulation_max_c = 20.0;
	CHECK(winding_derive(100, 0.008, 0.018, 0.01, &bad, &w, err, sizeof(err)) ==
	      MAGLEV_EINVAL);
}

/* The least-dissipation currents for the rig's weight (solid magnets, nominal pose): they
 * balance every wrench row, and no other currents that balance them dissipate less (random
 * directions in the null space of B, and the first-order condition: R i in B's row space). */
TEST(least_dissipation_bias_is_the_least)
{
	static struct rig rig;
	static struct field_rig fr;
	static struct lin_model m;
	char err[256];
	const double q0[AX_COUNT] = {0};
	double r[MAGLEV_MAX_COILS], i[MAGLEV_MAX_COILS];

	test_load_rig(&rig);
	rig.params.operating_point = RIG_OP_CONFIGURED; /* m.bias_a: the paper's biases */
	CHECK(field_rig_init(&fr, &rig, FIELD_RIG_COIL_NR, FIELD_RIG_COIL_NZ, FIELD_MAGNET_SOLID, 5, err, sizeof(err)) == 0);
	CHECK(field_rig_linearise(&fr, q0, 1e-6, &m, err, sizeof(err)) == 0);
	const int n = rig.n_coils;
	for (int j = 0; j < n; j++) {
		struct winding w;
		const struct rig_kind_params *kp = &rig.params.kind[rig.coil[j].kind];
		CHECK(winding_derive(kp->turns, kp->coil_inner_d_m, kp->coil_outer_d_m,
				     kp->coil_length_m, &rig.params.winding, &w, NULL, 0) == 0);
		r[j] = w.r20_ohm;
	}
	CHECK(model_least_dissipation_bias(&rig, &m, r, i, err, sizeof(err)) == 0);
	double p0 = 0, p_paper = 0;
	for (int j = 0; j < n; j++) {
		p0 += r[j] * i[j] * i[j];
		p_paper += r[j] * m.bias_a[j] * m.bias_a[j];
	}
	for (int a = 0; a < AX_COUNT; a++) {
		double s = m.gravity_w[a];
		for (int j = 0; j < n; j++)
			s += m.B[a][j] * i[j];
		CHECK(fabs(s) < 1e-12);
	}
	/* null space of B: d - P B d, P = B^T (B B^T)^-1 */
	static double Bf[AX_COUNT * MAGLEV_MAX_COILS], P[MAGLEV_MAX_COILS * AX_COUNT];
	for (int a = 0; a < AX_COUNT; a++)
		for (int j = 0; j < n; j++)
			Bf[a * n + j] = m.B[a][j];
	CHECK(la_pinv_right(AX_COUNT, n, Bf, P) == 0);
	uint64_t seed = 12345;
	double least_gain = INFINITY;
	for (int trial = 0; trial < 500; trial++) {
		double d[MAGLEV_MAX_COILS], bd[AX_COUNT] = {0};
		for (int j = 0; j < n; j++) {
			seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
			d[j] = ((double)(seed >> 11) / 9007199254740992.0 - 0.5) * 0.2;
		}
		for (int a = 0; a < AX_COUNT; a++)
			for (int j = 0; j < n; j++)
				bd[a] += Bf[a * n + j] * d[j];
		for (int j = 0; j < n; j++)
			for (int a = 0; a < AX_COUNT; a++)
				d[j] -= P[j * AX_COUNT + a] * bd[a];
		double p = 0;
		for (int j = 0; j < n; j++)
			p += r[j] * (i[j] + d[j]) * (i[j] + d[j]);
		least_gain = fmin(least_gain, p - p0);
	}
	/* first order: R i = B^T lambda, so its part off B's row space vanishes */
	double ri[MAGLEV_MAX_COILS], b_ri[AX_COUNT] = {0}, off = 0, norm = 0;
	for (int j = 0; j < n; j++)
		ri[j] = r[j] * i[j];
	for (int a = 0; a < AX_COUNT; a++)
		for (int j = 0; j < n; j++)
			b_ri[a] += Bf[a * n + j] * ri[j];
	for (int j = 0; j < n; j++) {
		double proj = 0;
		for (int a = 0; a < AX_COUNT; a++)
			proj += P[j * AX_COUNT + a] * b_ri[a];
		off += (ri[j] - proj) * (ri[j] - proj);
		norm += ri[j] * ri[j];
	}
	printf("least dissipation %.4f W (the paper's biases %.4f W at 20 C); 500 other "
	       "balancing currents: at least %.3g W more; R i off B's row space %.2e of it\n",
	       p0, p_paper, least_gain, sqrt(off / norm));
	CHECK(least_gain > 0.0);
	CHECK(sqrt(off / norm) < 1e-9);
	CHECK(p0 < p_paper);
	/* the start-up check of the operating point's heat: the paper's 1 A centering bias
	 * has no steady state; the least-dissipation one settles below the insulation class.
	 * The current the message names for good settles at exactly 130 C by the heat
	 * equation's steady state (winding_steady_state(): another path to the same law). */
	CHECK(model_bias_heat_check(&rig, &m, err, sizeof(err)) == MAGLEV_ERANGE);
	printf("paper's biases: %s\n", err);
	CHECK(strstr(err, "coil_centering_") == err);
	CHECK(strstr(err, "1.000 A bias has no steady state (a thermal runaway)") != NULL);
	const struct winding *wc = &rig.winding[RIG_CENTERING];
	const double ic = winding_continuous_current_a(wc, &rig.params.winding);
	double tc, pc;
	CHECK(winding_steady_state(wc, &rig.params.winding, ic, &tc, &pc) == 0);
	CHECK_NEAR(tc, rig.params.winding.insulation_max_c, 1e-9);
	CHECK_NEAR(pc, (tc - rig.params.winding.ambient_c) / wc->r_th_k_per_w, 1e-9);
	char want[32];
	snprintf(want, sizeof(want), "carries %.3f A for good", ic);
	CHECK(strstr(err, want) != NULL);
	{
		static struct lin_model least;
		least = m;
		memcpy(least.bias_a, i, sizeof(least.bias_a));
		CHECK(model_bias_heat_check(&rig, &least, err, sizeof(err)) == 0);
		/* just above the insulation class: a levitating bias that settles at 131 C */
		const struct winding *wl = &rig.winding[RIG_LEVITATING];
		struct winding_params hot = rig.params.winding;
		hot.insulation_max_c = 131.0;
		const double il = winding_continuous_current_a(wl, &hot);
		for (int j = 0; j < n; j++)
			if (rig.coil[j].kind == RIG_LEVITATING)
				least.bias_a[j] = il;
		CHECK(model_bias_heat_check(&rig, &least, err, sizeof(err)) == MAGLEV_ERANGE);
		CHECK(strstr(err, "coil_levitating_") == err &&
		      strstr(err, "settles at 131.0 C, above the insulation's 130.0 C"));
	}
	/* a coil with no resistance, and a rig whose limits it would break, are refused */
	r[0] = 0.0;
	CHECK(model_least_dissipation_bias(&rig, &m, r, i, err, sizeof(err)) == MAGLEV_EINVAL);
	r[0] = 20.0;
	for (int j = 0; j < n; j++)
		m.limit_a[j] = 0.1;
	CHECK(model_least_dissipation_bias(&rig, &m, r, i, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "limit") != NULL);
}

static const struct test_case cases[] = {
	{"centering_winding_from_its_window", test_centering_winding_from_its_window},
	{"dissipation_at_given_ampere_turns_does_not_depend_on_the_gauge",
	 test_dissipation_at_given_ampere_turns_does_not_depend_on_the_gauge},
	{"steady_state_is_where_the_heat_equation_settles",
	 test_steady_state_is_where_the_heat_equation_settles},
	{"thermal_step_is_the_heat_equations_exact_solution",
	 test_thermal_step_is_the_heat_equations_exact_solution},
	{"winding_refuses_what_is_not_one", test_winding_refuses_what_is_not_one},
	{"least_dissipation_bias_is_the_least", test_least_dissipation_bias_is_the_least},
};
TEST_MAIN(cases)
