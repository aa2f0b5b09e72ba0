/* bench_cycle.c - how long one control cycle takes to compute, on this machine.
 *
 *   maglev_bench_cycle [SOURCE_DIR] [CYCLES] [field|paper]   (default field)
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

#include "bench_common.h"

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

int main(int argc, char **argv)
{
	const char *dir = argc > 1 ? argv[1] : ".";
	long n = argc > 2 ? atol(argv[2]) : 100000;
	static struct bench_config b;
	char err[256];

	if (n < 100)
		n = 100;
	bench_load(dir, &b);
	const char *plant = argc > 3 && strcmp(argv[3], "paper") == 0 ? "paper" : "field";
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
					 ctl_model_wmap(&bench.model), NULL};
	if (loop_create(&lp, &parts, &lc, err, sizeof(err)))
		bench_die("loop", err);
	loop_post(lp, &cmd);
	measure(lp, 1000, t, n, "cycle without plant (replay)");
	printf("loop period at %.0f Hz: %.1f us\n", lc.rate_hz, 1e6 / lc.rate_hz);
	loop_destroy(lp);
	bench_close(&bench);
	free(t);
	return 0;
}
