/* bench_field.c - the cost of one field-and-gradient evaluation of a coil at a magnet's
 * position: direct (loop fields summed over the winding, 6 x 16 nodes, gradient by central
 * differences) against the interpolated per-ampere table.
 *
 *   maglev_bench_field [N]     (maglev_bench_field --help: the default)
 *
 * Results and the machine: docs/benchmarks.md. Rerun with valgrind --tool=callgrind for an
 * instruction count that does not depend on the machine's load.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "../src/tools/cli.h"
#include "maglev/field_table.h"

static double now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_bench_field [N]\n"
		"\n"
		"The cost of one field-and-gradient evaluation of the levitating coil at its magnet:\n"
		"direct (loop fields over the winding, gradient by central differences) against the\n"
		"interpolated per-ampere table, ns per point (docs/benchmarks.md).\n"
		"\n"
		"  N            points evaluated from the table (N / 1000 directly), a whole number;\n"
		"               fewer than 1000 are taken as 1000 (default: 1000000)\n"
		"  -h, --help   print this text and exit\n"
		"  --version    print the version and exit\n"
		"\n"
		"Exit status: 0 done; 1 the table cannot be built; 2 a usage error.\n");
}

int main(int argc, char **argv)
{
	static const struct option options[] = {CLI_STD_OPTIONS, {0}};
	struct cli cli = {.prog = "maglev_bench_field", .usage = usage, .options = options};
	long n = 1000000;
	struct field_coil lev;
	struct field_table t;
	double b[3], G[3][3], sink = 0.0;

	for (int n_args = 0, o; (o = cli_next(&cli, argc, argv)) != -1; n_args++) {
		if (n_args == 0)
			n = cli_count("N", optarg, 0, 1000000000L);
		else
			cli_usage_error(&cli, "too many arguments ('%s')", optarg);
	}
	if (n < 1000)
		n = 1000;
	field_coil_init(&lev, 0.015, 0.030, 0.040, 960, 6, 16);
	double t0 = now_s();
	if (field_table_build(&t, &lev, 0.035, 0.045, 2.5e-4, 0.2, 0.2, 2e-3)) {
		fprintf(stderr, "table build failed\n");
		return 1;
	}
	double t_build = now_s() - t0;
	long nd = n / 1000;
	t0 = now_s();
	for (long k = 0; k < nd; k++) {
		double p[3] = {1e-3 * (k % 7) / 7.0, 0.2e-3, -0.015 + 1e-6 * (k % 11)};
		field_coil_grad(&lev, 1.0, p, 0.0, b, G);
		sink += G[2][2];
	}
	double t_direct = (now_s() - t0) / nd;
	t0 = now_s();
	for (long k = 0; k < n; k++) {
		double p[3] = {1e-3 * (k % 7) / 7.0, 0.2e-3, -0.015 + 1e-6 * (k % 11)};
		field_table_eval(&t, p, b, G);
		sink += G[2][2];
	}
	double t_table = (now_s() - t0) / n;
	printf("levitating coil: table built in %.2f s\n", t_build);
	printf("field + gradient, direct:       %10.1f ns per point (%ld points)\n",
	       t_direct * 1e9, nd);
	printf("field + gradient, table:        %10.1f ns per point (%ld points)\n",
	       t_table * 1e9, n);
	printf("(checksum %.3g)\n", sink);
	field_table_free(&t);
	return 0;
}
