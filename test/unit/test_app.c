/* test_app.c - the application layer without ROS: the bench's assembly (bench.h) and the
 * health the diagnostics publish (health.h), on snapshots written by hand so that each
 * level and reason follows from the thresholds stated in health.c's contract (the loop's
 * rate within 10 % / 1 %, overruns above 1 % / 10 % of the period's cycles, currents above
 * 90 % of a limit, ...), not from the code's own output. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "maglev/app/bench.h"
#include "maglev/app/command.h"
#include "maglev/app/heat_memory.h"
#include "maglev/app/health.h"
#include "maglev/app/move.h"
#include "maglev/app/node_params.h"
#include "maglev/app/request.h"
#include "maglev/app/tuning.h"
#include "maglev/app/view.h"
#include "maglev/linalg.h"
#include "testlib.h"

static struct bench tb;
#define RIG (&tb.cfg.rig) /* its coils' names, for the requests' messages */
static struct health_status h;

/* The package's bench on the paper plant, not stepped: names, limits, configuration. */
static void open_bench(void)
{
	char err[256];

	CHECK(test_paper_bench(&tb, 0.0, 1.0, NULL, -1, err, sizeof(err)) == 0);
}

/* A snapshot of a healthy hold at the configured rate after `cycles` cycles. */
static struct maglev_snapshot holding(uint64_t cycles)
{
	struct maglev_snapshot s;

	memset(&s, 0, sizeof(s));
	s.cycle = cycles;
	s.mode = CTL_HOLD;
	s.n_coils = tb.cfg.rig.n_coils;
	s.n_sensors = tb.cfg.rig.n_sensors;
	s.est_valid = 1;
	s.rt_sched = 1;
	s.mlocked = 1;
	s.loop_rate_hz = tb.cfg.loop.rate_hz;
	s.gap_valid_mask = s.est_used_mask = (1u << s.n_sensors) - 1u;
	s.coil_temp_land_c = 120.0; /* the package's: class B less the 10 K margin */
	s.coil_temp_liftoff_c = 110.0;
	for (int j = 0; j < s.n_coils; j++) {
		s.coil_temp_c[j] = 25.0;
		s.coil_temp_truth_c[j] = NAN;
	}
	s.coil_temp_pred_max_c = 25.0;
	for (int k = 0; k < s.n_sensors; k++)
		s.gap_m[k] = 1.5e-3;
	for (int j = 0; j < s.n_coils; j++)
		s.current_a[j] = s.current_meas_a[j] = 0.5 * tb.model.lin.limit_a[j];
	s.current_max_abs_a = 0.5;
	return s;
}

static const char *value_of(const struct health_status *st, const char *key)
{
	for (int k = 0; k < st->n; k++)
		if (strcmp(st->values[k].key, key) == 0)
			return st->values[k].value;
	return NULL;
}

static struct health_input input(const struct maglev_snapshot *s,
				 const struct maglev_snapshot *prev)
{
	struct health_input in = {.bench = &tb, .s = s, .prev = prev};
	return in;
}

TEST(loop_levels_follow_the_rate_and_the_periods_overruns)
{
	open_bench();
	const double want = tb.cfg.loop.rate_hz;
	struct maglev_snapshot p = holding(10000), s = holding(12000);
	struct health_input in = input(&s, &p);

	health_loop(&in, &h);
	CHECK(h.level == HEALTH_OK);
	CHECK(strcmp(value_of(&h, "configured rate (Hz)"), "2000") == 0 && want == 2000.0);
	/* 10 % below the rate: ERROR; 1.25 % below: WARN; 0.5 %: OK */
	s.loop_rate_hz = 0.89 * want;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_ERROR && strcmp(h.message, "loop at 1780 Hz, configured 2000 Hz") == 0);
	s.loop_rate_hz = 0.9875 * want;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_WARN && strstr(h.message, "loop at 1975.0 Hz") != NULL);
	s.loop_rate_hz = 0.995 * want;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_OK);
	/* overruns of the period's 2000 cycles: 20 (1 %) is still OK, 24 WARN; 200 (10 %)
	 * WARN, 210 ERROR */
	s.loop_rate_hz = want;
	p.overruns = 500;
	s.overruns = 520;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_OK);
	CHECK(strcmp(value_of(&h, "overruns in the last period"), "20") == 0);
	s.overruns = 524;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_WARN && strstr(h.message, "1.2 % of the cycles overran") != NULL);
	s.overruns = 700;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_WARN);
	s.overruns = 710;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_ERROR && strstr(h.message, "10.5 % of the cycles overran") != NULL);
	/* without a period before, the counts since start are the period's */
	in.prev = NULL;
	s.overruns = 1;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_OK && strcmp(value_of(&h, "overruns in the last period"), "1") == 0);
	/* no SCHED_FIFO: WARN when a priority is configured, not when none is */
	s.rt_sched = 0;
	tb.cfg.loop.rt_priority = 0;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_OK);
	tb.cfg.loop.rt_priority = 80;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_WARN && strstr(h.message, "no real-time scheduling") != NULL);
	bench_close(&tb);
}

TEST(loop_reports_the_recorders_losses_unless_worse_is_wrong)
{
	open_bench();
	struct maglev_snapshot s = holding(1000);
	struct recorder_stats rs = {.active = 1, .written = 900, .write_errors = 7};
	snprintf(rs.path, sizeof(rs.path), "/tmp/r.mlrec");
	struct health_input in = input(&s, NULL);
	in.rec = &rs;

	health_loop(&in, &h);
	CHECK(h.level == HEALTH_WARN && strstr(h.message, "cannot write") && strstr(h.message, "7 samples"));
	CHECK(strcmp(value_of(&h, "recording"), "/tmp/r.mlrec") == 0);
	rs.write_errors = 0;
	rs.over_limit = 3;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_WARN && strstr(h.message, "record_max_mb"));
	rs.over_limit = 0;
	rs.dropped = 2;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_WARN && strcmp(h.message, "the recorder dropped 2 samples") == 0);
	s.loop_rate_hz = 100; /* the loop's own ERROR stays the summary */
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_ERROR && strstr(h.message, "loop at 100 Hz"));
	rs.active = 0;
	s.loop_rate_hz = tb.cfg.loop.rate_hz;
	health_loop(&in, &h);
	CHECK(h.level == HEALTH_OK && strcmp(value_of(&h, "recording"), "no") == 0);
	bench_close(&tb);
}

TEST(coils_warn_near_the_limit_and_on_saturation)
{
	open_bench();
	struct maglev_snapshot s = holding(1000);
	struct health_input in = input(&s, NULL);
	int n_setpoints = 0;

	health_coils(&in, &h);
	CHECK(h.level == HEALTH_OK && strcmp(h.message, "currents within limits") == 0);
	for (int k = 0; k < h.n; k++)
		n_setpoints += strstr(h.values[k].key, " setpoint (A)") != NULL;
	CHECK(n_setpoints == tb.cfg.rig.n_coils && tb.cfg.rig.n_coils == 14);
	/* coil 3 at 91 % of its limit: WARN naming it; exactly 90 %: not */
	const double lim = tb.model.lin.limit_a[3];
	s.current_a[3] = 0.9 * lim;
	health_coils(&in, &h);
	CHECK(h.level == HEALTH_OK);
	s.current_a[3] = -0.91 * lim;
	health_coils(&in, &h);
	CHECK(h.level == HEALTH_WARN && strstr(h.message, tb.cfg.rig.coil[3].name) &&
	      strstr(h.message, "above 90 % of the limit"));
	s.saturated = 1;
	health_coils(&in, &h);
	CHECK(h.level == HEALTH_WARN && strstr(h.message, "allocation saturated"));
	memset(s.current_a, 0, sizeof(s.current_a));
	s.current_max_abs_a = 0;
	s.saturated = 0;
	health_coils(&in, &h);
	CHECK(h.level == HEALTH_OK && strcmp(h.message, "coils off") == 0);
	/* the windings' heat: each coil's estimate among the values; a winding at the
	 * lift-off threshold (110 C) is a WARN naming it, an over-temperature fault an ERROR
	 * naming the coil that latched it */
	int n_temps = 0;
	for (int k = 0; k < h.n; k++)
		n_temps += strstr(h.values[k].key, " winding temperature (C, estimated)") != NULL;
	CHECK(n_temps == 14);
	s.coil_temp_c[5] = 109.9;
	health_coils(&in, &h);
	CHECK(h.level == HEALTH_OK);
	s.coil_temp_c[5] = 110.0;
	health_coils(&in, &h);
	char want[200];
	snprintf(want, sizeof(want), "%s is hot: 110.0 C (the bench lands above 120 C)",
		 tb.cfg.rig.coil[5].name);
	CHECK(h.level == HEALTH_WARN && strcmp(h.message, want) == 0);
	s.faults = CTL_FAULT_OVERTEMP;
	s.overtemp_coil = 5;
	health_coils(&in, &h);
	snprintf(want, sizeof(want),
		 "coil over-temperature: %s was predicted above 120 C, the bench landed (a "
		 "lift-off waits until every coil is below 110 C)",
		 tb.cfg.rig.coil[5].name);
	CHECK(h.level == HEALTH_ERROR && strcmp(h.message, want) == 0);
	bench_close(&tb);
}

TEST(sensors_and_controller_say_what_is_missing_and_what_latched)
{
	open_bench();
	struct maglev_snapshot s = holding(1000);
	struct health_input in = input(&s, NULL);
	char want[160];

	health_sensors(&in, &h);
	CHECK(h.level == HEALTH_OK && strcmp(h.message, "all 8 sensors used") == 0);
	s.est_used_mask &= ~0x1u;
	s.gap_valid_mask &= ~0x1u;
	health_sensors(&in, &h);
	snprintf(want, sizeof(want), "left out: %s (7 of 8 used)", tb.cfg.rig.sensor[0].name);
	CHECK(h.level == HEALTH_WARN && strcmp(h.message, want) == 0);
	snprintf(want, sizeof(want), "%s state", tb.cfg.rig.sensor[0].name);
	CHECK(strcmp(value_of(&h, want), "no reading") == 0);
	s.est_excluded_mask = 0x2u;
	s.est_used_mask &= ~0x2u;
	health_sensors(&in, &h);
	snprintf(want, sizeof(want), "%s state", tb.cfg.rig.sensor[1].name);
	CHECK(strstr(value_of(&h, want), "excluded") != NULL);
	s.faults = CTL_FAULT_SENSOR;
	health_sensors(&in, &h);
	CHECK(h.level == HEALTH_ERROR && strstr(h.message, "sensor fault latched"));

	health_controller(&in, &h);
	CHECK(h.level == HEALTH_ERROR &&
	      strcmp(h.message, "latched fault: sensor; call /maglev/reset") == 0);
	s.faults = CTL_FAULT_BACKEND | CTL_FAULT_ESTOP;
	s.hw_faults = HW_FAULT_SENSOR_TIMEOUT | HW_FAULT_BUS;
	health_controller(&in, &h);
	CHECK(strcmp(h.message, "latched fault: backend estop (backend: sensor timeout, bus "
				"fault); call /maglev/reset") == 0);
	s.faults = 0;
	s.hw_faults = 0;
	s.est_degraded = 1;
	health_controller(&in, &h);
	CHECK(h.level == HEALTH_WARN && strstr(h.message, "degraded"));
	s.est_degraded = 0;
	s.mode = CTL_IDLE;
	in.node_goals_rejected = 4;
	s.goals_rejected = 3;
	health_controller(&in, &h);
	CHECK(h.level == HEALTH_OK && strcmp(h.message, "landed, coils off") == 0);
	CHECK(strcmp(value_of(&h, "goals rejected"), "7") == 0);
	CHECK(value_of(&h, "controller plug-in") == NULL); /* none: not mentioned */
	/* a plug-in: named with its counters; WARN once the bench took over from it */
	s.mode = CTL_HOLD;
	snprintf(s.plugin_name, sizeof(s.plugin_name), "example_pid");
	s.plugin_running = 1;
	s.plugin_cycles = 1234;
	s.plugin_limited = 5;
	health_controller(&in, &h);
	CHECK(h.level == HEALTH_OK && strcmp(value_of(&h, "controller plug-in"), "example_pid") == 0);
	CHECK(strcmp(value_of(&h, "plug-in state"), "holding") == 0);
	CHECK(strcmp(value_of(&h, "plug-in cycles"), "1234") == 0);
	CHECK(strcmp(value_of(&h, "plug-in cycles held to its authority"), "5") == 0);
	CHECK(value_of(&h, "plug-in call time worst (us)") && !value_of(&h, "plug-in call time"));
	s.plugin_in_cycle = 1; /* (the external controller's): its calls are not timed */
	health_controller(&in, &h);
	CHECK(strcmp(value_of(&h, "plug-in call time"), "not timed: called in the loop's cycle") == 0);
	CHECK(value_of(&h, "plug-in call time worst (us)") == NULL);
	s.plugin_in_cycle = 0;
	s.plugin_running = 0;
	s.plugin_stopped = CTL_PLUGIN_NONFINITE;
	s.plugin_takeovers = 1;
	health_controller(&in, &h);
	CHECK(h.level == HEALTH_WARN &&
	      strcmp(h.message, "the bench took over from the plug-in example_pid (non-finite "
				"output) and holds") == 0);
	CHECK(strcmp(value_of(&h, "plug-in state"), "non-finite output") == 0);
	s.faults = CTL_FAULT_TRACKING; /* a fault still says the fault */
	health_controller(&in, &h);
	CHECK(h.level == HEALTH_ERROR && strstr(h.message, "latched fault: tracking"));
	bench_close(&tb);
}

TEST(backend_levels_on_the_simulated_rig_and_on_can)
{
	open_bench();
	struct maglev_snapshot p = holding(1000), s = holding(3000);
	struct health_input in = input(&s, &p);
	struct sim_faults f = {.silent_mask = 0x5};

	in.injected = &f;
	health_backend(&in, &h);
	CHECK(h.level == HEALTH_OK && strcmp(h.message, "simulated rig (paper plant)") == 0);
	CHECK(strcmp(value_of(&h, "silent sensors (injected)"), "5") == 0);
	p.clamped = s.clamped = 9; /* clamped before, not in this period */
	health_backend(&in, &h);
	CHECK(h.level == HEALTH_OK);
	s.clamped = 10;
	health_backend(&in, &h);
	CHECK(h.level == HEALTH_WARN && strstr(h.message, "clamped"));

	/* the CAN link: 1000 exchanges in the period, 10 without gaps is 1 %: OK, 11 WARN */
	struct hw_socketcan_stats c0 = {.exchanges = 5000, .gap_missed = 40};
	struct hw_socketcan_stats c1 = {.exchanges = 6000, .gap_missed = 50};
	in.can = &c1;
	in.can_prev = &c0;
	s.clamped = 9;
	health_backend(&in, &h);
	CHECK(h.level == HEALTH_OK && strcmp(h.message, "CAN link up") == 0);
	c1.gap_missed = 51;
	health_backend(&in, &h);
	CHECK(h.level == HEALTH_WARN &&
	      strcmp(h.message, "11 of 1000 exchanges without gap readings in the last period") == 0);
	c1.gap_missed = 50;
	c1.rejected[1] = 2;
	health_backend(&in, &h);
	CHECK(h.level == HEALTH_WARN && strstr(h.message, "2 frames refused and 0 error frames"));
	c1.faults = HW_FAULT_AMP_TIMEOUT;
	health_backend(&in, &h);
	CHECK(h.level == HEALTH_ERROR &&
	      strcmp(h.message, "latched (backend: amplifier heartbeat timeout): call /maglev/reset") ==
		      0);
	/* an amplifier's fault flags make the coils ERROR */
	c1.amp_faults[2] = 0x4;
	health_coils(&in, &h);
	CHECK(h.level == HEALTH_ERROR && strstr(h.message, tb.cfg.rig.coil[2].name));
	bench_close(&tb);
}

TEST(fault_names_list_every_bit)
{
	char buf[240];

	health_fault_names(0, buf, sizeof(buf));
	CHECK(strcmp(buf, "none") == 0);
	health_fault_names(CTL_FAULT_SENSOR | CTL_FAULT_TRACKING | CTL_FAULT_ENVELOPE, buf,
			   sizeof(buf));
	CHECK(strcmp(buf, "sensor tracking envelope") == 0);
	health_backend_fault_names(0, buf, sizeof(buf));
	CHECK(buf[0] == '\0');
	health_backend_fault_names((1u << HW_FAULT_BITS) - 1u, buf, sizeof(buf));
	CHECK(strcmp(buf, " (backend: sensor timeout, amplifier heartbeat timeout, amplifier "
			  "fault, bus fault, link down)") == 0);
}

/* bench_open refuses what it cannot build, and leaves nothing open. */
TEST(bench_open_refuses_an_unknown_backend_and_a_bad_rate)
{
	static struct bench_config cfg;
	char err[256];

	test_bench_config(&cfg, "paper");
	snprintf(cfg.backend, sizeof(cfg.backend), "ethercat");
	CHECK(bench_open(&tb, &cfg, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "'ethercat' is not a backend (sim, socketcan)") != NULL);
	CHECK(tb.loop == NULL && !tb.sim_open);
	test_bench_config(&cfg, "paper");
	cfg.loop.rate_hz = 100.0; /* below 20 x the bandwidth */
	CHECK(bench_open(&tb, &cfg, err, sizeof(err)) != 0);
	CHECK(tb.loop == NULL && !tb.sim_open);
	bench_close(&tb); /* harmless on a bench that did not open */
}


/* The paper's model runs at the paper's 1 A centering bias, which a winding that fits
 * cannot carry for good in still air (a thermal runaway, docs/physics.md): with the forced
 * cooling of config/paper_cooling.yaml (which the tests' and tools' paper bench loads,
 * bench_store_plant()) it opens; in still air it is refused with the coil named and the
 * file that would do, on the simulated rig and before a real one's backend is opened; the
 * field model at the paper's operating point is refused with the operating point that
 * would do. */
TEST(the_papers_biases_need_the_cooling_they_are_given)
{
	static struct bench_config cfg;
	char err[512];

	test_bench_config(&cfg, "paper");
	CHECK_NEAR(cfg.rig.params.winding.heat_transfer_w_per_m2_k, 1000.0, 0.0);
	CHECK(bench_open(&tb, &cfg, err, sizeof(err)) == 0);
	bench_close(&tb);
	test_bench_config(&cfg, "field"); /* still air: rig.yaml's 12 W/m^2/K */
	cfg.model.kind = CTL_MODEL_PAPER;
	cfg.plant.kind = PLANT_PAPER;
	const char *want = "model: coil_centering_A: its 1.000 A bias has no steady state (a "
			   "thermal runaway), above the insulation's 130 C: its winding (20.07 ohm, "
			   "85.6 K/W to 25 C) carries 0.207 A for good (the paper's model runs at the "
			   "paper's biases: they need forced cooling, which config/paper_cooling.yaml "
			   "gives the simulated rig; a real one only if it has it)";
	CHECK(bench_open(&tb, &cfg, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strcmp(err, want) == 0);
	CHECK(tb.loop == NULL && !tb.sim_open);
	snprintf(cfg.backend, sizeof(cfg.backend), "socketcan");
	CHECK(bench_open(&tb, &cfg, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strcmp(err, want) == 0);
	CHECK(tb.loop == NULL && !tb.can);
	test_bench_config(&cfg, "field");
	cfg.rig.params.operating_point = RIG_OP_CONFIGURED;
	CHECK(bench_open(&tb, &cfg, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "model: coil_centering_A: its 1.000 A bias") == err);
	CHECK(strstr(err, "(rig/operating_point: least_dissipation carries the weight with the "
			  "least heat)") != NULL);
	CHECK(tb.loop == NULL);
}

/* A lift-off asked for while a coil is at or above the lift-off threshold is refused at
 * once with the coil and the temperatures; just below, it is posted. */
TEST(a_lift_off_waits_for_hot_coils_to_cool)
{
	open_bench();
	struct maglev_snapshot s = holding(1000);
	struct req_wait w;
	bool ok = true;
	char msg[REQ_MESSAGE_MAX];

	s.mode = CTL_IDLE;
	s.coil_temp_c[3] = 110.0;
	s.coil_temp_c[7] = 112.5; /* the hottest is named, whichever comes first */
	CHECK(req_begin(&w, REQ_LEVITATE, &s, RIG, false, 1.0, &ok, msg, sizeof(msg)) ==
	      REQ_DONE);
	char want[REQ_MESSAGE_MAX];
	snprintf(want, sizeof(want),
		 "not lifting off: %s is at 112.5 C (estimated, the hottest); a lift-off waits "
		 "until every coil is below 110 C",
		 tb.cfg.rig.coil[7].name);
	CHECK(!ok && strcmp(msg, want) == 0);
	/* a coil whose estimate is not a number is never taken for cool */
	s.coil_temp_c[9] = NAN;
	CHECK(req_begin(&w, REQ_LEVITATE, &s, RIG, false, 1.0, &ok, msg, sizeof(msg)) ==
	      REQ_DONE);
	CHECK(!ok && strstr(msg, tb.cfg.rig.coil[9].name) && strstr(msg, "is at nan C"));
	s.coil_temp_c[9] = 25.0;
	s.coil_temp_c[3] = 109.9;
	s.coil_temp_c[7] = 109.9;
	CHECK(req_begin(&w, REQ_LEVITATE, &s, RIG, false, 1.0, &ok, msg, sizeof(msg)) == REQ_POST);
	bench_close(&tb);
}

/* ---- MoveTo's supervision ---- */

static const struct move_defaults defaults = {2e-6, 2e-5, 5.0, 0.05};

/* The loop's state while it moves to goal: the estimate err away from it on x. */
static struct maglev_snapshot moving(const double goal[AX_COUNT], double err_x)
{
	struct maglev_snapshot s = holding(1000);
	memcpy(s.goal, goal, sizeof(s.goal));
	memcpy(s.ref, goal, sizeof(s.ref));
	memcpy(s.pose, goal, sizeof(s.pose));
	s.pose[AX_X] += err_x;
	return s;
}

TEST(move_begin_checks_the_request_and_the_benchs_state)
{
	open_bench();
	struct move_watch w;
	struct move_request r = {.goal = {1e-4}};
	struct maglev_snapshot s = holding(1000);
	char msg[MOVE_MESSAGE_MAX];

	CHECK(move_begin(&w, &r, "", &defaults, &s, 10.0, msg, sizeof(msg)) == MOVE_GOING);
	CHECK(w.active && w.tol[AX_X] == 2e-6 && w.tol[AX_THETA] == 2e-5);
	CHECK(w.time_limit_s == 5.0 && w.settle_s == 0.05 && w.start_s == 10.0);
	r.tolerance[AX_PSI] = NAN; /* psi is ROS's roll */
	CHECK(move_begin(&w, &r, "", &defaults, &s, 10.0, msg, sizeof(msg)) == MOVE_INVALID_GOAL);
	CHECK(!w.active && strcmp(msg, "invalid goal, the platform does not go there: tolerance "
				       "of roll must be >= 0 (0: the default)") == 0);
	r.tolerance[AX_PSI] = 0;
	r.settle_s = 6.0; /* not shorter than the default limit */
	CHECK(move_begin(&w, &r, "", &defaults, &s, 10.0, msg, sizeof(msg)) == MOVE_INVALID_GOAL);
	CHECK(strstr(msg, "settle_s must be shorter than the time limit: 6 s against 5 s (the "
			  "default)"));
	r.settle_s = 0;
	r.time_limit_s = 0.01; /* the default settling time is not shorter */
	CHECK(move_begin(&w, &r, "", &defaults, &s, 10.0, msg, sizeof(msg)) == MOVE_INVALID_GOAL);
	CHECK(strstr(msg, "0.05 s (the default) against 0.01 s"));
	r.time_limit_s = 0;
	CHECK(move_begin(&w, &r, "outside the workspace", &defaults, &s, 10.0, msg, sizeof(msg)) ==
	      MOVE_INVALID_GOAL);
	CHECK(strstr(msg, ": outside the workspace"));
	s.faults = CTL_FAULT_TRACKING;
	CHECK(move_begin(&w, &r, "", &defaults, &s, 10.0, msg, sizeof(msg)) == MOVE_FAULT);
	CHECK(strcmp(msg, "latched fault (tracking): call /maglev/reset first") == 0);
	s.faults = 0;
	s.released_mask = 1u << AX_Z;
	CHECK(move_begin(&w, &r, "", &defaults, &s, 10.0, msg, sizeof(msg)) == MOVE_AXES_RELEASED);
	s.released_mask = 0;
	s.mode = CTL_IDLE;
	CHECK(move_begin(&w, &r, "", &defaults, &s, 10.0, msg, sizeof(msg)) == MOVE_NOT_LEVITATING);
	CHECK(strstr(msg, "the platform is landed"));
	s.mode = CTL_LANDING;
	CHECK(move_begin(&w, &r, "", &defaults, &s, 10.0, msg, sizeof(msg)) == MOVE_NOT_LEVITATING);
	CHECK(strstr(msg, "the platform is landing"));
	s.mode = CTL_LIFTOFF; /* a goal during the lift-off is taken: the platform rises to it */
	CHECK(move_begin(&w, &r, "", &defaults, &s, 10.0, msg, sizeof(msg)) == MOVE_GOING);
	bench_close(&tb);
}

TEST(move_step_succeeds_after_settling_and_times_out_naming_the_worst_axis)
{
	open_bench();
	struct move_watch w;
	struct move_request r = {.goal = {5e-4, 0, 1e-4}};
	struct maglev_snapshot s = holding(1000);
	char msg[MOVE_MESSAGE_MAX];
	bool fb;
	int n_fb = 0, st = MOVE_GOING;

	/* steps of 1/64 s (exact in binary): 3 um off until step 7 (0.109 s), then within 1 um;
	 * with a settling time of 1/16 s it succeeds 4 steps later, at 11/64 s */
	struct move_defaults d = defaults;
	d.settle_s = 0.0625;
	CHECK(move_begin(&w, &r, "", &d, &s, 0.0, msg, sizeof(msg)) == MOVE_GOING);
	double t = 0.0;
	for (int k = 1; k <= 40 && st == MOVE_GOING; k++) {
		t = k / 64.0;
		s = moving(r.goal, k < 7 ? 3e-6 : 1e-6);
		st = move_step(&w, &s, t, &fb, msg, sizeof(msg));
		n_fb += fb;
	}
	CHECK(st == MOVE_SUCCEEDED && t == 11 / 64.0 && !w.active);
	CHECK(strcmp(msg, "within the tolerance after 0.172 s") == 0);
	CHECK(n_fb == 2); /* steps 1 and 6 of the 10 that went on */

	/* 4 tolerances off in y at the time limit (5 s, the default) */
	CHECK(move_begin(&w, &r, "", &defaults, &s, 0.0, msg, sizeof(msg)) == MOVE_GOING);
	s = moving(r.goal, 0.0);
	s.pose[AX_Y] += 8e-6;
	CHECK(move_step(&w, &s, 4.99, &fb, msg, sizeof(msg)) == MOVE_GOING);
	CHECK(move_step(&w, &s, 5.01, &fb, msg, sizeof(msg)) == MOVE_TIMED_OUT);
	CHECK(strcmp(msg, "not within the tolerance after 5.01 s (y off by 8 um, 4 times its "
			  "tolerance of 2 um); the goal stays set") == 0);
	/* a rotation, in urad */
	CHECK(move_begin(&w, &r, "", &defaults, &s, 0.0, msg, sizeof(msg)) == MOVE_GOING);
	s = moving(r.goal, 0.0);
	s.pose[AX_PSI] += 3.0 * defaults.tolerance_rot_rad;
	CHECK(move_step(&w, &s, 5.01, &fb, msg, sizeof(msg)) == MOVE_TIMED_OUT);
	if (!strstr(msg, "(roll off by ") || !strstr(msg, " urad, 3 times its tolerance of "))
		printf("%s\n", msg);
	CHECK(strstr(msg, "(roll off by ") && strstr(msg, " urad, 3 times its tolerance of "));
	bench_close(&tb);
}

TEST(move_step_ends_on_what_else_happens_to_the_bench)
{
	open_bench();
	struct move_watch w;
	struct move_request r = {.goal = {5e-4}};
	const struct maglev_snapshot s0 = holding(1000);
	struct maglev_snapshot s = s0;
	char msg[MOVE_MESSAGE_MAX];
	bool fb;

	/* the loop never shows the goal: a fault after 0.5 s, not before */
	CHECK(move_begin(&w, &r, "", &defaults, &s, 0.0, msg, sizeof(msg)) == MOVE_GOING);
	CHECK(move_step(&w, &s, 0.5, &fb, msg, sizeof(msg)) == MOVE_GOING);
	CHECK(move_step(&w, &s, 0.51, &fb, msg, sizeof(msg)) == MOVE_FAULT);
	CHECK(strcmp(msg, "the loop did not take the goal (mode hold)") == 0);
	/* taken, then another goal replaces it */
	CHECK(move_begin(&w, &r, "", &defaults, &s0, 0.0, msg, sizeof(msg)) == MOVE_GOING);
	s = moving(r.goal, 1e-4);
	CHECK(move_step(&w, &s, 0.01, &fb, msg, sizeof(msg)) == MOVE_GOING && w.taken);
	s.goal[AX_X] = 0;
	CHECK(move_step(&w, &s, 0.02, &fb, msg, sizeof(msg)) == MOVE_SUPERSEDED);
	/* a fault latched during the move names it and the backend's */
	CHECK(move_begin(&w, &r, "", &defaults, &s0, 0.0, msg, sizeof(msg)) == MOVE_GOING);
	s = moving(r.goal, 1e-4);
	CHECK(move_step(&w, &s, 0.01, &fb, msg, sizeof(msg)) == MOVE_GOING);
	s.faults = CTL_FAULT_BACKEND;
	s.hw_faults = HW_FAULT_LINK;
	CHECK(move_step(&w, &s, 0.02, &fb, msg, sizeof(msg)) == MOVE_FAULT);
	CHECK(strcmp(msg, "fault latched during the move (backend (backend: link down)); the "
			  "bench lands") == 0);
	/* a land request */
	CHECK(move_begin(&w, &r, "", &defaults, &s0, 0.0, msg, sizeof(msg)) == MOVE_GOING);
	s = moving(r.goal, 1e-4);
	CHECK(move_step(&w, &s, 0.01, &fb, msg, sizeof(msg)) == MOVE_GOING);
	s.mode = CTL_LANDING;
	CHECK(move_step(&w, &s, 0.02, &fb, msg, sizeof(msg)) == MOVE_LANDED);
	/* an axis released while it moves */
	CHECK(move_begin(&w, &r, "", &defaults, &s0, 0.0, msg, sizeof(msg)) == MOVE_GOING);
	s = moving(r.goal, 1e-4);
	CHECK(move_step(&w, &s, 0.01, &fb, msg, sizeof(msg)) == MOVE_GOING);
	s.released_mask = 1u << AX_Z;
	CHECK(move_step(&w, &s, 0.02, &fb, msg, sizeof(msg)) == MOVE_AXES_RELEASED);
	CHECK(strstr(msg, "axes were released during the move") != NULL);
	/* a step on an ended watch changes nothing */
	CHECK(move_step(&w, &s, 0.03, &fb, msg, sizeof(msg)) == MOVE_GOING && !w.active);
	bench_close(&tb);
}

TEST(move_cancel_stops_at_the_reference_unless_it_is_below_the_workspace)
{
	open_bench();
	struct move_watch w;
	struct move_request r = {.goal = {5e-4}};
	struct maglev_snapshot s = holding(1000);
	char msg[MOVE_MESSAGE_MAX];
	bool stop;

	CHECK(move_begin(&w, &r, "", &defaults, &s, 0.0, msg, sizeof(msg)) == MOVE_GOING);
	s.ref[AX_X] = 2e-4;
	CHECK(move_cancel(&w, &s, &tb.cfg.ctl, true, &stop, msg, sizeof(msg)) == MOVE_PREEMPTED);
	CHECK(!stop && strcmp(msg, "preempted by a new goal") == 0 && !w.active);
	CHECK(move_cancel(&w, &s, &tb.cfg.ctl, false, &stop, msg, sizeof(msg)) == MOVE_PREEMPTED);
	CHECK(stop && strstr(msg, "stopping where the reference was"));
	/* rising from the pads: the reference is 1.5 mm below the nominal height, outside the
	 * +-1 mm workspace, and cannot be a goal */
	s.ref[AX_Z] = -1.5e-3;
	CHECK(move_cancel(&w, &s, &tb.cfg.ctl, false, &stop, msg, sizeof(msg)) == MOVE_PREEMPTED);
	CHECK(!stop && strstr(msg, "cannot stop half-way"));
	bench_close(&tb);
}

/* The end a client is told: the error against the goal (NaN when the goal was invalid:
 * there was no target), the elapsed time from the start, and the tf note only where the
 * goal was transformed. */
TEST(move_end_says_what_the_client_is_told)
{
	struct move_watch w;
	struct move_request r = {.goal = {1e-4, 0, 2e-4}};
	struct maglev_snapshot s = holding(1000);
	struct move_outcome o;
	char msg[MOVE_MESSAGE_MAX];

	s.pose[AX_X] = 1.5e-4;
	s.pose[AX_THETA] = 1e-5;
	CHECK(move_begin(&w, &r, "", &defaults, &s, 10.0, msg, sizeof(msg)) == MOVE_GOING);
	move_end(&w, MOVE_SUCCEEDED, "within", "latest transform of 'world'", &s, 12.25, &o);
	CHECK(!w.active && o.status == MOVE_SUCCEEDED);
	CHECK(strcmp(o.message, "within (latest transform of 'world')") == 0);
	CHECK(fabs(o.final_error[AX_X] - 0.5e-4) < 1e-18 && o.final_error[AX_Z] == -2e-4 &&
	      o.final_error[AX_THETA] == 1e-5 && o.final_pose[AX_X] == 1.5e-4);
	CHECK(o.elapsed_s == 2.25);
	/* an invalid goal: no error to give, and no note (its goal was not transformed) */
	r.goal[AX_Y] = NAN;
	CHECK(move_begin(&w, &r, "not a number", &defaults, &s, 10.0, msg, sizeof(msg)) ==
	      MOVE_INVALID_GOAL);
	move_end(&w, MOVE_INVALID_GOAL, msg, "latest transform", &s, 10.0, &o);
	for (int a = 0; a < AX_COUNT; a++)
		CHECK(isnan(o.final_error[a]));
	CHECK(strcmp(o.message, msg) == 0 && !strstr(o.message, "latest"));
	/* no state from the loop: a fault, against a platform at zero */
	r.goal[AX_Y] = 0.0;
	CHECK(move_begin(&w, &r, "", &defaults, NULL, 3.0, msg, sizeof(msg)) == MOVE_FAULT);
	CHECK(strcmp(msg, "no state from the loop") == 0 && !w.active);
	move_end(&w, MOVE_FAULT, msg, "", NULL, 3.5, &o);
	CHECK(o.final_error[AX_X] == -1e-4 && o.final_pose[AX_Z] == 0.0 && o.elapsed_s == 0.5);
	/* the longest message with the longest note fits, cut and terminated */
	char longest[MOVE_MESSAGE_MAX + MOVE_NOTE_MAX], note[2 * MOVE_TF_NOTE_MAX];
	memset(longest, 'm', sizeof(longest) - 1);
	longest[sizeof(longest) - 1] = '\0';
	memset(note, 'n', sizeof(note) - 1);
	note[sizeof(note) - 1] = '\0';
	move_end(&w, MOVE_TIMED_OUT, longest, note, &s, 4.0, &o);
	CHECK(strlen(o.message) == strlen(longest) + 2 + MOVE_TF_NOTE_MAX - 1 + 1);
	CHECK(o.message[strlen(o.message) - 1] == ')');
}

TEST(move_feedback_is_against_the_goal)
{
	struct move_watch w;
	struct move_request r = {.goal = {1e-4, -2e-4}};
	struct maglev_snapshot s = holding(1000);
	struct move_feedback f;
	char msg[MOVE_MESSAGE_MAX];

	CHECK(move_begin(&w, &r, "", &defaults, &s, 1.0, msg, sizeof(msg)) == MOVE_GOING);
	s.pose[AX_X] = 0.25e-4;
	s.ref[AX_X] = 0.75e-4;
	s.ref[AX_Y] = -2e-4;
	move_feedback_of(&w, &s, 1.5, &f);
	CHECK(f.pose_error[AX_X] == 0.25e-4 - 1e-4 && f.remaining[AX_X] == 0.75e-4 - 1e-4);
	CHECK(f.remaining[AX_Y] == 0.0 && f.pose_error[AX_Y] == s.pose[AX_Y] + 2e-4);
	CHECK(f.pose[AX_X] == 0.25e-4 && f.elapsed_s == 0.5);
}

/* The hand-over between the supervising thread and the telling one: an end is told once,
 * replaces its move's feedback, and nothing of a goal before the present one is told. */
TEST(move_outbox_tells_each_end_once_and_nothing_stale)
{
	struct move_outbox o = {0};
	struct move_outcome end = {.status = MOVE_SUCCEEDED}, got;
	struct move_feedback fb = {.elapsed_s = 0.25}, gotf;

	CHECK(move_outbox_take(&o, &got, &gotf) == 0);
	move_outbox_put_feedback(&o, &fb);
	fb.elapsed_s = 0.3; /* the latest feedback wins */
	move_outbox_put_feedback(&o, &fb);
	CHECK(move_outbox_take(&o, &got, &gotf) == MOVE_TAKE_FEEDBACK && gotf.elapsed_s == 0.3);
	CHECK(move_outbox_take(&o, &got, &gotf) == 0);
	/* an end and feedback: the end alone */
	move_outbox_put_feedback(&o, &fb);
	move_outbox_put_end(&o, &end);
	CHECK(move_outbox_take(&o, &got, &gotf) == MOVE_TAKE_END && got.status == MOVE_SUCCEEDED);
	CHECK(move_outbox_take(&o, &got, &gotf) == 0);
	/* a new goal drops what waited for the old one */
	move_outbox_put_feedback(&o, &fb);
	move_outbox_put_end(&o, &end);
	move_outbox_new_goal(&o);
	CHECK(move_outbox_take(&o, &got, &gotf) == 0);
	/* an end told another way (a cancel, a restart) is not told again */
	move_outbox_put_end(&o, &end);
	move_outbox_drop_end(&o);
	CHECK(move_outbox_take(&o, &got, &gotf) == 0);
}

/* ---- the service requests ---- */

TEST(requests_are_refused_or_answered_at_once_when_the_state_says_so)
{
	open_bench();
	struct req_wait w;
	struct maglev_snapshot s = holding(1000);
	char msg[REQ_MESSAGE_MAX];
	bool ok;

	CHECK(req_begin(&w, REQ_LEVITATE, NULL, RIG, false, 0.0, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(!ok && strcmp(msg, "no state from the loop") == 0);
	CHECK(req_begin(&w, REQ_LEVITATE, &s, RIG, false, 0.0, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(ok && strcmp(msg, "already levitating") == 0);
	s.mode = CTL_IDLE;
	s.faults = CTL_FAULT_ESTOP;
	CHECK(req_begin(&w, REQ_LEVITATE, &s, RIG, false, 0.0, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(!ok && strcmp(msg, "not lifting off: latched fault (estop); call reset first") == 0);
	s.faults = 0;
	s.mode = CTL_LANDING;
	CHECK(req_begin(&w, REQ_LEVITATE, &s, RIG, false, 0.0, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(!ok && strstr(msg, "the platform is landing"));
	CHECK(req_begin(&w, REQ_LAND, &s, RIG, false, 0.0, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(ok && strcmp(msg, "already landing") == 0);
	s.mode = CTL_IDLE;
	CHECK(req_begin(&w, REQ_LAND, &s, RIG, false, 0.0, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(ok && strcmp(msg, "already landed") == 0);
	CHECK(req_begin(&w, REQ_RESET, &s, RIG, true, 0.0, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(ok && strcmp(msg, "no latched fault") == 0);
	/* an e-stop is posted whatever the state, even without one */
	CHECK(req_begin(&w, REQ_ESTOP, NULL, RIG, false, 0.0, &ok, msg, sizeof(msg)) == REQ_POST);
	CHECK(req_loop_request(REQ_ESTOP) == CTL_REQ_ESTOP &&
	      req_loop_request(REQ_LEVITATE) == CTL_REQ_LEVITATE);
	bench_close(&tb);
}

TEST(a_posted_request_waits_for_its_effect_for_half_a_second)
{
	open_bench();
	struct req_wait w;
	struct maglev_snapshot s = holding(1000);
	char msg[REQ_MESSAGE_MAX];
	bool ok;

	s.mode = CTL_IDLE;
	CHECK(req_begin(&w, REQ_LEVITATE, &s, RIG, false, 1.0, &ok, msg, sizeof(msg)) == REQ_POST);
	CHECK(req_step(&w, &s, 1.1, &ok, msg, sizeof(msg)) == REQ_WAIT);
	CHECK(req_step(&w, NULL, 1.2, &ok, msg, sizeof(msg)) == REQ_WAIT); /* no snapshot */
	s.mode = CTL_LIFTOFF;
	CHECK(req_step(&w, &s, 1.3, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(ok && strcmp(msg, "lifting off") == 0);
	/* the loop refuses (the mode stays idle): an answer at the deadline, not before */
	s.mode = CTL_IDLE;
	CHECK(req_begin(&w, REQ_LEVITATE, &s, RIG, false, 1.0, &ok, msg, sizeof(msg)) == REQ_POST);
	CHECK(req_step(&w, &s, 1.0 + REQ_TAKE_TIMEOUT_S - 1e-3, &ok, msg, sizeof(msg)) == REQ_WAIT);
	CHECK(req_step(&w, &s, 1.0 + REQ_TAKE_TIMEOUT_S, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(!ok && strstr(msg, "refused the lift-off"));
	/* an e-stop while moving: latched, landing */
	s = holding(1000);
	CHECK(req_begin(&w, REQ_ESTOP, &s, RIG, false, 0.0, &ok, msg, sizeof(msg)) == REQ_POST);
	s.faults = CTL_FAULT_ESTOP;
	s.mode = CTL_LANDING;
	CHECK(req_step(&w, &s, 0.01, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(ok && strcmp(msg, "e-stop latched; landing") == 0);
	bench_close(&tb);
}

TEST(reset_recovers_the_backend_first_and_looks_again_after_20_ms)
{
	open_bench();
	struct req_wait w;
	struct maglev_snapshot s = holding(1000);
	char msg[REQ_MESSAGE_MAX];
	bool ok;

	s.mode = CTL_IDLE;
	s.faults = CTL_FAULT_BACKEND;
	s.hw_faults = HW_FAULT_BUS;
	/* on a backend that can recover: that first; its failure is the answer */
	CHECK(req_begin(&w, REQ_RESET, &s, RIG, true, 0.0, &ok, msg, sizeof(msg)) == REQ_RECOVER);
	CHECK(req_recovered(&w, -5, "no such device", 0.1, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(!ok && strcmp(msg, "the CAN backend could not be recovered: no such device") == 0);
	CHECK(req_begin(&w, REQ_RESET, &s, RIG, true, 0.0, &ok, msg, sizeof(msg)) == REQ_RECOVER);
	CHECK(req_recovered(&w, 0, "", 0.1, &ok, msg, sizeof(msg)) == REQ_POST);
	s.faults = 0;
	s.hw_faults = 0;
	CHECK(req_step(&w, &s, 0.11, &ok, msg, sizeof(msg)) == REQ_WAIT); /* cleared: settle */
	CHECK(req_step(&w, &s, 0.11 + 0.5 * REQ_RESET_SETTLE_S, &ok, msg, sizeof(msg)) == REQ_WAIT);
	CHECK(req_step(&w, &s, 0.11 + REQ_RESET_SETTLE_S, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(ok && strcmp(msg, "cleared: backend (CAN socket re-opened)") == 0);
	/* a cause that persists latches again: said so, with what */
	s.faults = CTL_FAULT_SENSOR;
	CHECK(req_begin(&w, REQ_RESET, &s, RIG, false, 0.0, &ok, msg, sizeof(msg)) == REQ_POST);
	s.faults = 0;
	CHECK(req_step(&w, &s, 0.001, &ok, msg, sizeof(msg)) == REQ_WAIT);
	s.faults = CTL_FAULT_SENSOR;
	s.hw_faults = HW_FAULT_SENSOR_TIMEOUT;
	CHECK(req_step(&w, &s, 0.05, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(!ok && strcmp(msg, "cleared sensor, but it latched again: sensor (backend: sensor "
				 "timeout)") == 0);
	bench_close(&tb);
}

/* The paper's model (PAPER_NOTES.md): theta (ROS's yaw) is its one unstable axis; Z rings
 * at 4.11 Hz. So Z may be released, yaw never. */
TEST(release_refuses_an_axis_the_model_cannot_hold_passively)
{
	open_bench();
	struct req_wait w;
	struct maglev_snapshot s = holding(1000);
	char msg[REQ_MESSAGE_MAX];
	bool ok;

	CHECK(tb.model.lin.K[AX_Z][AX_Z] > 0 && tb.model.lin.K[AX_THETA][AX_THETA] < 0);
	CHECK(req_release_begin(&w, 1u << AX_THETA | 1u << AX_Z, 5.0, false, &tb.model.lin, "paper", &s, 0.0,
				&ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(!ok && strstr(msg, "yaw is not passively stable on the paper model (stiffness -") &&
	      strstr(msg, "N m/rad): released, it would fall away; it stays held"));
	/* not holding: refused, with the mode and the fault */
	s.mode = CTL_LANDING;
	s.faults = CTL_FAULT_TRACKING;
	CHECK(req_release_begin(&w, 1u << AX_Z, 5.0, false, &tb.model.lin, "paper", &s, 0.0, &ok, msg,
				sizeof(msg)) == REQ_DONE);
	CHECK(!ok && strcmp(msg, "not holding (mode landing, latched fault tracking)") == 0);
	/* z while holding: posted, done when the loop shows it released */
	s = holding(1000);
	CHECK(req_release_begin(&w, 1u << AX_Z | 1u << AX_X, 5.0, false, &tb.model.lin, "paper", &s, 0.0, &ok,
				msg, sizeof(msg)) == REQ_POST);
	w.release_seq = 7; /* (what req_serve posted) */
	CHECK(req_step(&w, &s, 0.01, &ok, msg, sizeof(msg)) == REQ_WAIT);
	s.released_mask = 1u << AX_Z | 1u << AX_X;
	CHECK(req_step(&w, &s, 0.015, &ok, msg, sizeof(msg)) == REQ_WAIT); /* (an older one's) */
	s.release_seq = 7;
	CHECK(req_step(&w, &s, 0.02, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(ok && strcmp(msg, "released: x, z for 5 s, renewed by releasing them again (the "
				 "other axes held)") == 0);
	/* the lease is required, at most CTL_RELEASE_MAX_S; nothing is posted without it */
	const double bad_lease[] = {0.0, 0.01, -1.0, 60.001, NAN, INFINITY};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(bad_lease); k++) {
		CHECK(req_release_begin(&w, 1u << AX_Z, bad_lease[k], false, &tb.model.lin, "paper", &s,
					0.0, &ok, msg, sizeof(msg)) == REQ_DONE);
		CHECK(!ok && strstr(msg, "a release needs its lease: duration_s within [0.05, 60] s"));
	}
	CHECK(req_release_begin(&w, 1u << AX_Z, 60.0, false, &tb.model.lin, "paper", &s, 0.0, &ok, msg,
				sizeof(msg)) == REQ_POST);
	/* a renewal: only of exactly the axes released now */
	s.released_mask = 1u << AX_Z | 1u << AX_X;
	CHECK(req_release_begin(&w, 1u << AX_Z, 5.0, true, &tb.model.lin, "paper", &s, 0.0, &ok, msg,
				sizeof(msg)) == REQ_DONE);
	CHECK(!ok && strcmp(msg, "not renewed: other axes are released now (the lease ran out, "
				 "or another release replaced it)") == 0);
	s.released_mask = 0;
	CHECK(req_release_begin(&w, 1u << AX_Z, 5.0, true, &tb.model.lin, "paper", &s, 0.0, &ok, msg,
				sizeof(msg)) == REQ_DONE);
	CHECK(!ok && strstr(msg, "not renewed: every axis is held again"));
	s.released_mask = 1u << AX_Z;
	CHECK(req_release_begin(&w, 1u << AX_Z, 5.0, true, &tb.model.lin, "paper", &s, 0.0, &ok, msg,
				sizeof(msg)) == REQ_POST && w.release_renew);
	s.released_mask = 0;
	/* every axis held again: allowed in any mode */
	s.mode = CTL_IDLE;
	CHECK(req_release_begin(&w, 0, 0.0, false, &tb.model.lin, "paper", &s, 0.0, &ok, msg, sizeof(msg)) ==
	      REQ_POST);
	CHECK(req_step(&w, &s, REQ_TAKE_TIMEOUT_S, &ok, msg, sizeof(msg)) == REQ_DONE);
	CHECK(!ok && strcmp(msg, "the loop did not take it") == 0);
	bench_close(&tb);
}

/* A clock whose sleep steps the bench's loop (not threaded) for as long as it sleeps: the
 * runners then wait on a loop that runs, deterministically. */
struct stepping_clock {
	double t_s;
	long cycles;
};

static double stepping_now(void *ctx)
{
	return ((struct stepping_clock *)ctx)->t_s;
}

static void stepping_sleep(void *ctx, double s)
{
	struct stepping_clock *c = ctx;
	const double period = loop_period_s(tb.loop);
	for (double t = 0.0; t < s - 1e-12; t += period) {
		loop_cycle(tb.loop);
		c->cycles++;
	}
	c->t_s += s;
}

/* Time passes, the loop runs a fifth of it. */
static void fifth_speed_sleep(void *ctx, double s)
{
	struct stepping_clock *c = ctx;
	const double period = loop_period_s(tb.loop);
	for (double t = 0.0; t < s / 5.0 - 1e-12; t += period)
		loop_cycle(tb.loop);
	c->t_s += s;
}

/* Time passes, the loop does not run. */
static void frozen_sleep(void *ctx, double s)
{
	((struct stepping_clock *)ctx)->t_s += s;
}

/* req_run() and req_run_release() serve a request from its beginning to its answer on a
 * loop that runs: a lift-off is answered once the loop lifts off (within a few polls, and
 * not later than REQ_TAKE_TIMEOUT_S), a release of z once the loop shows it, a land at
 * once when landed; an e-stop latches and lands, a reset clears it. Commands go through
 * bench_cmd: each its own sequence number, the others kept. */
TEST(the_runners_serve_requests_to_their_answers_on_a_running_loop)
{
	struct bench_cmd c;
	struct stepping_clock sc = {100.0, 0};
	const struct req_clock clk = {stepping_now, stepping_sleep, &sc};
	struct maglev_snapshot s;
	char msg[REQ_MESSAGE_MAX];

	open_bench();
	CHECK(bench_cmd_init(&c, NULL) == 0);
	/* no loop attached: nothing posted, and the request says the loop gave no state */
	struct bench none = tb;
	none.loop = NULL;
	CHECK(!req_run(REQ_LEVITATE, &none, &c, &clk, msg) &&
	      strcmp(msg, "no state from the loop") == 0);
	CHECK(c.cmd.request_seq == 0);
	bench_cmd_attach(&c, tb.loop);
	CHECK(req_run(REQ_LEVITATE, &tb, &c, &clk, msg) && strcmp(msg, "lifting off") == 0);
	CHECK(c.cmd.request_seq == 1 && c.cmd.request == CTL_REQ_LEVITATE);
	CHECK(sc.cycles > 0 && sc.t_s - 100.0 < REQ_TAKE_TIMEOUT_S);
	stepping_sleep(&sc, 3.0); /* lifted off and holding */
	CHECK(bench_snapshot(tb.loop, &s) && s.mode == CTL_HOLD);
	CHECK(req_run(REQ_LEVITATE, &tb, &c, &clk, msg) &&
	      strcmp(msg, "already levitating") == 0);
	CHECK(c.cmd.request_seq == 1); /* refused at once: nothing posted */
	/* a goal, then a release of z (stable on the paper model): each its own sequence */
	const double g[AX_COUNT] = {1e-4, 0, 0, 0, 0, 0};
	bench_cmd_goal(&c, g);
	CHECK(c.cmd.goal_seq == 1 && c.cmd.goal[0] == 1e-4 && c.cmd.request_seq == 1);
	CHECK(req_run_release(1u << AX_Z, 2.0, false, &tb, &c, &clk, msg) &&
	      strcmp(msg, "released: z for 2 s, renewed by releasing them again (the other "
			  "axes held)") == 0);
	CHECK(c.cmd.release_seq == 1 && c.cmd.release_mask == 1u << AX_Z && c.cmd.goal_seq == 1);
	CHECK(c.cmd.release_for_s == 2.0);
	CHECK(bench_snapshot(tb.loop, &s) && s.released_mask == 1u << AX_Z && s.release_seq == 1);
	/* renewed: answered once the loop took the renewal, not at once on the old mask */
	CHECK(req_run_release(1u << AX_Z, 2.0, false, &tb, &c, &clk, msg) && c.cmd.release_seq == 2);
	CHECK(bench_snapshot(tb.loop, &s) && s.release_seq == 2 && s.release_left_s > 1.99);
	CHECK(req_run_release(0, 0.0, false, &tb, &c, &clk, msg) && c.cmd.release_seq == 3);
	/* an e-stop: latched and landing; landed, a land is answered at once; a reset clears */
	CHECK(req_run(REQ_ESTOP, &tb, &c, &clk, msg) &&
	      strcmp(msg, "e-stop latched; landing") == 0);
	stepping_sleep(&sc, 5.0);
	CHECK(bench_snapshot(tb.loop, &s) && s.mode == CTL_IDLE && (s.faults & CTL_FAULT_ESTOP));
	const uint32_t before = c.cmd.request_seq;
	CHECK(req_run(REQ_LAND, &tb, &c, &clk, msg) &&
	      strcmp(msg, "already landed") == 0 && c.cmd.request_seq == before);
	CHECK(req_run(REQ_RESET, &tb, &c, &clk, msg));
	CHECK(bench_snapshot(tb.loop, &s) && s.faults == 0);
	/* a reset that asks for a recovery on a backend that cannot: the reason */
	struct req_wait w = {.kind = REQ_RESET};
	CHECK(!req_serve(&w, REQ_RECOVER, false, &tb, &c, &clk, msg) &&
	      strstr(msg, "the backend cannot be recovered"));
	bench_cmd_destroy(&c);
	bench_close(&tb);
}

/* A shutdown lands and waits until the coils are off: from a hold the wait is at least the
 * controller's dwell on the pads (the platform comes down first), at most its timeout,
 * twice the longest landing; a loop that never runs is given up on at the timeout. */
TEST(a_shutdown_lands_and_waits_until_the_coils_are_off)
{
	struct bench_cmd c;
	struct stepping_clock sc = {50.0, 0};
	const struct req_clock clk = {stepping_now, stepping_sleep, &sc};
	struct maglev_snapshot s;
	char msg[REQ_MESSAGE_MAX];

	open_bench();
	CHECK(bench_cmd_init(&c, tb.loop) == 0);
	const double timeout = req_shutdown_land_timeout_s(&tb);
	CHECK(timeout == 2.0 * loop_landing_time_max_s(tb.loop) + REQ_TAKE_TIMEOUT_S);
	CHECK(timeout > tb.cfg.ctl.landed_dwell_s && timeout < 60.0);
	CHECK(req_run(REQ_LEVITATE, &tb, &c, &clk, msg));
	stepping_sleep(&sc, 3.0);
	CHECK(bench_snapshot(tb.loop, &s) && s.mode == CTL_HOLD);
	const double t0 = sc.t_s;
	CHECK(req_shutdown_land(&tb, &c, &clk));
	CHECK(bench_snapshot(tb.loop, &s) && s.mode == CTL_IDLE);
	CHECK(sc.t_s - t0 >= tb.cfg.ctl.landed_dwell_s && sc.t_s - t0 <= timeout);
	CHECK(c.cmd.request == CTL_REQ_LAND);
	/* landed already: answered within the two cycles that show the request taken */
	const double t1 = sc.t_s;
	CHECK(req_shutdown_land(&tb, &c, &clk) && sc.t_s - t1 < 0.01);
	/* a loop at a fifth of its rate (a slow plant, missed deadlines), landing from the
	 * workspace's top corner: longer in wall time than the timeout, which is the loop's */
	CHECK(req_run(REQ_LEVITATE, &tb, &c, &clk, msg));
	stepping_sleep(&sc, 3.0);
	const double corner[AX_COUNT] = {9e-4, 9e-4, 9e-4, 0, 0, 0};
	bench_cmd_goal(&c, corner);
	stepping_sleep(&sc, 1.0);
	CHECK(bench_snapshot(tb.loop, &s) && s.mode == CTL_HOLD && s.ref[AX_Z] == 9e-4);
	struct stepping_clock slow = {0.0, 0};
	const struct req_clock slow_clk = {stepping_now, fifth_speed_sleep, &slow};
	CHECK(req_shutdown_land(&tb, &c, &slow_clk));
	CHECK(bench_snapshot(tb.loop, &s) && s.mode == CTL_IDLE);
	printf("a landing from the top corner at a fifth of the loop's rate: %.2f s wall, "
	       "timeout %.2f s of loop time\n", slow.t_s, timeout);
	CHECK(slow.t_s > timeout);
	/* a loop that does not run: never idle after the request, so the wall clock's limit */
	CHECK(req_run(REQ_LEVITATE, &tb, &c, &clk, msg));
	stepping_sleep(&sc, 3.0);
	struct stepping_clock frozen = {0.0, 0};
	const struct req_clock idle_clk = {stepping_now, frozen_sleep, &frozen};
	CHECK(!req_shutdown_land(&tb, &c, &idle_clk));
	CHECK(frozen.t_s >= REQ_SHUTDOWN_STALL_FACTOR * timeout &&
	      frozen.t_s < REQ_SHUTDOWN_STALL_FACTOR * timeout + 0.01);
	/* no loop: nothing to land */
	struct bench none = tb;
	none.loop = NULL;
	CHECK(req_shutdown_land(&none, &c, &clk));
	bench_cmd_destroy(&c);
	bench_close(&tb);
}

/* A client's tuning reaches the loop and the answer is the loop's own values once it shows
 * them; one the core refuses changes nothing; one the loop does not take in time is said
 * to be so after REQ_TAKE_TIMEOUT_S. */
TEST(a_tuning_is_answered_with_the_loops_values_once_it_took_them)
{
	struct stepping_clock sc = {10.0, 0};
	const struct req_clock clk = {stepping_now, stepping_sleep, &sc};
	struct tuning_session ts = {0};
	struct maglev_snapshot s;
	struct ctl_tuning t, now;
	char msg[TUNING_MESSAGE_MAX];

	open_bench();
	loop_cycle(tb.loop);
	CHECK(bench_snapshot(tb.loop, &s));
	const struct ctl_tuning before = s.tuning;
	CHECK(tuning_begin(&ts, &before, &before) == 0 && ts.started && ts.untunable == 0);
	t = before;
	t.value[CTL_TUNE_BANDWIDTH_TRANS] = 0.8 * before.value[CTL_TUNE_BANDWIDTH_TRANS];
	CHECK(tuning_apply(&ts, &tb, &t, &clk, &now, msg, sizeof(msg)) == 0);
	CHECK(bench_snapshot(tb.loop, &s) && s.tuning_seq == ts.seq && ts.seq == 1);
	CHECK(now.value[CTL_TUNE_BANDWIDTH_TRANS] == t.value[CTL_TUNE_BANDWIDTH_TRANS]);
	CHECK(s.tuning.value[CTL_TUNE_BANDWIDTH_TRANS] == t.value[CTL_TUNE_BANDWIDTH_TRANS]);
	char want[TUNING_MESSAGE_MAX];
	snprintf(want, sizeof(want), "controller tuned: bandwidth %.3g / %.3g Hz",
		 t.value[CTL_TUNE_BANDWIDTH_TRANS], t.value[CTL_TUNE_BANDWIDTH_ROT]);
	CHECK(strncmp(msg, want, strlen(want)) == 0);
	CHECK(sc.t_s - 10.0 < REQ_TAKE_TIMEOUT_S);
	/* beyond the safe bounds: refused, and the loop keeps its values */
	struct ctl_tuning bad = now;
	bad.value[CTL_TUNE_BANDWIDTH_TRANS] = 1e6;
	CHECK(tuning_apply(&ts, &tb, &bad, &clk, &now, msg, sizeof(msg)) == MAGLEV_ERANGE);
	CHECK(strncmp(msg, "controller tuning refused, the values before stay: ", 51) == 0);
	stepping_sleep(&sc, 0.01);
	CHECK(bench_snapshot(tb.loop, &s) && s.tuning.value[CTL_TUNE_BANDWIDTH_TRANS] ==
						     t.value[CTL_TUNE_BANDWIDTH_TRANS]);
	CHECK(now.value[CTL_TUNE_BANDWIDTH_TRANS] == t.value[CTL_TUNE_BANDWIDTH_TRANS]);
	/* a loop that does not run: the wait ends after REQ_TAKE_TIMEOUT_S */
	struct stepping_clock frozen = {0.0, 0};
	const struct req_clock idle_clk = {stepping_now, frozen_sleep, &frozen};
	struct ctl_tuning late = before;
	CHECK(tuning_apply(&ts, &tb, &late, &idle_clk, &now, msg, sizeof(msg)) == MAGLEV_ETIMEDOUT);
	CHECK(frozen.t_s >= REQ_TAKE_TIMEOUT_S && frozen.t_s < REQ_TAKE_TIMEOUT_S + 0.01);
	CHECK(strcmp(msg, "controller tuning: the loop did not take it within 0.5 s") == 0);
	CHECK(memcmp(now.value, late.value, sizeof(now.value)) == 0);
	/* no loop: no state to tune against */
	struct bench none = tb;
	none.loop = NULL;
	memset(&now, 0xff, sizeof(now)); /* (NaNs: not left so) */
	CHECK(tuning_apply(&ts, &none, &late, &clk, &now, msg, sizeof(msg)) == MAGLEV_EINVAL);
	CHECK(memcmp(now.value, late.value, sizeof(now.value)) == 0);
	bench_close(&tb);
}

/* ---- start-up's words, and the recorder's life ---- */

TEST(a_configuration_error_names_the_parameter_unless_it_is_the_urdfs_or_the_rigs)
{
	char out[200];
	bench_config_error("controller/bandwidth_hz: 0 Hz is outside [1, 200]", "/bench_a", out,
			   sizeof(out));
	CHECK(strcmp(out, "parameter /bench_a/controller/bandwidth_hz: 0 Hz is outside [1, 200]") ==
	      0);
	bench_config_error("robot_description: no link maglev_base", "/", out, sizeof(out));
	CHECK(strcmp(out, "robot_description: no link maglev_base") == 0);
	bench_config_error("rig: coil c1 has no winding", "/", out, sizeof(out));
	CHECK(strcmp(out, "rig: coil c1 has no winding") == 0);
}

TEST(the_start_up_summary_says_what_was_assembled)
{
	char buf[400];
	open_bench();
	bench_summary(&tb, buf, sizeof(buf));
	char want[400];
	snprintf(want, sizeof(want),
		 "%d coils, %d gap sensors, loop %.0f Hz, backend sim, plant paper, controller "
		 "model paper",
		 tb.cfg.rig.n_coils, tb.cfg.rig.n_sensors, tb.cfg.loop.rate_hz);
	CHECK(strcmp(buf, want) == 0);
	CHECK(tb.cfg.rig.n_coils == 14 && tb.cfg.rig.n_sensors == 8); /* the paper's rig */
	/* the paper plant has no field fit, and sim no bus: nothing more to say */
	CHECK(!bench_describe(&tb, 0, buf, sizeof(buf)));
	bench_close(&tb);
}

/* ---- the windings' heat across restarts ---- */

static void write_text(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	CHECK(f != NULL);
	if (f) {
		fputs(text, f);
		fclose(f);
	}
}

/* Saved and read back, the temperatures are each coil's, cooled over the time between by
 * Newton's law with the winding's own C R_th (worked out here from the rig's windings),
 * never below start_c; a clock set back cools nothing; what gained heat since the last
 * save is saved hotter by that gain; a missing file is not an error. */
TEST(the_coils_heat_is_saved_and_read_back_cooled_by_newtons_law)
{
	char path[64], note[400], err[400];
	double T[MAGLEV_MAX_COILS], prev[MAGLEV_MAX_COILS], back[MAGLEV_MAX_COILS];

	open_bench();
	const struct rig *rig = &tb.cfg.rig;
	const struct winding_params *wp = &rig->params.winding;
	snprintf(path, sizeof(path), "/tmp/maglev-heat-%d.txt", (int)getpid());
	unlink(path);
	CHECK(heat_memory_load(path, rig, 1e9, back, note, sizeof(note), err, sizeof(err)) == 1);
	CHECK(back[0] == wp->start_c && note[0] == '\0');
	for (int j = 0; j < rig->n_coils; j++) {
		T[j] = 60.0 + 4.0 * j;
		prev[j] = T[j] - (j == 5 ? 1.5 : -2.0); /* coil 5 gained 1.5 K, the others cooled */
	}
	const double t0 = 1.7e9;
	CHECK(heat_memory_save(path, rig, T, prev, t0, err, sizeof(err)) == 0);
	CHECK(heat_memory_load(path, rig, t0, back, note, sizeof(note), err, sizeof(err)) == 0);
	for (int j = 0; j < rig->n_coils; j++)
		CHECK_NEAR(back[j], T[j] + (j == 5 ? 1.5 : 0.0), 1e-4);
	CHECK(strstr(note, rig->coil[rig->n_coils - 1].name) && strstr(note, "14 of 14 coils"));
	/* 300 s later: Newton's cooling from each, by the windings' own C and R_th */
	CHECK(heat_memory_save(path, rig, T, NULL, t0, err, sizeof(err)) == 0);
	CHECK(heat_memory_load(path, rig, t0 + 300.0, back, note, sizeof(note), err,
			       sizeof(err)) == 0);
	for (int j = 0; j < rig->n_coils; j++) {
		const struct winding *w = &rig->winding[rig->coil[j].kind];
		const double want = wp->ambient_c + (T[j] - wp->ambient_c) *
							exp(-300.0 / (w->heat_capacity_j_per_k *
								      w->r_th_k_per_w));
		CHECK_NEAR(back[j], want, 1e-3);
		CHECK(back[j] < T[j] - 1.0); /* every coil cooled measurably in 5 min */
	}
	CHECK(strstr(note, "saved 300 s ago"));
	/* a day later: at the ambient, never below start_c */
	CHECK(heat_memory_load(path, rig, t0 + 86400.0, back, note, sizeof(note), err,
			       sizeof(err)) == 0);
	for (int j = 0; j < rig->n_coils; j++)
		CHECK_NEAR(back[j], fmax(wp->ambient_c, wp->start_c), 1e-6);
	/* the clock set back an hour: no cooling */
	CHECK(heat_memory_load(path, rig, t0 - 3600.0, back, note, sizeof(note), err,
			       sizeof(err)) == 0);
	CHECK_NEAR(back[3], T[3], 1e-4);
	/* a NaN estimate is saved as the class */
	T[2] = NAN;
	CHECK(heat_memory_save(path, rig, T, NULL, t0, err, sizeof(err)) == 0);
	CHECK(heat_memory_load(path, rig, t0, back, note, sizeof(note), err, sizeof(err)) == 0);
	CHECK_NEAR(back[2], wp->insulation_max_c, 1e-4);
	unlink(path);
	bench_close(&tb);
}

/* A file that is not one is refused with its line, and a hint: never taken for cold. */
TEST(a_heat_file_that_is_not_one_is_refused_with_its_line)
{
	char path[64], note[400], err[400], text[600];
	double back[MAGLEV_MAX_COILS];

	open_bench();
	const struct rig *rig = &tb.cfg.rig;
	const char *a = rig->coil[0].name;
	snprintf(path, sizeof(path), "/tmp/maglev-heat-bad-%d.txt", (int)getpid());
#define HEAD "maglev_bench coil temperatures 1\n"
#define SAVED HEAD "saved_unix_s 5\n"
	struct {
		const char *fmt, *want;
	} bad[] = {
		{"hello\n", "line 1: not \"maglev_bench coil temperatures 1\""},
		{HEAD "saved_unix_s x\n", "line 2: not a name and a number"},
		{HEAD "when 5\n", "line 2: not saved_unix_s and a time"},
		{SAVED "%s nan\n", "line 3: not a name and a number"},
		{SAVED "%s 30 C\n", "line 3: not a name and a number"},
		{SAVED "%s 3000\n", "line 3: a temperature beyond"},
		{SAVED "%s 30\n%s 31\n", "line 4: a coil named twice"},
		{SAVED "coil_nobody 30\n", "names no coil of this rig"},
		{SAVED "\n", "line 3: not a name and a number"},
		{HEAD "%s 30\n", "line 2: not saved_unix_s and a time"},
	};
#undef SAVED
#undef HEAD
	for (size_t k = 0; k < sizeof(bad) / sizeof(bad[0]); k++) {
		snprintf(text, sizeof(text), bad[k].fmt, a, a);
		write_text(path, text);
		back[0] = -1.0;
		const int rc = heat_memory_load(path, rig, 10.0, back, note, sizeof(note), err,
						sizeof(err));
		if (rc != MAGLEV_EINVAL || !strstr(err, bad[k].want) ||
		    !strstr(err, "delete it if the coils are known to be at the ambient"))
			fprintf(stderr, "case %zu: rc %d, %s\n", k, rc, err);
		CHECK(rc == MAGLEV_EINVAL && strstr(err, bad[k].want) && strstr(err, path));
	}
	/* too long for one */
	FILE *f = fopen(path, "w");
	CHECK(f != NULL);
	if (f) {
		for (int k = 0; k < HEAT_MEMORY_MAX_BYTES + 10; k++)
			fputc('x', f);
		fclose(f);
	}
	CHECK(heat_memory_load(path, rig, 10.0, back, note, sizeof(note), err, sizeof(err)) ==
		      MAGLEV_EINVAL &&
	      strstr(err, "longer than any such file"));
	unlink(path);
	bench_close(&tb);
}

/* The loop's estimate starts where it is told, before it runs: the first snapshot shows it,
 * a lift-off waits for the hot coil, and it can be told only before the first cycle. */
TEST(the_estimate_starts_from_the_seeded_temperatures)
{
	double T[MAGLEV_MAX_COILS];
	struct maglev_snapshot s;
	struct bench_cmd c;
	char msg[REQ_MESSAGE_MAX];

	open_bench();
	for (int j = 0; j < tb.cfg.rig.n_coils; j++)
		T[j] = j == 4 ? 115.0 : 40.0;
	T[1] = NAN;
	CHECK(loop_seed_coil_temps(tb.loop, T) == MAGLEV_EINVAL);
	T[1] = 40.0;
	CHECK(loop_seed_coil_temps(tb.loop, T) == 0);
	CHECK(bench_snapshot(tb.loop, &s) && s.coil_temp_c[4] == 115.0 && s.coil_temp_c[0] == 40.0);
	CHECK(bench_cmd_init(&c, tb.loop) == 0);
	struct stepping_clock sc = {0.0, 0};
	const struct req_clock clk = {stepping_now, stepping_sleep, &sc};
	CHECK(!req_run(REQ_LEVITATE, &tb, &c, &clk, msg) && strstr(msg, tb.cfg.rig.coil[4].name));
	loop_cycle(tb.loop);
	CHECK(loop_seed_coil_temps(tb.loop, T) == MAGLEV_EINVAL); /* it has run */
	bench_cmd_destroy(&c);
	bench_close(&tb);
}

/* Where the node keeps the coils' heat: auto is a file per namespace under $ROS_HOME on a
 * real rig and none on the simulated one; "" none; a path must be absolute. */
TEST(the_heat_file_is_per_namespace_on_a_real_rig_and_none_on_the_simulated_one)
{
	char out[NODE_RECORD_DIR_MAX + 2], err[200];

	CHECK(node_params_heat_file(NULL, true, "/maglev", "/r", "/h", out, sizeof(out), err,
				    sizeof(err)) == 0 &&
	      strcmp(out, "/r/maglev/coil-temperatures-maglev.txt") == 0);
	CHECK(node_params_heat_file("auto", true, "/lab/bench_a", NULL, "/home/u", out,
				    sizeof(out), err, sizeof(err)) == 0 &&
	      strcmp(out, "/home/u/.ros/maglev/coil-temperatures-lab_bench_a.txt") == 0);
	CHECK(node_params_heat_file("auto", true, "/", "/r", "/h", out, sizeof(out), err,
				    sizeof(err)) == 0 &&
	      strcmp(out, "/r/maglev/coil-temperatures-root.txt") == 0);
	/* a namespace's other characters (ROS allows none, but) never reach the path */
	CHECK(node_params_heat_file("auto", true, "/a/../b c", "/r", "/h", out, sizeof(out), err,
				    sizeof(err)) == 0 &&
	      strcmp(out, "/r/maglev/coil-temperatures-a__bc.txt") == 0);
	CHECK(node_params_heat_file(NULL, false, "/maglev", "/r", "/h", out, sizeof(out), err,
				    sizeof(err)) == 0 &&
	      out[0] == '\0');
	CHECK(node_params_heat_file("", true, "/maglev", "/r", "/h", out, sizeof(out), err,
				    sizeof(err)) == 0 &&
	      out[0] == '\0');
	CHECK(node_params_heat_file("/var/lib/rig/heat.txt", false, "/m", "/r", "/h", out,
				    sizeof(out), err, sizeof(err)) == 0 &&
	      strcmp(out, "/var/lib/rig/heat.txt") == 0);
	CHECK(node_params_heat_file("heat.txt", true, "/m", "/r", "/h", out, sizeof(out), err,
				    sizeof(err)) == MAGLEV_EINVAL &&
	      strstr(err, "coil_temp_file: must be auto"));
}

/* ---- what rviz shows ---- */

/* The rotation of a unit quaternion applied to v (v' = v + 2 w (u x v) + 2 u x (u x v)). */
static void quat_rotate(const double q[4], const double v[3], double out[3])
{
	const double u[3] = {q[0], q[1], q[2]}, w = q[3];
	double t[3], t2[3];
	la_cross(u, v, t);
	la_cross(u, t, t2);
	for (int k = 0; k < 3; k++)
		out[k] = v[k] + 2.0 * w * t[k] + 2.0 * t2[k];
}

TEST(coil_markers_stand_on_the_coils_along_their_axes_and_scale_with_the_current)
{
	open_bench();
	static struct view_coil v[MAGLEV_MAX_COILS];
	struct maglev_snapshot s = holding(1000);
	const double z[3] = {0, 0, 1};

	s.current_a[0] = tb.model.lin.limit_a[0];   /* full positive */
	s.current_a[1] = -0.5 * tb.model.lin.limit_a[1];
	s.current_a[2] = 0.0;
	s.pose[AX_Z] = 1e-4;
	view_coils(&tb, &s, 0.01, v);
	for (int j = 0; j < tb.cfg.rig.n_coils; j++) {
		const struct rig_coil *c = &tb.cfg.rig.coil[j];
		const double len = tb.cfg.rig.params.kind[c->kind].coil_length_m;
		double a[3], d[3];
		quat_rotate(v[j].quat_xyzw, z, a); /* the cylinder's axis is the coil's */
		CHECK_NEAR(a[0], c->axis[0], 1e-12);
		CHECK_NEAR(a[1], c->axis[1], 1e-12);
		CHECK_NEAR(a[2], c->axis[2], 1e-12);
		/* its base on the coil's top face: centre - h/2 along the axis is pos + L/2 */
		for (int k = 0; k < 3; k++)
			d[k] = v[j].center_m[k] - 0.5 * v[j].height_m * c->axis[k] - c->pos_m[k];
		CHECK_NEAR(la_dot3(d, c->axis), 0.5 * len, 1e-12);
		CHECK_NEAR(sqrt(la_dot3(d, d)), 0.5 * len, 1e-12);
		/* the arrow starts at the magnet, moved with the platform (1e-4 up) */
		CHECK_NEAR(v[j].force_from_m[2], c->magnet_pos_m[2] + 1e-4, 1e-12);
		/* and is the model's force per ampere times the current, 1 cm per newton */
		for (int k = 0; k < 3; k++)
			CHECK_NEAR(v[j].force_to_m[k] - v[j].force_from_m[k],
				   0.01 * tb.model.lin.B[k][j] * s.current_a[j], 1e-15);
	}
	const double len0 = tb.cfg.rig.params.kind[tb.cfg.rig.coil[0].kind].coil_length_m;
	const double len1 = tb.cfg.rig.params.kind[tb.cfg.rig.coil[1].kind].coil_length_m;
	const double len2 = tb.cfg.rig.params.kind[tb.cfg.rig.coil[2].kind].coil_length_m;
	CHECK_NEAR(v[0].height_m, len0, 1e-15);        /* at its limit: the whole length */
	CHECK_NEAR(v[1].height_m, 0.5 * len1, 1e-15);  /* at half of it: half */
	CHECK_NEAR(v[2].height_m, 0.05 * len2, 1e-15); /* off: a sliver */
	CHECK(v[0].rgba[0] == 1.0f && v[0].rgba[2] < 0.2f);  /* positive: red */
	CHECK(v[1].rgba[2] > v[1].rgba[0]);                 /* negative: blue */
	CHECK(v[2].rgba[0] == 0.5f && v[2].rgba[1] == 0.5f); /* off: grey */
	for (int j = 0; j < tb.cfg.rig.n_coils; j++) { /* see-through coils, thin arrows */
		CHECK(v[j].rgba[3] > 0.0f && v[j].rgba[3] < 1.0f);
		CHECK(v[j].arrow_shaft_d_m < v[j].arrow_head_d_m &&
		      v[j].arrow_head_d_m < 0.2 * v[j].diameter_m);
		CHECK(memcmp(v[j].arrow_rgba, v[0].arrow_rgba, sizeof(v[0].arrow_rgba)) == 0);
	}
	bench_close(&tb);
}

/* ---- the node's own settings: a typed table ---- */

static int load_node(const char *yaml, struct node_params *p, char *err, size_t errlen)
{
	static struct params_store st;
	params_store_init(&st);
	CHECK(params_store_load_yaml_text(&st, yaml, strlen(yaml), "", err, errlen) == 0);
	struct param_source src = params_store_source(&st);
	return params_load(&node_param_table, p, &src, err, errlen);
}

TEST(node_settings_have_defaults_ranges_and_their_own_types)
{
	struct node_params p;
	char err[256];

	memset(&p, 0xff, sizeof(p));
	CHECK(load_node("{}", &p, err, sizeof(err)) == 0);
	CHECK(p.tf_rate_hz == 100.0 && p.auto_levitate == true && p.print_status == false);
	CHECK(p.move_settle_s == 0.05 && p.move_time_limit_s == 5.0);
	CHECK(node_params_check(&p, err, sizeof(err)) == 0);
	CHECK(load_node("{print_status: true, auto_levitate: 0}", &p, err, sizeof(err)) == 0);
	CHECK(p.print_status == true && p.auto_levitate == false);
	CHECK(load_node("{print_status: 2}", &p, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "print_status: must be true or false") == err);
	CHECK(load_node("{tf_rate_hz: 0}", &p, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strcmp(err, "tf_rate_hz: 0 is outside 0.01 .. 1000 Hz") == 0);
	CHECK(load_node("{move_settle_s: 6}", &p, err, sizeof(err)) == 0);
	CHECK(node_params_check(&p, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "move_settle_s: 6 s must be below move_time_limit_s (5 s)") == err);
	/* the loop's whole numbers and flag: typed too */
	{
		static struct params_store st;
		struct loop_config lc;
		const char *yaml = "{loop: {cpu: 1.5}}";
		params_store_init(&st);
		CHECK(params_store_load_yaml_text(&st, yaml, strlen(yaml), "", err, sizeof(err)) == 0);
		struct param_source src = params_store_source(&st);
		CHECK(params_load(&loop_param_table, &lc, &src, err, sizeof(err)) == MAGLEV_EINVAL);
		CHECK(strcmp(err, "loop/cpu: must be a whole number, not 1.5") == 0);
		CHECK(params_store_set(&st, "loop/cpu", "3") == 0);
		CHECK(params_store_set(&st, "loop/lock_memory", "false") == 0);
		CHECK(params_load(&loop_param_table, &lc, &src, err, sizeof(err)) == 0);
		CHECK(lc.cpu == 3 && lc.lock_memory == false && lc.rt_priority == 80);
	}
	/* every entry's default lies in its range, and a flag's range is 0 .. 1 */
	for (size_t k = 0; k < node_param_table.n; k++) {
		const struct param_desc *d = &node_param_table.desc[k];
		CHECK(d->def >= d->min && d->def <= d->max);
		CHECK(d->type != PARAM_BOOL || (d->min == 0 && d->max == 1));
	}
}

static const struct test_case cases[] = {
	{"a_lift_off_waits_for_hot_coils_to_cool", test_a_lift_off_waits_for_hot_coils_to_cool},
	{"the_papers_biases_need_the_cooling_they_are_given",
	 test_the_papers_biases_need_the_cooling_they_are_given},
	{"loop_levels_follow_the_rate_and_the_periods_overruns",
	 test_loop_levels_follow_the_rate_and_the_periods_overruns},
	{"loop_reports_the_recorders_losses_unless_worse_is_wrong",
	 test_loop_reports_the_recorders_losses_unless_worse_is_wrong},
	{"coils_warn_near_the_limit_and_on_saturation", test_coils_warn_near_the_limit_and_on_saturation},
	{"sensors_and_controller_say_what_is_missing_and_what_latched",
	 test_sensors_and_controller_say_what_is_missing_and_what_latched},
	{"backend_levels_on_the_simulated_rig_and_on_can",
	 test_backend_levels_on_the_simulated_rig_and_on_can},
	{"fault_names_list_every_bit", test_fault_names_list_every_bit},
	{"bench_open_refuses_an_unknown_backend_and_a_bad_rate",
	 test_bench_open_refuses_an_unknown_backend_and_a_bad_rate},
	{"a_shutdown_lands_and_waits_until_the_coils_are_off",
	 test_a_shutdown_lands_and_waits_until_the_coils_are_off},
	{"a_tuning_is_answered_with_the_loops_values_once_it_took_them",
	 test_a_tuning_is_answered_with_the_loops_values_once_it_took_them},
	{"a_configuration_error_names_the_parameter_unless_it_is_the_urdfs_or_the_rigs",
	 test_a_configuration_error_names_the_parameter_unless_it_is_the_urdfs_or_the_rigs},
	{"the_start_up_summary_says_what_was_assembled",
	 test_the_start_up_summary_says_what_was_assembled},
	{"move_end_says_what_the_client_is_told", test_move_end_says_what_the_client_is_told},
	{"move_feedback_is_against_the_goal", test_move_feedback_is_against_the_goal},
	{"move_outbox_tells_each_end_once_and_nothing_stale",
	 test_move_outbox_tells_each_end_once_and_nothing_stale},
	{"move_begin_checks_the_request_and_the_benchs_state",
	 test_move_begin_checks_the_request_and_the_benchs_state},
	{"move_step_succeeds_after_settling_and_times_out_naming_the_worst_axis",
	 test_move_step_succeeds_after_settling_and_times_out_naming_the_worst_axis},
	{"move_step_ends_on_what_else_happens_to_the_bench",
	 test_move_step_ends_on_what_else_happens_to_the_bench},
	{"move_cancel_stops_at_the_reference_unless_it_is_below_the_workspace",
	 test_move_cancel_stops_at_the_reference_unless_it_is_below_the_workspace},
	{"requests_are_refused_or_answered_at_once_when_the_state_says_so",
	 test_requests_are_refused_or_answered_at_once_when_the_state_says_so},
	{"a_posted_request_waits_for_its_effect_for_half_a_second",
	 test_a_posted_request_waits_for_its_effect_for_half_a_second},
	{"reset_recovers_the_backend_first_and_looks_again_after_20_ms",
	 test_reset_recovers_the_backend_first_and_looks_again_after_20_ms},
	{"release_refuses_an_axis_the_model_cannot_hold_passively",
	 test_release_refuses_an_axis_the_model_cannot_hold_passively},
	{"the_runners_serve_requests_to_their_answers_on_a_running_loop",
	 test_the_runners_serve_requests_to_their_answers_on_a_running_loop},
	{"the_coils_heat_is_saved_and_read_back_cooled_by_newtons_law",
	 test_the_coils_heat_is_saved_and_read_back_cooled_by_newtons_law},
	{"a_heat_file_that_is_not_one_is_refused_with_its_line",
	 test_a_heat_file_that_is_not_one_is_refused_with_its_line},
	{"the_estimate_starts_from_the_seeded_temperatures",
	 test_the_estimate_starts_from_the_seeded_temperatures},
	{"the_heat_file_is_per_namespace_on_a_real_rig_and_none_on_the_simulated_one",
	 test_the_heat_file_is_per_namespace_on_a_real_rig_and_none_on_the_simulated_one},
	{"coil_markers_stand_on_the_coils_along_their_axes_and_scale_with_the_current",
	 test_coil_markers_stand_on_the_coils_along_their_axes_and_scale_with_the_current},
	{"node_settings_have_defaults_ranges_and_their_own_types",
	 test_node_settings_have_defaults_ranges_and_their_own_types},
};

TEST_MAIN(cases)
