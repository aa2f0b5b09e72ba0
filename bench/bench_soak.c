/* bench_soak.c - the soak benchmark: the real-time loop thread on the simulated rig for an
 * hour (by default) at 5 kHz, a new goal every second, and what a long run does to it.
 *
 *   maglev_bench_soak [OPTION]...   (maglev_bench_soak --help: every option, unit, default)
 *
 * The loop runs as the node runs it (its own thread, SCHED_FIFO when permitted, memory
 * locked); this program is the node's place: it posts goals and reads snapshots every
 * 2 ms. Goals cycle through poses within the workspace (0.5 mm and 5 mrad steps, every axis).
 * Per report period (60 s) it prints one line: the resident memory (VmRSS), the cycles run,
 * missed deadlines, the largest wake-up latency (from the loop's histogram), the largest
 * true pose error from the goal once settled (from 0.3 s after each goal until the next),
 * and at the end a summary line "soak: ..." and "soak-json: {...}".
 *
 * Not a test and not in CI (an hour): rerun it and compare with docs/reliability.md.
 */
#define _GNU_SOURCE
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../src/tools/cli.h"
#include "bench_common.h"

static volatile sig_atomic_t g_stop;
static void on_signal(int sig)
{
	(void)sig;
	g_stop = 1;
}

/* Resident memory of this process, kB (VmRSS of /proc/self/status); -1 if unknown. */
static long rss_kb(void)
{
	char line[256];
	long kb = -1;
	FILE *f = fopen("/proc/self/status", "r");
	while (f && fgets(line, sizeof(line), f))
		if (sscanf(line, "VmRSS: %ld kB", &kb) == 1)
			break;
	if (f)
		fclose(f);
	return kb;
}

/* The upper edge of the highest histogram bin that gained counts, us (bin k < 16 holds
 * latencies below 2^k us; the last one everything from 32 ms up: reported as 65536). */
static double hist_max_us(const uint64_t now[], const uint64_t before[])
{
	for (int k = LOOP_LATENCY_BINS - 1; k >= 0; k--)
		if (now[k] > before[k])
			return (double)(1u << k);
	return 0.0;
}

static void sleep_s(double s)
{
	struct timespec ts = {(time_t)s, (long)((s - floor(s)) * 1e9)};
	nanosleep(&ts, NULL);
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_bench_soak [OPTION]...\n"
		"\n"
		"The soak benchmark: the real-time loop thread on the simulated rig, a new goal every\n"
		"--goal-period through every axis (0.5 mm, 5 mrad, out and back); per report period\n"
		"the resident memory, missed deadlines, the largest wake-up latency and settled pose\n"
		"error; at the end \"soak: ...\" and \"soak-json: {...}\" (docs/reliability.md).\n"
		"\n"
		"  --dir DIR             the package: urdf/ and config/ (default: .)\n"
		"  --duration S          run for S seconds, above 0, s (default: 3600)\n"
		"  --rate-hz HZ          loop rate, Hz, within loop/rate_hz's range (default: 5000)\n"
		"  --plant field|paper   the simulated plant and the controller's model (default: field)\n"
		"  --goal-period S       a new goal every S seconds, at least 0.5, s (default: 1)\n"
		"  --report-period S     a report line every S seconds, above 0, s (default: 60)\n"
		"  -h, --help            print this text and exit\n"
		"  --version             print the version and exit\n"
		"\n"
		"Exit status: 0 done; 1 the bench or its loop thread does not start; 2 a usage error.\n");
}

int main(int argc, char **argv)
{
	static struct bench_config b;
	static struct bench bench;
	const char *dir = ".";
	double duration = 3600, rate = 5000, goal_period = 1.0, report_period = 60;
	const char *plant = "field";
	enum {
		OPT_DIR = CLI_OPT, OPT_DURATION, OPT_RATE_HZ, OPT_GOAL_PERIOD, OPT_REPORT_PERIOD,
		OPT_PLANT,
	};
	static const struct option options[] = {
		{"dir", required_argument, NULL, OPT_DIR},
		{"duration", required_argument, NULL, OPT_DURATION},
		{"rate-hz", required_argument, NULL, OPT_RATE_HZ},
		{"goal-period", required_argument, NULL, OPT_GOAL_PERIOD},
		{"report-period", required_argument, NULL, OPT_REPORT_PERIOD},
		{"plant", required_argument, NULL, OPT_PLANT},
		CLI_STD_OPTIONS,
		{0},
	};
	struct cli cli = {.prog = "maglev_bench_soak", .usage = usage, .options = options};

	for (int o; (o = cli_next(&cli, argc, argv)) != -1;) {
		const char *v = optarg;
		switch (o) {
		case OPT_DIR: dir = v; break;
		case OPT_DURATION: duration = bench_number("--duration", v); break;
		case OPT_RATE_HZ: rate = bench_number("--rate-hz", v); break;
		case OPT_GOAL_PERIOD: goal_period = bench_number("--goal-period", v); break;
		case OPT_REPORT_PERIOD: report_period = bench_number("--report-period", v); break;
		case OPT_PLANT:
			if (strcmp(v, "field") && strcmp(v, "paper"))
				cli_usage_error(&cli, "--plant: '%.32s' is not a plant (field or paper)", v);
			plant = v;
			break;
		default: cli_usage_error(&cli, "no positional arguments ('%s' is one)", v);
		}
	}
	if (!(goal_period >= 0.5) || !(report_period > 0) || !(duration > 0))
		cli_usage_error(&cli, "--goal-period at least 0.5 s, the periods and duration > 0");
	bench_load(dir, &b);
	bench_set_double(&b, "loop/rate_hz", rate);
	bench_set_plant(&b, plant);
	bench_open_or_die(&bench, &b);
	struct maglev_loop *lp = bench.loop;
	signal(SIGINT, on_signal);
	signal(SIGTERM, on_signal);
	if (loop_start(lp))
		bench_die("loop", "could not start the thread");
	bool rt = false, locked = false;
	loop_realtime(lp, &rt, &locked);
	printf("soak: %s plant, loop %.0f Hz, %s, memory %s, %.0f s, a goal every %.1f s\n",
	       plant, b.loop.rate_hz,
	       rt ? "SCHED_FIFO" : "normal scheduling (no rtprio)", locked ? "locked" : "not locked",
	       duration, goal_period);
	fflush(stdout);

	/* the goals: every axis in turn, out and back (0.5 mm, 5 mrad), within the workspace */
	static const double step[AX_COUNT] = {5e-4, 5e-4, 5e-4, 5e-3, 5e-3, 5e-3};
	struct ctl_command cmd = {0};
	struct maglev_snapshot s, s_report;
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(lp, &cmd);
	const double t0 = bench_now_s();
	double next_goal = t0 + 3.0, next_report = t0 + report_period, goal_t = -1;
	long goals = 0, report_no = 0;
	double err_m = 0, err_rad = 0, all_err_m = 0, all_err_rad = 0;
	long rss0 = -1, rss_max = 0, rss_first = -1;
	uint64_t overruns_max_period = 0;
	double lat_max_us = 0;
	bool have_report = false, lost_hold = false;
	uint32_t faults = 0;
	while (!g_stop && bench_now_s() - t0 < duration) {
		sleep_s(0.002);
		const double now = bench_now_s();
		if (now >= next_goal) {
			next_goal += goal_period;
			const int a = (int)((goals / 2) % AX_COUNT);
			cmd.goal_seq++;
			memset(cmd.goal, 0, sizeof(cmd.goal));
			cmd.goal[a] = goals % 2 == 0 ? step[a] : 0.0;
			loop_post(lp, &cmd);
			goal_t = now;
			goals++;
		}
		if (!loop_snapshot(lp, &s))
			continue;
		faults |= s.faults;
		if (!have_report) {
			s_report = s;
			have_report = true;
			rss0 = rss_kb();
		}
		if (goals > 0 && s.mode != CTL_HOLD)
			lost_hold = true;
		if (goal_t > 0 && now - goal_t > 0.3 && s.mode == CTL_HOLD) {
			for (int a = 0; a < AX_COUNT; a++) {
				const double e = fabs(s.truth_pose[a] - s.goal[a]);
				if (a < 3 && e > err_m)
					err_m = e;
				if (a >= 3 && e > err_rad)
					err_rad = e;
			}
		}
		if (now >= next_report) {
			next_report += report_period;
			report_no++;
			const long rss = rss_kb();
			if (rss_first < 0)
				rss_first = rss;
			if (rss > rss_max)
				rss_max = rss;
			const uint64_t ov = s.overruns - s_report.overruns;
			const double lat = hist_max_us(s.wake_latency_hist, s_report.wake_latency_hist);
			if (ov > overruns_max_period)
				overruns_max_period = ov;
			if (lat > lat_max_us)
				lat_max_us = lat;
			printf("t=%6.0f s rss %ld kB cycles %llu overruns %llu (this period %llu) "
			       "wake latency < %.0f us, settled error %.3f um %.2f urad, mode %s, "
			       "faults 0x%x, goals %ld\n",
			       now - t0, rss, (unsigned long long)s.cycle,
			       (unsigned long long)s.overruns, (unsigned long long)ov, lat, 1e6 * err_m,
			       1e6 * err_rad, ctl_mode_name(s.mode), s.faults, goals);
			fflush(stdout);
			all_err_m = fmax(all_err_m, err_m);
			all_err_rad = fmax(all_err_rad, err_rad);
			err_m = err_rad = 0;
			s_report = s;
		}
	}
	all_err_m = fmax(all_err_m, err_m);
	all_err_rad = fmax(all_err_rad, err_rad);
	loop_snapshot(lp, &s);
	const double ran = bench_now_s() - t0;
	cmd.request_seq++;
	cmd.request = CTL_REQ_LAND;
	loop_post(lp, &cmd);
	for (int i = 0; i < 1000 && !(loop_snapshot(lp, &s_report) && s_report.mode == CTL_IDLE); i++)
		sleep_s(0.005);
	loop_stop(lp);
	const long rss_end = rss_kb();
	printf("soak: ran %.0f s, %llu cycles, %ld goals, overruns %llu (%.4f %%; most in one "
	       "period %llu), wake latency < %.0f us, settled error max %.3f um %.2f urad, "
	       "hold kept: %s, faults 0x%x, rss start %ld kB, first report %ld kB, max %ld kB, "
	       "end %ld kB\n",
	       ran, (unsigned long long)s.cycle, goals, (unsigned long long)s.overruns,
	       100.0 * (double)s.overruns / (double)(s.cycle ? s.cycle : 1),
	       (unsigned long long)overruns_max_period, lat_max_us, 1e6 * all_err_m,
	       1e6 * all_err_rad, lost_hold ? "no" : "yes", faults, rss0, rss_first, rss_max,
	       rss_end);
	printf("soak-json: {\"s\": %.0f, \"cycles\": %llu, \"goals\": %ld, \"overruns\": %llu, "
	       "\"overruns_period_max\": %llu, \"wake_latency_us_below\": %.0f, "
	       "\"settled_error_m\": %.4g, \"settled_error_rad\": %.4g, \"hold_kept\": %s, "
	       "\"faults\": %u, \"rss_kb\": [%ld, %ld, %ld, %ld]}\n",
	       ran, (unsigned long long)s.cycle, goals, (unsigned long long)s.overruns,
	       (unsigned long long)overruns_max_period, lat_max_us, all_err_m, all_err_rad,
	       lost_hold ? "false" : "true", faults, rss0, rss_first, rss_max, rss_end);
	bench_close(&bench);
	return 0;
}
