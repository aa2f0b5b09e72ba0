#define _POSIX_C_SOURCE 200809L
/* test_calib.c - the calibration (calib.h, app/calibrate.h): its lock-in against signals of
 * known amplitude and phase, and the whole run on a simulated rig whose hidden truth
 * (sim/deviation/) differs from the description, every recovered value compared with that
 * truth (the definition of each, computed from the deviated plant itself).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "maglev/app/calibrate.h"
#include "maglev/calib.h"
#include "maglev/freevib.h"
#include "maglev/linalg.h"
#include "maglev/rec_ring.h"
#include "testlib.h"

TEST(the_lockin_finds_amplitude_and_phase_and_ignores_the_others)
{
	static struct calib_lockin l;
	const double f[3] = {40.0, 41.0, 43.5}, dt = 5e-4;
	calib_lockin_init(&l, 3, f, 2, 0.25);
	/* two whole seconds: every frequency a whole number of periods */
	for (int k = 0; k < 4000; k++) {
		const double t = 0.25 + k * dt, w0 = 2 * MAGLEV_PI * f[0], w2 = 2 * MAGLEV_PI * f[2];
		double x[2];
		x[0] = 3.0 + 0.5 * cos(w0 * (t - 0.25) + 0.3) + 0.2 * sin(w2 * (t - 0.25));
		x[1] = -1e-6 + 2e-6 * cos(w2 * (t - 0.25) - 1.1);
		calib_lockin_add(&l, t, x);
	}
	double re, im;
	calib_lockin_phasor(&l, 0, 0, &re, &im);
	CHECK_NEAR(re, 0.5 * cos(0.3), 1e-12);
	CHECK_NEAR(im, 0.5 * sin(0.3), 1e-12);
	calib_lockin_phasor(&l, 1, 0, &re, &im); /* nothing at 41 Hz */
	CHECK_NEAR(hypot(re, im), 0.0, 1e-12);
	calib_lockin_phasor(&l, 2, 0, &re, &im); /* 0.2 sin = Re{-0.2 j e^(jwt)} */
	CHECK_NEAR(re, 0.0, 1e-12);
	CHECK_NEAR(im, -0.2, 1e-12);
	calib_lockin_phasor(&l, 2, 1, &re, &im);
	CHECK_NEAR(re, 2e-6 * cos(-1.1), 1e-17);
	CHECK_NEAR(im, 2e-6 * sin(-1.1), 1e-17);
	calib_lockin_phasor(&l, 3, 0, &re, &im);
	CHECK(isnan(re) && isnan(im));
}

/* A backend between the loop and the simulated rig that, by cycle, gives the readings of
 * the read before with its sample number (c % 5 == 1: no new sample), or new ones marked one
 * exchange late (c % 5 == 3: a group answering the SYNC before the last). */
static struct {
	struct hw hw, *inner;
	struct hw_sample last;
	long reads;
} g_pat;

static int pat_read(struct hw *hw, struct hw_sample *out)
{
	(void)hw;
	const long c = g_pat.reads++;
	const int rc = hw_read(g_pat.inner, out);
	if (rc == 0 && c > 0 && c % 5 == 1) {
		out->seq = g_pat.last.seq;
		memcpy(out->gap_m, g_pat.last.gap_m, sizeof(out->gap_m));
	} else if (rc == 0 && c % 5 == 3) {
		out->late_exchanges = 1;
	}
	if (rc == 0)
		g_pat.last = *out;
	return rc;
}

static int pat_write(struct hw *hw, const struct hw_command *cmd)
{
	(void)hw;
	return hw_write(g_pat.inner, cmd);
}

static void pat_stop(struct hw *hw)
{
	(void)hw;
	hw_safe_stop(g_pat.inner);
}

static void pat_close(struct hw *hw)
{
	(void)hw; /* the simulated rig is closed by the bench */
}

static const struct hw_ops pat_ops = {"pattern", pat_read, pat_write, pat_stop, pat_close};

static struct hw *wrap_pattern(struct hw *inner, void *ctx)
{
	(void)ctx;
	memset(&g_pat, 0, sizeof(g_pat));
	g_pat.inner = inner;
	hw_init(&g_pat.hw, &pat_ops, inner->n_coils, inner->limit_a);
	return &g_pat.hw;
}

/* The loop marks a cycle whose readings are not its own (no new sample, or one answering
 * an earlier exchange) in its snapshot and in the recording, and no other; the
 * calibration's readings lock-in leaves exactly those out. */
TEST(a_cycle_whose_readings_are_not_its_own_is_marked_in_the_snapshot_and_the_recording)
{
	static struct bench_config cfg;
	static struct bench b;
	static struct rec_sample slots[64];
	static struct rec_ring ring;
	char err[256];

	test_bench_config(&cfg, "paper");
	cfg.wrap_hw = wrap_pattern;
	CHECK(rec_ring_init(&ring, slots, 64) == 0);
	cfg.rec = &ring;
	CHECK(bench_open(&b, &cfg, err, sizeof(err)) == 0);
	atomic_store(&ring.enabled, true);
	int marked = 0;
	for (int k = 0; k < 40; k++) {
		struct maglev_snapshot s;
		loop_cycle(b.loop);
		CHECK(bench_snapshot(b.loop, &s));
		/* (read 0 was bench_open's first snapshot; cycle k made read k + 1; cycle 0 is
		 * not compared with that one) */
		const long c = (long)k + 1;
		const bool expect = k > 0 && (c % 5 == 1 || c % 5 == 3);
		CHECK(!!s.gap_stale == expect);
		marked += s.gap_stale != 0;
		const struct rec_sample *r;
		CHECK(rec_ring_peek(&ring, &r) >= 1);
		CHECK(r->cycle == s.cycle && !!(r->flags & REC_GAPS_STALE) == expect);
		rec_ring_release(&ring, 1);
	}
	CHECK(marked == 15); /* 7 without a new sample, 8 late */
	bench_close(&b);
}

/* The same signals with 5 % of the samples missing, at random (a seeded generator), over
 * the 500 Hz of the CAN bench: each tone still comes out exactly (the least squares), where
 * a plain lock-in over the samples left takes their share of the 3.0 mean and the other
 * tones (checked: the leak it would have, by the same sums, is above 1e-3 of the tone). */
TEST(the_lockin_with_samples_missing_is_still_exact)
{
	static struct calib_lockin l;
	const double f[3] = {40.0, 41.0, 43.5}, dt = 2e-3;
	double plain_xc = 0.0, n_plain = 0.0, sum_x = 0.0, sum_c = 0.0;
	uint64_t rng = 0x2545F4914F6CDD1Dull;
	long missing = 0;
	calib_lockin_init(&l, 3, f, 2, 0.25);
	for (int k = 0; k < 1000; k++) {
		rng = rng * 6364136223846793005ull + 1442695040888963407ull;
		if ((rng >> 33) % 100 < 5) {
			missing++;
			continue;
		}
		const double t = 0.25 + k * dt, w0 = 2 * MAGLEV_PI * f[0], w2 = 2 * MAGLEV_PI * f[2];
		double x[2];
		x[0] = 3.0 + 0.5 * cos(w0 * (t - 0.25) + 0.3) + 0.2 * sin(w2 * (t - 0.25));
		x[1] = -1e-6 + 2e-6 * cos(w2 * (t - 0.25) - 1.1);
		calib_lockin_add(&l, t, x);
		const double c0 = cos(w0 * (t - 0.25));
		plain_xc += x[0] * c0;
		sum_x += x[0];
		sum_c += c0;
		n_plain += 1.0;
	}
	CHECK(missing > 30 && missing < 80);
	double re, im, re0;
	calib_lockin_phasor(&l, 0, 0, &re, &im);
	re0 = re;
	CHECK_NEAR(re, 0.5 * cos(0.3), 1e-10);
	CHECK_NEAR(im, 0.5 * sin(0.3), 1e-10);
	calib_lockin_phasor(&l, 1, 0, &re, &im);
	CHECK_NEAR(hypot(re, im), 0.0, 1e-10);
	calib_lockin_phasor(&l, 2, 0, &re, &im);
	CHECK_NEAR(re, 0.0, 1e-10);
	CHECK_NEAR(im, -0.2, 1e-10);
	calib_lockin_phasor(&l, 2, 1, &re, &im);
	CHECK_NEAR(re, 2e-6 * cos(-1.1), 1e-15);
	CHECK_NEAR(im, 2e-6 * sin(-1.1), 1e-15);
	/* the plain lock-in's real part at 40 Hz over the same samples: off */
	const double plain_re = 2.0 / n_plain * (plain_xc - sum_x / n_plain * sum_c);
	printf("40 Hz: least squares %.12f, plain lock-in %.6f, truth %.12f\n",
	       re0, plain_re, 0.5 * cos(0.3));
	CHECK(fabs(plain_re - 0.5 * cos(0.3)) > 1e-3 * 0.5);
}

/* A rigid body's acceleration from a wrench about a point off its centre of mass: the
 * textbook case of a force through the centre (no rotation, whatever the offset) and a
 * pure couple (the same rotation about any point, and the origin swept round C). */
/* The currents' phasors as the currents that act (calib_current_response), against a
 * brute-force simulation: a cosine setpoint held over each period, an amplifier that
 * follows it first-order (exactly, in 2000 substeps a period), the reading at each period's
 * end stamped with the next cycle's time; the acting current's fundamental integrated over
 * the same window, and the readings' and the setpoints' by the same sums. */
TEST(the_current_that_acts_against_the_readings_brute_force)
{
	const double T = 5e-4, f_hz[3] = {40.0, 53.0, 250.0}, bw_hz[2] = {2000.0, 300.0};
	const int sub = 2000;
	for (int b = 0; b < 2; b++)
		for (int n = 0; n < 3; n++) {
			const double w = 2 * MAGLEV_PI * f_hz[n], wa = 2 * MAGLEV_PI * bw_hz[b];
			const double h = T / sub, a = exp(-wa * h);
			const long settle = 400, periods = 4000; /* 0.2 s, then a 2 s window */
			double i = 0.0, rr = 0.0, ri = 0.0, cr = 0.0, ci = 0.0, sr = 0.0, si = 0.0;
			for (long k = 0; k < settle + periods; k++) {
				const double t0 = k * T, sp = cos(w * t0);
				if (k >= settle) { /* the setpoint, stamped with its cycle */
					sr += sp * cos(w * t0);
					si -= sp * sin(w * t0);
				}
				for (int m = 0; m < sub; m++) {
					/* exact over the substep; its mean by the midpoint's exact value */
					const double tm = t0 + (m + 0.5) * h;
					const double imid = sp + (i - sp) * sqrt(a);
					if (k >= settle) {
						cr += imid * cos(w * tm) * h;
						ci -= imid * sin(w * tm) * h;
					}
					i = sp + (i - sp) * a;
				}
				if (k >= settle) { /* the reading at (k + 1) T */
					const double tr = (k + 1) * T;
					rr += i * cos(w * tr);
					ri -= i * sin(w * tr);
				}
			}
			const double tw = periods * T;
			cr *= 2.0 / tw;
			ci *= 2.0 / tw;
			rr *= 2.0 / (double)periods;
			ri *= 2.0 / (double)periods;
			sr *= 2.0 / (double)periods;
			si *= 2.0 / (double)periods;
			double er, ei, gr, gi;
			calib_current_response(f_hz[n], T, bw_hz[b], true, &gr, &gi);
			er = gr * sr - gi * si;
			ei = gr * si + gi * sr;
			CHECK(hypot(er - cr, ei - ci) < 2e-6 * hypot(cr, ci));
			calib_current_response(f_hz[n], T, bw_hz[b], false, &gr, &gi);
			/* acting = ratio x reading */
			er = gr * rr - gi * ri;
			ei = gr * ri + gi * rr;
			printf("  %5.0f Hz, amplifier %4.0f Hz: |acting / reading| %.6f (sinc %.6f), "
			       "error %.1e\n",
			       f_hz[n], bw_hz[b], hypot(cr, ci) / hypot(rr, ri),
			       sin(w * T / 2) / (w * T / 2), hypot(er - cr, ei - ci) / hypot(cr, ci));
			CHECK(hypot(er - cr, ei - ci) < 2e-6 * hypot(cr, ci));
		}
	/* no period, no correction */
	double gr, gi;
	calib_current_response(40.0, 0.0, 2000.0, false, &gr, &gi);
	CHECK(gr == 1.0 && gi == 0.0);
}

TEST(the_rigid_body_transfer_of_a_wrench)
{
	struct lin_model m = {0};
	for (int k = 0; k < 3; k++) {
		m.inertia[k] = 0.22;
		m.inertia[3 + k] = 1e-4 * (k + 1);
	}
	const double r[3] = {1e-3, -2e-3, 5e-4};
	double acc[AX_COUNT];
	/* F through C = O + r: about O its torque is r x F */
	double w[AX_COUNT] = {0.1, 0.2, -0.3, 0, 0, 0};
	la_cross(r, w, &w[3]);
	calib_accel_of_wrench(&m, r, w, acc);
	for (int k = 0; k < 3; k++) {
		CHECK_NEAR(acc[k], w[k] / 0.22, 1e-15);
		CHECK_NEAR(acc[3 + k], 0.0, 1e-15);
	}
	/* a couple: alpha = I^-1 t, and the origin, r from C, accelerates at -alpha x r */
	const double t[AX_COUNT] = {0, 0, 0, 1e-3, 0, 0};
	calib_accel_of_wrench(&m, r, t, acc);
	CHECK_NEAR(acc[3], 1e-3 / 1e-4, 1e-12);
	double alpha[3] = {10.0, 0, 0}, axr[3];
	la_cross(alpha, r, axr);
	for (int k = 0; k < 3; k++)
		CHECK_NEAR(acc[k], -axr[k], 1e-15);
}

/* fit written as a calibration file at a new temporary path (path: mkstemp's template,
 * filled in; the file stays, remove(path) when done) and loaded into cfg->calib as a bench
 * loads it: calib_file_load's code, why in err */
static int write_and_load(struct bench_config *cfg, const struct calib_fit *fit,
			  const struct calib_report *rep, char *path, char *err, size_t errlen)
{
	const int fd = mkstemp(path);
	CHECK(fd >= 0);
	FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
	const uint64_t hash = calib_description_hash(cfg);
	CHECK(f && calib_write_yaml(f, fit, rep, hash, "sim", "2026-12-24T00:00:00Z") == 0);
	if (f)
		fclose(f);
	return calib_file_load(path, hash, cfg->rig.n_coils, cfg->rig.n_sensors, &cfg->calib, err,
			       errlen);
}

static int step_cycle(void *ctx, struct maglev_snapshot *s)
{
	struct bench *b = ctx;
	loop_cycle(b->loop);
	return bench_snapshot(b->loop, s) ? 0 : MAGLEV_EIO;
}

/* Calibrate the rig of calib_random_deviation(seed, gains) with sim/stiffness_scale, and
 * check every value against its truth; its configuration, fit and report into the
 * pointers given (NULL: not wanted). Optionally the loop at rate_hz (0: the package's) and
 * each cycle's readings, with probability readings_late, the cycle before's. */
static void calibrate_a_deviated_rig_at(uint64_t seed, bool gains, double stiffness_scale,
					double rate_hz, double readings_late,
					struct bench_config *cfg_out, struct calib_fit *fit_out,
					struct calib_report *rep_out)
{
	static struct bench_config cfg;
	static struct bench b;
	static struct bench_cmd cmd;
	struct calib_plan plan;
	struct calib_fit fit;
	struct calib_report rep;
	char err[512];

	test_bench_config(&cfg, "field");
	calib_random_deviation(&cfg, seed, gains);
	cfg.plant.stiffness_scale = stiffness_scale;
	if (rate_hz > 0.0)
		cfg.loop.rate_hz = rate_hz;
	CHECK(bench_open(&b, &cfg, err, sizeof(err)) == 0);
	CHECK(bench_cmd_init(&cmd, b.loop) == 0);
	const struct sim_faults late = {.noise_factor = 1.0, .readings_late = readings_late};
	CHECK(hw_sim_faults_check(&b.sim, &late, err, sizeof(err)) == 0);
	hw_sim_set_faults(&b.sim, &late);
	calib_plan_default(&plan);
	struct calib_io io = {.ctx = &b, .next = step_cycle};
	int rc = calibrate_run(&b, &cmd, &plan, &io, &fit, &rep, err, sizeof(err));
	if (rc)
		printf("calibrate_run: %s\n", err);
	CHECK(rc == 0);
	const struct plant_deviation *d = &cfg.plant.dev;
	double truth[MAGLEV_MAX_COILS];
	calib_accel_scale_truth(&b.model.lin, &b.plant.lin, d->com_offset_m, truth);
	double worst = 0.0;
	printf("rig %llu: %.1f s of rig time, %ld samples in the window (%ld without their "
	       "readings), fit residual %.3g m/s^2, delay %.1f us, %d iterations\n",
	       (unsigned long long)seed, rep.rig_time_s, rep.window_samples, rep.window_stale,
	       fit.residual_rms_m_s2, fit.delay_s * 1e6, fit.iterations);
	for (int j = 0; j < cfg.rig.n_coils; j++) {
		const double e = fit.coil_accel_scale[j] / truth[j] - 1.0;
		printf("  coil %2d: accel scale %.4f +- %.4f, truth %.4f (force %.3f / mass %.3f), "
		       "error %+.2f %%\n",
		       j, fit.coil_accel_scale[j], fit.coil_accel_scale_sigma[j], truth[j],
		       d->coil_force_scale[j], d->mass_scale, 100 * e);
		CHECK(isfinite(fit.coil_accel_scale[j]));
		CHECK(fabs(e) < 0.02); /* the 2 % */
		CHECK(fabs(e) < 2.5 * fit.coil_accel_scale_sigma[j]); /* and its sigma says so */
		worst = fmax(worst, fabs(e));
	}
	for (int i = 0; i < 3; i++) {
		printf("  com %c: %+.1f +- %.1f um, truth %+.1f um\n", "xyz"[i],
		       fit.com_offset_m[i] * 1e6, fit.com_offset_m_sigma[i] * 1e6,
		       d->com_offset_m[i] * 1e6);
		CHECK(isfinite(fit.com_offset_m[i]));
		CHECK(fabs(fit.com_offset_m[i] - d->com_offset_m[i]) < 50e-6); /* the issue's */
		CHECK(fabs(fit.com_offset_m[i] - d->com_offset_m[i]) < 2.5 * fit.com_offset_m_sigma[i]);
	}
	int reported = 0;
	printf("  groups' common gains %.4f %.4f, readings' disagreement %.2g m\n",
	       fit.group_scale[0], fit.group_scale[1], fit.redundancy_rms_m);
	for (int k = 0; k < cfg.rig.n_sensors; k++) {
		printf("  sensor %d: offset %+.2f +- %.2f um, truth %+.2f um; gain %.4f +- %.4f, truth "
		       "%.4f\n",
		       k, fit.sensor_offset_m[k] * 1e6, fit.sensor_offset_m_sigma[k] * 1e6,
		       cfg.sim.sensor_offset_m[k] * 1e6, fit.sensor_gain[k], fit.sensor_gain_sigma[k],
		       cfg.sim.sensor_gain[k]);
		if (isfinite(fit.sensor_gain[k]))
			CHECK(fabs(fit.sensor_gain[k] / cfg.sim.sensor_gain[k] - 1.0) <
			      2.0 * fit.sensor_gain_sigma[k] / fit.sensor_gain[k]);
		if (isfinite(fit.sensor_offset_m[k])) {
			CHECK(fabs(fit.sensor_offset_m[k] - cfg.sim.sensor_offset_m[k]) < 2e-6);
			reported++;
		}
	}
	CHECK(reported >= 4); /* the sensors across the platform */
	/* the stiffness: the plant's own beyond the field's, sim/stiffness_scale */
	printf("  stiffness scale %.4f +- %.4f, truth %.4f\n", fit.stiffness_scale,
	       fit.stiffness_scale_sigma, cfg.plant.stiffness_scale);
	CHECK(isfinite(fit.stiffness_scale));
	CHECK(fabs(fit.stiffness_scale / cfg.plant.stiffness_scale - 1.0) < 0.02);
	CHECK(fabs(fit.stiffness_scale - cfg.plant.stiffness_scale) <
	      2.5 * fit.stiffness_scale_sigma);
	printf("  worst accel-scale error %.2f %%, largest current %.3f A, %llu cycles clamped\n",
	       100 * worst, rep.current_max_abs_a, (unsigned long long)rep.clamped);
	/* the run kept every limit: no current past its coil's limit, landed at the end */
	for (int j = 0; j < cfg.rig.n_coils; j++)
		CHECK(rep.current_max_abs_a <= b.model.lin.limit_a[j] + 1e-12);
	struct maglev_snapshot s;
	CHECK(bench_snapshot(b.loop, &s) && s.mode == CTL_IDLE && s.faults == 0);
	CHECK(rep.rig_time_s < 60.0);
	bench_cmd_destroy(&cmd);
	bench_close(&b);
	if (cfg_out)
		*cfg_out = cfg;
	if (fit_out)
		*fit_out = fit;
	if (rep_out)
		*rep_out = rep;
}

static void calibrate_a_deviated_rig(uint64_t seed, bool gains, double stiffness_scale,
				     struct bench_config *cfg_out, struct calib_fit *fit_out,
				     struct calib_report *rep_out)
{
	calibrate_a_deviated_rig_at(seed, gains, stiffness_scale, 0.0, 0.0, cfg_out, fit_out,
				    rep_out);
}

TEST(a_deviated_rig_is_calibrated_to_its_truth)
{
	calibrate_a_deviated_rig(1, false, 1.0, NULL, NULL, NULL);
}

TEST(a_deviated_rig_with_sensor_gains_is_calibrated_to_its_truth)
{
	calibrate_a_deviated_rig(2, true, 1.0, NULL, NULL, NULL);
}

/* Over CAN a cycle now and then reads the exchange before's readings (the rig answered
 * after the cycle read): 0.1-1 % of the cycles in the qemu guest. Here 3 %, at the CAN
 * bench's 500 Hz, where a tone at 50 Hz turns 0.63 rad in a period. Every value is still
 * within its bounds of the truth, each offset identified and within the 2 um:
 * taken as they came, those cycles' readings put the tones in at e^(-jwT) of themselves,
 * and this rig's vertical offsets came out 3.6-5.6 um off (one unidentified), its
 * vertical gains 0.3 % low. */
/* The plan's tones against the rate the readings come at: the default 40-53 Hz suit the
 * CAN bench's 500 Hz (a quarter: 125 Hz) and an exchange every second cycle (62.5 Hz), not
 * every third (41.7 Hz: coil 2's 42 Hz is the first past it); and the simulated rig's
 * late readings only within 0..0.5. */
TEST(the_tones_are_checked_against_the_readings_rate_and_late_readings_are_bounded)
{
	struct calib_plan plan;
	char err[256];
	calib_plan_default(&plan);
	CHECK(calib_plan_check(&plan, 14, 500.0, err, sizeof(err)) == 0);
	CHECK(calib_plan_check(&plan, 14, 500.0 / 2, err, sizeof(err)) == 0);
	CHECK(calib_plan_check(&plan, 14, 500.0 / 3, err, sizeof(err)) == MAGLEV_EINVAL);
	printf("  every third cycle: %s\n", err);
	CHECK(strstr(err, "coil 2's 42 Hz") != NULL && strstr(err, "readings' rate") != NULL);

	static struct bench_config cfg;
	static struct bench b;
	test_bench_config(&cfg, "paper");
	CHECK(bench_open(&b, &cfg, err, sizeof(err)) == 0);
	const double bad[] = {0.51, 1.0, -0.01, NAN, INFINITY};
	for (size_t i = 0; i < MAGLEV_ARRAY_SIZE(bad); i++) {
		const struct sim_faults f = {.noise_factor = 1.0, .readings_late = bad[i]};
		CHECK(hw_sim_faults_check(&b.sim, &f, err, sizeof(err)) == MAGLEV_EINVAL);
		CHECK(strstr(err, "readings_late") != NULL);
	}
	const struct sim_faults ok = {.noise_factor = 1.0, .readings_late = 0.5};
	CHECK(hw_sim_faults_check(&b.sim, &ok, err, sizeof(err)) == 0);
	bench_close(&b);
}

TEST(a_calibration_whose_readings_come_late_now_and_then_is_not_biased)
{
	struct calib_report rep;
	struct calib_fit fit;
	calibrate_a_deviated_rig_at(1, false, 1.0, 500.0, 0.03, NULL, &fit, &rep);
	CHECK(rep.window_stale > 30); /* (39 of the window's 2000) */
	for (int k = 0; k < fit.n_sensors; k++) /* each one identified (and checked above) */
		CHECK(isfinite(fit.sensor_offset_m[k]));
}

/* A calibration a bench loads but that is wrong for its rig, at the edges of what it
 * accepts (the stiffness 4 times the model's, the centre of mass 2 mm off on every axis,
 * every coil's scale 20-30 % off), on the nominal simulated rig, under a random sequence of
 * goals anywhere in the workspace at random intervals, then a landing. Asserted every
 * cycle on the simulated truth against the configuration's limits, not on the bench's own
 * report: no coil's current past its limit; while in hold the true pose within the
 * workspace and the envelope's margin; at the end landed on the pads. The model's errors
 * are the bench's to absorb; the limits stay. */
TEST(a_rig_with_a_hostile_but_loadable_calibration_keeps_its_limits)
{
	static struct bench_config cfg;
	static struct bench b;
	static struct bench_cmd cmd;
	struct calib_fit fit;
	struct calib_report rep;
	char err[512], path[] = "/tmp/maglev_calib_test_XXXXXX";

	test_bench_config(&cfg, "field");
	memset(&fit, 0, sizeof(fit));
	memset(&rep, 0, sizeof(rep));
	fit.n_coils = cfg.rig.n_coils;
	fit.n_sensors = cfg.rig.n_sensors;
	for (int j = 0; j < fit.n_coils; j++) {
		fit.coil_accel_scale[j] = cfg.rig.coil[j].kind == RIG_LEVITATING ? 1.3 : 0.8;
		fit.coil_accel_scale_sigma[j] = 0.01;
	}
	for (int i = 0; i < 3; i++) {
		fit.com_offset_m[i] = i == 1 ? -2e-3 : 2e-3;
		fit.com_offset_m_sigma[i] = 20e-6;
	}
	for (int k = 0; k < fit.n_sensors; k++) {
		fit.sensor_gain[k] = 1.0;
		fit.sensor_offset_m[k] = 0.0;
		fit.sensor_gain_sigma[k] = fit.sensor_offset_m_sigma[k] = NAN;
	}
	fit.stiffness_scale = 4.0;
	fit.stiffness_scale_sigma = 0.01;
	const int rc = write_and_load(&cfg, &fit, &rep, path, err, sizeof(err));
	remove(path);
	if (rc)
		printf("calib_file_load: %s\n", err);
	CHECK(rc == 0 && cfg.calib.stiffness_scale == 4.0);
	if (bench_open(&b, &cfg, err, sizeof(err))) {
		printf("bench_open: %s\n", err);
		CHECK(false);
		return;
	}
	CHECK(bench_cmd_init(&cmd, b.loop) == 0);
	const struct lin_model *lin = &b.model.lin;
	const struct ctl_config *cc = &cfg.ctl;
	/* (the model took the file: its extra stiffness and the weight's torque) */
	CHECK(lin->K_extra[AX_Z][AX_Z] != 0.0 && lin->gravity_w[AX_PSI] != 0.0);
	uint64_t lcg = 0x5eed18;
	double next_goal_s = -1.0, worst_frac = 0.0, worst_out = 0.0;
	int goals = 0, cycles_in_hold = 0;
	struct maglev_snapshot s;
	bench_cmd_request(&cmd, CTL_REQ_LEVITATE);
	for (int k = 0; k < 40000; k++) {
		loop_cycle(b.loop);
		CHECK(bench_snapshot(b.loop, &s));
		for (int j = 0; j < cfg.rig.n_coils; j++) {
			CHECK(fabs(s.current_meas_a[j]) <= lin->limit_a[j] + 1e-9);
			worst_frac = fmax(worst_frac, fabs(s.current_meas_a[j]) / lin->limit_a[j]);
		}
		if (s.mode == CTL_HOLD) {
			cycles_in_hold++;
			for (int a = 0; a < AX_COUNT; a++) {
				const double lim = a < 3 ? cc->workspace_trans_m + cc->envelope_margin_trans_m
							 : cc->workspace_rot_rad + cc->envelope_margin_rot_rad;
				const double out = fabs(s.truth_pose[a]) / lim;
				worst_out = fmax(worst_out, out);
				CHECK(out <= 1.0);
			}
			if (next_goal_s < 0.0 || s.t_s >= next_goal_s) {
				double goal[AX_COUNT];
				for (int a = 0; a < AX_COUNT; a++) {
					lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
					const double u = (double)(lcg >> 11) / (double)(1ULL << 53) * 2.0 - 1.0;
					goal[a] = 0.9 * u * (a < 3 ? cc->workspace_trans_m : cc->workspace_rot_rad);
				}
				bench_cmd_goal(&cmd, goal);
				goals++;
				lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
				next_goal_s = s.t_s + 0.02 + 0.4 * (double)(lcg >> 11) / (double)(1ULL << 53);
			}
		}
		if (goals >= 30 || (s.mode == CTL_IDLE && cycles_in_hold > 0))
			break;
	}
	/* then a landing, from wherever it is */
	bench_cmd_request(&cmd, CTL_REQ_LAND);
	for (int k = 0; k < 20000 && s.mode != CTL_IDLE; k++) {
		loop_cycle(b.loop);
		CHECK(bench_snapshot(b.loop, &s));
		for (int j = 0; j < cfg.rig.n_coils; j++)
			CHECK(fabs(s.current_meas_a[j]) <= lin->limit_a[j] + 1e-9);
	}
	printf("%d goals, %d cycles in hold, faults 0x%x; the largest current %.0f %% of its "
	       "limit, the true pose at most %.0f %% of the workspace and margin; landed at z "
	       "%.3f mm (the pads: %.3f mm)\n",
	       goals, cycles_in_hold, (unsigned)s.faults, 100 * worst_frac, 100 * worst_out,
	       1e3 * s.truth_pose[AX_Z], 1e3 * plant_rest_z_m(&cfg.rig));
	CHECK(cycles_in_hold > 1000);
	CHECK(s.mode == CTL_IDLE);
	CHECK(fabs(s.truth_pose[AX_Z] - plant_rest_z_m(&cfg.rig)) < 0.1e-3);
	bench_cmd_destroy(&cmd);
	bench_close(&b);
}

/* z released at 0.3 mm, as Fig. 10: the true z's ring-down frequency (the logarithmic
 * decrement's estimate, freevib.h) and what the controller's model predicts for it,
 * sqrt(K_zz / m). */
static void free_z(struct bench *b, double *measured_hz, double *model_hz)
{
	static double t[8000], z[8000];
	static struct bench_cmd cmd;
	struct maglev_snapshot s;
	CHECK(bench_cmd_init(&cmd, b->loop) == 0);
	bench_cmd_request(&cmd, CTL_REQ_LEVITATE);
	const double up[AX_COUNT] = {0, 0, 3e-4, 0, 0, 0};
	double t_hold = -1.0;
	for (int k = 0; k < 20000; k++) {
		loop_cycle(b->loop);
		CHECK(bench_snapshot(b->loop, &s));
		if (s.mode == CTL_HOLD && t_hold < 0.0) {
			t_hold = s.t_s;
			bench_cmd_goal(&cmd, up);
		}
		if (t_hold >= 0.0 && s.t_s - t_hold > 2.0)
			break;
	}
	CHECK(s.mode == CTL_HOLD && s.faults == 0 && fabs(s.pose[AX_Z] - 3e-4) < 5e-6);
	bench_cmd_release(&cmd, 1u << AX_Z, 3.0, false);
	size_t n = 0;
	const double t_rel = s.t_s;
	while (s.t_s < t_rel + 2.5 && n < 8000) {
		loop_cycle(b->loop);
		CHECK(bench_snapshot(b->loop, &s));
		if (s.released_mask & (1u << AX_Z)) {
			t[n] = s.t_s;
			z[n++] = s.truth_pose[AX_Z];
		}
	}
	CHECK(s.faults == 0 && n > 4000);
	struct freevib_result r;
	const struct lin_model *lin = &b->model.lin;
	CHECK(freevib_estimate(t, z, n, lin->inertia[AX_Z], 0.0, &r) == 0);
	*measured_hz = r.f_natural_hz;
	*model_hz = sqrt(lin->K[AX_Z][AX_Z] / lin->inertia[AX_Z]) / (2.0 * MAGLEV_PI);
	bench_cmd_destroy(&cmd);
}

/* The paper's own comparison (Fig. 10: 5 Hz measured where its model said 4.2 Hz, 19 %
 * above it): a rig with a stiffness error of its own, 50 % (seed 3's weaker coils take
 * some of it back: its z rings 19 % above the description's model), on top of issue 18's
 * deviations. Its stiffness is identified from the pose holds, and z's free vibration,
 * measured on the simulated truth, agrees with the calibrated model's prediction to 1 %. */
TEST(a_rig_with_the_papers_stiffness_error_is_calibrated_to_its_truth)
{
	static struct bench_config cfg;
	static struct bench b;
	struct calib_fit fit;
	struct calib_report rep;
	char err[512], path[] = "/tmp/maglev_calib_test_XXXXXX";
	double before_hz, before_model_hz, after_hz, after_model_hz;

	calibrate_a_deviated_rig(3, true, 1.5, &cfg, &fit, &rep);
	CHECK(bench_open(&b, &cfg, err, sizeof(err)) == 0);
	free_z(&b, &before_hz, &before_model_hz);
	bench_close(&b);
	const int rc = write_and_load(&cfg, &fit, &rep, path, err, sizeof(err));
	remove(path);
	CHECK(rc == 0 && fabs(cfg.calib.stiffness_scale - fit.stiffness_scale) < 1e-8);
	if (bench_open(&b, &cfg, err, sizeof(err))) {
		printf("bench_open with the calibration: %s\n", err);
		CHECK(false);
		return;
	}
	free_z(&b, &after_hz, &after_model_hz);
	bench_close(&b);
	printf("z's free vibration: without the calibration %.3f Hz, %+.1f %% above the model's "
	       "%.3f Hz; with it %.3f Hz, %+.2f %% above the model's %.3f Hz\n",
	       before_hz, 100 * (before_hz / before_model_hz - 1.0), before_model_hz, after_hz,
	       100 * (after_hz / after_model_hz - 1.0), after_model_hz);
	CHECK(before_hz / before_model_hz - 1.0 > 0.17);    /* the paper's 19 % */
	CHECK(fabs(after_hz / after_model_hz - 1.0) < 0.01); /* the 1 % */
}

/* The hold's true pose (the simulated truth), averaged over its second second; and the
 * worst tracking error of roll and pitch from the lift-off on (rot_err_rad, NULL: not
 * wanted). */
static void true_hold(struct bench *b, double mean[AX_COUNT], double *rot_err_rad)
{
	double worst_rot = 0.0;
	static struct bench_cmd cmd;
	struct maglev_snapshot s;
	CHECK(bench_cmd_init(&cmd, b->loop) == 0);
	bench_cmd_request(&cmd, CTL_REQ_LEVITATE);
	memset(mean, 0, sizeof(double) * AX_COUNT);
	long n = 0;
	double t_hold = -1.0;
	for (int k = 0; k < 20000; k++) {
		loop_cycle(b->loop);
		CHECK(bench_snapshot(b->loop, &s));
		if (s.mode == CTL_HOLD && t_hold < 0.0)
			t_hold = s.t_s;
		if (s.mode != CTL_IDLE)
			worst_rot = fmax(worst_rot, fmax(fabs(s.err[AX_PSI]), fabs(s.err[AX_PHI])));
		if (t_hold >= 0.0 && s.t_s - t_hold > 2.0) {
			for (int a = 0; a < AX_COUNT; a++)
				mean[a] += s.truth_pose[a];
			n++;
		}
		if (t_hold >= 0.0 && s.t_s - t_hold > 3.0)
			break;
	}
	CHECK(n > 1000 && s.mode == CTL_HOLD && s.faults == 0);
	for (int a = 0; a < AX_COUNT; a++)
		mean[a] /= (double)(n ? n : 1);
	if (rot_err_rad)
		*rot_err_rad = worst_rot;
	bench_cmd_destroy(&cmd);
}

/* The bench uses a calibration: its file, written by a run on a deviated rig, read back
 * into a bench of the same rig; the hold's true pose against the commanded one (the
 * nominal pose), before and after: every sensor's offset (up to 20 um) corrected, the
 * hold's absolute error within the 2 um on every axis (and its rotations within
 * 2 um at the vertical sensors, 40 mm off the axes: 50 urad). And the files a bench must
 * refuse: another description's, one cut short, one with a NaN, one with a list too
 * short. */
TEST(a_calibration_corrects_the_hold_and_bad_files_are_refused)
{
	static struct bench_config cfg;
	static struct bench b;
	static struct bench_cmd cmd;
	struct calib_plan plan;
	struct calib_fit fit;
	struct calib_report rep;
	char err[512], path[] = "/tmp/maglev_calib_test_XXXXXX";
	double before[AX_COUNT], after[AX_COUNT], rot_before, rot_after;
	int rc;

	test_bench_config(&cfg, "field");
	calib_random_deviation(&cfg, 2, true);
	/* levitating coils that carry this platform's weight within their insulation class
	 * (4 % off: seed 2's are 22 % weak, whose calibrated bias a bench refuses as too hot
	 * to hold for good, rightly) */
	for (int j = 0; j < cfg.rig.n_coils; j++)
		if (cfg.rig.coil[j].kind == RIG_LEVITATING)
			cfg.plant.dev.coil_force_scale[j] = cfg.plant.dev.mass_scale * (j % 2 ? 1.04 : 0.96);
	CHECK(bench_open(&b, &cfg, err, sizeof(err)) == 0);
	true_hold(&b, before, &rot_before);
	bench_close(&b);
	CHECK(bench_open(&b, &cfg, err, sizeof(err)) == 0);
	CHECK(bench_cmd_init(&cmd, b.loop) == 0);
	calib_plan_default(&plan);
	struct calib_io io = {.ctx = &b, .next = step_cycle};
	CHECK(calibrate_run(&b, &cmd, &plan, &io, &fit, &rep, err, sizeof(err)) == 0);
	bench_cmd_destroy(&cmd);
	bench_close(&b);
	CHECK(write_and_load(&cfg, &fit, &rep, path, err, sizeof(err)) == 0);
	const uint64_t hash = calib_description_hash(&cfg);
	CHECK(cfg.calib.loaded && cfg.calib.largest_scale_correction > 0.05);
	rc = bench_open(&b, &cfg, err, sizeof(err));
	if (rc) {
		printf("bench_open with the calibration: %s\n", err);
		CHECK(rc == 0);
		remove(path);
		return;
	}
	true_hold(&b, after, &rot_after);
	bench_close(&b);
	/* the same file without its centre of mass: the weight's torque left to the integral */
	double after_nocom[AX_COUNT], rot_nocom;
	for (int i = 0; i < 3; i++)
		cfg.calib.com_offset_m[i] = 0.0;
	CHECK(bench_open(&b, &cfg, err, sizeof(err)) == 0);
	true_hold(&b, after_nocom, &rot_nocom);
	bench_close(&b);
	printf("without its centre of mass: %.1f urad (the rig's: %+.0f %+.0f %+.0f um)\n",
	       1e6 * rot_nocom, 1e6 * cfg.plant.dev.com_offset_m[0],
	       1e6 * cfg.plant.dev.com_offset_m[1], 1e6 * cfg.plant.dev.com_offset_m[2]);
	/* the weight's torque about the origin, r x m g (rig 2's centre of mass 0.48 mm off in
	 * x, 0.18 mm in y: 1.1 mN m), carried by the model from the start instead of by the
	 * integral once the error has built it up */
	CHECK(rot_after < 0.25 * rot_nocom);
	printf("the hold's true pose against the nominal, before / after the calibration:\n");
	for (int a = 0; a < AX_COUNT; a++)
		printf("  %-5s %+9.2f %+9.2f %s\n", maglev_axis_name(a), before[a] * 1e6,
		       after[a] * 1e6, a < 3 ? "um" : "urad");
	printf("the worst roll and pitch tracking error from the lift-off on: %.1f urad, %.1f urad "
	       "with the calibration\n", 1e6 * rot_before, 1e6 * rot_after);
	double worst_before = 0.0;
	for (int a = 0; a < 3; a++)
		worst_before = fmax(worst_before, fabs(before[a]));
	CHECK(worst_before > 5e-6); /* (the offsets showed before) */
	for (int a = 0; a < AX_COUNT; a++)
		CHECK(fabs(after[a]) < (a < 3 ? 2e-6 : 50e-6));
	/* the refusals, each naming why */
	struct calib_correction c;
	CHECK(calib_file_load(path, hash ^ 1, cfg.rig.n_coils, cfg.rig.n_sensors, &c, err,
			      sizeof(err)) == MAGLEV_EINVAL && !c.loaded);
	CHECK(strstr(err, "made for another rig description") != NULL);
	FILE *in = fopen(path, "r");
	char text[8192];
	const size_t len = fread(text, 1, sizeof(text) - 1, in);
	fclose(in);
	text[len] = '\0';
	struct {
		const char *what, *find, *replace, *why;
	} bad[] = {
		{"cut short", "  sensor_gain:", NULL, "sensor_gain: missing"},
		{"a NaN", "  com_offset_m: [", "  com_offset_m: [.nan, ", "must be finite"},
		{"a list too short", "  sensor_gain: [", "  sensor_gain: [", "7 values"},
		{"not YAML", "\ncalibration:\n", "\ncalibration: [\n", "YAML"},
		{"another format", "format: 2", "format: 3", "format 2"},
		{"a key given twice", "date:", "sensor_gain: [2, 2, 2, 2, 2, 2, 2, 2]\n  date:",
		 "given twice"},
	};
	for (size_t i = 0; i < MAGLEV_ARRAY_SIZE(bad); i++) {
		char mod[8192];
		const char *at = strstr(text, bad[i].find);
		CHECK(at != NULL);
		if (!at)
			continue;
		size_t head = (size_t)(at - text);
		if (!bad[i].replace) { /* cut there */
			snprintf(mod, sizeof(mod), "%.*s", (int)head, text);
		} else if (bad[i].find[0] == ' ') {
			/* the list's first element dropped, or replaced by what replace adds */
			const char *comma = strchr(at, ',');
			snprintf(mod, sizeof(mod), "%.*s%s%s", (int)head, text, bad[i].replace, comma + 2);
		} else {
			snprintf(mod, sizeof(mod), "%.*s%s%s", (int)head, text, bad[i].replace,
				 at + strlen(bad[i].find));
		}
		FILE *f = fopen(path, "w");
		fputs(mod, f);
		fclose(f);
		const int rc = calib_file_load(path, hash, cfg.rig.n_coils, cfg.rig.n_sensors, &c, err,
					       sizeof(err));
		printf("  %s: %s\n", bad[i].what, err);
		CHECK(rc != 0 && !c.loaded && strstr(err, bad[i].why) != NULL);
	}
	CHECK(calib_file_load("/nonexistent/cal.yaml", hash, cfg.rig.n_coils, cfg.rig.n_sensors,
			      &c, err, sizeof(err)) != 0);
	/* a FIFO (nobody writing it) is refused at once, not waited on */
	remove(path);
	CHECK(mkfifo(path, 0600) == 0);
	CHECK(calib_file_load(path, hash, cfg.rig.n_coils, cfg.rig.n_sensors, &c, err,
			      sizeof(err)) != 0 && !c.loaded);
	printf("  a FIFO: %s\n", err);
	CHECK(strstr(err, "not a regular file") != NULL);
	remove(path);
}

/* The excitation is the cycle's: taken in hold only, whole or not at all, clamped to each
 * coil's limit every cycle, and ended by its lease, by leaving hold or by a zero lease. */
TEST(the_excitation_keeps_the_limits_and_ends_by_itself)
{
	static struct bench b;
	static struct bench_cmd cmd;
	struct maglev_snapshot s;
	char err[512];
	double amp[MAGLEV_MAX_COILS], f[MAGLEV_MAX_COILS];

	CHECK(test_paper_bench(&b, 0, 1.0, NULL, -1, err, sizeof(err)) == 0);
	CHECK(bench_cmd_init(&cmd, b.loop) == 0);
	const struct lin_model *m = &b.model.lin;
	const int nc = m->n_coils;
	for (int j = 0; j < nc; j++) {
		amp[j] = CTL_EXCITE_MAX_FRACTION * m->limit_a[j];
		f[j] = 40.0 + j;
	}
	/* landed: refused, counted */
	bench_cmd_excite(&cmd, amp, f, nc, 1.0);
	loop_cycle(b.loop);
	CHECK(bench_snapshot(b.loop, &s) && !s.exciting && s.excites_refused == 1);
	bench_cmd_request(&cmd, CTL_REQ_LEVITATE);
	for (int k = 0; k < 8000 && !(s.mode == CTL_HOLD); k++) {
		loop_cycle(b.loop);
		CHECK(bench_snapshot(b.loop, &s));
	}
	CHECK(s.mode == CTL_HOLD);
	/* too large on one coil, a frequency past a quarter of the loop rate, NaN: refused */
	amp[3] *= 1.01;
	bench_cmd_excite(&cmd, amp, f, nc, 1.0);
	loop_cycle(b.loop);
	CHECK(bench_snapshot(b.loop, &s) && !s.exciting && s.excites_refused == 2);
	amp[3] /= 1.01;
	f[5] = 0.26 * b.cfg.loop.rate_hz;
	bench_cmd_excite(&cmd, amp, f, nc, 1.0);
	loop_cycle(b.loop);
	CHECK(bench_snapshot(b.loop, &s) && !s.exciting && s.excites_refused == 3);
	f[5] = 45.0;
	bench_cmd_excite(&cmd, amp, f, nc, NAN);
	loop_cycle(b.loop);
	CHECK(bench_snapshot(b.loop, &s) && !s.exciting && s.excites_refused == 4);
	/* taken: the currents carry it, within their limits, for its lease of 0.5 s */
	bench_cmd_excite(&cmd, amp, f, nc, 0.5);
	double swing_max = 0.0;
	int excited = 0;
	for (int k = 0; k < 2000; k++) {
		loop_cycle(b.loop);
		CHECK(bench_snapshot(b.loop, &s));
		excited += s.exciting;
		for (int j = 0; j < nc; j++)
			CHECK(fabs(s.current_a[j]) <= m->limit_a[j]);
		if (s.exciting)
			swing_max = fmax(swing_max, fabs(s.current_a[0] - m->bias_a[0]));
	}
	CHECK(s.mode == CTL_HOLD && s.faults == 0);
	CHECK_NEAR(excited * loop_period_s(b.loop), 0.5, 2.0 * loop_period_s(b.loop));
	CHECK(swing_max > 0.8 * amp[0]);
	/* a zero lease ends one under way */
	bench_cmd_excite(&cmd, amp, f, nc, 10.0);
	loop_cycle(b.loop);
	CHECK(bench_snapshot(b.loop, &s) && s.exciting);
	bench_cmd_excite(&cmd, NULL, NULL, 0, 0.0);
	loop_cycle(b.loop);
	CHECK(bench_snapshot(b.loop, &s) && !s.exciting);
	/* leaving hold ends it: a landing */
	bench_cmd_excite(&cmd, amp, f, nc, 10.0);
	loop_cycle(b.loop);
	CHECK(bench_snapshot(b.loop, &s) && s.exciting);
	bench_cmd_request(&cmd, CTL_REQ_LAND);
	loop_cycle(b.loop);
	loop_cycle(b.loop);
	CHECK(bench_snapshot(b.loop, &s) && s.mode == CTL_LANDING && !s.exciting);
	bench_cmd_destroy(&cmd);
	bench_close(&b);
}

static const struct test_case cases[] = {
	{"the_tones_are_checked_against_the_readings_rate_and_late_readings_are_bounded",
	 test_the_tones_are_checked_against_the_readings_rate_and_late_readings_are_bounded},
	{"a_calibration_whose_readings_come_late_now_and_then_is_not_biased",
	 test_a_calibration_whose_readings_come_late_now_and_then_is_not_biased},
	{"a_cycle_whose_readings_are_not_its_own_is_marked_in_the_snapshot_and_the_recording",
	 test_a_cycle_whose_readings_are_not_its_own_is_marked_in_the_snapshot_and_the_recording},
	{"the_lockin_with_samples_missing_is_still_exact",
	 test_the_lockin_with_samples_missing_is_still_exact},
	{"the_lockin_finds_amplitude_and_phase_and_ignores_the_others",
	 test_the_lockin_finds_amplitude_and_phase_and_ignores_the_others},
	{"the_current_that_acts_against_the_readings_brute_force",
	 test_the_current_that_acts_against_the_readings_brute_force},
	{"the_rigid_body_transfer_of_a_wrench", test_the_rigid_body_transfer_of_a_wrench},
	{"a_deviated_rig_is_calibrated_to_its_truth", test_a_deviated_rig_is_calibrated_to_its_truth},
	{"a_deviated_rig_with_sensor_gains_is_calibrated_to_its_truth",
	 test_a_deviated_rig_with_sensor_gains_is_calibrated_to_its_truth},
	{"a_rig_with_the_papers_stiffness_error_is_calibrated_to_its_truth",
	 test_a_rig_with_the_papers_stiffness_error_is_calibrated_to_its_truth},
	{"a_rig_with_a_hostile_but_loadable_calibration_keeps_its_limits",
	 test_a_rig_with_a_hostile_but_loadable_calibration_keeps_its_limits},
	{"a_calibration_corrects_the_hold_and_bad_files_are_refused",
	 test_a_calibration_corrects_the_hold_and_bad_files_are_refused},
	{"the_excitation_keeps_the_limits_and_ends_by_itself",
	 test_the_excitation_keeps_the_limits_and_ends_by_itself},
};
TEST_MAIN(cases)
