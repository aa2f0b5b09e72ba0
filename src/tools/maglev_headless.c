/* maglev_headless.c - the bench server's core without ROS: the same real-time loop,
 * controller and backends as the node, driven from the command line. For hardware-in-the-
 * loop runs against maglev_rig_emulator (test/vm/), for a rig without a ROS install, and
 * for scripts.
 *
 *   maglev_headless [OPTION]...     (maglev_headless --help: every option, unit, default)
 *
 * Levitates (unless --no-levitate), holds for --duration seconds, lands (unless
 * --no-land: then exits with the platform up, as if killed), and prints a status line
 * every --status-period and one summary line "headless: ..." with the estimated pose
 * error over the hold (from --hold-from s after start) and the backend's counters. Exit
 * status 0 when it ran; 1 on a start-up error (nothing energised); 3 when a fault
 * latched; 2 on a usage error. Arguments containing ":=" (roslaunch's __name:=, __log:=
 * and remappings) are skipped.
 */
#define _GNU_SOURCE
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../../bench/bench_common.h"
#include "cli.h"
#include "maglev/app/calibrate.h"
#include "maglev/app/command.h"
#include "maglev/app/heat_memory.h"
#include "maglev/app/request.h"
#include "maglev/hw_socketcan.h"
#include "maglev/lat_hist.h"

static volatile sig_atomic_t g_stop;
static void on_signal(int sig)
{
	(void)sig;
	g_stop = 1;
}

static void sleep_s(double s)
{
	struct timespec ts = {(time_t)s, (long)((s - floor(s)) * 1e9)};
	nanosleep(&ts, NULL);
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_headless [OPTION]...\n"
		"\n"
		"The bench server's core without ROS: the node's real-time loop, controller and\n"
		"backends. Levitates, holds for --duration, lands, prints a status line every\n"
		"--status-period and a summary (\"headless: ...\", \"headless-json: {...}\").\n"
		"\n"
		"  --dir DIR             the package: urdf/ and config/ (default: %s)\n"
		"  --backend NAME        %s (default: sim)\n"
		"  --interface IF        CAN interface of the socketcan backend (default: can/interface\n"
		"                        of config/can.yaml)\n"
		"  --layout fd|classic   CAN frame layout (default: can/layout of config/can.yaml)\n"
		"  --rate-hz HZ          loop rate, Hz (default: loop/rate_hz of config/controller.yaml)\n"
		"  --duration S          run for S seconds from the start, s (default: 10)\n"
		"  --hold-from S         the summary's hold error from S s after the start, s\n"
		"                        (default: 3)\n"
		"  --levitate-after S    ask for the lift-off S s after the start, s (default: 0)\n"
		"  --no-levitate         do not lift off (default: lift off)\n"
		"  --no-land             exit with the platform up, as if killed, without landing\n"
		"                        (default: land at the end)\n"
		"  --coil-temp-file FILE start the coils' temperature estimate from FILE, cooled\n"
		"                        since it was saved, and keep it there every 0.1 s and at\n"
		"                        the end (app/heat_memory.h; a missing FILE: from\n"
		"                        rig/winding/start_c) (default: none)\n"
		"  --rt-priority P       the loop thread's SCHED_FIFO priority, 0: normal scheduling\n"
		"                        (default: loop/rt_priority of config/controller.yaml)\n"
		"  --status-period S     a status line every S seconds, s (default: 1)\n"
		"  --plant field|paper   the simulated plant and the controller's model (default: field)\n"
		"  --plugin NAME|PATH    hold with a controller plug-in (docs/controllers.md): a bare\n"
		"                        name is the package's maglev_NAME.so beside this program,\n"
		"                        e.g. example_pid (default: the bench's own controller)\n"
		"  --plugin-set KEY=NUMBER  one of the plug-in's parameters, e.g.\n"
		"                        example_pid/bandwidth_trans_hz=10 (default: its own)\n"
		"  --calibration FILE    a calibration of this rig (maglev_calibrate; refused when made\n"
		"                        for another description) (default: none)\n"
		"  --latency-file FILE   write the loop thread's wake-up latencies from --hold-from\n"
		"                        to the end as a histogram, one \"us count\" line per 1 us\n"
		"                        bin (the summary gives p50, p99, max) (default: none)\n"
		"  --set KEY=VALUE       any parameter of the controller/, ctl_model/, sim/, loop/ or\n"
		"                        can/ tables in its units, within its range, e.g.\n"
		"                        --set can/startup_timeout_s=30; repeatable, up to 32\n"
		"                        (default: config/*.yaml)\n"
		"  -h, --help            print this text and exit\n"
		"  --version             print the version and exit\n"
		"\n"
		"Arguments containing \":=\" (roslaunch's __name:=, __log:=, remappings) are skipped.\n"
		"Exit status: 0 it ran; 1 a start-up error (nothing energised); 2 a usage error; 3 a\n"
		"fault latched; 4 the lift-off was refused (the reason is printed: a hot coil, ...).\n",
		MAGLEV_SOURCE_DIR, bench_backend_names());
}

/* The wall clock (the coil temperature file's time stamps: they outlive the process). */
static double wall_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_REALTIME, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void print_stats(const struct hw_socketcan_stats *s)
{
	printf(" | can: exchanges %llu rx %llu tx %llu dropped %llu groups %llu missed %llu "
	       "refused",
	       (unsigned long long)s->exchanges, (unsigned long long)s->frames_rx,
	       (unsigned long long)s->frames_tx, (unsigned long long)s->tx_dropped,
	       (unsigned long long)s->gap_groups, (unsigned long long)s->gap_missed);
	for (int k = 1; k < CAN_E_COUNT; k++)
		printf(" %s=%llu", can_error_name(k), (unsigned long long)s->rejected[k]);
	printf(" errframes");
	for (int c = 0; c < CANSOCK_ERR_CLASSES; c++)
		if (s->error_frames[c])
			printf(" %s=%llu", cansock_err_class_name(c),
			       (unsigned long long)s->error_frames[c]);
	printf(" hwfaults 0x%x", s->faults);
}

int main(int argc, char **argv)
{
	static struct bench_config b;
	static struct bench bench;
	const char *dir = MAGLEV_SOURCE_DIR, *backend = "sim", *iface = NULL, *layout = NULL;
	double duration = 10, hold_from = 3, rate = 0, status_period = 1, rt_prio = -1;
	const char *latency_file = NULL, *calibration = NULL;
	static struct lat_window lat;
	bool lat_started = false;
	double levitate_after = 0;
	int levitate = 1, land = 1, n_set = 0;
	const char *plant = "field", *heat_file = NULL, *plugin = NULL;
	const char *sets[32], *plugin_sets[32];
	int n_plugin_set = 0;
	char err[512];

	enum {
		OPT_DIR = CLI_OPT, OPT_BACKEND, OPT_INTERFACE, OPT_LAYOUT, OPT_RATE_HZ, OPT_DURATION,
		OPT_HOLD_FROM, OPT_LEVITATE_AFTER, OPT_STATUS_PERIOD, OPT_RT_PRIORITY, OPT_PLANT,
		OPT_SET, OPT_NO_LEVITATE, OPT_NO_LAND, OPT_COIL_TEMP_FILE, OPT_PLUGIN, OPT_PLUGIN_SET,
		OPT_LATENCY_FILE, OPT_CALIBRATION,
	};
	static const struct option options[] = {
		{"dir", required_argument, NULL, OPT_DIR},
		{"backend", required_argument, NULL, OPT_BACKEND},
		{"interface", required_argument, NULL, OPT_INTERFACE},
		{"layout", required_argument, NULL, OPT_LAYOUT},
		{"rate-hz", required_argument, NULL, OPT_RATE_HZ},
		{"duration", required_argument, NULL, OPT_DURATION},
		{"hold-from", required_argument, NULL, OPT_HOLD_FROM},
		{"levitate-after", required_argument, NULL, OPT_LEVITATE_AFTER},
		{"status-period", required_argument, NULL, OPT_STATUS_PERIOD},
		{"rt-priority", required_argument, NULL, OPT_RT_PRIORITY},
		{"plant", required_argument, NULL, OPT_PLANT},
		{"set", required_argument, NULL, OPT_SET},
		{"no-levitate", no_argument, NULL, OPT_NO_LEVITATE},
		{"no-land", no_argument, NULL, OPT_NO_LAND},
		{"coil-temp-file", required_argument, NULL, OPT_COIL_TEMP_FILE},
		{"plugin", required_argument, NULL, OPT_PLUGIN},
		{"plugin-set", required_argument, NULL, OPT_PLUGIN_SET},
		{"latency-file", required_argument, NULL, OPT_LATENCY_FILE},
		{"calibration", required_argument, NULL, OPT_CALIBRATION},
		CLI_STD_OPTIONS,
		{0},
	};
	struct cli cli = {.prog = "maglev_headless", .usage = usage, .options = options,
			  .skip_ros_args = true};

	for (int o; (o = cli_next(&cli, argc, argv)) != -1;) {
		const char *v = optarg;
		switch (o) {
		case OPT_DIR: dir = v; break;
		case OPT_BACKEND: backend = v; break;
		case OPT_INTERFACE: iface = v; break;
		case OPT_LAYOUT: layout = v; break;
		case OPT_RATE_HZ: rate = bench_number("--rate-hz", v); break;
		case OPT_DURATION: duration = bench_number("--duration", v); break;
		case OPT_HOLD_FROM: hold_from = bench_number("--hold-from", v); break;
		case OPT_LATENCY_FILE: latency_file = v; break;
		case OPT_CALIBRATION: calibration = v; break;
		case OPT_LEVITATE_AFTER: levitate_after = bench_number("--levitate-after", v); break;
		case OPT_STATUS_PERIOD: status_period = bench_number("--status-period", v); break;
		case OPT_RT_PRIORITY: rt_prio = bench_number("--rt-priority", v); break;
		case OPT_PLANT:
			if (strcmp(v, "field") && strcmp(v, "paper"))
				cli_usage_error(&cli, "--plant: '%.32s' is not a plant (field or paper)", v);
			plant = v;
			break;
		case OPT_SET:
			if (n_set == 32)
				cli_usage_error(&cli, "--set: at most 32");
			sets[n_set++] = v;
			break;
		case OPT_NO_LEVITATE: levitate = 0; break;
		case OPT_NO_LAND: land = 0; break;
		case OPT_COIL_TEMP_FILE: heat_file = v; break;
		case OPT_PLUGIN: plugin = v; break;
		case OPT_PLUGIN_SET:
			if (n_plugin_set == 32)
				cli_usage_error(&cli, "--plugin-set: at most 32");
			plugin_sets[n_plugin_set++] = v;
			break;
		default: cli_usage_error(&cli, "no positional arguments ('%s' is one)", v);
		}
	}
	if (bench_backend_check(backend, err, sizeof(err)))
		cli_usage_error(&cli, "--backend: %s", err);
	bench_load(dir, &b);
	struct params_store *st = bench_store();
	if (iface && params_store_set(st, "can/interface", iface))
		cli_usage_error(&cli, "--interface: the parameter store is full or the name too long");
	if (layout && params_store_set(st, "can/layout", layout))
		cli_usage_error(&cli, "--layout: the parameter store is full or the name too long");
	bench_set_applies_can = true;
	bench_set_plant(&b, plant); /* first: a --set sim/plant or ctl_model/model overrides it */
	for (int k = 0; k < n_set; k++)
		bench_set_assignment(&b, sets[k]);
	/* through the tables, so their ranges apply */
	if (rate > 0)
		bench_set_double(&b, "loop/rate_hz", rate);
	if (rt_prio >= 0) /* (a whole number: the table's type refuses a fraction) */
		bench_set_double(&b, "loop/rt_priority", rt_prio);
	/* the hold is the plug-in's; its parameters its own (--plugin-set: the plug-in reads
	 * them, and refuses what it does not take) */
	static struct params_store plugin_store;
	params_store_init(&plugin_store);
	struct param_source plugin_src = params_store_source(&plugin_store);
	for (int k = 0; k < n_plugin_set; k++) {
		const char *eq = strchr(plugin_sets[k], '=');
		char key[96];
		if (!eq || eq == plugin_sets[k] || (size_t)(eq - plugin_sets[k]) >= sizeof(key) ||
		    !cli_is_decimal(eq + 1))
			cli_usage_error(&cli, "--plugin-set: '%.64s' is not KEY=NUMBER", plugin_sets[k]);
		snprintf(key, sizeof(key), "%.*s", (int)(eq - plugin_sets[k]), plugin_sets[k]);
		if (params_store_set(&plugin_store, key, eq + 1))
			cli_usage_error(&cli, "--plugin-set: the parameter store is full");
	}
	/* a calibration of this description (docs/calibration.md): refused with the reason,
	 * nothing energised, when made for another */
	if (calibration && calib_file_load(calibration, calib_description_hash(&b), b.rig.n_coils,
					   b.rig.n_sensors, &b.calib, err, sizeof(err))) {
		fprintf(stderr, "headless: not started, nothing energised: %s\n", err);
		return 1;
	}
	if (n_plugin_set && !plugin)
		cli_usage_error(&cli, "--plugin-set without --plugin");
	if (plugin) {
		char why[512];
		if (plugin_resolve(plugin, b.plugin_path, sizeof(b.plugin_path), why, sizeof(why)))
			cli_usage_error(&cli, "--plugin: %s", why);
		b.plugin_params = &plugin_src;
	}
	if (strcmp(backend, "sim")) {
		char why[512];
		struct param_source src = params_store_source(st);
		if (bench_config_load_params(&b, &src, backend, why, sizeof(why)) ||
		    bench_open(&bench, &b, why, sizeof(why))) {
			fprintf(stderr, "headless: not started, nothing energised: %s\n", why);
			return 1;
		}
		if (bench.note[0])
			fprintf(stderr, "warning: %s\n", bench.note);
	} else {
		bench_open_or_die(&bench, &b);
	}
	if (bench.can)
		printf("headless: socketcan backend on %s, %s layout, loop %.0f Hz, bus load %.1f %%\n",
		       b.can.interface, can_layout_name(b.can.layout), b.loop.rate_hz,
		       100 * hw_socketcan_bus_load(bench.can));
	else
		printf("headless: simulated rig, loop %.0f Hz\n", b.loop.rate_hz);
	if (bench.plugin_first >= 0)
		printf("headless: the hold is the plug-in %s's (%s)\n",
		       bench.plugins[bench.plugin_first].ops->name,
		       bench.plugins[bench.plugin_first].lib.path);
	fflush(stdout);
	struct maglev_loop *lp = bench.loop;
	struct hw_socketcan *can = bench.can;
	/* the coils' heat of the last run, cooled since (before the loop runs) */
	static struct heat_keeper heat;
	{
		char note[512], why[512];
		if (heat_keeper_open(&heat, heat_file, &bench, wall_s(), note, sizeof(note), why,
				     sizeof(why))) {
			fprintf(stderr, "headless: not started, nothing energised: --coil-temp-file %s\n",
				why);
			bench_close(&bench);
			return 1;
		}
		if (heat_file)
			printf("headless: %s\n", note[0] ? note
							  : "no coil temperature file yet: the coils "
							    "from rig/winding/start_c");
	}
	signal(SIGINT, on_signal);
	signal(SIGTERM, on_signal);
	{
		char why[160], warn[200];
		if (bench_start(&bench, why, sizeof(why), warn, sizeof(warn))) {
			fprintf(stderr, "headless: not started, nothing energised: %s\n", why);
			bench_close(&bench);
			return 1;
		}
	}
	bool rt_sched = false, mlocked = false;
	loop_realtime(lp, &rt_sched, &mlocked);
	if (rt_sched)
		printf("headless: the loop at SCHED_FIFO %d%s\n", b.loop.rt_priority,
		       mlocked ? ", memory locked" : "");
	else
		printf("headless: the loop at normal scheduling (no real-time priority granted)\n");
	fflush(stdout);
	struct bench_cmd cmd;
	if (bench_cmd_init(&cmd, lp))
		bench_die("loop", "could not make its command's lock");
	const double t0 = bench_now_s();
	bool levitate_sent = false, levitate_refused = false;
	double next_status = t0 + status_period, sum2[AX_COUNT] = {0}, maxe[AX_COUNT] = {0};
	long n_hold = 0;
	double hold_first_s = -1, hold_last_s = -1; /* since start, of the hold's samples */
	uint64_t hold_cycles_outside = 0;
	struct maglev_snapshot s;
	struct hw_socketcan_stats cs;
	memset(&cs, 0, sizeof(cs));
	uint32_t faults_seen = 0, hw_faults_seen = 0;
	/* the most deadlines the loop missed between two of these 5 ms polls since the lift-off
	 * was asked for: a burst of them is a stall of the whole loop (the machine took the CPU
	 * away), what the hardware-in-the-loop tests in an emulated guest must tell apart from
	 * a fault of the code */
	uint64_t overruns_prev = 0, overrun_burst = 0;
	bool have_prev = false;
	/* and the most in one status period (a sustained starvation, not one stall) */
	uint64_t overruns_period_start = 0, overrun_period_max = 0;
	while (!g_stop && bench_now_s() - t0 < duration) {
		sleep_s(0.005);
		if (levitate && !levitate_sent && bench_now_s() - t0 >= levitate_after) {
			/* as the services do (request.h): refused with a reason, or taken */
			char msg[REQ_MESSAGE_MAX];
			levitate_refused = !req_run(REQ_LEVITATE, &bench, &cmd, &req_wall_clock, msg);
			printf("headless: levitate: %s\n", msg);
			fflush(stdout);
			levitate_sent = true;
		}
		if (!loop_snapshot(lp, &s))
			continue;
		{
			char why[512];
			if (heat_keeper_step(&heat, &b.rig, &s, bench_now_s(), wall_s(), false, why,
					     sizeof(why)) &&
			    heat.errors == 1)
				fprintf(stderr, "warning: --coil-temp-file: %s\n", why);
		}
		faults_seen |= s.faults;
		hw_faults_seen |= s.hw_faults;
		if (levitate_sent && have_prev && s.overruns - overruns_prev > overrun_burst)
			overrun_burst = s.overruns - overruns_prev;
		overruns_prev = s.overruns;
		have_prev = levitate_sent;
		if (bench_now_s() - t0 >= hold_from && !lat_started) {
			loop_latency_take(lp, LOOP_LATENCY_WAKE, &lat); /* (the start-up's: dropped) */
			lat_started = true;
		}
		if (bench_now_s() - t0 >= hold_from && s.mode == CTL_HOLD) {
			if (hold_first_s < 0)
				hold_first_s = bench_now_s() - t0;
			hold_last_s = bench_now_s() - t0;
			for (int a = 0; a < AX_COUNT; a++) {
				double e = s.pose[a] - s.goal[a];
				sum2[a] += e * e;
				maxe[a] = fmax(maxe[a], fabs(e));
			}
			n_hold++;
		} else if (bench_now_s() - t0 >= hold_from) {
			hold_cycles_outside++;
		}
		if (bench_now_s() >= next_status) {
			next_status += status_period;
			if (levitate_sent && s.overruns - overruns_period_start > overrun_period_max)
				overrun_period_max = s.overruns - overruns_period_start;
			overruns_period_start = s.overruns;
			printf("t=%5.1f s mode %-8s z %+8.2f um err x %+7.2f y %+7.2f z %+7.2f um "
			       "faults 0x%x hw 0x%x overruns %llu burst %llu/%llu excluded 0x%x",
			       bench_now_s() - t0, ctl_mode_name(s.mode), 1e6 * s.pose[2],
			       1e6 * s.err[0], 1e6 * s.err[1], 1e6 * s.err[2], s.faults, s.hw_faults,
			       (unsigned long long)s.overruns, (unsigned long long)overrun_burst,
			       (unsigned long long)overrun_period_max, s.est_excluded_mask);
			if (can && hw_socketcan_stats(can, &cs))
				print_stats(&cs);
			printf("\n");
			fflush(stdout);
		}
	}
	if (!land) { /* as if killed: the platform stays up, the amplifiers' watchdog acts */
		printf("headless: exiting without landing\n");
		fflush(stdout);
		_exit(0);
	}
	/* the wake-up latency from --hold-from on, before the landing */
	loop_latency_take(lp, LOOP_LATENCY_WAKE, &lat);
	if (!lat_started)
		lat.samples = 0;
	if (latency_file) {
		FILE *f = fopen(latency_file, "w");
		if (!f) {
			fprintf(stderr, "warning: --latency-file %s: cannot write it\n", latency_file);
		} else {
			fprintf(f, "# maglev_headless: the loop thread's wake-up latency, %.0f Hz, "
				   "1 us bins: us count\n", b.loop.rate_hz);
			for (uint32_t k = 0; k < lat.n_bins; k++)
				fprintf(f, "%u %u\n", k, lat.counts[k]);
			fclose(f);
		}
	}
	if (!req_shutdown_land(&bench, &cmd, &req_wall_clock))
		fprintf(stderr, "warning: the landing did not finish in %.1f s; the coils are "
				"switched off\n", req_shutdown_land_timeout_s(&bench));
	loop_snapshot(lp, &s);
	{
		char why[512];
		if (heat_keeper_step(&heat, &b.rig, &s, bench_now_s(), wall_s(), true, why,
				     sizeof(why)))
			fprintf(stderr, "warning: --coil-temp-file: %s\n", why);
	}
	if (can)
		hw_socketcan_stats(can, &cs);
	printf("headless: hold samples %ld (outside hold %llu), estimated error RMS x %.3f y %.3f "
	       "z %.3f um roll %.3f pitch %.3f yaw %.3f urad, max x %.3f y %.3f z %.3f um, "
	       "faults 0x%x hw 0x%x, final mode %s, overruns %llu",
	       n_hold, (unsigned long long)hold_cycles_outside,
	       1e6 * sqrt(sum2[0] / (n_hold ? n_hold : 1)), 1e6 * sqrt(sum2[1] / (n_hold ? n_hold : 1)),
	       1e6 * sqrt(sum2[2] / (n_hold ? n_hold : 1)), 1e6 * sqrt(sum2[3] / (n_hold ? n_hold : 1)),
	       1e6 * sqrt(sum2[4] / (n_hold ? n_hold : 1)), 1e6 * sqrt(sum2[5] / (n_hold ? n_hold : 1)),
	       1e6 * maxe[0], 1e6 * maxe[1], 1e6 * maxe[2], faults_seen, hw_faults_seen,
	       ctl_mode_name(s.mode), (unsigned long long)s.overruns);
	if (can)
		print_stats(&cs);
	if (lat.samples)
		printf(", wake-up latency over %llu cycles p50 %.0f us p99 %.0f us max %.1f us",
		       (unsigned long long)lat.samples, 1e6 * lat.p50_s, 1e6 * lat.p99_s,
		       1e6 * lat.max_s);
	if (s.plugin_name[0])
		printf(", plug-in %s %s, %llu cycles, %llu limited, %llu clamped, %llu late, %llu "
		       "take-overs",
		       s.plugin_name, s.plugin_running ? "running" : ctl_plugin_stop_name(s.plugin_stopped),
		       (unsigned long long)s.plugin_cycles, (unsigned long long)s.plugin_limited,
		       (unsigned long long)s.plugin_clamped, (unsigned long long)s.plugin_late,
		       (unsigned long long)s.plugin_takeovers);
	printf("\n");
	/* the same, for scripts (test/vm/hil_test.py) */
	/* start_mono_s, hold_*_mono_s: CLOCK_MONOTONIC, the emulator's log clock (mono_s) */
	printf("headless-json: {\"hold_samples\": %ld, \"hold_s\": %.3f, \"outside_hold\": %llu, "
	       "\"start_mono_s\": %.6f, \"hold_first_mono_s\": %.6f, \"hold_last_mono_s\": %.6f, "
	       "\"rms\": [",
	       n_hold, hold_first_s >= 0 ? hold_last_s - hold_first_s : 0.0,
	       (unsigned long long)hold_cycles_outside, t0, hold_first_s >= 0 ? t0 + hold_first_s : 0.0,
	       hold_first_s >= 0 ? t0 + hold_last_s : 0.0);
	for (int a = 0; a < AX_COUNT; a++)
		printf("%s%.6g", a ? ", " : "", sqrt(sum2[a] / (n_hold ? n_hold : 1)));
	printf("], \"max\": [");
	for (int a = 0; a < AX_COUNT; a++)
		printf("%s%.6g", a ? ", " : "", maxe[a]);
	printf("], \"faults\": %u, \"hw_faults\": %u, \"final_mode\": \"%s\", \"overruns\": %llu, "
	       "\"overrun_burst\": %llu, \"overruns_period_max\": %llu, \"excluded\": %u, "
	       "\"rejected_solutions\": %llu",
	       faults_seen, hw_faults_seen, ctl_mode_name(s.mode), (unsigned long long)s.overruns,
	       (unsigned long long)overrun_burst, (unsigned long long)overrun_period_max,
	       s.est_excluded_mask,
	       (unsigned long long)s.est_rejected_solutions);
	if (s.plugin_name[0])
		printf(", \"plugin\": {\"name\": \"%s\", \"running\": %s, \"stopped\": \"%s\", "
		       "\"cycles\": %llu, \"limited\": %llu, \"clamped\": %llu, \"late\": %llu, "
		       "\"takeovers\": %llu}",
		       s.plugin_name, s.plugin_running ? "true" : "false",
		       ctl_plugin_stop_name(s.plugin_stopped), (unsigned long long)s.plugin_cycles,
		       (unsigned long long)s.plugin_limited, (unsigned long long)s.plugin_clamped,
		       (unsigned long long)s.plugin_late, (unsigned long long)s.plugin_takeovers);
	if (can) {
		printf(", \"can\": {\"exchanges\": %llu, \"frames_rx\": %llu, \"frames_tx\": %llu, "
		       "\"tx_dropped\": %llu, \"gap_groups\": %llu, \"gap_missed\": %llu, "
		       "\"recoveries\": %llu, \"rejected\": {",
		       (unsigned long long)cs.exchanges, (unsigned long long)cs.frames_rx,
		       (unsigned long long)cs.frames_tx, (unsigned long long)cs.tx_dropped,
		       (unsigned long long)cs.gap_groups, (unsigned long long)cs.gap_missed,
		       (unsigned long long)cs.recoveries);
		for (int k = 1; k < CAN_E_COUNT; k++)
			printf("%s\"%s\": %llu", k > 1 ? ", " : "", can_error_name(k),
			       (unsigned long long)cs.rejected[k]);
		printf("}, \"error_frames\": {");
		for (int c = 0; c < CANSOCK_ERR_CLASSES; c++)
			printf("%s\"%s\": %llu", c ? ", " : "", cansock_err_class_name(c),
			       (unsigned long long)cs.error_frames[c]);
		printf("}}");
	}
	printf("}\n");
	fflush(stdout);
	bench_close(&bench);
	bench_cmd_destroy(&cmd);
	return faults_seen ? 3 : levitate_refused ? 4 : 0;
}
