/* maglev_faults.c - the fault campaign on the simulated rig: every fault the simulated
 * backend can be given (struct sim_faults, the rig emulator's options in process) and bad
 * commands, each injected into a levitating platform, with what it ended in and the
 * figures that say how well: touchdown speed, time to land, largest pose error, largest
 * coil current against its limit, samples lost.
 *
 *   maglev_faults [OPTION]...     (maglev_faults --help: every option, unit, default)
 *
 * Each case runs the package's rig (URDF and config/) on a fresh loop, stepped cycle by
 * cycle (loop_cycle: the real-time cycle without its thread, so the run is deterministic
 * and as fast as the machine): lift-off at 0, the fault at 1.5 s, a 0.5 mm move in X at
 * 2.0 s and back at 3.0 s (a stuck or noisy reading shows while the platform moves), end
 * at 5 s. It prints one Markdown table row per case (docs/reliability.md). With --check it
 * exits 1 when a case did not end as expected or broke a limit: a coil current beyond its
 * limit, a touchdown faster than limits.yaml's touchdown_speed_max_m_s, a hold outside
 * 30 um / 1 mrad of the goal, a non-finite value anywhere.
 *
 * The CAN path's timing on the simulated rig, to tell the landing from the machine: the
 * loop's rate (--rate-hz; the guest runs 500), the readings' age (--sensor-latency-s; one
 * exchange on the CAN path), and late answers (--late P --late-burst N: a fraction P of
 * the cycles, in runs of N, given the last sample again; see hw_late below).
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../bench/bench_common.h"
#include "cli.h"

enum outcome {
	OUT_HOLD = 1,     /* holds on every reading, no fault */
	OUT_DEGRADED = 2, /* holds without some readings (left out: a warning), no fault */
	OUT_LANDED = 4,   /* a fault latched, landed on the pads */
};

static const char *outcome_name(int o)
{
	return o == OUT_HOLD ? "holds" : o == OUT_DEGRADED ? "holds, degraded (warning)"
		: o == OUT_LANDED ? "controlled landing" : "NOT SAFE";
}

struct fault_case {
	const char *name;
	const char *what; /* for the table */
	struct sim_faults f;
	int bad_goal;     /* 1: NaN goal, 2: outside the workspace, posted at the fault time */
	int expect;       /* enum outcome bits: what is acceptable */
	int open_loop;    /* no reading left at all: nothing can control the descent, the
			   * currents ramp out (lost_ramp_s); the touchdown limit cannot apply,
			   * it must stay under half the speed of a drop from the hold */
};

#define NOISE10 .noise_factor = 10.0
static const struct fault_case cases[] = {
	{"none", "no fault (reference)", {.noise_factor = 1}, 0, OUT_HOLD, 0},
	{"one_silent", "one sensor silent (gap_sensor_5)", {.silent_mask = 0x10, .noise_factor = 1},
	 0, OUT_DEGRADED, 0},
	{"one_stuck", "one sensor stuck (gap_sensor_5; frozen, still marked valid)",
	 {.stuck_mask = 0x10, .noise_factor = 1}, 0, OUT_DEGRADED, 0},
	{"one_stuck_vertical", "one vertical sensor stuck (gap_sensor_1)",
	 {.stuck_mask = 0x01, .noise_factor = 1}, 0, OUT_DEGRADED, 0},
	/* not detectable in general (estimator.h): it holds where the wrong reading says */
	{"one_offset", "one sensor reads 20 um too far (gap_sensor_5; knocked; not detectable)",
	 {.offset_mask = 0x10, .offset_m = 2e-5, .noise_factor = 1}, 0, OUT_HOLD, 0},
	{"one_offset_vertical", "one vertical sensor reads 20 um too far (gap_sensor_2; not "
	 "detectable)", {.offset_mask = 0x02, .offset_m = 2e-5, .noise_factor = 1}, 0, OUT_HOLD, 0},
	{"one_noisy", "one sensor's noise x10 (gap_sensor_1)", {.noisy_mask = 0x01, NOISE10}, 0,
	 OUT_HOLD, 0},
	{"all_noisy", "every sensor's noise x10", {.noisy_mask = 0xff, NOISE10}, 0, OUT_HOLD, 0},
	{"two_silent", "two sensors silent (gap_sensor_4, gap_sensor_5)",
	 {.silent_mask = 0x18, .noise_factor = 1}, 0, OUT_DEGRADED | OUT_LANDED, 0},
	{"three_vertical_silent", "three vertical sensors silent (1-3)",
	 {.silent_mask = 0x07, .noise_factor = 1}, 0, OUT_LANDED, 0},
	{"all_silent", "every sensor silent (open-loop ramp-out)",
	 {.silent_mask = 0xff, .noise_factor = 1}, 0, OUT_LANDED, 1},
	{"loss_0.1", "sensor samples lost: 0.1 %", {.sample_loss = 0.001, .noise_factor = 1}, 0,
	 OUT_HOLD, 0},
	{"loss_1", "sensor samples lost: 1 %", {.sample_loss = 0.01, .noise_factor = 1}, 0,
	 OUT_HOLD, 0},
	{"loss_10", "sensor samples lost: 10 %", {.sample_loss = 0.1, .noise_factor = 1}, 0,
	 OUT_HOLD, 0},
	{"loss_50", "sensor samples lost: 50 %", {.sample_loss = 0.5, .noise_factor = 1}, 0,
	 OUT_HOLD, 0},
	{"amp_overtemp", "amplifier over-temperature (levitating coil 11)",
	 {.amp_overtemp_mask = 1u << 10, .noise_factor = 1}, 0, OUT_LANDED, 0},
	{"amp_overcurrent", "amplifier over-current, its coil off (levitating coil 11)",
	 {.amp_overcurrent_mask = 1u << 10, .noise_factor = 1}, 0, OUT_LANDED, 0},
	{"amp_overcurrent_centering", "amplifier over-current, its coil off (centering coil 1)",
	 {.amp_overcurrent_mask = 1u << 0, .noise_factor = 1}, 0, OUT_LANDED, 0},
	{"nan_goal", "a goal with NaN (posted to the core)", {.noise_factor = 1}, 1, OUT_HOLD, 0},
	{"far_goal", "a goal 5 mm away (outside the workspace)", {.noise_factor = 1}, 2, OUT_HOLD, 0},
};

struct result {
	int outcome;
	double t_land_s;           /* fault to idle; NAN when it did not land */
	double touchdown_m_s;      /* vertical speed reaching the pads; NAN when none */
	double hold_err_m, hold_err_rad; /* largest true error from the goal in hold after the fault */
	double current_ratio;      /* largest |I| / limit over the run */
	uint64_t clamped;
	uint64_t lost;             /* sensor samples the fault took away */
	uint64_t repeated;         /* cycles given the last sample again (--late) */
	uint32_t excluded;         /* readings the estimator excluded */
	uint32_t faults;
	bool finite;
	uint64_t goals_rejected;
};

/* Late answers, as on the CAN path: a backend around the simulated rig that gives a
 * fraction P of the cycles, in runs of exactly N, the last fresh sample's gap readings
 * again (the same seq, time, readings and valid mask; the currents and faults are this
 * cycle's), as the socketcan backend does when the rig's gap group has not come in by the
 * start of the cycle (in the emulated guest 7-25 % of the exchanges). After each fresh
 * read a run starts with probability q = P / (N (1 - P)), so late cycles are P of all. N
 * stays below the backend's sensor timeout (20 exchanges), which this does not model.
 * Writes go through unchanged. */
static double g_late_p;
static int g_late_burst = 1;
#define LATE_BURST_MAX 19

struct hw_late {
	struct hw hw;
	struct hw *inner;
	int left;                 /* cycles of the present run still to repeat */
	struct hw_sample last;
	uint64_t rng;
	uint64_t repeated;        /* reads that were given the last sample again */
};

static double late_uniform(struct hw_late *l)
{
	l->rng ^= l->rng << 13; /* xorshift64 */
	l->rng ^= l->rng >> 7;
	l->rng ^= l->rng << 17;
	return (double)(l->rng >> 11) * 0x1.0p-53;
}

static int late_read(struct hw *hw, struct hw_sample *out)
{
	struct hw_late *l = maglev_container_of(hw, struct hw_late, hw);

	/* the simulated rig's read every cycle (it applies posted faults, reads the sensors'
	 * ring; no other side effect), whether its sample is passed on or an old one */
	int rc = hw_read(l->inner, out);
	if (rc == 0 && l->left > 0) {
		l->left--;
		l->repeated++;
		out->seq = l->last.seq;
		out->t_s = l->last.t_s;
		out->gap_valid_mask = l->last.gap_valid_mask;
		memcpy(out->gap_m, l->last.gap_m, sizeof(out->gap_m));
		return 0;
	}
	if (rc == 0) {
		l->last = *out;
		if (g_late_p > 0.0 &&
		    late_uniform(l) < g_late_p / (g_late_burst * (1.0 - g_late_p)))
			l->left = g_late_burst;
	}
	return rc;
}

static int late_write(struct hw *hw, const struct hw_command *cmd)
{
	return hw_write(maglev_container_of(hw, struct hw_late, hw)->inner, cmd);
}

static void late_stop(struct hw *hw)
{
	hw_safe_stop(maglev_container_of(hw, struct hw_late, hw)->inner);
}

static void late_close(struct hw *hw)
{
	(void)hw; /* the simulated rig is closed by its owner */
}

static const struct hw_ops late_ops = {"late answers", late_read, late_write, late_stop,
				       late_close};

/* The late answers between the loop and the simulated rig (bench_config.wrap_hw). */
static struct hw_late late;

static struct hw *wrap_late(struct hw *inner, void *ctx)
{
	(void)ctx;
	memset(&late, 0, sizeof(late));
	late.inner = inner;
	late.rng = 0x9e3779b97f4a7c15ull;
	hw_init(&late.hw, &late_ops, inner->n_coils, inner->limit_a);
	return &late.hw;
}

static void run_case(const struct bench_config *b0, const struct fault_case *fc,
		     struct result *r)
{
	static struct bench bench;
	struct bench_config b = *b0;
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;
	char err[256];

	const double rate = b.loop.rate_hz, period = 1.0 / rate;
	b.loop.cpu = -1;
	if (g_late_p > 0.0)
		b.wrap_hw = wrap_late;
	bench_open_or_die(&bench, &b);
	struct hw_sim *const sim = bench_sim(&bench);
	const struct plant *const plant = bench_plant(&bench);
	struct maglev_loop *const lp = bench.loop;

	memset(r, 0, sizeof(*r));
	r->t_land_s = NAN;
	r->touchdown_m_s = NAN;
	r->finite = true;
	const long n = lround(5.0 * rate), k_fault = lround(1.5 * rate);
	const long k_move = lround(2.0 * rate), k_back = lround(3.0 * rate);
	static double zs[100000], vzs[100000]; /* the true height and its rate, per cycle */
	long k_idle = -1;
	if (n > 100000)
		bench_die("maglev_faults", "loop rate too high for the run's record");
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(lp, &cmd);
	for (long k = 0; k < n; k++) {
		if (k == k_fault) {
			if (hw_sim_post_faults(sim, &fc->f, err, sizeof(err)))
				bench_die(fc->name, err);
			if (fc->bad_goal) {
				cmd.goal_seq++;
				for (int a = 0; a < AX_COUNT; a++)
					cmd.goal[a] = 0.0;
				cmd.goal[AX_X] = fc->bad_goal == 1 ? NAN : 5e-3;
				loop_post(lp, &cmd);
			}
		}
		if (k == k_move || k == k_back) {
			cmd.goal_seq++;
			for (int a = 0; a < AX_COUNT; a++)
				cmd.goal[a] = 0.0;
			cmd.goal[AX_X] = k == k_move ? 5e-4 : 0.0;
			loop_post(lp, &cmd);
		}
		loop_cycle(lp);
		if (!loop_snapshot(lp, &s))
			continue;
		double q[AX_COUNT], v[AX_COUNT];
		plant_state(plant, q, v);
		for (int a = 0; a < AX_COUNT; a++)
			r->finite = r->finite && isfinite(q[a]) && isfinite(v[a]) && isfinite(s.pose[a]);
		for (int j = 0; j < s.n_coils; j++) {
			const double ratio = fabs(s.current_a[j]) / sim->hw.limit_a[j];
			r->finite = r->finite && isfinite(s.current_a[j]);
			if (ratio > r->current_ratio)
				r->current_ratio = ratio;
		}
		if (k > k_fault && s.mode == CTL_HOLD && k > k_fault + lround(0.05 * rate)) {
			for (int a = 0; a < AX_COUNT; a++) {
				/* from the reference (the move's trajectory), which the goal becomes */
				const double e = fabs(q[a] - s.ref[a]);
				if (a < 3 && e > r->hold_err_m)
					r->hold_err_m = e;
				if (a >= 3 && e > r->hold_err_rad)
					r->hold_err_rad = e;
			}
		}
		zs[k] = q[AX_Z];
		vzs[k] = v[AX_Z];
		if (k > k_fault && s.mode == CTL_IDLE && k_idle < 0)
			k_idle = k;
		r->faults |= s.faults;
		r->excluded |= s.est_excluded_mask;
	}
	/* touchdown: the fastest descent over the last 50 um above where it came to rest */
	if (s.mode == CTL_IDLE) {
		const double z_rest = zs[n - 1];
		double vmax = 0.0;
		for (long k = k_fault; k < n; k++)
			if (zs[k] <= z_rest + 50e-6 && -vzs[k] > vmax)
				vmax = -vzs[k];
		r->touchdown_m_s = vmax;
	}
	r->clamped = s.clamped;
	r->lost = sim->samples_lost;
	r->repeated = late.repeated;
	r->goals_rejected = s.goals_rejected;
	if (s.mode == CTL_HOLD && s.faults == 0) {
		const uint32_t all = (1u << s.n_sensors) - 1u;
		r->outcome = (s.est_used_mask == all) ? OUT_HOLD : OUT_DEGRADED;
	} else if (s.mode == CTL_IDLE && s.faults) {
		r->outcome = OUT_LANDED;
		r->t_land_s = (double)(k_idle - k_fault) * period;
	}
	bench_close(&bench);
}

/* How far the platform falls from the hold to its pads: to its height resting on them. */
static double drop_height_m(const struct bench_config *b)
{
	return -plant_rest_z_m(&b->rig);
}

/* --case NAME[,NAME...] (no spaces) */
static bool case_selected(const char *list, const char *name)
{
	const size_t n = strlen(name);

	for (const char *p = list; *p; p += strcspn(p, ","), p += *p == ',')
		if (strncmp(p, name, n) == 0 && (p[n] == ',' || p[n] == '\0'))
			return true;
	return false;
}

/* Every name in the list is a case's (a misspelt one would quietly test less). */
static bool case_list_known(const char *list)
{
	for (const char *p = list; *p; p += strcspn(p, ","), p += *p == ',') {
		const size_t n = strcspn(p, ",");
		bool known = false;
		for (size_t c = 0; c < MAGLEV_ARRAY_SIZE(cases) && !known; c++)
			known = strlen(cases[c].name) == n && strncmp(p, cases[c].name, n) == 0;
		if (!known) {
			fprintf(stderr, "no case named %.*s\n", (int)n, p);
			return false;
		}
	}
	return true;
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_faults [OPTION]...\n"
		"\n"
		"The fault campaign on the simulated rig: each case's fault injected into a levitating\n"
		"platform on a fresh loop, stepped cycle by cycle (lift-off at 0, the fault at 1.5 s, a\n"
		"0.5 mm move in X at 2 s and back at 3 s, end at 5 s); one Markdown table row per case\n"
		"(docs/reliability.md).\n"
		"\n"
		"  --dir DIR              the package: urdf/ and config/ (default: %s)\n"
		"  --plant field|paper    the simulated plant and the controller's model\n"
		"                         (default: field)\n"
		"  --rate-hz HZ           loop rate, Hz (default: loop/rate_hz of\n"
		"                         config/controller.yaml)\n"
		"  --sensor-latency-s S   the readings' age, 0 to 0.01 s (default: rig/sensor/latency_s\n"
		"                         of config/sensors.yaml)\n"
		"  --late P               late answers: a fraction P of the cycles given the last sample\n"
		"                         again, 0 to N / (N + 1) (default: 0)\n"
		"  --late-burst N         ... in runs of N cycles, 1 to %d (default: 1)\n"
		"  --set KEY=VALUE        a controller/, ctl_model/, sim/ or loop/ parameter in its\n"
		"                         units, within its range (not loop/cpu, loop/rt_priority,\n"
		"                         loop/lock_memory: no loop thread); repeatable, up to 16\n"
		"                         (default: config/*.yaml)\n"
		"  --case NAME[,NAME...]  only these cases (default: all):",
		MAGLEV_SOURCE_DIR, LATE_BURST_MAX);
	for (size_t c = 0, col = 0; c < MAGLEV_ARRAY_SIZE(cases); c++) {
		const size_t n = strlen(cases[c].name);
		if (col == 0 || col + n + 2 > 88) { /* a new line, indented */
			fprintf(f, "%s\n%27s", c ? "," : "", "");
			col = 27;
		} else {
			col += (size_t)fprintf(f, ", ");
		}
		col += (size_t)fprintf(f, "%s", cases[c].name);
	}
	fprintf(f,
		"\n"
		"  --check                exit 1 when a case did not end as expected or broke a limit\n"
		"                         (default: report only)\n"
		"  -h, --help             print this text and exit\n"
		"  --version              print the version and exit\n"
		"\n"
		"Exit status: 0 done (with --check: every case as expected); 1 with --check a case\n"
		"failed, or the bench does not start; 2 a usage error.\n");
}

int main(int argc, char **argv)
{
	static struct bench_config b;
	const char *dir = MAGLEV_SOURCE_DIR, *only = NULL;
	const char *plant = "field";
	int check = 0;
	double rate = 0, latency_s = -1, late_p = 0;
	int late_burst = 1, n_set = 0;
	const char *sets[16];
	enum {
		OPT_DIR = CLI_OPT, OPT_CASE, OPT_RATE_HZ, OPT_SENSOR_LATENCY_S, OPT_SET, OPT_LATE,
		OPT_LATE_BURST, OPT_PLANT, OPT_CHECK,
	};
	static const struct option options[] = {
		{"dir", required_argument, NULL, OPT_DIR},
		{"case", required_argument, NULL, OPT_CASE},
		{"rate-hz", required_argument, NULL, OPT_RATE_HZ},
		{"sensor-latency-s", required_argument, NULL, OPT_SENSOR_LATENCY_S},
		{"set", required_argument, NULL, OPT_SET},
		{"late", required_argument, NULL, OPT_LATE},
		{"late-burst", required_argument, NULL, OPT_LATE_BURST},
		{"plant", required_argument, NULL, OPT_PLANT},
		{"check", no_argument, NULL, OPT_CHECK},
		CLI_STD_OPTIONS,
		{0},
	};
	struct cli cli = {.prog = "maglev_faults", .usage = usage, .options = options};

	for (int o; (o = cli_next(&cli, argc, argv)) != -1;) {
		const char *v = optarg;
		switch (o) {
		case OPT_DIR: dir = v; break;
		case OPT_CASE: only = v; break;
		case OPT_RATE_HZ: rate = bench_number("--rate-hz", v); break;
		case OPT_SENSOR_LATENCY_S: latency_s = bench_number("--sensor-latency-s", v); break;
		case OPT_SET:
			if (n_set == 16)
				cli_usage_error(&cli, "--set: at most 16");
			sets[n_set++] = v;
			break;
		case OPT_LATE: late_p = bench_number("--late", v); break;
		case OPT_LATE_BURST:
			late_burst = (int)cli_count("--late-burst", v, 1, LATE_BURST_MAX);
			break;
		case OPT_PLANT:
			if (strcmp(v, "field") && strcmp(v, "paper"))
				cli_usage_error(&cli, "--plant: '%.32s' is not a plant (field or paper)", v);
			plant = v;
			break;
		case OPT_CHECK: check = 1; break;
		default: cli_usage_error(&cli, "no positional arguments ('%s' is one)", v);
		}
	}
	if (only && !case_list_known(only))
		return 2;
	bench_load(dir, &b);
	bench_set_plant(&b, plant); /* first: a --set sim/plant or ctl_model/model overrides it */
	bench_set_not_applied = bench_set_loop_thread_keys;
	for (int k = 0; k < n_set; k++) /* controller/, sim/, loop/ KEY=VALUE */
		bench_set_assignment(&b, sets[k]);
	if (rate != 0) /* the loop's rate, through its table (e.g. 500: the guest's HIL rate) */
		bench_set_double(&b, "loop/rate_hz", rate);
	if (latency_s >= 0) { /* the rig's own copy; hw_sim_open() checks it against its ring */
		if (!(latency_s <= 0.01))
			cli_usage_error(&cli, "--sensor-latency-s: 0 to 0.01 s (rig/sensor/latency_s)");
		b.rig.params.sensor_latency_s = latency_s;
	}
	if (!(late_burst >= 1 && late_burst <= LATE_BURST_MAX) ||
	    !(late_p >= 0.0 && late_p <= (double)late_burst / (late_burst + 1)))
		cli_usage_error(&cli, "--late-burst 1 to %d cycles (below the sensor timeout) and --late "
				      "P from 0 to N / (N + 1) (P in runs of N, a fresh sample between)",
				LATE_BURST_MAX);
	g_late_p = late_p;
	g_late_burst = late_burst;
	printf("fault campaign, %s plant, loop %.0f Hz, touchdown limit %.1f mm/s, sensor latency "
	       "%.2f ms",
	       plant_kind_name(b.plant.kind), b.loop.rate_hz,
	       1e3 * b.ctl.touchdown_speed_max_m_s, 1e3 * b.rig.params.sensor_latency_s);
	if (g_late_p > 0.0)
		printf(", %.3g %% of the cycles given the last sample again, in runs of %d",
		       100.0 * g_late_p, g_late_burst);
	printf("\n\n");
	printf("| fault (at 1.5 s; move 0.5 mm at 2 s and back at 3 s) | expected | outcome | "
	       "time to land (s) | touchdown (mm/s) | largest error from the reference after the fault "
	       "(um / urad) | "
	       "largest current / limit | samples lost | readings excluded |\n");
	printf("|---|---|---|---|---|---|---|---|---|\n");
	int bad = 0, ran = 0;
	/* a drop from the hold onto the pads: free fall over the landed depth */
	const double v_drop = sqrt(2.0 * b.rig.params.gravity_m_s2 * drop_height_m(&b));
	for (size_t c = 0; c < MAGLEV_ARRAY_SIZE(cases); c++) {
		const struct fault_case *fc = &cases[c];
		if (only && !case_selected(only, fc->name))
			continue;
		struct result r;
		run_case(&b, fc, &r);
		ran++;
		char exp[96] = "";
		for (int o = OUT_HOLD; o <= OUT_LANDED; o <<= 1)
			if (fc->expect & o)
				snprintf(exp + strlen(exp), sizeof(exp) - strlen(exp), "%s%s",
					 exp[0] ? " or " : "", outcome_name(o));
		const bool landed = r.outcome == OUT_LANDED;
		char tl[32] = "-", td[32] = "-", he[48] = "-";
		if (landed)
			snprintf(tl, sizeof(tl), "%.3f", r.t_land_s);
		if (landed && isfinite(r.touchdown_m_s))
			snprintf(td, sizeof(td), "%.2f", 1e3 * r.touchdown_m_s);
		if (r.hold_err_m > 0)
			snprintf(he, sizeof(he), "%.2f / %.1f", 1e6 * r.hold_err_m, 1e6 * r.hold_err_rad);
		char lost[64];
		snprintf(lost, sizeof(lost), "%llu", (unsigned long long)r.lost);
		if (g_late_p > 0.0)
			snprintf(lost + strlen(lost), sizeof(lost) - strlen(lost), " (+%llu late)",
				 (unsigned long long)r.repeated);
		printf("| %s | %s | %s | %s | %s | %s | %.3f | %s | 0x%02x |\n", fc->what, exp,
		       outcome_name(r.outcome), tl, td, he, r.current_ratio, lost, r.excluded);
		fflush(stdout);
		const char *why = NULL;
		if (!(r.outcome & fc->expect))
			why = "not the expected outcome";
		else if (!r.finite)
			why = "a non-finite value";
		else if (r.current_ratio > 1.0 + 1e-12)
			why = "a coil current beyond its limit";
		else if (landed && !fc->open_loop && !(r.touchdown_m_s <= b.ctl.touchdown_speed_max_m_s))
			why = "touchdown faster than the limit";
		else if (landed && fc->open_loop && !(r.touchdown_m_s <= 0.5 * v_drop))
			why = "touchdown faster than half a drop";
		else if (!landed && (r.hold_err_m > 30e-6 || r.hold_err_rad > 1e-3))
			why = "the hold left 30 um / 1 mrad";
		else if (fc->bad_goal && r.goals_rejected == 0)
			why = "the bad goal was not rejected";
		if (why) {
			bad++;
			fprintf(stderr, "FAIL %s: %s\n", fc->name, why);
		}
	}
	if (!ran) {
		fprintf(stderr, "no case named %s\n", only ? only : "");
		return 2;
	}
	printf("\n%d case(s), %d failed (a drop from the hold: %.0f mm/s)\n", ran, bad, 1e3 * v_drop);
	return check && bad ? 1 : 0;
}
