/* bench_control.c - control quality on the simulated rig: the `field` plant (all 14 x 14
 * pairs, three unstable modes with solid magnets) with the configured sensor noise, quantisation, latency and
 * amplifiers, under the package's controller at its configured rates (issue 4).
 *
 *   maglev_bench_control [SOURCE_DIR] [all|hold|steps|robust]
 *   maglev_bench_control SOURCE_DIR plant STIFFNESS FORCE [STIFFNESS FORCE ...]
 *                        (robustness runs with the plant's scales, one after the other)
 *
 * hold:   RMS error of the true pose per axis over 5 s of hold, against the floor that the
 *         sensor noise alone imposes through the estimator: the static least-squares pose
 *         from one set of readings has the covariance sigma^2 (H^T H)^-1 (H the sensors'
 *         Jacobian at the nominal pose, sigma the noise with the quantisation's q^2/12).
 * steps:  1 mm in X, Y, Z and 1 degree about each axis from hold: settling time to 1 um /
 *         10 urad after the goal is posted (the issue: 150 ms), overshoot (at most 5 %),
 *         the largest excursion of the other axes, and the largest coil current against
 *         its limit.
 * robust: the plant's stiffness and force constants off by +-20 % from the model the
 *         controller is designed on: hold and a 1 mm X step; then the margins (how far
 *         each can go, the other nominal, before the bench no longer holds and steps).
 * Results and the machine they came from: docs/benchmarks.md. maglev_bench_control --help: the
 * defaults.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../src/tools/cli.h"
#include "bench_common.h"
#include "maglev/field_poly.h"
#include "maglev/linalg.h"

static struct bench_config b;
static struct bench bench;
static struct hw_sim *sim;
static struct plant *plant; /* sim's */
static struct maglev_loop *lp;
static struct ctl_command cmd;
static double q_rest[AX_COUNT];

static void new_loop(void)
{
	char err[256];
	double zero[AX_COUNT] = {0}, i0[MAGLEV_MAX_COILS] = {0};

	plant_set_state(plant, q_rest, zero);
	hw_sim_set_currents(sim, i0);
	bench.cfg.ctl = b.ctl;
	if (bench_restart_loop(&bench, err, sizeof(err)))
		bench_die("loop", err);
	lp = bench.loop;
	memset(&cmd, 0, sizeof(cmd));
	/* the readings in flight (0.1 ms) are of the previous run's end, which may have been
	 * a blow-up: let the sensors see the new state before anything is asked */
	for (int k = 0; k < 20; k++)
		loop_cycle(lp);
}

static void post_request(int request)
{
	cmd.request_seq++;
	cmd.request = request;
	loop_post(lp, &cmd);
}

static void post_goal(const double g[AX_COUNT])
{
	cmd.goal_seq++;
	memcpy(cmd.goal, g, sizeof(cmd.goal));
	loop_post(lp, &cmd);
}

static struct maglev_snapshot snap;

static void cycle(void)
{
	loop_cycle(lp);
	loop_snapshot(lp, &snap);
}

static void run_s(double s)
{
	for (long k = 0; k < lround(s * b.loop.rate_hz); k++)
		cycle();
}

/* Lift off and wait for hold (at most 5 s); true when it got there without a fault. */
static bool levitate(void)
{
	post_request(CTL_REQ_LEVITATE);
	for (long k = 0; k < lround(5.0 * b.loop.rate_hz); k++) {
		cycle();
		if (snap.mode == CTL_HOLD)
			return snap.faults == 0;
	}
	return false;
}

/* The largest setpoint of this cycle against its limit, as the controller sent it (before
 * hw_write() would clamp it, so a value above 1 would show). */
static double max_current_ratio(void)
{
	double r = 0.0;

	for (int j = 0; j < b.rig.n_coils; j++)
		r = fmax(r, fabs(snap.current_a[j]) / bench.model.lin.limit_a[j]);
	return r;
}

static double tol(int a)
{
	return a < 3 ? 1e-6 : 10e-6;
}

struct step_result {
	double settle_s;   /* INFINITY: never within tolerance for good */
	double overshoot;  /* fraction of the step */
	double cross_m, cross_rad; /* largest excursion of the other axes */
	double current_ratio;
	bool ok;           /* hold without faults throughout */
};

/* A step of amp on axis a from hold at the origin, recorded for 0.6 s, then back. */
static struct step_result step(int a, double amp)
{
	struct step_result r = {0};
	double g[AX_COUNT] = {0}, t0 = snap.t_s, last_out = 0.0;

	g[a] = amp;
	post_goal(g);
	r.ok = true;
	for (long k = 0; k < lround(0.6 * b.loop.rate_hz); k++) {
		cycle();
		double t = snap.t_s - t0, e = snap.truth_pose[a] - amp;
		if (fabs(e) > tol(a))
			last_out = t;
		r.overshoot = fmax(r.overshoot, e / amp);
		for (int o = 0; o < AX_COUNT; o++) {
			if (o == a)
				continue;
			double *c = o < 3 ? &r.cross_m : &r.cross_rad;
			*c = fmax(*c, fabs(snap.truth_pose[o]));
		}
		r.current_ratio = fmax(r.current_ratio, max_current_ratio());
		r.ok = r.ok && snap.mode == CTL_HOLD && snap.faults == 0;
	}
	r.settle_s = last_out >= 0.6 - 2.0 / b.loop.rate_hz ? INFINITY : last_out;
	memset(g, 0, sizeof(g));
	post_goal(g);
	run_s(0.5);
	r.ok = r.ok && snap.mode == CTL_HOLD && snap.faults == 0;
	return r;
}

static void hold(void)
{
	double se[AX_COUNT] = {0}, ee[AX_COUNT] = {0}, H[MAGLEV_MAX_SENSORS * AX_COUNT];
	double A[AX_COUNT * AX_COUNT] = {0}, floor_[AX_COUNT];
	const int ns = b.rig.n_sensors;
	long n = 0;

	/* the floor: sigma^2 (H^T H)^-1 at the nominal pose */
	double q0[AX_COUNT] = {0};
	for (int k = 0; k < ns; k++)
		rig_sensor_jacobian(&b.rig.sensor[k], q0, &H[k * AX_COUNT]);
	for (int i = 0; i < AX_COUNT; i++)
		for (int j = 0; j < AX_COUNT; j++)
			for (int k = 0; k < ns; k++)
				A[i * AX_COUNT + j] += H[k * AX_COUNT + i] * H[k * AX_COUNT + j];
	double res = b.rig.params.sensor_resolution_m;
	double sigma = sqrt(pow(b.rig.params.sensor_noise_m * b.sim.noise_scale, 2) +
			    res * res / 12.0);
	for (int a = 0; a < AX_COUNT; a++) {
		double e[AX_COUNT] = {0}, x[AX_COUNT];
		e[a] = 1.0;
		la_solve_spd(AX_COUNT, A, e, x);
		floor_[a] = sigma * sqrt(x[a]);
	}
	new_loop();
	if (!levitate())
		bench_die("hold", "did not reach hold");
	run_s(1.0);
	for (long k = 0; k < lround(5.0 * b.loop.rate_hz); k++) {
		cycle();
		for (int a = 0; a < AX_COUNT; a++) {
			se[a] += snap.truth_pose[a] * snap.truth_pose[a];
			double d = snap.pose[a] - snap.truth_pose[a];
			ee[a] += d * d;
		}
		n++;
	}
	printf("\nHold, 5 s (sensor noise %.3g m, quantisation %.3g m, %d sensors):\n",
	       b.rig.params.sensor_noise_m * b.sim.noise_scale, res, ns);
	printf("  %-6s %14s %14s %14s %8s %8s\n", "axis", "RMS true error", "noise floor",
	       "RMS estimate", "ratio", "ratio2");
	for (int a = 0; a < AX_COUNT; a++) {
		double rms = sqrt(se[a] / n), rme = sqrt(ee[a] / n);
		printf("  %-6s %11.3g %-2s %11.3g %-2s %11.3g %-2s %8.2f %8.2f\n",
		       maglev_axis_name(a), rms, a < 3 ? "m" : "rad", floor_[a], a < 3 ? "m" : "rad",
		       rme, a < 3 ? "m" : "rad", rms / floor_[a], rms / rme);
	}
	printf("  (ratio: RMS true error / the static floor; ratio2: / the RMS error of the\n"
	       "  filtered estimate, the floor the estimator actually reaches; the issue's\n"
	       "  target is at most 1.5; mode %s, faults %u, overruns %llu)\n",
	       ctl_mode_name(snap.mode), snap.faults, (unsigned long long)snap.overruns);
}

static void steps(void)
{
	printf("\nSteps from hold (settling to 1 um / 10 urad after the goal; the issue: 150 ms, "
	       "overshoot <= 5 %%):\n");
	printf("  %-6s %12s %10s %10s %22s %14s %s\n", "axis", "step", "settle", "overshoot",
	       "other axes (m, rad)", "max |i|/limit", "");
	new_loop();
	if (!levitate())
		bench_die("steps", "did not reach hold");
	run_s(1.0);
	for (int a = 0; a < AX_COUNT; a++) {
		double amp = a < 3 ? 1e-3 : MAGLEV_PI / 180.0;
		struct step_result r = step(a, amp);
		printf("  %-6s %9.4g %-3s %7.1f ms %9.2f %% %10.3g %10.3g %14.3f %s\n",
		       maglev_axis_name(a), amp, a < 3 ? "m" : "rad", r.settle_s * 1e3,
		       100.0 * r.overshoot, r.cross_m, r.cross_rad, r.current_ratio,
		       r.ok ? "" : "(fault or left hold)");
	}
}

/* Hold and a 1 mm X step with the plant off by (s, f); true when both went well. */
static bool try_plant(double s, double f, struct step_result *out)
{
	plant_set_model_error(plant, s, f);
	new_loop();
	bool ok = levitate();
	if (ok) {
		run_s(1.0);
		ok = snap.mode == CTL_HOLD && snap.faults == 0;
	}
	if (ok) {
		*out = step(AX_X, 1e-3);
		ok = out->ok && isfinite(out->settle_s);
	}
	plant_set_model_error(plant, 1.0, 1.0);
	return ok;
}

/* The largest (or smallest) scale from 1 towards `limit` that still works, by bisection. */
static double margin(int which, double limit)
{
	double good = 1.0, bad = limit;
	struct step_result r;

	if (try_plant(which ? 1.0 : limit, which ? limit : 1.0, &r))
		return limit; /* works all the way */
	for (int it = 0; it < 7; it++) {
		double mid = 0.5 * (good + bad);
		if (try_plant(which ? 1.0 : mid, which ? mid : 1.0, &r))
			good = mid;
		else
			bad = mid;
	}
	return good;
}

static void robust(void)
{
	const double sc[4][2] = {{0.8, 0.8}, {0.8, 1.2}, {1.2, 0.8}, {1.2, 1.2}};

	printf("\nRobustness: plant stiffness and force constants off the controller's model:\n");
	printf("  %-10s %-10s %12s %12s %s\n", "stiffness", "force", "X step settle",
	       "max |i|/lim", "");
	for (int k = 0; k < 4; k++) {
		struct step_result r = {0};
		bool ok = try_plant(sc[k][0], sc[k][1], &r);
		printf("  x %-8.2f x %-8.2f %9.1f ms %12.3f %s\n", sc[k][0], sc[k][1],
		       r.settle_s * 1e3, r.current_ratio, ok ? "holds and steps" : "FAILS");
	}
	printf("  margins (the other at 1; holds and settles a 1 mm step within 0.6 s):\n");
	printf("    stiffness from x %.3f to x %.3f (searched -20 .. 100)\n", margin(0, -20.0),
	       margin(0, 100.0));
	printf("    force constants from x %.3f to x %.3f (searched 0.2 .. 3)\n", margin(1, 0.2),
	       margin(1, 3.0));
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_bench_control [SOURCE_DIR] [all|hold|steps|robust]\n"
		"       maglev_bench_control SOURCE_DIR plant STIFFNESS FORCE [STIFFNESS FORCE]...\n"
		"\n"
		"Control quality on the simulated rig's field plant under the package's controller\n"
		"(docs/benchmarks.md).\n"
		"\n"
		"  SOURCE_DIR   the package: urdf/ and config/ (default: .)\n"
		"  all          hold, steps and robust (the default)\n"
		"  hold         RMS error of the true pose per axis over 5 s of hold, against the\n"
		"               floor the sensor noise imposes\n"
		"  steps        1 mm in X, Y, Z and 1 degree about each axis from hold: settling time,\n"
		"               overshoot, cross-coupling, largest current against its limit\n"
		"  robust       the plant's stiffness and force constants off by 20 %% from the model:\n"
		"               hold and a 1 mm X step, then the margins\n"
		"  plant        one robustness run per pair, one after the other:\n"
		"  STIFFNESS    the plant's stiffness scale against the model, a factor (1: as\n"
		"               designed; may be negative)\n"
		"  FORCE        the plant's force-constant scale, a factor (1: as designed)\n"
		"  -h, --help   print this text and exit\n"
		"  --version    print the version and exit\n"
		"\n"
		"Exit status: 0 done; 1 the bench does not start or reach hold; 2 a usage error.\n");
}

int main(int argc, char **argv)
{
	static const struct option options[] = {CLI_STD_OPTIONS, {0}};
	struct cli cli = {.prog = "maglev_bench_control", .usage = usage, .options = options};
	const char *dir = ".", *what = "all";
	double scales[64]; /* plant: STIFFNESS FORCE pairs */
	int n_scales = 0, n_args = 0;

	for (int o; (o = cli_next(&cli, argc, argv)) != -1; n_args++) {
		if (n_args == 0)
			dir = optarg;
		else if (n_args == 1 && (!strcmp(optarg, "all") || !strcmp(optarg, "hold") ||
					 !strcmp(optarg, "steps") || !strcmp(optarg, "robust") ||
					 !strcmp(optarg, "plant")))
			what = optarg;
		else if (n_args == 1)
			cli_usage_error(&cli, "'%.32s' is not all, hold, steps, robust or plant",
					optarg);
		else if (!strcmp(what, "plant") && n_scales < (int)MAGLEV_ARRAY_SIZE(scales)) {
			scales[n_scales] = bench_number(n_scales % 2 ? "FORCE" : "STIFFNESS", optarg);
			n_scales++;
		} else {
			cli_usage_error(&cli, "too many arguments ('%s')", optarg);
		}
	}
	if (!strcmp(what, "plant") && (n_scales == 0 || n_scales % 2))
		cli_usage_error(&cli, "plant: STIFFNESS FORCE pairs (%s)",
				n_scales ? "a FORCE is missing" : "none given");

	bench_load(dir, &b);
	bench_set_plant(&b, "field");
	bench_open_or_die(&bench, &b);
	sim = bench_sim(&bench);
	plant = bench_plant(&bench);
	lp = bench.loop;
	double v[AX_COUNT];
	plant_state(plant, q_rest, v);
	printf("field plant at %.0f Hz, loop %.0f Hz, bandwidths %.0f Hz / %.0f Hz, observer "
	       "%.0f Hz\n",
	       b.sim.rate_hz, b.loop.rate_hz, b.ctl.bandwidth_trans_hz, b.ctl.bandwidth_rot_hz,
	       b.ctl.observer_bandwidth_hz);
	if (!strcmp(what, "all") || !strcmp(what, "hold"))
		hold();
	if (!strcmp(what, "all") || !strcmp(what, "steps"))
		steps();
	if (!strcmp(what, "all") || !strcmp(what, "robust"))
		robust();
	/* runs one after the other: plant STIFFNESS FORCE [STIFFNESS FORCE ...] */
	for (int k = 0; k + 1 < n_scales; k += 2) {
		struct step_result r = {0};
		double s = scales[k], f = scales[k + 1];
		bool ok = try_plant(s, f, &r);
		printf("stiffness x %g, force x %g: %s; X step settles in %.1f ms, mode %s, faults "
		       "%u\n",
		       s, f, ok ? "holds and steps" : "FAILS", r.settle_s * 1e3,
		       ctl_mode_name(snap.mode), snap.faults);
	}
	bench_close(&bench);
	return 0;
}
