#define _POSIX_C_SOURCE 200809L
/* bench_calib_campaign.c - the calibration on many random simulated rigs (issue 18,
 * docs/calibration.md): each rig's hidden truth drawn within the ranges (coils
 * +-15 %, magnets +-5 %, mass +-10 %, centre of mass +-0.5 mm, sensor offsets +-20 um,
 * gains +-3 %), calibrated by the same run as maglev_calibrate (stepped), and every
 * identified value compared with that truth. One line per rig and a summary; exit 1 when a
 * rig misses a bound (accel scales 2 %, centre of mass 50 um, offsets 2 um).
 *
 *   build/core/maglev_bench_calib_campaign [RIGS [FIRST_SEED [--closed-loop]
 *                                           [--stiffness-scale S]]]   (20 1, S 1)
 *
 * --stiffness-scale S: every rig's stiffness S times its field's too (sim/stiffness_scale:
 * the paper's kind of model error, 5 Hz measured against 4.2 Hz), identified from the pose
 * holds (bound: 2 %).
 *
 * --closed-loop: each rig's closed loop too, without and with its calibration (the file
 * written and read back as the bench reads it): the hold's true pose against the commanded
 * one, a 1 mm step in x (settling to 2 % and overshoot, on the truth), the largest current,
 * and z's free vibration (released at 0.3 mm, as Fig. 10) against the frequency the
 * controller's model predicts (sqrt(K_zz / m)); the nominal rig's figures first.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_common.h"
#include "maglev/app/calibrate.h"
#include "maglev/app/health.h"
#include "maglev/freevib.h"

static int step_cycle(void *ctx, struct maglev_snapshot *s)
{
	struct bench *b = ctx;
	loop_cycle(b->loop);
	return bench_snapshot(b->loop, s) ? 0 : MAGLEV_EIO;
}

/* The closed loop's figures on an open bench (stepped). */
struct loop_figures {
	bool ok;
	double hold_trans_m, hold_rot_rad;   /* the largest |true - commanded| over the hold */
	double settle_s, overshoot;          /* the 1 mm step in x: to within 2 %, peak beyond */
	double current_max_a;
	double f_meas_hz, f_model_hz;        /* z released at 0.3 mm; the model's sqrt(K/m) */
	char why[200];                       /* !ok: where and how it ended */
};

static bool run_until(struct bench *b, struct maglev_snapshot *s, double t_end,
		      struct loop_figures *f)
{
	while (s->t_s < t_end) {
		loop_cycle(b->loop);
		if (!bench_snapshot(b->loop, s) || s->faults || s->mode != CTL_HOLD) {
			char names[96];
			health_fault_names(s->faults, names, sizeof(names));
			snprintf(f->why, sizeof(f->why), "at %.2f s: %s, faults %.96s", s->t_s,
				 ctl_mode_name(s->mode), names);
			return false;
		}
		f->current_max_a = fmax(f->current_max_a, s->current_max_abs_a);
	}
	return true;
}

static void closed_loop(struct bench *b, struct loop_figures *f)
{
	static double t[20000], z[20000];
	struct bench_cmd cmd;
	struct maglev_snapshot s;
	memset(f, 0, sizeof(*f));
	if (bench_cmd_init(&cmd, b->loop))
		return;
	bench_cmd_request(&cmd, CTL_REQ_LEVITATE);
	for (int k = 0; k < 20000; k++) {
		loop_cycle(b->loop);
		if (!bench_snapshot(b->loop, &s))
			goto out;
		if (s.mode == CTL_HOLD)
			break;
	}
	if (s.mode != CTL_HOLD) {
		snprintf(f->why, sizeof(f->why), "the lift-off did not reach hold");
		goto out;
	}
	if (!run_until(b, &s, s.t_s + 2.0, f))
		goto out;
	/* the hold, a second: true against commanded (the nominal pose) */
	const double t_hold = s.t_s + 1.0;
	double sum[AX_COUNT] = {0};
	long n = 0;
	while (s.t_s < t_hold) {
		if (!run_until(b, &s, s.t_s + 1e-9, f))
			goto out;
		for (int a = 0; a < AX_COUNT; a++)
			sum[a] += s.truth_pose[a] - s.goal[a];
		n++;
	}
	for (int a = 0; a < AX_COUNT; a++) {
		const double e = fabs(sum[a] / (double)n);
		if (a < 3)
			f->hold_trans_m = fmax(f->hold_trans_m, e);
		else
			f->hold_rot_rad = fmax(f->hold_rot_rad, e);
	}
	/* the 1 mm step in x */
	const double x0 = s.truth_pose[AX_X];
	double goal[AX_COUNT] = {1e-3, 0, 0, 0, 0, 0};
	bench_cmd_goal(&cmd, goal);
	const double t_step = s.t_s;
	double last_out = t_step, peak = 0.0;
	while (s.t_s < t_step + 3.0) {
		if (!run_until(b, &s, s.t_s + 1e-9, f))
			goto out;
		const double x = s.truth_pose[AX_X] - x0;
		peak = fmax(peak, x);
		if (fabs(x - 1e-3) > 0.02e-3)
			last_out = s.t_s;
	}
	f->settle_s = last_out - t_step;
	f->overshoot = (peak - 1e-3) / 1e-3;
	/* back, then z at 0.3 mm released: its free vibration */
	double up[AX_COUNT] = {0, 0, 3e-4, 0, 0, 0};
	bench_cmd_goal(&cmd, up);
	if (!run_until(b, &s, s.t_s + 3.0, f))
		goto out;
	bench_cmd_release(&cmd, 1u << AX_Z, 3.0, false);
	size_t m = 0;
	const double t_rel = s.t_s;
	while (s.t_s < t_rel + 2.5 && m < 20000) {
		loop_cycle(b->loop);
		if (!bench_snapshot(b->loop, &s) || s.faults) {
			char names[96];
			health_fault_names(s.faults, names, sizeof(names));
			snprintf(f->why, sizeof(f->why), "z released: faults %.96s", names);
			goto out;
		}
		if (s.released_mask & (1u << AX_Z)) {
			t[m] = s.t_s;
			z[m++] = s.truth_pose[AX_Z];
		}
	}
	struct freevib_result r;
	const struct lin_model *lin = &b->model.lin;
	if (freevib_estimate(t, z, m, lin->inertia[AX_Z], 0.0, &r)) {
		snprintf(f->why, sizeof(f->why), "z released: fewer than 4 turning points in %zu "
						 "samples", m);
		goto out;
	}
	f->f_meas_hz = r.f_natural_hz;
	f->f_model_hz = sqrt(lin->K[AX_Z][AX_Z] / lin->inertia[AX_Z]) / (2.0 * MAGLEV_PI);
	f->ok = true;
out:
	bench_cmd_destroy(&cmd);
}

static void print_figures(const char *what, const struct loop_figures *f)
{
	if (!f->ok) {
		printf("    %-22s the closed loop did not complete (%s)\n", what, f->why);
		return;
	}
	printf("    %-22s hold %6.2f um %7.2f urad | step settles %.3f s, overshoot %5.1f %% | "
	       "imax %.3f A | free z %.3f Hz, model %.3f Hz (measured %+.1f %%)\n",
	       what, 1e6 * f->hold_trans_m, 1e6 * f->hold_rot_rad, f->settle_s, 100 * f->overshoot,
	       f->current_max_a, f->f_meas_hz, f->f_model_hz,
	       100 * (f->f_meas_hz / f->f_model_hz - 1.0));
}

int main(int argc, char **argv)
{
	const int rigs = argc > 1 ? atoi(argv[1]) : 20;
	const uint64_t first = argc > 2 ? strtoull(argv[2], NULL, 10) : 1;
	bool loop_too = false;
	double stiffness = 1.0;
	for (int i = 3; i < argc; i++) {
		if (!strcmp(argv[i], "--closed-loop")) {
			loop_too = true;
		} else if (!strcmp(argv[i], "--stiffness-scale") && i + 1 < argc) {
			char *end;
			stiffness = strtod(argv[++i], &end);
			if (*end || !(stiffness >= 0.5 && stiffness <= 2.0))
				bench_die("--stiffness-scale", "0.5 to 2");
		} else {
			bench_die(argv[i], "an unknown option (--closed-loop, --stiffness-scale S)");
		}
	}
	struct loop_figures nominal_f;
	static struct bench_config base, cfg;
	static struct bench b;
	int missed = 0;
	double worst_acc = 0, worst_com = 0, worst_off = 0, worst_gain = 0, worst_k = 0, sum2 = 0;
	long n_acc = 0;

	bench_load(MAGLEV_SOURCE_DIR, &base);
	bench_set_plant(&base, "field");
	base.loop.rt_priority = 0;
	base.loop.lock_memory = 0;
	base.loop.cpu = -1;
	if (loop_too) {
		char err[512];
		cfg = base;
		if (bench_open(&b, &cfg, err, sizeof(err)))
			bench_die("bench_open", err);
		closed_loop(&b, &nominal_f);
		bench_close(&b);
		printf("the nominal rig (no deviation):\n");
		print_figures("", &nominal_f);
	}
	printf("| rig | accel scale: worst error, rms | centre of mass: worst error | gains: worst "
	       "error (identified) | offsets: worst error (identified) | stiffness: error | rig "
	       "time |\n");
	printf("|---|---|---|---|---|---|---|\n");
	for (int n = 0; n < rigs; n++) {
		const uint64_t seed = first + (uint64_t)n;
		char err[512];
		cfg = base;
		calib_random_deviation(&cfg, seed, true);
		cfg.plant.stiffness_scale = stiffness;
		if (bench_open(&b, &cfg, err, sizeof(err)))
			bench_die("bench_open", err);
		struct bench_cmd cmd;
		if (bench_cmd_init(&cmd, b.loop))
			bench_die("bench_cmd_init", "lock");
		struct calib_plan plan;
		struct calib_fit fit;
		struct calib_report rep;
		calib_plan_default(&plan);
		struct calib_io io = {.ctx = &b, .next = step_cycle};
		if (calibrate_run(&b, &cmd, &plan, &io, &fit, &rep, err, sizeof(err))) {
			printf("| %llu | failed: %s |\n", (unsigned long long)seed, err);
			missed++;
			bench_cmd_destroy(&cmd);
			bench_close(&b);
			continue;
		}
		double truth[MAGLEV_MAX_COILS], wa = 0, s2 = 0, wc = 0, wg = 0, wo = 0;
		int na = 0, ng = 0, no = 0, nc = 0;
		calib_accel_scale_truth(&b.model.lin, &b.plant.lin, cfg.plant.dev.com_offset_m, truth);
		for (int j = 0; j < cfg.rig.n_coils; j++)
			if (isfinite(fit.coil_accel_scale[j])) {
				const double e = fabs(fit.coil_accel_scale[j] / truth[j] - 1.0);
				wa = fmax(wa, e);
				s2 += e * e;
				na++;
			}
		for (int i = 0; i < 3; i++)
			if (isfinite(fit.com_offset_m[i])) {
				wc = fmax(wc, fabs(fit.com_offset_m[i] - cfg.plant.dev.com_offset_m[i]));
				nc++;
			}
		for (int k = 0; k < cfg.rig.n_sensors; k++) {
			if (isfinite(fit.sensor_gain[k])) {
				wg = fmax(wg, fabs(fit.sensor_gain[k] / cfg.sim.sensor_gain[k] - 1.0));
				ng++;
			}
			if (isfinite(fit.sensor_offset_m[k])) {
				wo = fmax(wo, fabs(fit.sensor_offset_m[k] - cfg.sim.sensor_offset_m[k]));
				no++;
			}
		}
		const double ek = fabs(fit.stiffness_scale / stiffness - 1.0); /* (NaN: missed) */
		const bool ok = na == cfg.rig.n_coils && wa < 0.02 && wc < 50e-6 && wo < 2e-6 &&
				ek < 0.02;
		worst_k = fmax(worst_k, isfinite(ek) ? ek : 1.0);
		missed += !ok;
		worst_acc = fmax(worst_acc, wa);
		worst_com = fmax(worst_com, wc);
		worst_gain = fmax(worst_gain, wg);
		worst_off = fmax(worst_off, wo);
		sum2 += s2;
		n_acc += na;
		printf("| %llu | %.2f %%, %.2f %% (%d) | %.1f um (%d axes) | %.2f %% (%d) | %.2f um (%d) | "
		       "%.2f %% | %.1f s |%s\n",
		       (unsigned long long)seed, 100 * wa, 100 * sqrt(s2 / (na ? na : 1)), na, 1e6 * wc,
		       nc, 100 * wg, ng, 1e6 * wo, no, 100 * ek, rep.rig_time_s, ok ? "" : " MISSED");
		fflush(stdout);
		bench_cmd_destroy(&cmd);
		bench_close(&b);
		if (!loop_too)
			continue;
		/* without, then with the calibration (its file, as the bench reads it) */
		struct loop_figures before, after;
		if (bench_open(&b, &cfg, err, sizeof(err)))
			bench_die("bench_open", err);
		closed_loop(&b, &before);
		bench_close(&b);
		char path[] = "/tmp/maglev_campaign_XXXXXX";
		const int fd = mkstemp(path);
		FILE *fp = fd >= 0 ? fdopen(fd, "w") : NULL;
		const uint64_t hash = calib_description_hash(&cfg);
		if (!fp || calib_write_yaml(fp, &fit, &rep, hash, "sim", "2026-01-01T00:00:00Z") ||
		    fclose(fp) ||
		    calib_file_load(path, hash, cfg.rig.n_coils, cfg.rig.n_sensors, &cfg.calib, err,
				    sizeof(err)))
			bench_die("the calibration file", err);
		remove(path);
		if (bench_open(&b, &cfg, err, sizeof(err))) {
			printf("    with the calibration: not started: %s\n", err);
		} else {
			closed_loop(&b, &after);
			bench_close(&b);
			print_figures("without calibration", &before);
			print_figures("with it", &after);
		}
		fflush(stdout);
	}
	printf("\n%d rigs (stiffness scale %.3f): accel scales worst %.2f %% (rms %.2f %%), centre "
	       "of mass worst %.1f um, gains worst %.2f %%, offsets worst %.2f um, stiffness worst "
	       "%.2f %%; %d missed a bound\n",
	       rigs, stiffness, 100 * worst_acc, 100 * sqrt(sum2 / (n_acc ? n_acc : 1)),
	       1e6 * worst_com, 100 * worst_gain, 1e6 * worst_off, 100 * worst_k, missed);
	return missed ? 1 : 0;
}
