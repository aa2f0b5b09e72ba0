/* maglev_goal_streams.c - the adversarial goal-stream campaign on the closed loop: random
 * sequences of goals that each pass every check (values and timing together) streamed into
 * a levitating platform, asserted every cycle on the simulated truth.
 *
 *   maglev_goal_streams [OPTION]...   (maglev_goal_streams --help: every option, default)
 *
 * The package's rig (URDF and config/) on the simulated backend, one loop stepped cycle by
 * cycle (loop_cycle: the real-time cycle without its thread, deterministic and faster than
 * real time). First the streams of issue 13 that drove the old trajectory past the
 * workspace, then N random ones: 1 to 12 goals, each anywhere in the workspace, at its
 * corners, on one axis or on all six, the last goal again; 0 to 100 ms apart, often a few ms
 * (preempting a brake), sometimes two between cycles. Every cycle: the true pose within
 * the workspace plus the envelope's margin (limits.yaml) and above the pads, no coil
 * setpoint beyond its limit, the mode hold with no fault (goals the core rejects, e.g.
 * those that would bring a landing foot within pad_clearance_m of its pad, are counted).
 * Should a sequence end in a fault, the landing must still be controlled (touchdown slower
 * than touchdown_speed_max_m_s), and the bench lifts off again. --tuning max runs with the
 * move limits at the top of their tunable range. Prints the figures; with --check exits 1
 * when a cycle broke one of these or any sequence ended in a fault.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../bench/bench_common.h"
#include "cli.h"

static struct bench_config b;
static struct bench bench;
static struct maglev_loop *lp;
static struct ctl_command cmd;
static struct maglev_snapshot snap;

struct stats {
	long sequences, goals, cycles, failures, fault_landings;
	double touchdown_worst_m_s;
	double worst_out[AX_COUNT];   /* the true pose beyond the workspace (m or rad; < 0: inside) */
	double worst_abs[AX_COUNT];   /* the largest |true pose| */
	double worst_current;         /* setpoint / limit */
	double z_lowest_m;
};

#define SEED_DEFAULT 0x2545f4914f6cdd1dull
static uint64_t rng = SEED_DEFAULT;
static double urand(void)
{
	rng ^= rng >> 12, rng ^= rng << 25, rng ^= rng >> 27;
	return (double)((rng * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}

static double ws(int a)
{
	return a < 3 ? b.ctl.workspace_trans_m : b.ctl.workspace_rot_rad;
}

static double margin(int a)
{
	return a < 3 ? b.ctl.envelope_margin_trans_m : b.ctl.envelope_margin_rot_rad;
}

static void post_goal(const double g[AX_COUNT])
{
	cmd.goal_seq++;
	memcpy(cmd.goal, g, sizeof(cmd.goal));
	loop_post(lp, &cmd);
}

static void post_request(int request)
{
	cmd.request_seq++;
	cmd.request = request;
	loop_post(lp, &cmd);
}

static void report(long seq, const char *what)
{
	fprintf(stderr,
		"sequence %ld, t = %.4f s: %s: mode %s, faults %u, truth x %.4f y %.4f z %.4f mm "
		"roll %.3f pitch %.3f yaw %.3f mrad\n",
		seq, snap.t_s, what, ctl_mode_name(snap.mode), snap.faults, snap.truth_pose[0] * 1e3,
		snap.truth_pose[1] * 1e3, snap.truth_pose[2] * 1e3, snap.truth_pose[3] * 1e3,
		snap.truth_pose[4] * 1e3, snap.truth_pose[5] * 1e3);
}

/* After a fault: the landing to idle, its touchdown (the true height's rate where it
 * first reaches the pads) checked; then lift off again. */
static void follow_landing(struct stats *st, long seq)
{
	double z_prev = snap.truth_pose[AX_Z], period = 1.0 / b.loop.rate_hz, td = NAN;
	double z_pads = model_landed_z_m(&b.rig);

	st->fault_landings++;
	report(seq, "a fault: landing");
	for (long k = 0; k < lround(10.0 * b.loop.rate_hz) && snap.mode != CTL_IDLE; k++) {
		loop_cycle(lp);
		loop_snapshot(lp, &snap);
		double z = snap.truth_pose[AX_Z];
		if (isnan(td) && z <= z_pads + 1e-6)
			td = (z_prev - z) / period;
		z_prev = z;
	}
	if (snap.mode != CTL_IDLE || !(td <= b.ctl.touchdown_speed_max_m_s)) {
		st->failures++;
		fprintf(stderr, "sequence %ld: the landing after the fault touched down at %.2f mm/s "
				"(limit %.1f), mode %s\n",
			seq, td * 1e3, b.ctl.touchdown_speed_max_m_s * 1e3, ctl_mode_name(snap.mode));
	}
	if (!isnan(td))
		st->touchdown_worst_m_s = fmax(st->touchdown_worst_m_s, td);
}

/* One cycle, checked; false when it is no longer holding (a fault, or a broken limit). */
static bool cycle(struct stats *st, long seq, bool *reported)
{
	bool ok = true;

	loop_cycle(lp);
	loop_snapshot(lp, &snap);
	st->cycles++;
	if (*reported)
		return false; /* after a fault: not a figure of the hold */
	if (snap.mode != CTL_HOLD || snap.faults) {
		*reported = true;
		follow_landing(st, seq);
		return false;
	}
	for (int a = 0; a < AX_COUNT; a++) {
		double q = snap.truth_pose[a];
		double out = fabs(q) - ws(a);
		st->worst_out[a] = fmax(st->worst_out[a], out);
		st->worst_abs[a] = fmax(st->worst_abs[a], fabs(q));
		if (!(out <= margin(a)))
			ok = false;
	}
	if (!(snap.truth_pose[AX_Z] > model_landed_z_m(&b.rig) + 1e-4))
		ok = false; /* holding, yet on (or near) the pads */
	st->z_lowest_m = fmin(st->z_lowest_m, snap.truth_pose[AX_Z]);
	for (int j = 0; j < b.rig.n_coils; j++) {
		double r = fabs(snap.current_a[j]) / bench.model.lin.limit_a[j];
		st->worst_current = fmax(st->worst_current, r);
		if (!(r <= 1.0 + 1e-12))
			ok = false;
	}
	if (!ok) {
		*reported = true;
		st->failures++;
		report(seq, "OUT OF THE ENVELOPE IN HOLD");
	}
	return ok;
}

/* Lift off (again, after a failure) and hold at 0. */
static void levitate(void)
{
	double zero[AX_COUNT] = {0};

	post_request(CTL_REQ_RESET);
	loop_cycle(lp);
	post_goal(zero);
	loop_cycle(lp);
	post_request(CTL_REQ_LEVITATE);
	for (long k = 0; k < lround(8.0 * b.loop.rate_hz); k++) {
		loop_cycle(lp);
		loop_snapshot(lp, &snap);
		if (snap.mode == CTL_HOLD && k > lround(0.5 * b.loop.rate_hz))
			return;
		if (snap.mode == CTL_IDLE && k > lround(0.1 * b.loop.rate_hz)) {
			post_request(CTL_REQ_RESET);
			loop_cycle(lp);
			post_request(CTL_REQ_LEVITATE);
		}
	}
	bench_die("maglev_goal_streams", "the platform did not lift off");
}

/* Goals g[k] with waits w_s[k] after each, then the settling: a sequence of the campaign. */
static void run_sequence(struct stats *st, long seq, int n, const double (*g)[AX_COUNT],
			 const double *w_s)
{
	bool reported = false, ok = true;
	double period = 1.0 / b.loop.rate_hz;

	for (int i = 0; i < n; i++) {
		post_goal(g[i]);
		st->goals++;
		for (long k = 0; k < lround(w_s[i] / period); k++)
			ok &= cycle(st, seq, &reported);
	}
	st->sequences++;
	if (!ok)
		levitate();
}

static double coord(int a, double last)
{
	double u = urand(), w = ws(a);
	if (u < 0.35)
		return urand() < 0.5 ? -w : w;
	if (u < 0.45)
		return 0.0;
	if (u < 0.6)
		return last;
	return w * (2.0 * urand() - 1.0);
}

static void random_sequence(struct stats *st, long seq, double last[AX_COUNT])
{
	double g[13][AX_COUNT], w[13];
	int n = 1 + (int)(urand() * 12.0);
	int one_axis = urand() < 0.5 ? (int)(urand() * AX_COUNT) : -1;

	for (int i = 0; i < n; i++) {
		for (int a = 0; a < AX_COUNT; a++) {
			g[i][a] = (one_axis < 0 || a == one_axis) ? coord(a, last[a]) : last[a];
			last[a] = g[i][a];
		}
		double u = urand();
		/* 0: the next goal before the next cycle (only the later one is taken) */
		w[i] = u < 0.1 ? 0.0 : u < 0.4 ? 0.005 * urand() : 0.1 * urand();
	}
	w[n - 1] += 0.1 + 0.3 * urand(); /* the last one: time to get there, or nearly */
	run_sequence(st, seq, n, (const double(*)[AX_COUNT])g, w);
}

/* The streams of issue 13 along X (mm, ms): ten times the long one with its return to 0,
 * then the short one. */
static void reported_streams(struct stats *st)
{
	static const double seq_mm_ms[9][2] = {{-0.992, 16}, {-0.627, 20}, {0.773, 34},
					       {1.000, 50},  {0.951, 50},  {0.000, 2},
					       {0.697, 14},  {1.000, 46},  {0.000, 350}};
	double g[9][AX_COUNT] = {{0}}, w[9];

	for (int rep = 0; rep < 10; rep++) {
		for (int i = 0; i < 9; i++) {
			g[i][AX_X] = seq_mm_ms[i][0] * 1e-3 * ws(AX_X) / 1e-3;
			w[i] = seq_mm_ms[i][1] * 1e-3;
		}
		run_sequence(st, -1, 9, (const double(*)[AX_COUNT])g, w);
	}
	double g3[3][AX_COUNT] = {{-ws(AX_X)}, {0.0}, {-ws(AX_X)}}, w3[3] = {0.05, 0.002, 0.4};
	run_sequence(st, -1, 3, (const double(*)[AX_COUNT])g3, w3);
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_goal_streams [OPTION]...\n"
		"\n"
		"The adversarial goal-stream campaign on the closed loop (simulated rig, stepped cycle\n"
		"by cycle): issue 13's streams, then N random sequences of goals that pass every check,\n"
		"asserted every cycle on the simulated truth (workspace plus the envelope's margin,\n"
		"above the pads, no setpoint beyond its limit, hold without a fault).\n"
		"\n"
		"  --dir DIR                 the package: urdf/ and config/ (default: %s)\n"
		"  --plant field|paper       the simulated plant and the controller's model\n"
		"                            (default: field)\n"
		"  --sequences N             random sequences, 0 or more (default: 1000)\n"
		"  --seed S                  the random sequences' seed, a positive integer\n"
		"                            (default: %llu)\n"
		"  --tuning default|max      the move limits as configured, or at the top of their\n"
		"                            tunable range (default: default)\n"
		"  --set KEY=VALUE           a controller/, ctl_model/, sim/ or loop/ parameter in its\n"
		"                            units, within its range (not loop/cpu, loop/rt_priority,\n"
		"                            loop/lock_memory: no loop thread; with --tuning max not\n"
		"                            the move limits); repeatable, up to 16\n"
		"                            (default: config/*.yaml)\n"
		"  --check                   exit 1 when a cycle broke a limit or a sequence ended in\n"
		"                            a fault (default: report only)\n"
		"  -h, --help                print this text and exit\n"
		"  --version                 print the version and exit\n"
		"\n"
		"Exit status: 0 done (with --check: no failure); 1 with --check a failure, or the bench\n"
		"does not start or lift off; 2 a usage error.\n",
		MAGLEV_SOURCE_DIR, (unsigned long long)SEED_DEFAULT);
}

int main(int argc, char **argv)
{
	const char *dir = MAGLEV_SOURCE_DIR;
	bool check = false, tuning_max = false;
	long n_seq = 1000;
	const char *sets[16];
	int n_set = 0;
	const char *plant = "field";
	enum {
		OPT_DIR = CLI_OPT, OPT_PLANT, OPT_SEQUENCES, OPT_SEED, OPT_TUNING, OPT_SET, OPT_CHECK,
	};
	static const struct option options[] = {
		{"dir", required_argument, NULL, OPT_DIR},
		{"plant", required_argument, NULL, OPT_PLANT},
		{"sequences", required_argument, NULL, OPT_SEQUENCES},
		{"seed", required_argument, NULL, OPT_SEED},
		{"tuning", required_argument, NULL, OPT_TUNING},
		{"set", required_argument, NULL, OPT_SET},
		{"check", no_argument, NULL, OPT_CHECK},
		CLI_STD_OPTIONS,
		{0},
	};
	struct cli cli = {.prog = "maglev_goal_streams", .usage = usage, .options = options};

	for (int o; (o = cli_next(&cli, argc, argv)) != -1;) {
		const char *v = optarg;
		char *end = NULL;
		unsigned long long seed;
		switch (o) {
		case OPT_DIR: dir = v; break;
		case OPT_PLANT:
			if (strcmp(v, "field") && strcmp(v, "paper"))
				cli_usage_error(&cli, "--plant: '%.32s' is not a plant (field or paper)", v);
			plant = v;
			break;
		case OPT_SEQUENCES: n_seq = cli_count("--sequences", v, 0, 1000000000L); break;
		case OPT_SEED:
			errno = 0;
			seed = strtoull(v, &end, 10);
			if (!(*v >= '0' && *v <= '9') || *end != '\0' || errno || seed == 0) {
				fprintf(stderr, "maglev_goal_streams: --seed: a positive integer\n");
				return 2;
			}
			rng = seed;
			break;
		case OPT_TUNING:
			if (strcmp(v, "default") && strcmp(v, "max"))
				cli_usage_error(&cli, "--tuning: '%.32s' is not default or max", v);
			tuning_max = !strcmp(v, "max");
			break;
		case OPT_SET:
			if (n_set == 16)
				cli_usage_error(&cli, "--set: at most 16");
			sets[n_set++] = v;
			break;
		case OPT_CHECK: check = true; break;
		default: cli_usage_error(&cli, "no positional arguments ('%s' is one)", v);
		}
	}
	bench_load(dir, &b);
	bench_set_plant(&b, plant); /* first: a --set sim/plant or ctl_model/model overrides it */
	bench_set_not_applied = bench_set_loop_thread_keys;
	for (int k = 0; k < n_set; k++) {
		if (tuning_max && (strstr(sets[k], "controller/speed_") ||
				   strstr(sets[k], "controller/accel_") ||
				   strstr(sets[k], "controller/jerk_"))) {
			fprintf(stderr, "--set %.60s: --tuning max sets the move limits itself\n",
				sets[k]);
			return 2;
		}
		bench_set_assignment(&b, sets[k]);
	}
	b.loop.cpu = -1;
	if (tuning_max) { /* the move limits at the top of their tunable range */
		b.ctl.speed_trans_m_s = ctl_tuning_bounds[CTL_TUNE_SPEED_TRANS].max;
		b.ctl.speed_rot_rad_s = ctl_tuning_bounds[CTL_TUNE_SPEED_ROT].max;
		b.ctl.accel_trans_m_s2 = ctl_tuning_bounds[CTL_TUNE_ACCEL_TRANS].max;
		b.ctl.accel_rot_rad_s2 = ctl_tuning_bounds[CTL_TUNE_ACCEL_ROT].max;
		b.ctl.jerk_trans_m_s3 = ctl_tuning_bounds[CTL_TUNE_JERK_TRANS].max;
		b.ctl.jerk_rot_rad_s3 = ctl_tuning_bounds[CTL_TUNE_JERK_ROT].max;
	}
	bench_open_or_die(&bench, &b);
	lp = bench.loop;
	for (int k = 0; k < 20; k++)
		loop_cycle(lp);
	levitate();

	struct stats st = {.z_lowest_m = INFINITY};
	for (int a = 0; a < AX_COUNT; a++)
		st.worst_out[a] = -INFINITY;
	double t0 = bench_now_s();
	reported_streams(&st);
	double last[AX_COUNT] = {0};
	for (long s = 0; s < n_seq; s++)
		random_sequence(&st, s, last);
	double wall = bench_now_s() - t0;

	printf("%s plant, loop %.0f Hz, move limits %s: %ld sequences (%ld random), %ld goals, "
	       "%.1f s simulated in %.1f s\n",
	       plant_kind_name(b.plant.kind), b.loop.rate_hz,
	       tuning_max ? "at the tuning's maximum" : "as configured", st.sequences, n_seq,
	       st.goals, st.cycles / b.loop.rate_hz, wall);
	printf("largest |true pose|: x %.4f y %.4f z %.4f mm, roll %.3f pitch %.3f yaw %.3f mrad\n",
	       st.worst_abs[0] * 1e3, st.worst_abs[1] * 1e3, st.worst_abs[2] * 1e3,
	       st.worst_abs[3] * 1e3, st.worst_abs[4] * 1e3, st.worst_abs[5] * 1e3);
	double wt = fmax(st.worst_out[0], fmax(st.worst_out[1], st.worst_out[2]));
	double wr = fmax(st.worst_out[3], fmax(st.worst_out[4], st.worst_out[5]));
	printf("largest excursion beyond the workspace: %.2f um (margin %.0f um), %.3f mrad "
	       "(margin %.3f mrad); lowest z %.4f mm; largest setpoint %.3f of its limit\n",
	       wt * 1e6, b.ctl.envelope_margin_trans_m * 1e6, wr * 1e3,
	       b.ctl.envelope_margin_rot_rad * 1e3, st.z_lowest_m * 1e3, st.worst_current);
	printf("goals rejected by the core (a foot within pad_clearance_m of its pad): %llu of "
	       "%ld\n", (unsigned long long)snap.goals_rejected, st.goals);
	printf("sequences ended by a fault and a controlled landing: %ld (%.2f %%), touchdown at "
	       "up to %.2f mm/s (limit %.1f)\n",
	       st.fault_landings, 100.0 * st.fault_landings / (st.sequences ? st.sequences : 1),
	       st.touchdown_worst_m_s * 1e3, b.ctl.touchdown_speed_max_m_s * 1e3);
	printf("sequences that broke a limit: %ld\n", st.failures);
	if (st.fault_landings > 0) /* a goal that passed every check never ends in a fault */
		st.failures++;
	bench_close(&bench);
	return check && st.failures ? 1 : 0;
}
