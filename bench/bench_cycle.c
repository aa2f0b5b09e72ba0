/* bench_cycle.c - how long one control cycle takes to compute, on this machine.
 *
 *   maglev_bench_cycle [SOURCE_DIR] [CYCLES] [field|paper]   (--help: the defaults)
 *
 * Runs the package's rig (urdf/ + config/) levitating in hold and times loop_cycle()
 * without the real-time thread: (a) with the simulated rig, whose plant integration
 * (10 RK4 steps per cycle) is part of every cycle, and (b) with a replay backend that hands
 * back a recorded sample and drops the write, which leaves only what the real rig's cycle
 * computes (estimator, controller, allocator, hand-over). Prints median, 99th percentile
 * and maximum per cycle. Results and the machine they came from: docs/benchmarks.md.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../src/tools/cli.h"
#include "bench_common.h"
#include "maglev/alloc.h"
#include "maglev/estimator.h"
#include "maglev/field_poly.h"

static struct bench bench;

/* A backend that returns one recorded sample and accepts every write. */
struct hw_replay {
	struct hw hw;
	struct hw_sample sample;
};

static int replay_read(struct hw *hw, struct hw_sample *out)
{
	struct hw_replay *r = maglev_container_of(hw, struct hw_replay, hw);

	/* the same sample, not a fresh one (seq unchanged): as fresh, its unchanging readings
	 * would be excluded as frozen after 20 cycles and the cycle measured degraded */
	*out = r->sample;
	return 0;
}

static int replay_write(struct hw *hw, const struct hw_command *cmd)
{
	(void)hw;
	(void)cmd;
	return 0;
}

static void replay_stop(struct hw *hw)
{
	(void)hw;
}

static const struct hw_ops replay_ops = {"replay", replay_read, replay_write, replay_stop,
					 replay_stop};

static void report(const char *name, double *t, long n)
{
	qsort(t, (size_t)n, sizeof(double), bench_cmp_double);
	printf("%-34s median %6.2f us   p99 %6.2f us   max %7.2f us   (%ld cycles)\n", name,
	       t[n / 2] * 1e6, t[(long)(n * 0.99)] * 1e6, t[n - 1] * 1e6, n);
}

/* Run warmup cycles, then time n cycles one by one and report them. */
static void measure(struct maglev_loop *lp, long warmup, double *t, long n, const char *name)
{
	for (long k = 0; k < warmup; k++)
		loop_cycle(lp);
	for (long k = 0; k < n; k++) {
		double t0 = bench_now_s();
		loop_cycle(lp);
		t[k] = bench_now_s() - t0;
	}
	report(name, t, n);
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_bench_cycle [SOURCE_DIR] [CYCLES] [field|paper]\n"
		"\n"
		"How long one control cycle takes to compute: loop_cycle() timed in hold, with the\n"
		"simulated rig and with a replay backend (what the real rig's cycle computes); median,\n"
		"99th percentile and maximum (docs/benchmarks.md).\n"
		"\n"
		"  SOURCE_DIR    the package: urdf/ and config/ (default: .)\n"
		"  CYCLES        cycles timed in each run, a whole number; fewer than 100 are taken\n"
		"                as 100 (default: 100000)\n"
		"  field|paper   the simulated plant (default: field)\n"
		"  -h, --help    print this text and exit\n"
		"  --version     print the version and exit\n"
		"\n"
		"Exit status: 0 done; 1 the bench does not start; 2 a usage error.\n");
}

int main(int argc, char **argv)
{
	static const struct option options[] = {CLI_STD_OPTIONS, {0}};
	struct cli cli = {.prog = "maglev_bench_cycle", .usage = usage, .options = options};
	const char *dir = ".", *plant = "field";
	long n = 100000;
	static struct bench_config b;
	char err[256];

	for (int n_args = 0, o; (o = cli_next(&cli, argc, argv)) != -1; n_args++) {
		if (n_args == 0)
			dir = optarg;
		else if (n_args == 1)
			n = cli_count("CYCLES", optarg, 0, 1000000000L);
		else if (n_args == 2 && (!strcmp(optarg, "field") || !strcmp(optarg, "paper")))
			plant = optarg;
		else if (n_args == 2)
			cli_usage_error(&cli, "'%.32s' is not a plant (field or paper)", optarg);
		else
			cli_usage_error(&cli, "too many arguments ('%s')", optarg);
	}
	if (n < 100)
		n = 100;
	bench_load(dir, &b);
	bench_set_plant(&b, plant);
	bench_open_or_die(&bench, &b);
	struct hw_sim *sim = bench_sim(&bench);
	const struct loop_config lc = b.loop;
	printf("plant: %s, simulated at %.0f Hz (%d substeps per cycle)\n", plant, b.sim.rate_hz,
	       sim->substeps);

	struct maglev_loop *lp = bench.loop;
	struct ctl_command cmd = {0};
	double *t = malloc(sizeof(double) * (size_t)n);
	if (!t)
		bench_die("bench", "out of memory");
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(lp, &cmd);
	/* lift off and settle in hold, then time */
	measure(lp, (long)(2.0 * lc.rate_hz), t, n, "cycle with the simulated rig");

	/* replay: the same controller state, a recorded sample, no plant */
	static struct hw_replay rep;
	hw_init(&rep.hw, &replay_ops, b.rig.n_coils, bench.model.lin.limit_a);
	if (hw_read(&sim->hw, &rep.sample))
		bench_die("sample", "read failed");
	/* the bench's controller on the replaying backend, no simulated rig: the loop alone */
	const struct loop_parts parts = {&rep.hw, &bench.cfg.rig, &bench.model.lin, bench.cfg.ctl,
					 ctl_model_wmap(&bench.model), NULL, NULL, NULL};
	if (loop_create(&lp, &parts, &lc, err, sizeof(err)))
		bench_die("loop", err);
	loop_post(lp, &cmd);
	measure(lp, 1000, t, n, "cycle without plant (replay)");

	/* its parts, timed alone on the same sample (the counts per part: callgrind,
	 * docs/benchmarks.md): the pose solve from the last pose, as every cycle makes it;
	 * W(q) and its allocation, as a cycle makes them when the pose has moved more than
	 * CTL_WMAP_REUSE_* since their last evaluation (a move; not in hold) */
	{
		double q0[AX_COUNT] = {0}, q[AX_COUNT], W[AX_COUNT][MAGLEV_MAX_COILS];
		const uint32_t all = (1u << b.rig.n_sensors) - 1;
		est_solve_pose(&bench.cfg.rig, rep.sample.gap_m, all, q0, q0, NULL);
		for (long k = 0; k < n; k++) {
			double t0 = bench_now_s();
			est_solve_pose(&bench.cfg.rig, rep.sample.gap_m, all, q0, q, NULL);
			t[k] = bench_now_s() - t0;
		}
		report("  pose solve (from the last pose)", t, n);
		struct field_poly *wm = ctl_model_wmap(&bench.model);
		static struct alloc al;
		if (wm && alloc_init(&al, &bench.model.lin, 0) == 0) {
			for (long k = 0; k < n; k++) {
				double qk[AX_COUNT];
				memcpy(qk, q, sizeof(qk));
				qk[AX_X] += 1e-9 * (double)(k % 100); /* (a new pose each time) */
				double t0 = bench_now_s();
				if (field_poly_matrix(wm, qk, W))
					alloc_update(&al, W);
				t[k] = bench_now_s() - t0;
			}
			report("  W(q) and its allocation (moving)", t, n);
		}
	}
	printf("loop period at %.0f Hz: %.1f us\n", lc.rate_hz, 1e6 / lc.rate_hz);
	loop_destroy(lp);
	bench_close(&bench);
	free(t);
	return 0;
}
