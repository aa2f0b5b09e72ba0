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
	/* accepted (below the class), with a note: the bias settles above the landing
	 * threshold */
	CHECK(strstr(tb.note, "'s 1.000 A bias settles at 12") &&
	      strstr(tb.note, "above the landing threshold 120.0 C") &&
	      strstr(tb.note, "a long hold will land for over-temperature"));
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
	/* a margin that puts the lift-off threshold at or below the ambient: refused (the
	 * coils would never cool enough to lift off again) */
	struct ctl_config wide = cc;
	const double ambient_c = wp->ambient_c;
	wide.coil_temp_margin_k = 45.0; /* 130 - 90 = 40 C */
	rig.params.winding.ambient_c = 40.0;
	CHECK(ctl_init(&c, &wide, &rig, &lin, 1.0 / rate, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "controller/coil_temp_margin_k: 45 K puts the lift-off threshold") ==
		      err &&
	      strstr(err, "at 40.0 C, not above the ambient 40.0 C"));
	rig.params.winding.ambient_c = 39.9;
	CHECK(ctl_init(&c, &wide, &rig, &lin, 1.0 / rate, err, sizeof(err)) == 0);
	rig.params.winding.ambient_c = ambient_c;
	/* a horizon shorter than the landing: refused, naming both */
	cc.coil_temp_horizon_s = 0.5 * t_land;
	CHECK(ctl_init(&c, &cc, &rig, &lin, 1.0 / rate, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "controller/coil_temp_horizon_s") == err &&
	      strstr(err, "shorter than the longest landing"));
}

/* What the estimate takes from a backend that measured nonsense: a current that is NaN,
 * infinite or beyond its kind's limit heats the estimate exactly as the limit does (it errs
 * hot, never cold), on every coil alike; a NaN temperature (a corrupt state) makes the
 * prediction NaN, which the controller lands on. Against the limit's own step, and the
 * closed form for the limit held from ambient. */
TEST(a_nonsense_current_heats_the_estimate_as_the_limit_does)
{
	static struct rig rig;
	static struct thermal_est ref, bad;
	double lim[MAGLEV_MAX_COILS], cur[MAGLEV_MAX_COILS];
	const double nonsense[] = {NAN, -NAN, INFINITY, -INFINITY, 1e9, -3.0};

	test_load_rig(&rig);
	for (int j = 0; j < rig.n_coils; j++) {
		lim[j] = rig.params.kind[rig.coil[j].kind].current_limit_a;
		cur[j] = nonsense[j % 6] * (j % 6 == 5 ? lim[j] / 2.0 : 1.0);
	}
	thermal_init(&ref, &rig);
	thermal_init(&bad, &rig);
	for (int n = 0; n < 2000; n++) { /* 1 s at 2 kHz */
		thermal_step(&ref, lim, 5e-4);
		thermal_step(&bad, cur, 5e-4);
	}
	const struct winding_params *wp = &rig.params.winding;
	for (int j = 0; j < rig.n_coils; j++) {
		CHECK(bad.temp_c[j] == ref.temp_c[j]);
		CHECK(bad.rate_k_per_s[j] == ref.rate_k_per_s[j]);
		const struct winding *w = &rig.winding[rig.coil[j].kind];
		const double g = lim[j] * lim[j] * w->r20_ohm * w->r_th_k_per_w;
		const double k = 1.0 - WINDING_ALPHA_CU_PER_K * g;
		const double Ts = (wp->ambient_c + g * (1.0 - 20.0 * WINDING_ALPHA_CU_PER_K)) / k;
		const double tau = w->heat_capacity_j_per_k * w->r_th_k_per_w / k;
		CHECK_NEAR(bad.temp_c[j], Ts + (wp->start_c - Ts) * exp(-1.0 / tau), 1e-9);
	}
	int hot = -1;
	CHECK(isfinite(thermal_predicted_max_c(&bad, 3.0, &hot)) && hot >= 0);
	bad.temp_c[3] = NAN;
	CHECK(isnan(thermal_predicted_max_c(&bad, 3.0, &hot)) && isnan(thermal_max_c(&bad)));
}

/* Random sequences of goals and requests, values and timing, on hot paper benches: each
 * bench's centering bias settles at about 128 C (start-up accepts it) and its coils start
 * anywhere from 100 to 125 C, so some lift-offs are refused (above 110 C), some holds heat
 * into an over-temperature landing, and moves add their heat on top. Goals anywhere in the
 * workspace, at its corners, or hostile (NaN, twice the workspace: rejected); lift-off,
 * land, e-stop and reset requests; 0 to 200 ms apart, sometimes two in one cycle, sometimes
 * 1 to 3 s of quiet. (A ROS client cannot command coil currents: the fastest heating the
 * bench allows, the current limit, is the horizon test's above.)
 * Asserted every cycle on the simulated truth: no winding at or above its insulation
 * class, no setpoint beyond its limit, the estimate within 0.05 K of the truth, and every
 * touchdown (commanded or after a fault) slower than touchdown_speed_max_m_s. */
static uint64_t rng_state = 0x9e3779b97f4a7c15ull;
static double urand(void)
{
	rng_state ^= rng_state >> 12, rng_state ^= rng_state << 25, rng_state ^= rng_state >> 27;
	return (double)((rng_state * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}

TEST(random_goals_and_requests_never_heat_a_winding_to_its_class)
{
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;
	long overtemp = 0, refused = 0, touchdowns = 0, hostile = 0, rejected = 0;
	double truth_max = 0.0, est_err = 0.0, vz_worst = 0.0, cur_worst = 0.0;
	const int sequences = 8;

	for (int q = 0; q < sequences; q++) {
		const double start = 100.0 + 25.0 * urand();
		open_paper(285.0, start);
		struct maglev_loop *lp = tb.loop;
		const struct ctl_config *cc = &tb.cfg.ctl;
		const double rate = tb.cfg.loop.rate_hz;
		const double limit = tb.cfg.rig.params.winding.insulation_max_c;
		const double z_pads = model_landed_z_m(&tb.cfg.rig);
		CHECK(loop_snapshot(lp, &s));
		uint64_t refused0 = s.requests_refused, rejected0 = s.goals_rejected;
		bool latched = false;
		double z_prev = NAN, td = NAN;
		long next = 0;
		enum ctl_mode mode_prev = CTL_IDLE;
		for (long n = 0; n < lround(15.0 * rate); n++) {
			int goal_posted = 0; /* 1: a goal, 2: a hostile one, the last this cycle */
			while (n >= next) { /* an event; a gap of 0 puts two in one cycle */
				const double u = urand();
				if (u < 0.70) {
					double g[AX_COUNT] = {0};
					const bool all = urand() < 0.5, corner = urand() < 0.2;
					for (int a = 0; a < AX_COUNT; a++) {
						const double w = a < 3 ? cc->workspace_trans_m
								       : cc->workspace_rot_rad;
						if (all || urand() < 0.3)
							g[a] = corner ? (urand() < 0.5 ? -w : w)
								      : w * (2.0 * urand() - 1.0);
					}
					if (urand() < 0.1) { /* hostile: must be rejected */
						const int a = (int)(urand() * AX_COUNT);
						g[a] = urand() < 0.5 ? NAN : 2.0 * (a < 3 ? cc->workspace_trans_m
									     : cc->workspace_rot_rad);
						hostile++;
					}
					goal_posted = isfinite(g[0] + g[1] + g[2] + g[3] + g[4] + g[5]) &&
							      fabs(g[0]) <= cc->workspace_trans_m &&
							      fabs(g[1]) <= cc->workspace_trans_m &&
							      fabs(g[2]) <= cc->workspace_trans_m &&
							      fabs(g[3]) <= cc->workspace_rot_rad &&
							      fabs(g[4]) <= cc->workspace_rot_rad &&
							      fabs(g[5]) <= cc->workspace_rot_rad
						      ? 1
						      : 2;
					cmd.goal_seq++;
					memcpy(cmd.goal, g, sizeof(g));
				} else {
					const double r = (u - 0.70) / 0.30;
					cmd.request_seq++;
					cmd.request = r < 0.55 ? CTL_REQ_LEVITATE
						      : r < 0.75 ? CTL_REQ_LAND
						      : r < 0.80 ? CTL_REQ_ESTOP
								 : CTL_REQ_RESET;
				}
				loop_post(lp, &cmd);
				{
					const double v = urand();
					next = n + (v < 0.1    ? 0
						    : v < 0.95 ? 1 + (long)(urand() * 0.2 * rate)
							       : (long)((1.0 + 2.0 * urand()) * rate));
				}
			}
			const uint64_t rejected_before = s.goals_rejected;
			loop_cycle(lp);
			CHECK(loop_snapshot(lp, &s));
			if (goal_posted == 2) /* the cycle's goal was hostile: rejected, each one */
				CHECK(s.goals_rejected == rejected_before + 1);
			for (int j = 0; j < s.n_coils; j++) {
				truth_max = fmax(truth_max, s.coil_temp_truth_c[j]);
				est_err = fmax(est_err, fabs(s.coil_temp_c[j] - s.coil_temp_truth_c[j]));
				const double r = fabs(s.current_a[j]) / tb.model.lin.limit_a[j];
				cur_worst = fmax(cur_worst, r);
				if (!(s.coil_temp_truth_c[j] < limit) || !(r <= 1.0 + 1e-12)) {
					fprintf(stderr, "sequence %d, t %.4f s: %s at %.3f C, %.4f A\n", q,
						n / rate, tb.cfg.rig.coil[j].name, s.coil_temp_truth_c[j],
						s.current_a[j]);
					CHECK(false);
				}
			}
			if (!latched && (s.faults & CTL_FAULT_OVERTEMP))
				overtemp++;
			latched = s.faults & CTL_FAULT_OVERTEMP;
			/* a touchdown: the true height's rate where it first reaches the pads, on
			 * the way down from a lift-off, a hold or a landing */
			const double z = s.truth_pose[AX_Z];
			if (isfinite(z_prev) && z <= z_pads + 1e-6 && z_prev > z_pads + 1e-6) {
				td = (z_prev - z) * rate;
				touchdowns++;
				vz_worst = fmax(vz_worst, td);
				if (!(td <= cc->touchdown_speed_max_m_s)) {
					fprintf(stderr, "sequence %d, t %.4f s: touchdown at %.2f mm/s "
							"(mode %s, was %s, faults 0x%x)\n",
						q, n / rate, 1e3 * td, ctl_mode_name(s.mode),
						ctl_mode_name(mode_prev), s.faults);
					CHECK(false);
				}
			}
			z_prev = z;
			mode_prev = s.mode;
		}
		refused += (long)(s.requests_refused - refused0);
		rejected += (long)(s.goals_rejected - rejected0);
		bench_close(&tb);
	}
	printf("%d sequences: %ld over-temperature landings, %ld touchdowns (fastest %.2f mm/s), "
	       "%ld requests refused, %ld goals rejected (%ld hostile sent); hottest truth %.2f C, "
	       "estimate within %.3g K, largest setpoint %.4f of its limit\n",
	       sequences, overtemp, touchdowns, 1e3 * vz_worst, refused, rejected, hostile,
	       truth_max, est_err, cur_worst);
	/* the campaign reached what it is for: hot lift-offs refused, over-temperature
	 * landings (each hostile goal is checked where it is taken) */
	CHECK(overtemp >= 3 && refused >= 3 && touchdowns >= 10);
	CHECK(est_err < 0.05);
}

static const struct test_case cases[] = {
	{"a_held_current_heats_its_winding_as_the_heat_equation_says",
	 test_a_held_current_heats_its_winding_as_the_heat_equation_says},
	{"a_hot_coil_lands_the_bench_before_its_insulation_class",
	 test_a_hot_coil_lands_the_bench_before_its_insulation_class},
	{"the_horizon_covers_a_landing_at_the_current_limit",
	 test_the_horizon_covers_a_landing_at_the_current_limit},
	{"a_nonsense_current_heats_the_estimate_as_the_limit_does",
	 test_a_nonsense_current_heats_the_estimate_as_the_limit_does},
	{"random_goals_and_requests_never_heat_a_winding_to_its_class",
	 test_random_goals_and_requests_never_heat_a_winding_to_its_class},
};
TEST_MAIN(cases)
