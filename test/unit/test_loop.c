/* test_loop.c - the real-time loop thread end to end: it starts, levitates the simulated
 * platform on request, hands its state over while running, lands and stops with the coils
 * off. (Functional only: timing is measured by the benchmark, not asserted here.) */
#define _GNU_SOURCE /* sched_getaffinity, CPU_SET */
#include <dirent.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "maglev/hw_sim.h"
#include "maglev/field_poly.h"
#include "maglev/freevib.h"
#include "maglev/loop.h"
#include "testlib.h"

static struct bench tb; /* the bench of make_loop() and test_paper_bench() */

/* Allocation counters: the test is linked with -Wl,--wrap=malloc (and calloc, realloc,
 * free), so every call from the core's objects comes through here. */
void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t m);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t m);
void *__wrap_realloc(void *p, size_t n);
void __wrap_free(void *p);
static bool counting;
static long allocations;

void *__wrap_malloc(size_t n)
{
	allocations += counting;
	return __real_malloc(n);
}

void *__wrap_calloc(size_t n, size_t m)
{
	allocations += counting;
	return __real_calloc(n, m);
}

void *__wrap_realloc(void *p, size_t n)
{
	allocations += counting;
	return __real_realloc(p, n);
}

void __wrap_free(void *p)
{
	allocations += counting && p;
	__real_free(p);
}

static double now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static bool wait_mode(struct maglev_loop *lp, int mode, double timeout_s,
		      struct maglev_snapshot *s)
{
	double end = now_s() + timeout_s;
	struct timespec nap = {0, 2000000};

	while (now_s() < end) {
		if (loop_snapshot(lp, s) && s->mode == mode)
			return true;
		nanosleep(&nap, NULL);
	}
	return false;
}

/* The package's rig on the simulated backend; the loop at rate_hz (0: the configured
 * rate), with normal scheduling so the tests need no privileges. */
static int make_loop_scaled(double rate_hz, double force_scale, struct maglev_loop **lp,
			    char *err, size_t errlen);

static int make_loop(double rate_hz, struct maglev_loop **lp, char *err, size_t errlen)
{
	return make_loop_scaled(rate_hz, 1.0, lp, err, errlen);
}

/* As make_loop, the simulated coils' force per ampere scaled by force_scale (a model
 * error the controller's integral action makes up for). */
static int make_loop_scaled(double rate_hz, double force_scale, struct maglev_loop **lp,
			    char *err, size_t errlen)
{
	int rc = test_paper_bench(&tb, rate_hz, force_scale, NULL, -1, err, errlen);
	*lp = tb.loop;
	return rc;
}

/* Lift off to a hold at z_m (the loop stepped by hand for s seconds). */
static void levitate_and_hold(struct maglev_loop *lp, struct ctl_command *cmd, double z_m,
			      double s)
{
	const double rate = 1.0 / loop_period_s(lp);
	cmd->request_seq++;
	cmd->request = CTL_REQ_LEVITATE;
	cmd->goal_seq++;
	cmd->goal[AX_Z] = z_m;
	loop_post(lp, cmd);
	for (long k = 0; k < lround(s * rate); k++)
		loop_cycle(lp);
}

TEST(thread_levitates_lands_and_stops)
{
	struct maglev_loop *lp;
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;
	char err[256];

	CHECK(make_loop(0.0, &lp, err, sizeof(err)) == 0);
	CHECK(loop_snapshot(lp, &s) && s.mode == CTL_IDLE);
	CHECK(loop_start(lp) == 0);
	CHECK(loop_start(lp) == MAGLEV_EBUSY);

	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(lp, &cmd);
	CHECK(wait_mode(lp, CTL_HOLD, 30.0, &s));
	CHECK(s.faults == 0);
	CHECK(fabs(s.pose[AX_Z]) < 5e-6);
	CHECK(s.current_max_abs_a > 0.5);
	uint64_t c1 = s.cycle;
	CHECK(wait_mode(lp, CTL_HOLD, 1.0, &s));

	cmd.request_seq = 2;
	cmd.request = CTL_REQ_LAND;
	loop_post(lp, &cmd);
	CHECK(wait_mode(lp, CTL_IDLE, 30.0, &s));
	CHECK(s.cycle > c1);
	CHECK(s.current_max_abs_a == 0.0);
	/* every wake-up of the thread is in the latency histogram: the snapshot of cycle k
	 * (counted from 0) comes after k + 1 wake-ups */
	uint64_t wakes = 0;
	for (int k = 0; k < LOOP_LATENCY_BINS; k++)
		wakes += s.wake_latency_hist[k];
	if (wakes != s.cycle + 1)
		fprintf(stderr, "wakes %llu, cycle %llu\n", (unsigned long long)wakes,
			(unsigned long long)s.cycle);
	CHECK(wakes == s.cycle + 1);
	loop_stop(lp);
	loop_stop(lp); /* stopping twice is harmless */
	for (int j = 0; j < tb.cfg.rig.n_coils; j++)
		CHECK(tb.sim.setpoint_a[j] == 0.0); /* the backend was stopped safely */
	bench_close(&tb);
}

TEST(latency_histogram_bins_are_powers_of_two)
{
	CHECK(loop_latency_bin(0) == 0);
	CHECK(loop_latency_bin(999) == 0);       /* < 1 us */
	CHECK(loop_latency_bin(1000) == 1);      /* [1, 2) us */
	CHECK(loop_latency_bin(1999) == 1);
	CHECK(loop_latency_bin(2000) == 2);      /* [2, 4) us */
	CHECK(loop_latency_bin(50000) == 6);     /* 50 us in [32, 64) */
	CHECK(loop_latency_bin(-5000) == 0);     /* early (cannot happen): the first bin */
	CHECK(loop_latency_bin(INT64_MAX) == LOOP_LATENCY_BINS - 1);
	CHECK(loop_latency_bin(40000000) == LOOP_LATENCY_BINS - 1); /* 40 ms: the last */
}

TEST(bad_loop_rates_are_refused)
{
	struct maglev_loop *lp = NULL;
	char err[256];

	CHECK(make_loop(0.5, &lp, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(lp == NULL);
	/* the 15 Hz bandwidth needs at least 300 Hz */
	CHECK(make_loop(100.0, &lp, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "bandwidth") != NULL);
	CHECK(lp == NULL);
}

/* No allocation or release in the cycle: lift-off, hold, goals, a preemption, a bad goal,
 * an e-stop and the landing, 6000 cycles in all, with every allocation counted. */
TEST(the_cycle_never_allocates)
{
	struct maglev_loop *lp;
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;
	char err[256];

	struct ctl_config ctl;
	double rate;

	test_load_ctl(&ctl, &rate);
	CHECK(make_loop(0.0, &lp, err, sizeof(err)) == 0);
	/* in milliseconds of loop time: lift-off, two goals (the second preempts), a NaN
	 * goal, an e-stop at 4 s and the landing it causes; 6 s in all */
	const long ms = lround(rate / 1000.0);
	counting = true;
	for (long k = 0; k < 6000 * ms; k++) {
		if (k == 0 || k == 4000 * ms) {
			cmd.request_seq++;
			cmd.request = k == 0 ? CTL_REQ_LEVITATE : CTL_REQ_ESTOP;
			loop_post(lp, &cmd);
		}
		if (k == 1500 * ms || k == 1530 * ms || k == 2500 * ms) {
			cmd.goal_seq++;
			cmd.goal[AX_X] = k == 1500 * ms ? 0.8e-3 : k == 1530 * ms ? -0.5e-3 : NAN;
			loop_post(lp, &cmd);
		}
		loop_cycle(lp);
		CHECK(loop_snapshot(lp, &s));
	}
	counting = false;
	CHECK(allocations == 0);
	CHECK(s.goals_accepted == 2 && s.goals_rejected == 1);
	CHECK(s.mode == CTL_IDLE && s.faults == CTL_FAULT_ESTOP);
	/* the counter works: allocations outside the cycle are seen */
	counting = true;
	bench_close(&tb); /* the loop's block and its two latency histograms (lat_hist.h); the
			   * paper plant and model have none */
	counting = false;
	CHECK(allocations == 3);
}

/* The same on the field plant, with the controller's W(q) at every cycle, and through the
 * sensor-loss paths: a landing on a degraded estimate and an open-loop ramp-out. */
/* A sensor silenced from another thread while the loop thread runs (the node's fault
 * injection service): the cycle applies it, the estimate leaves it out, the hold goes on;
 * restored, it is used again. Also run under ThreadSanitizer. */
TEST(sim_silence_from_another_thread_is_applied_by_the_cycle)
{
	struct maglev_loop *lp;
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;
	char err[256];
	struct timespec nap = {0, 2000000};

	CHECK(make_loop(0.0, &lp, err, sizeof(err)) == 0);
	CHECK(loop_start(lp) == 0);
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(lp, &cmd);
	CHECK(wait_mode(lp, CTL_HOLD, 30.0, &s));
	CHECK(s.est_used_mask & 0x1u);
	CHECK(hw_sim_post_silence(&tb.sim, 0x1u) == 0);
	double end = now_s() + 5.0;
	/* (a snapshot not taken, the loop writing at that instant, is tried again) */
	while (now_s() < end && (!loop_snapshot(lp, &s) || (s.est_used_mask & 0x1u)))
		nanosleep(&nap, NULL);
	CHECK(!(s.est_used_mask & 0x1u) && !(s.gap_valid_mask & 0x1u));
	CHECK(wait_mode(lp, CTL_HOLD, 1.0, &s) && s.faults == 0);
	CHECK(hw_sim_post_silence(&tb.sim, 0) == 0);
	end = now_s() + 5.0;
	while (now_s() < end && (!loop_snapshot(lp, &s) || !(s.est_used_mask & 0x1u)))
		nanosleep(&nap, NULL);
	CHECK(s.est_used_mask & 0x1u);
	CHECK(s.mode == CTL_HOLD && s.faults == 0);
	bench_close(&tb);
}

TEST(sim_faults_are_refused_without_the_simulated_rig)
{
	struct maglev_loop *lp;
	struct sim_faults f = {.silent_mask = 0x1u};
	char err[256];

	/* a bench that is not on the simulated rig (here: closed) refuses, with the reason */
	CHECK(make_loop(0.0, &lp, err, sizeof(err)) == 0);
	bench_close(&tb);
	CHECK(bench_sim_faults(&tb, &f, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "simulated rig only") != NULL);
	/* on the simulated rig, a mask beyond its sensors is refused and nothing posted */
	CHECK(make_loop(0.0, &lp, err, sizeof(err)) == 0);
	f.silent_mask = 1u << tb.cfg.rig.n_sensors;
	CHECK(bench_sim_faults(&tb, &f, err, sizeof(err)) == MAGLEV_EINVAL);
	loop_cycle(lp);
	CHECK(tb.sim.faults.silent_mask == 0);
	bench_close(&tb);
}

/* dynamic_reconfigure's path: a tuning within the safe bounds is applied by the next cycle,
 * without a jump in the currents, and the hold goes on at the new bandwidth; one outside
 * the bounds is refused with the reason and changes nothing. */
TEST(tuning_while_holding_is_bumpless_and_bounded)
{
	struct maglev_loop *lp;
	struct ctl_command cmd = {0};
	struct maglev_snapshot s, s1;
	struct ctl_tuning t;
	char err[256];

	/* coils 10 % weaker than the model, which the controller does not know */
	CHECK(make_loop_scaled(0.0, 0.9, &lp, err, sizeof(err)) == 0);
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(lp, &cmd);
	const double rate = 1.0 / loop_period_s(lp);
	for (long k = 0; k < lround(3.0 * rate); k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.mode == CTL_HOLD && s.tuning_seq == 0);
	CHECK(s.tuning.value[CTL_TUNE_BANDWIDTH_TRANS] == 15.0);

	t = s.tuning;
	t.seq = 1;
	t.value[CTL_TUNE_BANDWIDTH_TRANS] = 1000.0;
	CHECK(loop_tune(lp, &t, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "bandwidth_trans_hz") && strstr(err, "safe range 5 .. 40 Hz"));
	t.value[CTL_TUNE_BANDWIDTH_TRANS] = NAN;
	CHECK(loop_tune(lp, &t, err, sizeof(err)) == MAGLEV_ERANGE);
	t.value[CTL_TUNE_BANDWIDTH_TRANS] = 15.0;
	t.value[CTL_TUNE_MAX_ERROR_TRANS] = 0.1;
	CHECK(loop_tune(lp, &t, err, sizeof(err)) == MAGLEV_ERANGE);
	loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.tuning_seq == 0); /* nothing was posted */

	t = s.tuning;
	t.seq = 2;
	t.value[CTL_TUNE_BANDWIDTH_TRANS] = 30.0;
	t.value[CTL_TUNE_BANDWIDTH_ROT] = 25.0;
	CHECK(loop_tune(lp, &t, err, sizeof(err)) == 0);
	loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s1) && s1.tuning_seq == 2);
	CHECK(s1.tuning.value[CTL_TUNE_BANDWIDTH_TRANS] == 30.0);
	double jump = 0.0, step_max = 0.0;
	for (int j = 0; j < s.n_coils; j++)
		jump = fmax(jump, fabs(s1.current_a[j] - s.current_a[j]));
	/* the cycle-to-cycle change of the currents at the new gains (sensor noise through
	 * the derivative): the tuning's own step is no larger. (The integral's carry-over is
	 * not what this shows: the observer takes up the model error here, and the integral
	 * holds little either way.) */
	for (long k = 0; k < lround(1.0 * rate); k++) {
		loop_cycle(lp);
		CHECK(loop_snapshot(lp, &s));
		for (int j = 0; j < s.n_coils; j++)
			step_max = fmax(step_max, fabs(s.current_a[j] - s1.current_a[j]));
		s1 = s;
	}
	fprintf(stderr, "tuning step %.4f A, cycle-to-cycle steps up to %.4f A\n", jump,
		step_max);
	CHECK(jump <= 1.5 * step_max);
	CHECK(s.mode == CTL_HOLD && s.faults == 0);
	CHECK(fabs(s.truth_pose[AX_Z]) < 2e-6 && fabs(s.truth_pose[AX_X]) < 2e-6);
	bench_close(&tb);
}


/* The cycle of the loop time t at which a release posted before cycle k0 with lease L ends:
 * the controller holds the axis again in the first cycle whose time is not before
 * t(k0) + L, counted here from the loop's period alone. */
static long lease_end_cycle(long k0, double lease_s, double period_s)
{
	return (long)ceil((double)k0 + lease_s / period_s - 1e-9);
}

/* A release is a lease (issue 17): the axis is held again by the loop itself when its lease
 * runs out, to the cycle, whatever the client does; the same release posted again renews
 * it from the cycle that takes it; a lease out of range (0, 60] s is ignored and counted,
 * and changes nothing; the platform returns to its goal once held. */
TEST(a_release_is_a_lease_the_loop_ends_by_itself)
{
	struct maglev_loop *lp;
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;
	char err[256];

	CHECK(make_loop(0.0, &lp, err, sizeof(err)) == 0);
	const double dt = loop_period_s(lp);
	levitate_and_hold(lp, &cmd, 3e-4, 3.0);
	CHECK(loop_snapshot(lp, &s) && s.mode == CTL_HOLD && s.released_mask == 0);
	/* bad leases first: nothing released, each counted */
	const double bad[] = {0.0, -0.5, 60.5, NAN, INFINITY};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(bad); k++) {
		cmd.release_seq++;
		cmd.release_mask = 1u << AX_Z;
		cmd.release_for_s = bad[k];
		loop_post(lp, &cmd);
		loop_cycle(lp);
		CHECK(loop_snapshot(lp, &s) && s.released_mask == 0);
		CHECK(s.releases_refused == k + 1 && s.release_seq == cmd.release_seq);
	}
	/* released for 0.2502 s at cycle k0 (not a whole number of periods: the end is one
	 * cycle, not a rounding's choice between two) */
	const double lease_s = 0.2502;
	const long k0 = (long)s.cycle + 1; /* the next cycle takes it */
	cmd.release_seq++;
	cmd.release_for_s = lease_s;
	loop_post(lp, &cmd);
	/* renewed after 0.2 s: the end moves to a lease after the renewal */
	const long k_renew = k0 + lround(0.2 / dt);
	const long k_end = lease_end_cycle(k_renew, lease_s, dt);
	long k_held = -1;
	uint64_t rejected0 = 0;
	for (long k = k0; k <= k_end + 2000; k++) {
		if (k == k_renew) {
			cmd.release_seq++;
			loop_post(lp, &cmd);
		}
		if (k == k0 + 10) { /* a goal while released: refused, the goal stays */
			rejected0 = s.goals_rejected;
			cmd.goal_seq++;
			cmd.goal[AX_X] = 1e-4;
			loop_post(lp, &cmd);
		}
		loop_cycle(lp);
		CHECK(loop_snapshot(lp, &s) && (long)s.cycle == k);
		if (k < k_end) {
			if (s.released_mask != 1u << AX_Z)
				fprintf(stderr, "cycle %ld (end %ld): held early\n", k, k_end);
			CHECK(s.released_mask == 1u << AX_Z);
			const long from = k < k_renew ? k0 : k_renew;
			CHECK(fabs(s.release_left_s - (lease_s - (double)(k - from) * dt)) < 1e-9);
		} else if (k_held < 0 && s.released_mask == 0) {
			k_held = k;
		}
	}
	fprintf(stderr, "lease: released at cycle %ld, renewed at %ld, held again at %ld "
		"(expected %ld)\n", k0, k_renew, k_held, k_end);
	CHECK(k_held == k_end);
	CHECK(s.goals_rejected == rejected0 + 1 && s.goal[AX_X] == 0.0);
	CHECK(s.releases_expired == 1 && s.releases_refused == 5 && s.release_left_s == 0.0);
	/* held: back at its goal, no fault */
	CHECK(s.mode == CTL_HOLD && s.faults == 0 && fabs(s.truth_pose[AX_Z] - 3e-4) < 2e-6);
	/* the command still carries the mask: it is not taken again (no new seq) */
	for (int k = 0; k < 100; k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.released_mask == 0 && s.releases_expired == 1);
	/* a renewal that comes after its lease ran out frees nothing again; a release does */
	cmd.release_seq++;
	cmd.release_renew = true;
	loop_post(lp, &cmd);
	loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.released_mask == 0 && s.releases_refused == 6);
	cmd.release_seq++;
	cmd.release_renew = false;
	loop_post(lp, &cmd);
	loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.released_mask == 1u << AX_Z);
	bench_close(&tb);
}

/* The commanded wrench (what the currents ask of the magnets, on the controller's model)
 * against Newton: holding still, the coils carry the platform's weight m g and nothing
 * else, on the mean over a second (each cycle's currents carry the sensors' noise).
 * Zero once landed. */
TEST(the_commanded_wrench_carries_the_weight)
{
	struct maglev_loop *lp;
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;
	char err[256];
	double mean[AX_COUNT] = {0};

	CHECK(make_loop(0.0, &lp, err, sizeof(err)) == 0);
	levitate_and_hold(lp, &cmd, 2e-4, 4.0);
	const long n = lround(1.0 / loop_period_s(lp));
	for (long c = 0; c < n; c++) {
		loop_cycle(lp);
		CHECK(loop_snapshot(lp, &s) && s.mode == CTL_HOLD && s.faults == 0);
		for (int a = 0; a < AX_COUNT; a++)
			mean[a] += s.wrench_cmd[a] / (double)n;
	}
	const double mg = tb.cfg.rig.body.mass_kg * 9.80665;
	fprintf(stderr, "mean wrench %.2e %.2e %.6f N, %.2e %.2e %.2e N m; m g %.6f N\n",
		mean[0], mean[1], mean[2], mean[3], mean[4], mean[5], mg);
	CHECK(fabs(mean[AX_Z] - mg) < 1e-3 * mg);
	for (int a = 0; a < AX_COUNT; a++)
		if (a != AX_Z)
			CHECK(fabs(mean[a]) < (a < 3 ? 1e-4 * mg : 1e-6));
	cmd.request_seq++;
	cmd.request = CTL_REQ_LAND;
	loop_post(lp, &cmd);
	for (long c = 0; c < lround(3.0 / loop_period_s(lp)); c++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.mode == CTL_IDLE);
	for (int a = 0; a < AX_COUNT; a++)
		CHECK(s.wrench_cmd[a] == 0.0);
	bench_close(&tb);
}

/* The free-vibration experiment on the loop (paper plant): z released at 0.3 mm rings down
 * about the magnets' own equilibrium at the model's natural frequency and damping (4.11 Hz,
 * zeta = c / (2 m w) = 0.058), the other axes held; re-engaged, it moves back smoothly. */
TEST(a_released_axis_rings_at_the_models_frequency_and_is_taken_back)
{
	struct maglev_loop *lp;
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;
	char err[256];
	static double t[20000], z[20000];
	size_t n = 0;

	CHECK(make_loop(0.0, &lp, err, sizeof(err)) == 0);
	const double rate = 1.0 / loop_period_s(lp);
	levitate_and_hold(lp, &cmd, 3e-4, 3.0);
	CHECK(loop_snapshot(lp, &s) && s.mode == CTL_HOLD && fabs(s.truth_pose[AX_Z] - 3e-4) < 2e-6);
	cmd.release_seq++;
	cmd.release_mask = 1u << AX_Z;
	cmd.release_for_s = 30.0;
	loop_post(lp, &cmd);
	double xmax = 0.0;
	for (long k = 0; k < lround(3.0 * rate) && n < 20000; k++) {
		loop_cycle(lp);
		CHECK(loop_snapshot(lp, &s));
		t[n] = s.t_s;
		z[n++] = s.truth_pose[AX_Z];
		for (int a = 0; a < AX_COUNT; a++)
			if (a != AX_Z)
				xmax = fmax(xmax, fabs(s.truth_pose[a] - s.goal[a]));
	}
	CHECK(s.released_mask == (1u << AX_Z) && s.faults == 0 && s.mode == CTL_HOLD);
	struct freevib_result r;
	CHECK(freevib_estimate(t, z, n, tb.model.lin.inertia[AX_Z], 0.0, &r) == 0);
	fprintf(stderr, "released z: %.4f Hz, zeta %.4f, %d turning points; other axes within %.2f um\n",
		r.f_natural_hz, r.zeta, r.n_extrema, 1e6 * xmax);
	const double f_model = sqrt(tb.model.lin.K[AX_Z][AX_Z] / tb.model.lin.inertia[AX_Z]) / (2.0 * MAGLEV_PI);
	const double zeta_model = tb.model.lin.damping[AX_Z] / (2.0 * tb.model.lin.inertia[AX_Z] * 2.0 * MAGLEV_PI * f_model);
	CHECK(fabs(r.f_natural_hz - f_model) < 0.02 * f_model);
	CHECK(fabs(r.zeta - zeta_model) < 0.2 * zeta_model);
	CHECK(xmax < 2e-5); /* the held axes stay within 20 um / 20 urad of a 0.3 mm ring */
	cmd.release_seq++;
	cmd.release_mask = 0;
	loop_post(lp, &cmd);
	for (long k = 0; k < lround(2.0 * rate); k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.released_mask == 0 && s.faults == 0);
	CHECK(fabs(s.truth_pose[AX_Z] - 3e-4) < 2e-6);

	/* released again, then a landing: it lands as any landing does (the release does not
	 * take the reference back up), and the next lift-off holds every axis */
	cmd.release_seq++;
	cmd.release_mask = 1u << AX_Z;
	cmd.release_for_s = 30.0;
	loop_post(lp, &cmd);
	for (long k = 0; k < lround(0.5 * rate); k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.released_mask == (1u << AX_Z));
	cmd.request_seq++;
	cmd.request = CTL_REQ_LAND;
	loop_post(lp, &cmd);
	double vz_down = 0.0, z_prev = s.truth_pose[AX_Z];
	for (long k = 0; k < lround(3.0 * rate); k++) {
		loop_cycle(lp);
		CHECK(loop_snapshot(lp, &s));
		CHECK(s.released_mask == 0);
		vz_down = fmax(vz_down, (z_prev - s.truth_pose[AX_Z]) * rate);
		z_prev = s.truth_pose[AX_Z];
	}
	fprintf(stderr, "landing after a release: fastest descent %.4f m/s\n", vz_down);
	CHECK(s.mode == CTL_IDLE && s.faults == 0);
	CHECK(vz_down < 0.01); /* a controlled landing (2 mm/s; the ring's own swing adds) */
	cmd.request_seq++;
	cmd.request = CTL_REQ_LEVITATE; /* the command still carries release_mask = z */
	loop_post(lp, &cmd);
	for (long k = 0; k < lround(3.0 * rate); k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.mode == CTL_HOLD && s.released_mask == 0);
	CHECK(fabs(s.truth_pose[AX_Z] - 3e-4) < 2e-6);
	bench_close(&tb);
}

TEST(the_field_cycle_never_allocates_even_losing_sensors)
{
	static struct bench_config cfg;
	static struct hw_fault fault;
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;
	char err[256];

	test_bench_config(&cfg, "field");
	cfg.wrap_hw = test_fault_wrap;
	cfg.wrap_ctx = &fault;
	CHECK(bench_open(&tb, &cfg, err, sizeof(err)) == 0);
	CHECK(ctl_model_wmap(&tb.model) != NULL);
	struct maglev_loop *lp = tb.loop;
	const double rate = cfg.loop.rate_hz;
	const long ms = lround(rate / 1000.0);
	bool degraded_seen = false;
	allocations = 0;
	counting = true;
	for (long k = 0; k < 9000 * ms; k++) {
		if (k == 0 || k == 5000 * ms) { /* lift off; again after the reset */
			cmd.request_seq++;
			cmd.request = CTL_REQ_LEVITATE;
			loop_post(lp, &cmd);
		}
		if (k == 1500 * ms) {
			cmd.goal_seq++;
			cmd.goal[AX_PSI] = 0.01;
			loop_post(lp, &cmd);
		}
		if (k == 2500 * ms)
			fault.hide_mask = 0x07; /* three vertical sensors: a degraded landing */
		if (k == 4800 * ms) {
			fault.hide_mask = 0;
			cmd.request_seq++;
			cmd.request = CTL_REQ_RESET;
			loop_post(lp, &cmd);
		}
		if (k == 7500 * ms)
			fault.hide_mask = 0xFF; /* every sensor: the open-loop ramp-out */
		loop_cycle(lp);
		CHECK(loop_snapshot(lp, &s));
		degraded_seen = degraded_seen || s.est_degraded;
	}
	counting = false;
	CHECK(allocations == 0);
	CHECK(degraded_seen);
	CHECK(s.mode == CTL_IDLE && (s.faults & CTL_FAULT_SENSOR));
	CHECK(lp != NULL);
	bench_close(&tb);
}

/* The CPUs the kernel lets the thread named NAME of this process run on, as
 * /proc/self/task/<tid>/status says (Cpus_allowed_list); "" if there is no such thread. */
static void thread_cpus(const char *name, char *out, size_t outlen)
{
	DIR *d = opendir("/proc/self/task");
	struct dirent *e;
	char path[300], line[256];

	out[0] = 0;
	while (d && (e = readdir(d)) != NULL) {
		snprintf(path, sizeof(path), "/proc/self/task/%s/comm", e->d_name);
		FILE *f = fopen(path, "r");
		bool match = f && fgets(line, sizeof(line), f) && strncmp(line, name, strlen(name)) == 0;
		if (f)
			fclose(f);
		if (!match)
			continue;
		snprintf(path, sizeof(path), "/proc/self/task/%s/status", e->d_name);
		f = fopen(path, "r");
		while (f && fgets(line, sizeof(line), f))
			if (outlen >= 64 && sscanf(line, "Cpus_allowed_list: %63s", out) == 1)
				break;
		if (f)
			fclose(f);
	}
	if (d)
		closedir(d);
}

TEST(loop_cpu_pins_the_thread_and_a_cpu_not_allowed_is_refused)
{
	struct maglev_loop *lp = NULL;
	struct maglev_snapshot s;
	cpu_set_t allowed;
	char err[256], cpus[64], want[16];

	CHECK(sched_getaffinity(0, sizeof(allowed), &allowed) == 0);
	int last = -1;
	for (int c = 0; c < CPU_SETSIZE; c++)
		if (CPU_ISSET(c, &allowed))
			last = c;
	CHECK(last >= 0);
	const long outside = sysconf(_SC_NPROCESSORS_CONF); /* no such CPU */

	/* a CPU the machine does not have: an error, no thread, the coils untouched */
	CHECK(test_paper_bench(&tb, 0.0, 1.0, NULL, (int)outside, err, sizeof(err)) == 0);
	lp = tb.loop;
	CHECK(loop_start(lp) == MAGLEV_EINVAL);
	thread_cpus("maglev_loop", cpus, sizeof(cpus));
	CHECK(cpus[0] == 0);
	bench_close(&tb);

	/* an allowed one: the loop thread runs there and only there, and holds */
	CHECK(test_paper_bench(&tb, 0.0, 1.0, NULL, last, err, sizeof(err)) == 0);
	lp = tb.loop;
	CHECK(loop_start(lp) == 0);
	thread_cpus("maglev_loop", cpus, sizeof(cpus));
	snprintf(want, sizeof(want), "%d", last);
	if (strcmp(cpus, want) != 0)
		fprintf(stderr, "loop thread's CPUs: '%s', want '%s'\n", cpus, want);
	CHECK(strcmp(cpus, want) == 0);
	struct ctl_command cmd = {.request_seq = 1, .request = CTL_REQ_LEVITATE};
	loop_post(lp, &cmd);
	CHECK(wait_mode(lp, CTL_HOLD, 30.0, &s) && s.faults == 0);
	loop_stop(lp);
	bench_close(&tb);
}

/* A stuck reading (frozen, still marked valid) is found and left out while the platform
 * holds on the others; a reset request gives it another chance (found again while still
 * stuck, used again once it lives); a bad injection is refused and changes nothing. */
TEST(a_stuck_sensor_is_left_out_until_a_reset)
{
	struct maglev_loop *lp;
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;
	char err[256];

	CHECK(test_paper_bench(&tb, 0.0, 1.0, NULL, -1, err, sizeof(err)) == 0);
	lp = tb.loop;
	const long rate = lround(1.0 / loop_period_s(lp));
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(lp, &cmd);
	for (long k = 0; k < 2 * rate; k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.mode == CTL_HOLD && s.est_excluded_mask == 0);
	struct sim_faults f = {.stuck_mask = 0x10, .noise_factor = 1};
	struct sim_faults bad = {.noisy_mask = 1, .noise_factor = NAN};
	CHECK(hw_sim_post_faults(&tb.sim, &bad, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "noise_factor") != NULL);
	CHECK(hw_sim_post_faults(&tb.sim, &f, err, sizeof(err)) == 0);
	for (long k = 0; k < rate / 10; k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.mode == CTL_HOLD && s.faults == 0);
	CHECK(s.est_excluded_mask == 0x10 && (s.est_used_mask & 0x10) == 0);
	/* a reset while it is still stuck: used again, then found again */
	cmd.request_seq++;
	cmd.request = CTL_REQ_RESET;
	loop_post(lp, &cmd);
	loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.est_excluded_mask == 0);
	for (long k = 0; k < rate / 10; k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.est_excluded_mask == 0x10 && s.mode == CTL_HOLD);
	/* it lives again; after a reset it stays in */
	struct sim_faults none = {.noise_factor = 1};
	CHECK(hw_sim_post_faults(&tb.sim, &none, err, sizeof(err)) == 0);
	loop_cycle(lp);
	cmd.request_seq++;
	loop_post(lp, &cmd);
	for (long k = 0; k < rate / 2; k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.est_excluded_mask == 0 && s.est_used_mask == 0xff);
	CHECK(s.mode == CTL_HOLD && s.faults == 0);
	bench_close(&tb);
}

/* The same goal streamed (at 1 kHz into the 2 kHz loop) reaches it as fast as one goal
 * sent once: a goal equal to the active one does not restart the move. The reference: the
 * time the one goal takes, from the trajectory's own duration (1 mm: jerk-limited,
 * cbrt(60 d / J) = 84 ms). */
TEST(a_streamed_goal_arrives_as_fast_as_one_goal)
{
	double arrive_s[2];

	for (int streamed = 0; streamed < 2; streamed++) {
		struct maglev_loop *lp;
		struct ctl_command cmd = {0};
		struct maglev_snapshot s;
		char err[256];
		CHECK(make_loop(0.0, &lp, err, sizeof(err)) == 0);
		const double rate = 1.0 / loop_period_s(lp);
		cmd.request_seq = 1;
		cmd.request = CTL_REQ_LEVITATE;
		loop_post(lp, &cmd);
		for (long k = 0; k < lround(2.0 * rate); k++)
			loop_cycle(lp);
		CHECK(loop_snapshot(lp, &s) && s.mode == CTL_HOLD);
		arrive_s[streamed] = INFINITY;
		for (long k = 0; k < lround(2.0 * rate); k++) {
			if (k == 0 || (streamed && k % 2 == 0)) { /* every 1 ms */
				cmd.goal_seq++;
				cmd.goal[AX_X] = 1e-3;
				loop_post(lp, &cmd);
			}
			loop_cycle(lp);
			loop_snapshot(lp, &s);
			if (s.ref[AX_X] == 1e-3) {
				arrive_s[streamed] = (k + 1) / rate;
				break;
			}
		}
		bench_close(&tb);
	}
	printf("1 mm: one goal %.1f ms, the same goal every 1 ms %.1f ms\n", arrive_s[0] * 1e3,
	       arrive_s[1] * 1e3);
	CHECK_NEAR(arrive_s[0], cbrt(60.0 * 1e-3 / 100.0), 1e-3);
	CHECK_NEAR(arrive_s[1], arrive_s[0], 1e-9);
}

/* A landing requested while an axis is released starts that axis from where the magnets
 * have taken it (the estimate), not from its old reference: no pull back under saturated
 * coils before the descent (found by review: the field plant's Z sagged 1 mm, and the
 * landing pulled it back up first). */
TEST(a_landing_with_an_axis_released_starts_where_the_axis_is)
{
	struct maglev_loop *lp;
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;
	char err[256];

	CHECK(make_loop(0.0, &lp, err, sizeof(err)) == 0);
	const double rate = 1.0 / loop_period_s(lp);
	levitate_and_hold(lp, &cmd, 3e-4, 3.0);
	cmd.release_seq++;
	cmd.release_mask = 1u << AX_Z;
	cmd.release_for_s = 30.0;
	loop_post(lp, &cmd);
	/* a quarter period of the paper plant's 4.1 Hz ring: Z well away from 0.3 mm */
	double z_away = 0.0;
	for (long k = 0; k < lround(0.12 * rate); k++) {
		loop_cycle(lp);
		CHECK(loop_snapshot(lp, &s));
		z_away = fmax(z_away, fabs(s.pose[AX_Z] - 3e-4));
	}
	CHECK(z_away > 5e-5);
	cmd.request_seq++;
	cmd.request = CTL_REQ_LAND;
	loop_post(lp, &cmd);
	loop_cycle(lp);
	CHECK(loop_snapshot(lp, &s) && s.mode == CTL_LANDING);
	fprintf(stderr, "landing from a released Z %.1f um from its old reference: reference %.1f "
			"um from the estimate\n",
		1e6 * fabs(s.pose[AX_Z] - 3e-4), 1e6 * fabs(s.ref[AX_Z] - s.pose[AX_Z]));
	CHECK(fabs(s.ref[AX_Z] - s.pose[AX_Z]) < 5e-6);
	double zmax = s.truth_pose[AX_Z];
	for (long k = 0; k < lround(0.3 * rate); k++) {
		loop_cycle(lp);
		loop_snapshot(lp, &s);
		zmax = fmax(zmax, s.truth_pose[AX_Z]);
	}
	CHECK(zmax < 3e-4); /* never back up to the old reference */
	bench_close(&tb);
}

static const struct test_case cases[] = {
	{"a_landing_with_an_axis_released_starts_where_the_axis_is",
	 test_a_landing_with_an_axis_released_starts_where_the_axis_is},
	{"a_streamed_goal_arrives_as_fast_as_one_goal", test_a_streamed_goal_arrives_as_fast_as_one_goal},
	{"a_stuck_sensor_is_left_out_until_a_reset", test_a_stuck_sensor_is_left_out_until_a_reset},
	{"loop_cpu_pins_the_thread_and_a_cpu_not_allowed_is_refused",
	 test_loop_cpu_pins_the_thread_and_a_cpu_not_allowed_is_refused},
	{"the_field_cycle_never_allocates_even_losing_sensors",
	 test_the_field_cycle_never_allocates_even_losing_sensors},
	{"latency_histogram_bins_are_powers_of_two", test_latency_histogram_bins_are_powers_of_two},
	{"sim_silence_from_another_thread_is_applied_by_the_cycle",
	 test_sim_silence_from_another_thread_is_applied_by_the_cycle},
	{"the_commanded_wrench_carries_the_weight", test_the_commanded_wrench_carries_the_weight},
	{"a_release_is_a_lease_the_loop_ends_by_itself",
	 test_a_release_is_a_lease_the_loop_ends_by_itself},
	{"a_released_axis_rings_at_the_models_frequency_and_is_taken_back",
	 test_a_released_axis_rings_at_the_models_frequency_and_is_taken_back},
	{"tuning_while_holding_is_bumpless_and_bounded",
	 test_tuning_while_holding_is_bumpless_and_bounded},
	{"sim_faults_are_refused_without_the_simulated_rig",
	 test_sim_faults_are_refused_without_the_simulated_rig},
	{"thread_levitates_lands_and_stops", test_thread_levitates_lands_and_stops},
	{"bad_loop_rates_are_refused", test_bad_loop_rates_are_refused},
	{"the_cycle_never_allocates", test_the_cycle_never_allocates},
};
TEST_MAIN(cases)
