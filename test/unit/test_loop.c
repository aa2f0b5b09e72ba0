/* test_loop.c - the real-time loop thread end to end: it starts, levitates the simulated
 * platform on request, hands its state over while running, lands and stops with the coils
 * off. (Functional only: timing is measured by the benchmark, not asserted here.) */
#define _POSIX_C_SOURCE 200809L
#include <string.h>
#include <time.h>

#include "maglev/hw_sim.h"
#include "maglev/loop.h"
#include "testlib.h"

static struct rig rig;
static struct lin_model lin;
static struct hw_sim sim;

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

TEST(thread_levitates_lands_and_stops)
{
	struct ctl_config ctl;
	struct sim_config sc;
	struct loop_config lc = {0};
	struct loop_parts parts;
	struct maglev_loop *lp;
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;
	double rate;
	char err[256];

	test_load_rig(&rig);
	test_load_ctl(&ctl, &rate);
	test_load_sim(&sc);
	CHECK(model_paper_build(&rig, &lin, err, sizeof(err)) == 0);
	CHECK(hw_sim_open(&sim, &rig, &sc, 1.0 / rate, err, sizeof(err)) == 0);
	lc.rate_hz = rate;
	lc.rt_priority = 0; /* normal scheduling: the test must not need privileges */
	parts = (struct loop_parts){&sim.hw, &sim, &rig, &lin, ctl};
	CHECK(loop_create(&lp, &parts, &lc, err, sizeof(err)) == 0);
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
	loop_stop(lp);
	loop_stop(lp); /* stopping twice is harmless */
	for (int j = 0; j < rig.n_coils; j++)
		CHECK(sim.current_a[j] == 0.0);
	loop_destroy(lp);
}

TEST(bad_loop_rates_are_refused)
{
	struct ctl_config ctl;
	struct sim_config sc;
	struct loop_config lc = {0};
	struct loop_parts parts;
	struct maglev_loop *lp = NULL;
	char err[256];

	test_load_rig(&rig);
	test_load_ctl(&ctl, NULL);
	test_load_sim(&sc);
	CHECK(model_paper_build(&rig, &lin, err, sizeof(err)) == 0);
	CHECK(hw_sim_open(&sim, &rig, &sc, 1e-3, err, sizeof(err)) == 0);
	parts = (struct loop_parts){&sim.hw, &sim, &rig, &lin, ctl};
	lc.rate_hz = 0.0;
	CHECK(loop_create(&lp, &parts, &lc, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(lp == NULL);
	lc.rate_hz = 100.0; /* the 15 Hz bandwidth needs at least 300 Hz */
	CHECK(loop_create(&lp, &parts, &lc, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "bandwidth") != NULL);
}

static const struct test_case cases[] = {
	{"thread_levitates_lands_and_stops", test_thread_levitates_lands_and_stops},
	{"bad_loop_rates_are_refused", test_bad_loop_rates_are_refused},
};
TEST_MAIN(cases)
