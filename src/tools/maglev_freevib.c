/* maglev_freevib.c - the free-vibration experiment's analysis: from a recording of the
 * running server (recorder.h) in which one axis was released, the natural frequency and
 * damping by logarithmic decrement (freevib.h, as the paper reads Fig. 10), a CSV and a PNG.
 *
 *   maglev_freevib FILE.rec AXIS OUT_DIR NAME [--truth] [--min-swing S]
 *
 * AXIS: x y z roll pitch yaw. The samples taken are those with AXIS released; the signal
 * is the estimated pose (--truth: the simulated rig's true pose). min_swing, the
 * hysteresis of a turning point, is by default 5 x the gap sensors' noise (1 um, 10 urad).
 * Writes OUT_DIR/NAME.csv (t_s from the release, the estimate and, on the simulator, the
 * truth) and OUT_DIR/NAME.png (gnuplot), prints the figures and one line
 * "freevib-json: {...}". OUT_DIR is made, with its parents, when missing. Exit 1 when the
 * recording has no such release or too few turns, 2 on a usage error.
 * (rosrun maglev_bench freevib runs the whole experiment on the server and calls this.)
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "maglev/freevib.h"
#include "maglev/rec_ring.h"
#include "maglev/recorder.h"
#include "cli.h"
#include "model_figures.h"

static const char *const axis_names[AX_COUNT] = {"x", "y", "z", "roll", "pitch", "yaw"};

static void die(const char *what)
{
	fprintf(stderr, "maglev_freevib: %s\n", what);
	exit(1);
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_freevib FILE.rec AXIS OUT_DIR NAME [--truth] [--min-swing S]\n"
		"\n"
		"The free-vibration experiment's analysis: from a recording of the running server in\n"
		"which AXIS was released, the natural frequency and damping by logarithmic decrement,\n"
		"OUT_DIR/NAME.csv and OUT_DIR/NAME.png (gnuplot), and one line \"freevib-json: {...}\".\n"
		"\n"
		"  FILE.rec        the recording (the server's /maglev/record/start)\n"
		"  AXIS            the released axis: x y z roll pitch yaw\n"
		"  OUT_DIR         where NAME.csv and NAME.png go; made, with its parents, when\n"
		"                  missing\n"
		"  NAME            the files' name, without extension\n"
		"  --truth         analyse the simulated rig's true pose (default: the estimate)\n"
		"  --min-swing S   the hysteresis of a turning point, m (x y z) or rad (roll pitch\n"
		"                  yaw), 0 or more (default: 1e-6 m, 1e-5 rad: 5 x the gap sensors'\n"
		"                  noise)\n"
		"  -h, --help      print this text and exit\n"
		"  --version       print the version and exit\n"
		"\n"
		"Exit status: 0 done; 1 the recording cannot be read, has no such release, has too\n"
		"few turning points, or a file cannot be written; 2 a usage error.\n");
}

int main(int argc, char **argv)
{
	enum { OPT_TRUTH = CLI_OPT, OPT_MIN_SWING };
	static const struct option options[] = {
		{"truth", no_argument, NULL, OPT_TRUTH},
		{"min-swing", required_argument, NULL, OPT_MIN_SWING},
		CLI_STD_OPTIONS,
		{0},
	};
	struct cli cli = {.prog = "maglev_freevib", .usage = usage, .options = options};
	const char *args[4] = {NULL, NULL, NULL, NULL}; /* FILE.rec AXIS OUT_DIR NAME */
	int axis = -1, truth = 0, n_args = 0;
	double min_swing = -1;

	for (int o; (o = cli_next(&cli, argc, argv)) != -1;) {
		if (o == OPT_TRUTH) {
			truth = 1;
		} else if (o == OPT_MIN_SWING) {
			min_swing = cli_number("--min-swing", optarg);
			if (min_swing < 0)
				cli_usage_error(&cli, "--min-swing: 0 or more (m or rad)");
		} else if (n_args < 4) {
			args[n_args++] = optarg;
		} else {
			cli_usage_error(&cli, "too many arguments ('%s')", optarg);
		}
	}
	if (n_args < 4)
		cli_usage_error(&cli, "FILE.rec AXIS OUT_DIR NAME: %d of the 4 given", n_args);
	const char *rec_path = args[0], *out_dir = args[2], *name = args[3];
	for (int a = 0; a < AX_COUNT; a++)
		if (!strcmp(args[1], axis_names[a]))
			axis = a;
	if (axis < 0)
		cli_usage_error(&cli, "AXIS '%.32s' is not one of x y z roll pitch yaw", args[1]);
	if (min_swing < 0)
		min_swing = axis < 3 ? 1e-6 : 1e-5;
	FILE *in = fopen(rec_path, "rb");
	if (!in)
		die("cannot open the recording");
	struct recorder_header h;
	if (fread(&h, sizeof(h), 1, in) != 1 || memcmp(h.magic, REC_MAGIC, sizeof(h.magic)) ||
	    h.version != REC_VERSION || h.sample_bytes != sizeof(struct rec_sample) ||
	    h.header_bytes != sizeof(h))
		die("not a recording of this version (maglev_rec2csv says more)");
	size_t cap = 1 << 16, n = 0;
	double *t = malloc(cap * sizeof(double)), *x = malloc(cap * sizeof(double)),
	       *xt = malloc(cap * sizeof(double));
	struct rec_sample s;
	double t0 = NAN;
	while (t && x && xt && fread(&s, sizeof(s), 1, in) == 1) {
		if (!(s.released_mask & (1u << axis))) {
			if (n > 0)
				break; /* the first release only */
			continue;
		}
		if (n == cap) {
			cap *= 2;
			t = realloc(t, cap * sizeof(double));
			x = realloc(x, cap * sizeof(double));
			xt = realloc(xt, cap * sizeof(double));
			if (!t || !x || !xt)
				die("out of memory");
		}
		if (n == 0)
			t0 = s.t_s;
		t[n] = s.t_s - t0;
		x[n] = s.pose[axis];
		xt[n] = s.truth_pose[axis];
		n++;
	}
	fclose(in);
	if (n < 10)
		die("the recording has no release of that axis (call /maglev/release while "
		    "recording)");
	const int have_truth = isfinite(xt[0]);
	if (truth && !have_truth)
		die("--truth: the recording has no true pose (not the simulated rig)");
	struct freevib_result r;
	if (freevib_estimate(t, truth ? xt : x, n, h.inertia[axis], min_swing, &r))
		die("fewer than 4 turning points: a longer ring, a larger amplitude, or a smaller "
		    "--min-swing");

	cli_output_dir(&cli, "OUT_DIR", out_dir);
	char path[1200];
	snprintf(path, sizeof(path), "%s/%s.csv", out_dir, name);
	FILE *o = fopen(path, "w");
	if (!o)
		die("cannot write the CSV");
	const char *u = axis < 3 ? "m" : "rad";
	fprintf(o, "t_s,%s_estimated_%s%s%s%s\n", axis_names[axis], u, have_truth ? "," : "",
		have_truth ? axis_names[axis] : "", have_truth ? (axis < 3 ? "_true_m" : "_true_rad")
							  : "");
	for (size_t k = 0; k < n; k++) {
		fprintf(o, "%.6f,%.9g", t[k], x[k]);
		if (have_truth)
			fprintf(o, ",%.9g", xt[k]);
		fputc('\n', o);
	}
	fclose(o);
	char title[256];
	snprintf(title, sizeof(title),
		 "free vibration of %s: %.3f Hz, zeta %.4f (logarithmic decrement %.4f)",
		 axis_names[axis], r.f_natural_hz, r.zeta, r.decrement);
	int png = model_plot(out_dir, name, title, "t (s)", 1.0,
			     axis < 3 ? "position (m)" : "angle (rad)", have_truth ? 3 : 2, NULL);
	const double w = 2.0 * MAGLEV_PI * r.f_natural_hz;
	const double k = h.inertia[axis] * w * w;
	printf("free vibration of %s over %.2f s (%zu samples, %d turning points): natural "
	       "frequency %.4f Hz (damped %.4f Hz), damping ratio %.4f, logarithmic decrement "
	       "%.4f, damping %.4g %s, stiffness %.4g %s\n",
	       axis_names[axis], t[n - 1], n, r.n_extrema, r.f_natural_hz, r.f_damped_hz, r.zeta,
	       r.decrement, r.damping, axis < 3 ? "N s/m" : "N m s", k,
	       axis < 3 ? "N/m" : "N m/rad");
	printf("wrote %s/%s.csv%s\n", out_dir, name, png == 0 ? " and .png" : " (no PNG)");
	printf("freevib-json: {\"axis\": \"%s\", \"samples\": %zu, \"n_extrema\": %d, "
	       "\"f_natural_hz\": %.6g, \"f_damped_hz\": %.6g, \"zeta\": %.6g, \"decrement\": %.6g, "
	       "\"damping\": %.6g, \"stiffness\": %.6g, \"csv\": \"%s/%s.csv\", \"png\": %s}\n",
	       axis_names[axis], n, r.n_extrema, r.f_natural_hz, r.f_damped_hz, r.zeta,
	       r.decrement, r.damping, k, out_dir, name, png == 0 ? "true" : "false");
	free(t);
	free(x);
	free(xt);
	return 0;
}
