/* bench_calib_campaign.c - the calibration on many random simulated rigs (issue 18,
 * docs/calibration.md): each rig's hidden truth drawn within the ranges (coils
 * +-15 %, magnets +-5 %, mass +-10 %, centre of mass +-0.5 mm, sensor offsets +-20 um,
 * gains +-3 %), calibrated by the same run as maglev_calibrate (stepped), and every
 * identified value compared with that truth. One line per rig and a summary; exit 1 when a
 * rig misses a bound (accel scales 2 %, centre of mass 50 um, offsets 2 um).
 *
 *   build/core/maglev_bench_calib_campaign [RIGS [FIRST_SEED]]     (default 20 1)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_common.h"
#include "maglev/app/calibrate.h"

/* x in [-1, 1) from a 64-bit LCG */
static double uniform(uint64_t *s)
{
	*s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
	return (double)(*s >> 11) / (double)(1ULL << 53) * 2.0 - 1.0;
}

static void deviate(struct bench_config *cfg, uint64_t seed)
{
	uint64_t s = seed * 0x9E3779B97F4A7C15ULL + 1;
	struct plant_deviation *d = &cfg->plant.dev;
	for (int j = 0; j < cfg->rig.n_coils; j++) {
		d->coil_force_scale[j] = 1.0 + 0.15 * uniform(&s);
		d->magnet_br_scale[j] = 1.0 + 0.05 * uniform(&s);
	}
	d->n_coil_force_scale = d->n_magnet_br_scale = cfg->rig.n_coils;
	d->mass_scale = 1.0 + 0.1 * uniform(&s);
	for (int i = 0; i < 3; i++)
		d->com_offset_m[i] = 0.5e-3 * uniform(&s);
	d->n_com_offset_m = 3;
	for (int k = 0; k < cfg->rig.n_sensors; k++) {
		cfg->sim.sensor_offset_m[k] = 20e-6 * uniform(&s);
		cfg->sim.sensor_gain[k] = 1.0 + 0.03 * uniform(&s);
	}
	cfg->sim.n_sensor_offset_m = cfg->sim.n_sensor_gain = cfg->rig.n_sensors;
	cfg->sim.seed = (int)(seed % 2147483647);
}

static int step_cycle(void *ctx, struct maglev_snapshot *s)
{
	struct bench *b = ctx;
	loop_cycle(b->loop);
	return bench_snapshot(b->loop, s) ? 0 : MAGLEV_EIO;
}

int main(int argc, char **argv)
{
	const int rigs = argc > 1 ? atoi(argv[1]) : 20;
	const uint64_t first = argc > 2 ? strtoull(argv[2], NULL, 10) : 1;
	static struct bench_config base, cfg;
	static struct bench b;
	int missed = 0;
	double worst_acc = 0, worst_com = 0, worst_off = 0, worst_gain = 0, sum2 = 0;
	long n_acc = 0;

	bench_load(MAGLEV_SOURCE_DIR, &base);
	bench_set_plant(&base, "field");
	base.loop.rt_priority = 0;
	base.loop.lock_memory = 0;
	base.loop.cpu = -1;
	printf("| rig | accel scale: worst error, rms | centre of mass: worst error | gains: worst "
	       "error (identified) | offsets: worst error (identified) | rig time |\n");
	printf("|---|---|---|---|---|---|\n");
	for (int n = 0; n < rigs; n++) {
		const uint64_t seed = first + (uint64_t)n;
		char err[512];
		cfg = base;
		deviate(&cfg, seed);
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
		const bool ok = na == cfg.rig.n_coils && wa < 0.02 && wc < 50e-6 && wo < 2e-6;
		missed += !ok;
		worst_acc = fmax(worst_acc, wa);
		worst_com = fmax(worst_com, wc);
		worst_gain = fmax(worst_gain, wg);
		worst_off = fmax(worst_off, wo);
		sum2 += s2;
		n_acc += na;
		printf("| %llu | %.2f %%, %.2f %% (%d) | %.1f um (%d axes) | %.2f %% (%d) | %.2f um (%d) | "
		       "%.1f s |%s\n",
		       (unsigned long long)seed, 100 * wa, 100 * sqrt(s2 / (na ? na : 1)), na, 1e6 * wc,
		       nc, 100 * wg, ng, 1e6 * wo, no, rep.rig_time_s, ok ? "" : " MISSED");
		fflush(stdout);
		bench_cmd_destroy(&cmd);
		bench_close(&b);
	}
	printf("\n%d rigs: accel scales worst %.2f %% (rms %.2f %%), centre of mass worst %.1f um, "
	       "gains worst %.2f %%, offsets worst %.2f um; %d missed a bound\n",
	       rigs, 100 * worst_acc, 100 * sqrt(sum2 / (n_acc ? n_acc : 1)), 1e6 * worst_com,
	       100 * worst_gain, 1e6 * worst_off, missed);
	return missed ? 1 : 0;
}
