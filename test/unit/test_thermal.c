/* test_thermal.c - the coils' heat (issue 15): the simulated windings against the heat
 * equation, the core's estimate against the simulated truth, and an over-temperature that
 * lands the bench before any winding reaches its insulation class, asserted on the truth. */
#include <string.h>

#include "maglev/app/bench.h"
#include "maglev/controller.h"
#include "maglev/model.h"
#include "maglev/params.h"
#include "maglev/thermal.h"
#include "testlib.h"

static struct bench tb;

/* The package's paper bench with the windings cooled by h_w_per_m2_k and starting at
 * start_c (through the parameter store, so that rig_build() derives the windings' thermal
 * resistance from them). */
static void open_paper(double h_w_per_m2_k, double start_c)
{
	static struct params_store st;
	static struct bench_config cfg;
	char err[512], path[512], v[32];

	CHECK(params_store_load_package(&st, MAGLEV_SOURCE_DIR, err, sizeof(err)) == 0);
	CHECK(bench_store_plant(&st, MAGLEV_SOURCE_DIR, "paper", err, sizeof(err)) == 0);
	snprintf(v, sizeof(v), "%.17g", h_w_per_m2_k);
	CHECK(params_store_set(&st, "rig/winding/heat_transfer_w_per_m2_k", v) == 0);
	snprintf(v, sizeof(v), "%.17g", start_c);
	CHECK(params_store_set(&st, "rig/winding/start_c", v) == 0);
	struct param_source src = params_store_source(&st);
	snprintf(path, sizeof(path), "%s/urdf/maglev.urdf", MAGLEV_SOURCE_DIR);
	CHECK(bench_config_load_file(&cfg, path, &src, "sim", err, sizeof(err)) == 0);
	cfg.loop.rt_priority = 0;
	cfg.loop.lock_memory = 0;
	cfg.loop.cpu = -1;
	if (bench_open(&tb, &cfg, err, sizeof(err)))
		fprintf(stderr, "bench_open: %s\n", err);
	CHECK(tb.loop != NULL);
}

/* A current held in one simulated coil heats its winding as the lumped heat equation says
 * (the test's closed form: the approach to the steady state with the time constant
 * C R_th / (1 - alpha I^2 R20 R_th)); the others stay at their start. */
TEST(a_held_current_heats_its_winding_as_the_heat_equation_says)
{
	double sp[MAGLEV_MAX_COILS] = {0}, T[MAGLEV_MAX_COILS];

	open_paper(400.0, 40.0);
	const struct rig *rig = &tb.cfg.rig;
	const int a = test_coil(rig, "coil_centering_A");
	const struct winding *w = &rig->winding[RIG_CENTERING];
	const struct winding_params *wp = &rig->params.winding;
	sp[a] = 1.2;
	struct hw_command cmd = {.n_coils = rig->n_coils, .enable = true};
	memcpy(cmd.current_a, sp, sizeof(cmd.current_a));
	const double period = 1.0 / tb.cfg.loop.rate_hz;
	const double I = 1.2, g = I * I * w->r20_ohm * w->r_th_k_per_w;
	const double k = 1.0 - WINDING_ALPHA_CU_PER_K * g;
	const double Ts = (wp->ambient_c + g * (1.0 - 20.0 * WINDING_ALPHA_CU_PER_K)) / k;
	const double tau = w->heat_capacity_j_per_k * w->r_th_k_per_w / k;
	for (int n = 1; n <= 20000; n++) { /* 10 s */
		CHECK(hw_write(tb.hw, &cmd) == 0);
		if (n % 4000)
			continue;
		hw_sim_coil_temps(&tb.sim, T);
		const double t = n * period;
		const double want = Ts + (40.0 - Ts) * exp(-t / tau);
		printf("t %4.1f s: coil A %.4f C (closed form %.4f C), coil B %.4f C\n", t, T[a],
		       want, T[test_coil(rig, "coil_centering_B")]);
		/* the amplifier's rise (under a millisecond) heats a little later */
		CHECK_NEAR(T[a], want, 0.02);
		/* no current: Newton's cooling, T_a + (T_0 - T_a) exp(-t / (C R_th)) */
		CHECK_NEAR(T[test_coil(rig, "coil_centering_B")],
			   wp->ambient_c + (40.0 - wp->ambient_c) *
						exp(-t / (w->heat_capacity_j_per_k * w->r_th_k_per_w)),
			   1e-9);
	}
	bench_close(&tb);
}

/* The paper's bench with its centering coils cooled just enough for their 1 A bias to
 * settle at about 128 C, 2 K below the class-B 130 C (start-up accepts it), starting at
 * 105 C: in hold they heat towards it. The bench lands when the hottest coil is predicted
 * within coil_temp_margin_k (10 K) of the class coil_temp_horizon_s (2 s) ahead; the
 * simulated truth never reaches 130 C (nor the landing threshold by more than the
 * landing's heat), the estimate follows the truth, the touchdown is within the limit,
 * and a lift-off is refused while a coil is above 110 C. */
TEST(a_hot_coil_lands_the_bench_before_its_insulation_class)
{
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;

	open_paper(285.0, 105.0);
	struct maglev_loop *lp = tb.loop;
	const double rate = tb.cfg.loop.rate_hz, limit = tb.cfg.rig.params.winding.insulation_max_c;
	CHECK(loop_snapshot(lp, &s) && s.coil_temp_land_c == limit - 10.0 &&
	      s.coil_temp_liftoff_c == limit - 20.0);
	cmd.request_seq++;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(lp, &cmd);
	double truth_max = 0.0, est_err = 0.0, t_fault = -1.0, truth_at_fault = 0.0;
	double vz_touch = 0.0, z_prev = NAN;
	bool held = false;
	for (long n = 0; n < lround(60.0 * rate); n++) {
		loop_cycle(lp);
		CHECK(loop_snapshot(lp, &s));
		for (int j = 0; j < s.n_coils; j++) {
			truth_max = fmax(truth_max, s.coil_temp_truth_c[j]);
			est_err = fmax(est_err, fabs(s.coil_temp_c[j] - s.coil_temp_truth_c[j]));
		}
		held = held || s.mode == CTL_HOLD;
		if (t_fault < 0 && (s.faults & CTL_FAULT_OVERTEMP)) {
			t_fault = n / rate;
			for (int j = 0; j < s.n_coils; j++)
				truth_at_fault = fmax(truth_at_fault, s.coil_temp_truth_c[j]);
		}
		/* the descent speed on the last 0.2 mm above the landed height */
		if (t_fault > 0 && isfinite(z_prev) && s.truth_pose[AX_Z] < -0.0013)
			vz_touch = fmax(vz_touch, (z_prev - s.truth_pose[AX_Z]) * rate);
		z_prev = s.truth_pose[AX_Z];
		if (t_fault > 0 && s.mode == CTL_IDLE)
			break;
	}
	printf("over-temperature at %.2f s (hottest truth %.2f C then), %s; hottest truth %.2f C "
	       "(class %.0f C), estimate within %.3g K, touchdown %.2f mm/s\n",
	       t_fault, truth_at_fault, ctl_mode_name(s.mode), truth_max, limit, est_err,
	       1e3 * vz_touch);
	CHECK(held);
	CHECK(t_fault > 5.0);
	CHECK(s.mode == CTL_IDLE && (s.faults & CTL_FAULT_OVERTEMP));
	CHECK(strncmp(tb.cfg.rig.coil[s.overtemp_coil].name, "coil_centering_", 15) == 0);
	CHECK(truth_max < limit - 5.0);
	CHECK(est_err < 0.05);
	CHECK(vz_touch < tb.cfg.ctl.touchdown_speed_max_m_s);
	/* down and hot: a reset clears the fault, but no lift-off until below 110 C */
	cmd.request_seq++;
	cmd.request = CTL_REQ_RESET;
	loop_post(lp, &cmd);
	for (int k = 0; k < 10; k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s));
	double hottest = 0.0;
	for (int j = 0; j < s.n_coils; j++)
		hottest = fmax(hottest, s.coil_temp_c[j]);
	/* the fault is cleared (the coil is below the landing threshold, cooling): what
	 * refuses the lift-off below is the temperature itself */
	CHECK(s.faults == 0);
	CHECK(hottest > s.coil_temp_liftoff_c && hottest < s.coil_temp_land_c);
	const uint64_t refused = s.requests_refused;
	cmd.request_seq++;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(lp, &cmd);
	for (int k = 0; k < 100; k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.mode == CTL_IDLE && s.requests_refused == refused + 1);
	bench_close(&tb);
}

/* The fastest heating the bench allows: every coil held at its current limit in still air
 * (rig.yaml's cooling) from ambient. The estimate latches over-temperature when its
 * prediction passes the class less the margin; the coil, still at the limit for the whole
 * of the longest landing (ctl_landing_time_max_s(), which start-up requires the horizon to
 * cover), stays below the class by the test's own closed form. A horizon shorter than the
 * landing is refused at start-up. */
TEST(the_horizon_covers_a_landing_at_the_current_limit)
{
	static struct rig rig;
	static struct lin_model lin;
	static struct controller c;
	static struct thermal_est te;
	struct ctl_config cc;
	double rate, cur[MAGLEV_MAX_COILS];
	char err[512];

	test_load_rig(&rig);
	CHECK_NEAR(rig.params.winding.heat_transfer_w_per_m2_k, 12.0, 0.0);
	CHECK(model_paper_build(&rig, &lin, err, sizeof(err)) == 0);
	test_load_ctl(&cc, &rate);
	CHECK(ctl_init(&c, &cc, &rig, &lin, 1.0 / rate, err, sizeof(err)) == 0);
	const double t_land = ctl_landing_time_max_s(&c), h = cc.coil_temp_horizon_s;
	const struct winding_params *wp = &rig.params.winding;
	const double land = wp->insulation_max_c - cc.coil_temp_margin_k;
	CHECK(t_land > 1.0 && h >= t_land);
	for (int j = 0; j < rig.n_coils; j++)
		cur[j] = rig.params.kind[rig.coil[j].kind].current_limit_a;
	thermal_init(&te, &rig);
	long n = 0;
	int hot = -1;
	while (thermal_predicted_max_c(&te, h, &hot) <= land && n < lround(600 * rate)) {
		thermal_step(&te, cur, 1.0 / rate);
		n++;
	}
	const double t_latch = n / rate;
	const struct winding *w = &rig.winding[rig.coil[hot].kind];
	const double I = cur[hot], g = I * I * w->r20_ohm * w->r_th_k_per_w;
	const double k = 1.0 - WINDING_ALPHA_CU_PER_K * g;
	const double Ts = (wp->ambient_c + g * (1.0 - 20.0 * WINDING_ALPHA_CU_PER_K)) / k;
	const double tau = w->heat_capacity_j_per_k * w->r_th_k_per_w / k; /* < 0: runaway */
	const double T_latch = Ts + (wp->ambient_c - Ts) * exp(-t_latch / tau);
	const double T_end = Ts + (wp->ambient_c - Ts) * exp(-(t_latch + t_land) / tau);
	printf("%s at %.1f A in still air: latched at %.3f s, %.2f C (estimate %.2f C); after the "
	       "longest landing (%.3f s; horizon %.1f s) %.2f C, class %.0f C\n",
	       rig.coil[hot].name, I, t_latch, T_latch, te.temp_c[hot], t_land, h, T_end,
	       wp->insulation_max_c);
	CHECK(t_latch > 0.5 && t_latch < 600);
	CHECK_NEAR(te.temp_c[hot], T_latch, 1e-6 * T_latch);
	CHECK(T_end < wp->insulation_max_c);
	/* a horizon shorter than the landing: refused, naming both */
	cc.coil_temp_horizon_s = 0.5 * t_land;
	CHECK(ctl_init(&c, &cc, &rig, &lin, 1.0 / rate, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "controller/coil_temp_horizon_s") == err &&
	      strstr(err, "shorter than the longest landing"));
}

static const struct test_case cases[] = {
	{"a_held_current_heats_its_winding_as_the_heat_equation_says",
	 test_a_held_current_heats_its_winding_as_the_heat_equation_says},
	{"a_hot_coil_lands_the_bench_before_its_insulation_class",
	 test_a_hot_coil_lands_the_bench_before_its_insulation_class},
	{"the_horizon_covers_a_landing_at_the_current_limit",
	 test_the_horizon_covers_a_landing_at_the_current_limit},
};
TEST_MAIN(cases)
