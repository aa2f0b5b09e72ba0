/* bench_plant.c - the cost of one physics step of the simulated rig's `field` plant (all
 * 14 x 14 coil-magnet pairs, rigid body, amplifiers, sensors), on this machine.
 *
 *   maglev_bench_plant [SOURCE_DIR] [CYCLES] [DEGREE|tables]
 *
 * The package's rig (urdf/ + config/) levitates under its controller; after 2 s of hold,
 * every plant advance (hw_write: one loop period of sim/rate_hz substeps, each amplifiers,
 * one RK4 step and the sensor samples) is timed. Prints the time per physics step and how
 * much faster than real time the plant runs. DEGREE overrides sim/field_degree; `tables`
 * evaluates the tables at every RK4 stage (the reference the polynomial is fitted to).
 *
 * Instructions per step, independent of the machine's load:
 *   valgrind --tool=callgrind --toggle-collect=measured_write maglev_bench_plant . 2000
 * then Ir of measured_write / (CYCLES x substeps); the program prints the divisor.
 * Results and the machine they came from: docs/benchmarks.md. maglev_bench_plant --help: the
 * defaults.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../src/tools/cli.h"
#include "bench_common.h"

static struct bench_config b;
static struct bench bench;
static struct hw *sim_hw; /* the simulated rig's backend, behind the timed one */

/* A backend in front of the simulated one that times its writes once `measuring`. */
struct hw_timed {
	struct hw hw;
	bool measuring;
	double *t;
	long n, cap;
};

static int timed_read(struct hw *hw, struct hw_sample *out)
{
	(void)hw;
	return hw_read(sim_hw, out);
}

/* Not static and not inlined, so that callgrind can count it alone. */
__attribute__((noinline)) int measured_write(const struct hw_command *cmd);
__attribute__((noinline)) int measured_write(const struct hw_command *cmd)
{
	return hw_write(sim_hw, cmd);
}

static int timed_write(struct hw *hw, const struct hw_command *cmd)
{
	struct hw_timed *tw = maglev_container_of(hw, struct hw_timed, hw);

	if (!tw->measuring || tw->n >= tw->cap)
		return hw_write(sim_hw, cmd);
	double t0 = bench_now_s();
	int rc = measured_write(cmd);
	tw->t[tw->n++] = bench_now_s() - t0;
	return rc;
}

static void timed_stop(struct hw *hw)
{
	(void)hw;
	hw_safe_stop(sim_hw);
}

static const struct hw_ops timed_ops = {"timed-sim", timed_read, timed_write, timed_stop,
					timed_stop};

static struct hw_timed tw;

static struct hw *wrap_timed(struct hw *inner, void *ctx)
{
	(void)ctx;
	sim_hw = inner;
	hw_init(&tw.hw, &timed_ops, inner->n_coils, inner->limit_a);
	return &tw.hw;
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_bench_plant [SOURCE_DIR] [CYCLES] [DEGREE|tables]\n"
		"\n"
		"The cost of one physics step of the simulated rig's field plant: after 2 s of hold\n"
		"under the controller, every plant advance timed; the time per physics step and how\n"
		"much faster than real time the plant runs (docs/benchmarks.md).\n"
		"\n"
		"  SOURCE_DIR   the package: urdf/ and config/ (default: .)\n"
		"  CYCLES       loop periods timed, a whole number; fewer than 100 are taken as 100\n"
		"               (default: 20000)\n"
		"  DEGREE       the force polynomial's degree, sim/field_degree, 1 to 5 (default:\n"
		"               sim/field_degree of config/sim.yaml)\n"
		"  tables       the tables at every RK4 stage instead (sim/field_degree 0)\n"
		"  -h, --help   print this text and exit\n"
		"  --version    print the version and exit\n"
		"\n"
		"Instructions per step: valgrind --tool=callgrind --toggle-collect=measured_write\n"
		"maglev_bench_plant . 2000, then Ir of measured_write / the printed divisor.\n"
		"Exit status: 0 done; 1 the bench does not start; 2 a usage error.\n");
}

int main(int argc, char **argv)
{
	static const struct option options[] = {CLI_STD_OPTIONS, {0}};
	struct cli cli = {.prog = "maglev_bench_plant", .usage = usage, .options = options};
	const char *dir = ".", *degree = NULL;
	long n = 20000;

	for (int n_args = 0, o; (o = cli_next(&cli, argc, argv)) != -1; n_args++) {
		if (n_args == 0)
			dir = optarg;
		else if (n_args == 1)
			n = cli_count("CYCLES", optarg, 0, 1000000000L);
		else if (n_args == 2)
			degree = strcmp(optarg, "tables") == 0
					 ? "0"
					 : (cli_count("DEGREE", optarg, 1, 1000), optarg);
		else
			cli_usage_error(&cli, "too many arguments ('%s')", optarg);
	}
	if (n < 100)
		n = 100;
	bench_load(dir, &b);
	bench_set_plant(&b, "field");
	if (degree) /* through the sim/ table, so that its range applies */
		bench_set(&b, "sim/field_degree", degree);
	b.wrap_hw = wrap_timed;
	double t0 = bench_now_s();
	bench_open_or_die(&bench, &b);
	double t_open = bench_now_s() - t0;
	const struct hw_sim *const sim = bench_sim(&bench);
	const struct plant *const plant = bench_plant(&bench);
	const struct field_poly *fp = plant->poly;
	printf("field plant at %.0f Hz (%d substeps per %.0f Hz loop period), the bench (plant, "
	       "controller model, loop) set up in %.2f s\n",
	       b.sim.rate_hz, sim->substeps, b.loop.rate_hz, t_open);
	if (fp)
		printf("forces: degree-%d pose polynomial (%d monomials), fitted to the tables at %d "
		       "poses;\n  on %s: RMS error %.2e of the forces, largest %.2e N/A, "
		       "%.2e N m/A\n",
		       fp->degree, fp->n_mono, fp->fit.n_fit,
		       fp->fit.n_check ? "other poses" : "(no check poses)", fp->fit.rms_rel,
		       fp->fit.max_force_n_per_a, fp->fit.max_torque_n_m_per_a);
	else
		printf("forces: tables at every RK4 stage\n");

	tw.t = malloc(sizeof(double) * (size_t)n);
	tw.cap = n;
	if (!tw.t)
		bench_die("bench", "out of memory");
	struct maglev_loop *lp = bench.loop;
	struct ctl_command cmd = {0};
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(lp, &cmd);
	for (long k = 0; k < (long)(2.0 * b.loop.rate_hz); k++)
		loop_cycle(lp);
	uint64_t misses0 = plant->poly_misses;
	tw.measuring = true;
	while (tw.n < n)
		loop_cycle(lp);
	tw.measuring = false;

	struct maglev_snapshot snap;
	loop_snapshot(lp, &snap);
	double sum = 0.0;
	for (long k = 0; k < n; k++)
		sum += tw.t[k];
	qsort(tw.t, (size_t)n, sizeof(double), bench_cmp_double);
	double steps = (double)sim->substeps, period = 1.0 / b.loop.rate_hz;
	printf("physics step: mean %7.0f ns   median %7.0f ns   p99 %7.0f ns   (%ld x %d steps)\n",
	       sum / n / steps * 1e9, tw.t[n / 2] / steps * 1e9, tw.t[(long)(n * 0.99)] / steps * 1e9,
	       n, sim->substeps);
	printf("faster than real time: %.1f x (mean), %.1f x (median)\n", period / (sum / n),
	       period / tw.t[n / 2]);
	printf("mode at the end: %s; RK4 stages outside the polynomial's box: %llu\n",
	       ctl_mode_name(snap.mode), (unsigned long long)(plant->poly_misses - misses0));
	printf("callgrind divisor (measured steps): %ld\n", n * (long)sim->substeps);
	bench_close(&bench);
	free(tw.t);
	return 0;
}
