/* maglev_calibrate.c - calibrate the rig against its description (issue 18): the landed
 * readings, a lift-off, a multisine on the hold's currents (one frequency per coil), a
 * landing, then the fit (calib.h) and the calibration file (--out, YAML).
 *
 *   maglev_calibrate --out FILE [OPTION]...   (--help: every option, unit, default)
 *
 * On the simulated rig the loop is stepped (faster than real time) unless --realtime;
 * on the socketcan backend it runs in its thread, in real time. Ctrl-C (or SIGTERM) ends
 * the run in a controlled landing. Exit status 0 when the file was written; 1 when the
 * run or the fit failed (landed); 2 on a usage error.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../../bench/bench_common.h"
#include "cli.h"
#include "maglev/app/calibrate.h"
#include "maglev/app/command.h"
#include "maglev/rec_ring.h"

static volatile sig_atomic_t g_abort;
static void on_signal(int sig)
{
	(void)sig;
	g_abort = 1;
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_calibrate --out FILE [OPTION]...\n"
		"\n"
		"Calibrates the rig against its description (docs/calibration.md): reads the gap\n"
		"sensors landed, lifts off, adds a multisine to the hold's currents (coil j at\n"
		"F0 + j DF Hz), holds at poses displaced either way along each axis, lands, fits\n"
		"each coil's current-to-acceleration scale, the centre of mass, the stiffness and\n"
		"the sensors' gains and offsets, with their sigmas, and writes FILE (YAML).\n"
		"About 19 s of rig time; on the simulated rig the loop is stepped, faster than real\n"
		"time. Ctrl-C lands.\n"
		"\n"
		"  --out FILE            the calibration file to write (required)\n"
		"  --dir DIR             the package: urdf/ and config/ (default: %s)\n"
		"  --backend NAME        %s (default: sim)\n"
		"  --interface IF        CAN interface of the socketcan backend (default: can/interface\n"
		"                        of config/can.yaml)\n"
		"  --plant field|paper   the simulated plant and the controller's model (default: field)\n"
		"  --set KEY=VALUE       a controller/, ctl_model/, sim/ or loop/ parameter, e.g. the\n"
		"                        simulated rig's hidden truth,\n"
		"                        --set sim/deviation/sensor_offset_m=[0,2e-5,0,0,0,0,0,0]\n"
		"  --window S            the lock-in's window, s; F0 and DF whole multiples of 1/S\n"
		"                        (default: 4)\n"
		"  --f0 HZ               coil 0's frequency, Hz (default: 40)\n"
		"  --df HZ               the step between coils' frequencies, Hz (default: 1)\n"
		"  --amplitude FRACTION  each coil's amplitude, of its current limit, 0 to 0.25\n"
		"                        (default: 0.1)\n"
		"  --pose-step M,RAD     the pose holds' displacement along x, y, z (20 um to 0.5 mm)\n"
		"                        and about roll, pitch, yaw (0.5 to 10 mrad); 0,0: none,\n"
		"                        the stiffness not identified (default: 0.0003,0.006)\n"
		"  --realtime            on the simulated rig: run the loop in its thread, in real time\n"
		"                        (default: stepped)\n"
		"  --quiet               no progress lines (default: a line per phase)\n"
		"  -h, --help            print this text and exit\n"
		"  --version             print the version and exit\n"
		"\n"
		"Exit status: 0 the file was written; 1 the run or the fit failed (the platform\n"
		"landed); 2 a usage error.\n",
		MAGLEV_SOURCE_DIR, bench_backend_names());
}

/* A running loop's every cycle, through the recorder's ring (rec_ring.h): the lock-in
 * needs each cycle's readings and currents, and polling the published snapshot misses
 * cycles whenever the tool is scheduled late (in the CAN guest it missed enough for the
 * window to outlast its excitation). 8192 cycles: 4 s at 2 kHz, drained every quarter
 * period. */
#define RING_CYCLES 8192
static struct rec_sample ring_slots[RING_CYCLES];
static struct rec_ring ring;

struct io_ctx {
	struct bench *bench;
	bool stepped;
	uint64_t dropped;
	bool quiet;
	char last_phase[32];
	int last_pct;
};

/* Stepped: one cycle, then its snapshot. Running: the oldest cycle in the ring, its
 * readings, currents, pose, reference, goal, mode, faults and whether it was excited; the
 * rest (the excitation's number, the counters) from the newest snapshot. A cycle the
 * ring dropped (the tool fell 4 s behind) ends the run: the lock-ins need every cycle's
 * currents. */
static int next(void *ctx, struct maglev_snapshot *s)
{
	struct io_ctx *io = ctx;
	if (io->stepped) {
		loop_cycle(io->bench->loop);
		return bench_snapshot(io->bench->loop, s) ? 0 : MAGLEV_EIO;
	}
	const double period = loop_period_s(io->bench->loop);
	const double t0 = bench_now_s();
	for (;;) {
		const struct rec_sample *r;
		if (atomic_load(&ring.dropped) != io->dropped) {
			fprintf(stderr, "calibrate: the tool fell behind the loop by more than %d "
					"cycles\n", RING_CYCLES);
			return MAGLEV_EIO;
		}
		/* (a snapshot read that kept meeting the loop's write: again, after a pause) */
		if (rec_ring_peek(&ring, &r) > 0 && bench_snapshot(io->bench->loop, s)) {
			s->cycle = r->cycle;
			s->t_s = r->t_s;
			s->mode = r->mode;
			s->faults = r->faults;
			s->gap_valid_mask = r->gap_valid_mask;
			s->gap_stale = !!(r->flags & REC_GAPS_STALE);
			/* (the window starts its settling time after the first excited cycle) */
			s->exciting = !!(r->flags & REC_EXCITING);
			memcpy(s->gap_m, r->gap_m, sizeof(s->gap_m));
			/* (the pose holds wait for the reference to reach the goal: the same
			 * cycle's, or the averaging starts while the platform still moves) */
			memcpy(s->pose, r->pose, sizeof(s->pose));
			memcpy(s->vel, r->vel, sizeof(s->vel));
			memcpy(s->ref, r->ref, sizeof(s->ref));
			memcpy(s->goal, r->goal, sizeof(s->goal));
			memcpy(s->current_a, r->current_a, sizeof(s->current_a));
			memcpy(s->current_meas_a, r->current_meas_a, sizeof(s->current_meas_a));
			memcpy(s->truth_pose, r->truth_pose, sizeof(s->truth_pose));
			rec_ring_release(&ring, 1);
			return 0;
		}
		struct timespec ts = {0, (long)(0.25 * period * 1e9)};
		nanosleep(&ts, NULL);
		if (bench_now_s() - t0 > 1.0)
			return MAGLEV_ETIMEDOUT;
	}
}

static void progress(void *ctx, const char *phase, double fraction)
{
	struct io_ctx *io = ctx;
	const int pct = (int)(100.0 * fraction);
	if (io->quiet || (!strcmp(phase, io->last_phase) && pct < io->last_pct + 10))
		return;
	snprintf(io->last_phase, sizeof(io->last_phase), "%s", phase);
	io->last_pct = pct;
	printf("calibrate: [%3d %%] %s\n", pct, phase);
	fflush(stdout);
}

int main(int argc, char **argv)
{
	static struct bench_config b;
	static struct bench bench;
	const char *dir = MAGLEV_SOURCE_DIR, *backend = "sim", *iface = NULL, *out = NULL;
	const char *plant = "field", *sets[32];
	int n_set = 0, realtime = 0, quiet = 0;
	struct calib_plan plan;
	char err[512];

	calib_plan_default(&plan);
	enum {
		OPT_OUT = CLI_OPT, OPT_DIR, OPT_BACKEND, OPT_INTERFACE, OPT_PLANT, OPT_SET, OPT_WINDOW,
		OPT_F0, OPT_DF, OPT_AMPLITUDE, OPT_POSE_STEP, OPT_REALTIME, OPT_QUIET,
	};
	static const struct option options[] = {
		{"out", required_argument, NULL, OPT_OUT},
		{"dir", required_argument, NULL, OPT_DIR},
		{"backend", required_argument, NULL, OPT_BACKEND},
		{"interface", required_argument, NULL, OPT_INTERFACE},
		{"plant", required_argument, NULL, OPT_PLANT},
		{"set", required_argument, NULL, OPT_SET},
		{"window", required_argument, NULL, OPT_WINDOW},
		{"f0", required_argument, NULL, OPT_F0},
		{"df", required_argument, NULL, OPT_DF},
		{"amplitude", required_argument, NULL, OPT_AMPLITUDE},
		{"pose-step", required_argument, NULL, OPT_POSE_STEP},
		{"realtime", no_argument, NULL, OPT_REALTIME},
		{"quiet", no_argument, NULL, OPT_QUIET},
		CLI_STD_OPTIONS,
		{0},
	};
	struct cli cli = {.prog = "maglev_calibrate", .usage = usage, .options = options,
			  .skip_ros_args = true};
	for (int o; (o = cli_next(&cli, argc, argv)) != -1;) {
		const char *v = optarg;
		switch (o) {
		case OPT_OUT: out = v; break;
		case OPT_DIR: dir = v; break;
		case OPT_BACKEND: backend = v; break;
		case OPT_INTERFACE: iface = v; break;
		case OPT_PLANT:
			if (strcmp(v, "field") && strcmp(v, "paper"))
				cli_usage_error(&cli, "--plant: field or paper, not '%.32s'", v);
			plant = v;
			break;
		case OPT_SET:
			if (n_set == 32)
				cli_usage_error(&cli, "--set: at most 32");
			sets[n_set++] = v;
			break;
		case OPT_WINDOW: plan.window_s = bench_number("--window", v); break;
		case OPT_F0: plan.f0_hz = bench_number("--f0", v); break;
		case OPT_DF: plan.df_hz = bench_number("--df", v); break;
		case OPT_AMPLITUDE: plan.amp_fraction = bench_number("--amplitude", v); break;
		case OPT_POSE_STEP: {
			char m[64];
			const char *comma = strchr(v, ',');
			if (!comma || (size_t)(comma - v) >= sizeof(m))
				cli_usage_error(&cli, "--pose-step: M,RAD (e.g. 0.0003,0.006), not "
						      "'%.32s'", v);
			memcpy(m, v, (size_t)(comma - v));
			m[comma - v] = '\0';
			plan.pose_step_trans_m = bench_number("--pose-step", m);
			plan.pose_step_rot_rad = bench_number("--pose-step", comma + 1);
			break;
		}
		case OPT_REALTIME: realtime = 1; break;
		case OPT_QUIET: quiet = 1; break;
		default: cli_usage_error(&cli, "no positional arguments ('%s' is one)", v);
		}
	}
	if (!out)
		cli_usage_error(&cli, "--out FILE is required");
	if (bench_backend_check(backend, err, sizeof(err)))
		cli_usage_error(&cli, "--backend: %s", err);
	/* a Ctrl-C, a closed terminal or pipe from here on ends the run in a landing (before
	 * the lift-off: nothing is energised); a broken pipe is only a lost progress line */
	signal(SIGINT, on_signal);
	signal(SIGTERM, on_signal);
	signal(SIGHUP, on_signal);
	signal(SIGQUIT, on_signal);
	signal(SIGPIPE, SIG_IGN);
	bench_load(dir, &b);
	struct params_store *st = bench_store();
	if (iface && params_store_set(st, "can/interface", iface))
		cli_usage_error(&cli, "--interface: the name is too long");
	bench_set_applies_can = true;
	bench_set_plant(&b, plant);
	for (int k = 0; k < n_set; k++)
		bench_set_assignment(&b, sets[k]);
	/* the simulated rig measures its currents every cycle; the CAN rig every tenth exchange
	 * (AMP_STATUS), too seldom for a lock-in at 40-53 Hz: there the setpoints */
	plan.currents_commanded = strcmp(backend, "sim") != 0;
	if (calib_plan_check(&plan, b.rig.n_coils, b.loop.rate_hz, err, sizeof(err)))
		cli_usage_error(&cli, "the plan (--window, --f0, --df, --amplitude, --pose-step): %s",
				err);
	/* the file: written beside FILE and renamed onto it once complete, so that a run that
	 * fails leaves whatever was there; FILE itself must be a regular file or new (not a
	 * device, a directory, a link's target's stand-in) */
	struct stat sb;
	if (!lstat(out, &sb) && !S_ISREG(sb.st_mode))
		cli_usage_error(&cli, "--out %.200s: exists and is not a regular file", out);
	char tmp[1100];
	if (snprintf(tmp, sizeof(tmp), "%s.tmp-%ld", out, (long)getpid()) >= (int)sizeof(tmp))
		cli_usage_error(&cli, "--out: too long a path");
	const bool stepped = !strcmp(backend, "sim") && !realtime;
	if (!stepped) { /* every cycle through the ring (next()) */
		rec_ring_init(&ring, ring_slots, RING_CYCLES);
		atomic_store(&ring.enabled, true);
		b.rec = &ring;
	}
	if (strcmp(backend, "sim")) {
		struct param_source src = params_store_source(st);
		if (bench_config_load_params(&b, &src, backend, err, sizeof(err)) ||
		    bench_open(&bench, &b, err, sizeof(err))) {
			fprintf(stderr, "calibrate: not started, nothing energised: %s\n", err);
			return 1;
		}
	} else {
		if (stepped) { /* (nobody else steps it: no thread, so no real-time requests) */
			b.loop.rt_priority = 0;
			b.loop.lock_memory = 0;
			b.loop.cpu = -1;
		}
		bench_open_or_die(&bench, &b);
	}
	/* (made once the bench is open: a start-up that exits leaves nothing behind) */
	const int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
	FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
	if (!f) {
		fprintf(stderr, "maglev_calibrate: --out %.200s: cannot write beside it: %s\n", out,
			strerror(errno));
		bench_close(&bench);
		return 2;
	}
	if (g_abort) {
		fprintf(stderr, "calibrate: aborted before the lift-off, nothing energised\n");
		bench_close(&bench);
		fclose(f);
		remove(tmp);
		return 1;
	}
	if (!stepped) {
		char why[160], warn[200];
		if (bench_start(&bench, why, sizeof(why), warn, sizeof(warn))) {
			fprintf(stderr, "calibrate: not started, nothing energised: %s\n", why);
			bench_close(&bench);
			fclose(f);
			remove(tmp);
			return 1;
		}
		if (warn[0])
			fprintf(stderr, "calibrate: warning: %s\n", warn);
	}
	struct bench_cmd cmd;
	if (bench_cmd_init(&cmd, bench.loop))
		bench_die("loop", "could not make its command's lock");
	struct io_ctx ioc = {.bench = &bench, .stepped = stepped, .quiet = quiet, .last_pct = -100};
	struct calib_io io = {.ctx = &ioc, .next = next, .progress = progress, .abort = &g_abort};
	struct calib_fit fit;
	struct calib_report rep;
	const double wall0 = bench_now_s();
	int rc = calibrate_run(&bench, &cmd, &plan, &io, &fit, &rep, err, sizeof(err));
	const double wall_s = bench_now_s() - wall0;
	bench_cmd_destroy(&cmd);
	const uint64_t hash = calib_description_hash(&b);
	/* the bus's exchanges without a new gap group (the readings' lock-in leaves those
	 * cycles out: window_stale), for the record (a read that meets the loop's write: again;
	 * none: null) */
	struct hw_socketcan_stats cs = {0};
	bool have_cs = false;
	for (int k = 0; bench.can && !have_cs && k < 100; k++) {
		have_cs = hw_socketcan_stats(bench.can, &cs);
		if (!have_cs)
			nanosleep(&(struct timespec){0, 1000000}, NULL);
	}
	char cs_json[96] = "\"can_exchanges\": null, \"can_gap_missed\": null";
	if (have_cs)
		snprintf(cs_json, sizeof(cs_json), "\"can_exchanges\": %llu, \"can_gap_missed\": %llu",
			 (unsigned long long)cs.exchanges, (unsigned long long)cs.gap_missed);
	bench_close(&bench);
	if (rc) {
		fprintf(stderr, "calibrate: %s\n", err);
		fclose(f);
		remove(tmp);
		return 1;
	}
	char date[32];
	const time_t now = time(NULL);
	struct tm tm;
	gmtime_r(&now, &tm);
	strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%SZ", &tm);
	if (calib_write_yaml(f, &fit, &rep, hash, backend, date) || fflush(f) || fsync(fd) ||
	    fclose(f)) {
		fprintf(stderr, "calibrate: --out %s: could not be written: %s\n", out,
			strerror(errno));
		remove(tmp);
		return 1;
	}
	/* read back as a bench reads it: a value beyond what a bench loads (a stiffness 4.5
	 * times the model's) ends here, not at the bench's start-up */
	static struct calib_correction check;
	if (calib_file_load(tmp, hash, fit.n_coils, fit.n_sensors, &check, err, sizeof(err))) {
		fprintf(stderr, "calibrate: the fit found the rig beyond what a bench loads, so no "
				"file is written (the rig differs too much from its description: check "
				"it, or describe it anew): %s\n", err);
		remove(tmp);
		return 1;
	}
	if (rename(tmp, out)) {
		fprintf(stderr, "calibrate: --out %s: could not be written: %s\n", out,
			strerror(errno));
		remove(tmp);
		return 1;
	}
	if (fit.beyond_validated)
		fprintf(stderr, "calibrate: warning: a coil's scale is beyond %.2f .. %.2f, their "
				"mean beyond %.2f .. %.2f or the stiffness beyond %.2f .. %.2f: the rig "
				"differs from its description more than the simulated rigs the sigmas "
				"were measured on (docs/calibration.md); the values may be biased "
				"beyond them\n",
			CALIB_VALIDATED_SCALE_MIN, CALIB_VALIDATED_SCALE_MAX, CALIB_VALIDATED_MEAN_MIN,
			CALIB_VALIDATED_MEAN_MAX, CALIB_VALIDATED_STIFFNESS_MIN,
			CALIB_VALIDATED_STIFFNESS_MAX);
	if (fit.excite_clamped)
		fprintf(stderr, "calibrate: warning: the excitation was clamped at a coil's limit in "
				"%llu cycles: a smaller --amplitude\n",
			(unsigned long long)fit.excite_clamped);
	int n_acc = 0, n_off = 0, n_gain = 0, n_com = 0;
	double worst = 0.0;
	for (int j = 0; j < fit.n_coils; j++)
		if (isfinite(fit.coil_accel_scale[j])) {
			n_acc++;
			worst = fmax(worst, fabs(fit.coil_accel_scale[j] - 1.0));
		}
	for (int k = 0; k < fit.n_sensors; k++) {
		n_gain += isfinite(fit.sensor_gain[k]);
		n_off += isfinite(fit.sensor_offset_m[k]);
	}
	for (int i = 0; i < 3; i++)
		n_com += isfinite(fit.com_offset_m[i]);
	char stiff[64] = "the stiffness not identified", stiff_json[32] = "null";
	if (isfinite(fit.stiffness_scale)) {
		snprintf(stiff, sizeof(stiff), "the stiffness %.3f +- %.3f of the model's",
			 fit.stiffness_scale, fit.stiffness_scale_sigma);
		snprintf(stiff_json, sizeof(stiff_json), "%.6f", fit.stiffness_scale);
	}
	printf("calibrate: %.1f s of rig time (%.1f s of wall time); identified %d of %d coil "
	       "scales (largest correction %.1f %%), %d of 3 centre-of-mass axes, %d of %d "
	       "sensor gains, %d of %d offsets, %s; wrote %s\n",
	       rep.rig_time_s, wall_s, n_acc, fit.n_coils, 100.0 * worst, n_com, n_gain,
	       fit.n_sensors, n_off, fit.n_sensors, stiff, out);
	printf("calibrate-json: {\"rig_time_s\": %.3f, \"wall_s\": %.3f, \"coil_scales\": %d, "
	       "\"com_axes\": %d, \"sensor_gains\": %d, \"sensor_offsets\": %d, "
	       "\"largest_correction\": %.6f, \"stiffness_scale\": %s, "
	       "\"current_max_abs_a\": %.4f, \"description_hash\": \"%016llx\", "
	       "\"excite_start_s\": %.4f, \"window_stale\": %ld, %s}\n",
	       rep.rig_time_s, wall_s, n_acc, n_com, n_gain, n_off, worst,
	       stiff_json, rep.current_max_abs_a,
	       (unsigned long long)hash, rep.excite_start_s, rep.window_stale, cs_json);
	return 0;
}
