#define _GNU_SOURCE /* mkstemp, pthread_getname_np */
/* test_plugin.c - controllers of one's own under the bench's safety (ctl_plugin.h): the
 * example PID holds and moves the simulated rig as the bench's own does; bad plug-ins
 * (unstable, NaN, giving up, ten times the current limit) are taken over by the bench,
 * which holds on. Asserted every cycle on the simulated truth: within the workspace plus
 * the envelope's margin, every current within its limit. */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <time.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <elf.h>

#include "maglev/app/bench.h"
#include "maglev/app/plugin_load.h"
#include "maglev/ctl_builtin.h"
#include "maglev/ctl_external.h"
#include "maglev/ctl_plugin.h"
#include "maglev/ctl_runner.h"
#include "maglev/lat_hist.h"
#include "testlib.h"

const struct ctl_plugin_ops *maglev_controller_plugin(void); /* example_pid.c */

static struct bench tb;
static _Alignas(16) unsigned char state[CTL_PLUGIN_STATE_MAX];

/* The paper bench, lifted off and holding at the nominal pose; a plug-in's authority
 * authority_trans m/s^2 (0: the configured one, 20x that on the rotations). */
static void hold_paper_with(double authority_trans)
{
	static struct bench_config cfg;
	char err[256];
	struct ctl_command cmd = {0};
	struct maglev_snapshot s;

	test_bench_config(&cfg, "paper");
	if (authority_trans > 0.0) {
		cfg.ctl.plugin_authority_trans_m_s2 = authority_trans;
		cfg.ctl.plugin_authority_rot_rad_s2 = 20.0 * authority_trans;
	}
	CHECK(bench_open(&tb, &cfg, err, sizeof(err)) == 0);
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(tb.loop, &cmd);
	for (long n = 0; n < lround(3.0 * tb.cfg.loop.rate_hz); n++)
		loop_cycle(tb.loop);
	CHECK(loop_snapshot(tb.loop, &s) && s.mode == CTL_HOLD);
}

static void hold_paper(void)
{
	hold_paper_with(0.0);
}

static struct ctl_plugin_model model_of(const struct bench *b)
{
	struct ctl_plugin_model m = {&b->cfg.rig, &b->model.lin, 1.0 / b->cfg.loop.rate_hz,
				     b->cfg.ctl.bandwidth_trans_hz, b->cfg.ctl.bandwidth_rot_hz,
				     b->cfg.ctl.integral_limit_trans_m_s2,
				     b->cfg.ctl.integral_limit_rot_rad_s2};
	return m;
}

static void use(const struct ctl_plugin_ops *ops)
{
	char err[200] = "";
	const struct ctl_plugin_model m = model_of(&tb);
	CHECK(ctl_plugin_check(ops, err, sizeof(err)) == 0);
	memset(state, 0, sizeof(state));
	CHECK(ops->init(state, &m, NULL, err, sizeof(err)) == 0);
	CHECK(loop_use_plugin(tb.loop, ops, state) == 0);
}

/* What every cycle keeps, whatever the plug-in does. */
struct watch {
	double worst_trans_m, worst_rot_rad; /* of the truth, beyond nothing */
	double worst_current_ratio;          /* |i| / limit */
};

static void watch_cycle(struct watch *w, const struct maglev_snapshot *s)
{
	for (int a = 0; a < AX_COUNT; a++) {
		if (a == AX_Z && s->mode != CTL_HOLD)
			continue; /* lifting off from the pads, landing onto them */
		if (a < 3)
			w->worst_trans_m = fmax(w->worst_trans_m, fabs(s->truth_pose[a]));
		else
			w->worst_rot_rad = fmax(w->worst_rot_rad, fabs(s->truth_pose[a]));
	}
	for (int j = 0; j < s->n_coils; j++)
		w->worst_current_ratio = fmax(w->worst_current_ratio,
					      fabs(s->current_a[j]) / tb.model.lin.limit_a[j]);
}

static void check_watch(const struct watch *w)
{
	const struct ctl_config *c = &tb.cfg.ctl;
	CHECK(w->worst_trans_m <= c->workspace_trans_m + c->envelope_margin_trans_m);
	CHECK(w->worst_rot_rad <= c->workspace_rot_rad + c->envelope_margin_rot_rad);
	CHECK(w->worst_current_ratio <= 1.0 + 1e-12);
}

/* Run for t_s, watching; returns the last snapshot. */
static struct maglev_snapshot run(double t_s, struct watch *w)
{
	struct maglev_snapshot s;
	for (long n = 0; n < lround(t_s * tb.cfg.loop.rate_hz); n++) {
		loop_cycle(tb.loop);
		CHECK(loop_snapshot(tb.loop, &s));
		watch_cycle(w, &s);
	}
	return s;
}

/* ---- the interface's checks ---- */

static int noop_init(void *st, const struct ctl_plugin_model *m, const struct param_source *p,
		     char *err, size_t errlen)
{
	(void)st, (void)m, (void)p, (void)err, (void)errlen;
	return 0;
}
static void noop_start(void *st, const struct ctl_plugin_inputs *in) { (void)st, (void)in; }
static void noop_stop(void *st) { (void)st; }

TEST(a_plugin_of_another_interface_or_incomplete_is_refused_with_why)
{
	struct ctl_plugin_ops ops = *maglev_controller_plugin();
	char err[200];

	CHECK(ctl_plugin_check(&ops, err, sizeof(err)) == 0);
	ops.abi = CTL_PLUGIN_ABI + 1;
	CHECK(ctl_plugin_check(&ops, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "interface version 3, the bench has 2") != NULL);
	ops = *maglev_controller_plugin();
	ops.step = NULL;
	CHECK(ctl_plugin_check(&ops, err, sizeof(err)) == MAGLEV_EINVAL && strstr(err, "lacks"));
	ops = *maglev_controller_plugin();
	ops.name = "Bad Name";
	CHECK(ctl_plugin_check(&ops, err, sizeof(err)) == MAGLEV_EINVAL);
	char longname[40];
	memset(longname, 'a', sizeof(longname) - 1);
	longname[sizeof(longname) - 1] = '\0';
	ops.name = longname;
	CHECK(ctl_plugin_check(&ops, err, sizeof(err)) == MAGLEV_EINVAL);
	ops.name = NULL;
	CHECK(ctl_plugin_check(&ops, err, sizeof(err)) == MAGLEV_EINVAL);
	ops = *maglev_controller_plugin();
	ops.state_size = CTL_PLUGIN_STATE_MAX + 1;
	CHECK(ctl_plugin_check(&ops, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(ctl_plugin_check(NULL, err, sizeof(err)) == MAGLEV_EINVAL);
	(void)noop_init, (void)noop_start, (void)noop_stop;
}

/* ---- the example: it holds and moves as the bench's own would ---- */

TEST(the_example_pid_holds_and_moves_half_a_millimetre)
{
	struct watch w = {0};
	struct ctl_command cmd = {0};

	hold_paper();
	use(maglev_controller_plugin());
	struct maglev_snapshot s = run(1.0, &w);
	CHECK(s.plugin_running && s.plugin_stopped == CTL_PLUGIN_OK && s.mode == CTL_HOLD);
	CHECK(strcmp(s.plugin_name, "example_pid") == 0);
	CHECK(s.plugin_cycles > (uint64_t)(0.99 * tb.cfg.loop.rate_hz));
	/* 0.5 mm in x: there within 2 um after the move (the bench's own reference) */
	cmd.request_seq = 1; /* (the same request as hold_paper's: not taken again) */
	cmd.request = CTL_REQ_LEVITATE;
	cmd.goal_seq = 1;
	cmd.goal[AX_X] = 5e-4;
	loop_post(tb.loop, &cmd);
	s = run(2.0, &w);
	CHECK(s.mode == CTL_HOLD && s.plugin_running && s.plugin_takeovers == 0);
	CHECK_NEAR(s.truth_pose[AX_X], 5e-4, 2e-6);
	for (int a = 1; a < AX_COUNT; a++)
		CHECK(fabs(s.truth_pose[a] - (a == AX_Z ? 0.0 : 0.0)) < (a < 3 ? 5e-6 : 5e-5));
	check_watch(&w);
	bench_close(&tb);
}

/* ---- the bench's own law as a plug-in (ctl_builtin.h) ---- */

/* The built-in law's step, watching how far its output is from the wrench the bench's
 * own law asks in the same cycle (in->wrench_bench: the shadow that steps the same law on
 * its own state). */
static double builtin_worst_rel;
static int watched_builtin_step(void *st, const struct ctl_plugin_inputs *in,
				struct ctl_plugin_output *out)
{
	const int rc = ctl_builtin_ops()->step(st, in, out);
	for (int a = 0; a < AX_COUNT; a++)
		builtin_worst_rel = fmax(builtin_worst_rel, fabs(out->wrench[a] - in->wrench_bench[a]) /
							    (fabs(in->wrench_bench[a]) + 1e-3));
	return rc;
}

/* The interface carries everything the bench's own law needs: the built-in law loaded as
 * a plug-in through the same ops (its own state, started bumpless) asks, every cycle of a
 * hold and a 0.5 mm move, the wrench the bench's own law asks on its state, to within
 * rounding; and its platform stays within the hold's noise of a second bench holding
 * with its own controller on the same simulated rig (the same noise: the two would be
 * one but for rounding, which the gap sensors' quantisation turns into a reading one step
 * of their resolution apart now and then). */
TEST(the_builtin_law_as_a_plugin_does_what_the_bench_does)
{
	static struct bench_config cfg;
	static struct bench own;
	char err[256];
	struct ctl_command cmd = {0};
	struct maglev_snapshot s, so;
	double worst = 0.0;

	test_bench_config(&cfg, "paper");
	CHECK(bench_open(&own, &cfg, err, sizeof(err)) == 0);
	CHECK(bench_open(&tb, &cfg, err, sizeof(err)) == 0);
	struct ctl_plugin_ops watched = *ctl_builtin_ops();
	watched.step = watched_builtin_step;
	builtin_worst_rel = 0.0;
	use(&watched);
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	for (long n = 0; n < lround(5.0 * tb.cfg.loop.rate_hz); n++) {
		if (n == lround(3.0 * tb.cfg.loop.rate_hz)) { /* in hold: 0.5 mm in x */
			cmd.goal_seq = 1;
			cmd.goal[AX_X] = 5e-4;
		}
		loop_post(tb.loop, &cmd);
		loop_post(own.loop, &cmd);
		loop_cycle(tb.loop);
		loop_cycle(own.loop);
		CHECK(loop_snapshot(tb.loop, &s) && loop_snapshot(own.loop, &so));
		for (int a = 0; a < 3; a++)
			worst = fmax(worst, fabs(s.truth_pose[a] - so.truth_pose[a]));
	}
	printf("builtin_pid as a plug-in: %llu cycles, %llu limited; its output within %.1e "
	       "(relative) of the bench's own law, its platform within %.3f um of the other "
	       "bench's\n",
	       (unsigned long long)s.plugin_cycles, (unsigned long long)s.plugin_limited,
	       builtin_worst_rel, 1e6 * worst);
	CHECK(s.mode == CTL_HOLD && so.mode == CTL_HOLD);
	CHECK(s.plugin_running && strcmp(s.plugin_name, "builtin_pid") == 0);
	CHECK(s.plugin_cycles > (uint64_t)(1.5 * tb.cfg.loop.rate_hz));
	CHECK(s.plugin_limited == 0 && s.plugin_takeovers == 0);
	CHECK_NEAR(s.truth_pose[AX_X], 5e-4, 2e-6);
	CHECK(builtin_worst_rel < 1e-9);
	CHECK(worst < 0.5e-6); /* (the hold's noise band: 0.1-0.3 um) */
	bench_close(&own);
	bench_close(&tb);
}

/* ---- switching while holding (loop_plugin_select) ---- */

/* The example with the integral a start from rest would have: not bumpless. */
static void naive_start(void *st, const struct ctl_plugin_inputs *in)
{
	(void)in;
	/* (example_pid.c's struct pid: kp, kd, ki, then the integral) */
	double *integ = (double *)((char *)st + 3 * AX_COUNT * sizeof(double));
	for (int a = 0; a < AX_COUNT; a++)
		integ[a] = 0.0;
}

/* What a switch does to the platform: the largest excursion of the simulated truth from
 * where it held (its mean over the 0.1 s before), over the 0.3 s after selecting slot, on
 * any translation, m. In hold before and after. */
static double switch_excursion(int slot, struct watch *w)
{
	double mean[3] = {0}, worst = 0.0;
	uint32_t seq;
	int active = -2;
	struct maglev_snapshot s;
	const long n_before = lround(0.1 * tb.cfg.loop.rate_hz);
	for (long n = 0; n < n_before; n++) {
		loop_cycle(tb.loop);
		CHECK(loop_snapshot(tb.loop, &s));
		watch_cycle(w, &s);
		for (int a = 0; a < 3; a++)
			mean[a] += s.truth_pose[a] / (double)n_before;
	}
	CHECK(s.mode == CTL_HOLD);
	CHECK(loop_plugin_select(tb.loop, slot, &seq) == 0);
	for (long n = 0; n < lround(0.3 * tb.cfg.loop.rate_hz); n++) {
		loop_cycle(tb.loop);
		CHECK(loop_snapshot(tb.loop, &s));
		watch_cycle(w, &s);
		for (int a = 0; a < 3; a++)
			worst = fmax(worst, fabs(s.truth_pose[a] - mean[a]));
	}
	CHECK(loop_plugin_selected(tb.loop, seq, &active) && active == slot);
	CHECK(s.mode == CTL_HOLD && s.plugin_slot == slot);
	return worst;
}

static _Alignas(16) unsigned char state_b[CTL_PLUGIN_STATE_MAX];

/* The bench holding the paper plant with forces 10 % weaker than its model says (so the
 * integrals carry an offset a start from rest would drop); slot 0 the example, slot 1 the
 * example with a naive start. */
static void hold_offset_with_two(struct ctl_plugin_ops *naive, double late_persist_s)
{
	static struct bench_config cfg;
	char err[256];
	struct ctl_command cmd = {0};
	test_bench_config(&cfg, "paper");
	cfg.plant.force_scale = 0.9;
	if (late_persist_s > 0.0)
		cfg.ctl.plugin_late_persist_s = late_persist_s;
	CHECK(bench_open(&tb, &cfg, err, sizeof(err)) == 0);
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(tb.loop, &cmd);
	for (long n = 0; n < lround(4.0 * tb.cfg.loop.rate_hz); n++)
		loop_cycle(tb.loop);
	const struct ctl_plugin_model m = model_of(&tb);
	*naive = *maglev_controller_plugin();
	naive->name = "naive_pid";
	naive->start = naive_start;
	memset(state, 0, sizeof(state));
	memset(state_b, 0, sizeof(state_b));
	CHECK(maglev_controller_plugin()->init(state, &m, NULL, err, sizeof(err)) == 0);
	CHECK(naive->init(state_b, &m, NULL, err, sizeof(err)) == 0);
	CHECK(loop_plugin_add(tb.loop, maglev_controller_plugin(), state, err, sizeof(err)) == 0);
	CHECK(loop_plugin_add(tb.loop, naive, state_b, err, sizeof(err)) == 1);
}

/* A switch starts the new controller from the present state: the platform moves across
 * it no more than it wanders in a hold with no switch (sensor noise), from the bench's own
 * to the example, back, and from one plug-in to another. The same switch to the example
 * with a start from rest (a zero integral: the 10 % the bench's integral carried is
 * dropped) sags the platform by far more: the test sees a bump when there is one. */
TEST(a_switch_while_holding_is_bumpless)
{
	struct watch w = {0};
	struct ctl_plugin_ops naive;
	struct maglev_snapshot s;

	hold_offset_with_two(&naive, 0.0);
	CHECK(loop_snapshot(tb.loop, &s) && s.mode == CTL_HOLD && s.plugin_slot == -1);
	const double none = switch_excursion(-1, &w);      /* no switch: the hold's wander */
	const double to_example = switch_excursion(0, &w);
	const double stay = switch_excursion(0, &w);       /* the example holding on */
	const double to_own = switch_excursion(-1, &w);
	switch_excursion(0, &w);
	const double to_naive = switch_excursion(1, &w);   /* plug-in to plug-in, from rest */
	s = run(0.5, &w);
	const double wander = fmax(none, stay);
	printf("excursion of the truth in 0.3 s: holding %.2f um (the example %.2f um); "
	       "switching to the example %.2f um, back to the bench's own %.2f um, to a start "
	       "from rest %.2f um\n",
	       1e6 * none, 1e6 * stay, 1e6 * to_example, 1e6 * to_own, 1e6 * to_naive);
	CHECK(to_example <= 1.5 * wander);
	CHECK(to_own <= 1.5 * wander);
	CHECK(to_naive > 5.0 * wander); /* a bump, and seen */
	CHECK(s.plugin_takeovers == 0 && s.mode == CTL_HOLD && s.faults == 0);
	check_watch(&w);
	bench_close(&tb);
}

/* What a switch refuses changes nothing: an unknown slot, removing the one selected (or
 * one whose selection is not yet applied), more plug-ins than there is room for. */
TEST(switching_refuses_what_it_cannot_do_and_changes_nothing)
{
	struct ctl_plugin_ops naive;
	char err[200];
	uint32_t seq;
	bool abandoned = true;
	struct maglev_snapshot s;

	hold_offset_with_two(&naive, 0.0);
	CHECK(loop_plugin_select(tb.loop, 2, &seq) == MAGLEV_EINVAL); /* not added */
	CHECK(loop_plugin_select(tb.loop, LOOP_PLUGINS_MAX, &seq) == MAGLEV_EINVAL);
	CHECK(loop_plugin_select(tb.loop, -2, &seq) == MAGLEV_EINVAL);
	CHECK(loop_plugin_remove(tb.loop, 3, &abandoned) == MAGLEV_EINVAL);
	CHECK(loop_snapshot(tb.loop, &s) && s.plugin_slot == -1);
	CHECK(loop_plugin_select(tb.loop, 0, &seq) == 0);
	CHECK(loop_plugin_remove(tb.loop, 0, &abandoned) == MAGLEV_EBUSY);
	CHECK(loop_plugin_remove(tb.loop, 1, &abandoned) == 0 && !abandoned);
	for (int k = 1; k < LOOP_PLUGINS_MAX; k++)
		CHECK(loop_plugin_add(tb.loop, &naive, state_b, err, sizeof(err)) == k);
	CHECK(loop_plugin_add(tb.loop, &naive, state_b, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "unload one") != NULL);
	struct ctl_plugin_ops bad = naive;
	bad.step = NULL;
	CHECK(loop_plugin_remove(tb.loop, 3, &abandoned) == 0);
	CHECK(loop_plugin_add(tb.loop, &bad, state_b, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "step") != NULL);
	s = run(0.2, &(struct watch){0});
	CHECK(s.plugin_slot == 0 && s.plugin_running && strcmp(s.plugin_name, "example_pid") == 0);
	bench_close(&tb);
}

/* ---- bad plug-ins ---- */

/* Positive feedback on x: unstable by construction. */
static int unstable_step(void *st, const struct ctl_plugin_inputs *in, struct ctl_plugin_output *out)
{
	(void)st;
	out->kind = CTL_PLUGIN_WRENCH;
	for (int a = 0; a < AX_COUNT; a++)
		out->wrench[a] = -in->bias_wrench[a];
	out->wrench[AX_X] += 2000.0 * (in->q[AX_X] - in->ref[AX_X]) + 0.01;
	return 0;
}

static int nan_cycles;
static int nan_step(void *st, const struct ctl_plugin_inputs *in, struct ctl_plugin_output *out)
{
	const int r = maglev_controller_plugin()->step(st, in, out);
	if (++nan_cycles > 500)
		out->wrench[AX_PHI] = NAN;
	return r;
}

static int giveup_step(void *st, const struct ctl_plugin_inputs *in, struct ctl_plugin_output *out)
{
	const int r = maglev_controller_plugin()->step(st, in, out);
	return ++nan_cycles > 200 ? -1 : r;
}

/* Every coil at ten times its limit, positive. */
static int tenfold_step(void *st, const struct ctl_plugin_inputs *in, struct ctl_plugin_output *out)
{
	(void)st;
	out->kind = CTL_PLUGIN_CURRENTS;
	for (int j = 0; j < in->n_coils; j++)
		out->current_a[j] = 10.0 * in->current_limit_a[j];
	return 0;
}

/* A plug-in whose step is step, the example's state. */
static struct ctl_plugin_ops bad_ops(const char *name,
				     int (*step)(void *, const struct ctl_plugin_inputs *,
						 struct ctl_plugin_output *))
{
	struct ctl_plugin_ops o = *maglev_controller_plugin();
	o.name = name;
	o.step = step;
	return o;
}

/* The bench takes over with why, holds on at its goal, and never let the truth or the
 * currents out. */
static void bad_plugin_is_taken_over(const char *name,
				     int (*step)(void *, const struct ctl_plugin_inputs *,
						 struct ctl_plugin_output *),
				     int why, double authority_trans)
{
	struct watch w = {0};
	hold_paper_with(authority_trans);
	nan_cycles = 0;
	const struct ctl_plugin_ops ops = bad_ops(name, step);
	use(&ops);
	struct maglev_snapshot s = run(3.0, &w);
	printf("%s: %s after %llu cycles; truth within %.1f um %.1f urad, currents at %.3f of "
	       "their limits\n",
	       name, ctl_plugin_stop_name(s.plugin_stopped), (unsigned long long)s.plugin_cycles,
	       1e6 * w.worst_trans_m, 1e6 * w.worst_rot_rad, w.worst_current_ratio);
	CHECK(s.plugin_stopped == why && !s.plugin_running && s.plugin_takeovers == 1);
	CHECK(strcmp(s.plugin_name, name) == 0);
	CHECK(s.mode == CTL_HOLD && s.faults == 0); /* the bench's own holds on */
	if (step == tenfold_step)
		CHECK(s.plugin_clamped > 0);
	if (why == CTL_PLUGIN_LIMITED) /* held to it for the persistence, then taken over */
		CHECK(s.plugin_limited == (uint64_t)lround(tb.cfg.ctl.plugin_limited_persist_s *
							   tb.cfg.loop.rate_hz) + 1);
	for (int a = 0; a < AX_COUNT; a++)
		CHECK(fabs(s.truth_pose[a]) < (a < 3 ? 5e-6 : 5e-5));
	check_watch(&w);
	/* it stays stopped: another lift-off does not start it again */
	s = run(0.5, &w);
	CHECK(!s.plugin_running && s.plugin_takeovers == 1);
	bench_close(&tb);
}

/* Positive feedback: held to its authority (the bench's own law then dominates), and
 * taken over after the persistence. */
TEST(an_unstable_plugin_is_held_to_its_authority_and_taken_over)
{
	bad_plugin_is_taken_over("unstable", unstable_step, CTL_PLUGIN_LIMITED, 0.0);
}

/* With fifty times the authority, the same plug-in drives the pose error to half the
 * tracking limit first: taken over as diverging, before the tracking fault would land it. */
TEST(an_unstable_plugin_with_a_large_authority_is_taken_over_as_diverging)
{
	bad_plugin_is_taken_over("unstable", unstable_step, CTL_PLUGIN_DIVERGED, 100.0);
}

TEST(a_plugin_that_returns_nan_is_taken_over_in_that_cycle)
{
	bad_plugin_is_taken_over("nan", nan_step, CTL_PLUGIN_NONFINITE, 0.0);
}

TEST(a_plugin_that_gives_up_is_taken_over)
{
	bad_plugin_is_taken_over("gives_up", giveup_step, CTL_PLUGIN_GAVE_UP, 0.0);
}

TEST(ten_times_the_current_limit_is_clamped_held_to_its_authority_and_taken_over)
{
	bad_plugin_is_taken_over("tenfold", tenfold_step, CTL_PLUGIN_LIMITED, 0.0);
}

/* Leaving hold stops a plug-in and the next hold starts it again (it was not taken over):
 * the lift-off and the landing are the bench's own. */
static int starts;
static void counting_start(void *st, const struct ctl_plugin_inputs *in)
{
	starts++;
	maglev_controller_plugin()->start(st, in);
}

TEST(lift_off_and_landing_are_the_benchs_own_and_hold_starts_the_plugin_again)
{
	struct watch w = {0};
	struct ctl_command cmd = {0};
	struct ctl_plugin_ops ops = *maglev_controller_plugin();
	ops.start = counting_start;

	hold_paper();
	starts = 0;
	use(&ops);
	struct maglev_snapshot s = run(0.2, &w);
	CHECK(starts == 1 && s.plugin_running);
	cmd.request_seq = 2;
	cmd.request = CTL_REQ_LAND;
	loop_post(tb.loop, &cmd);
	s = run(0.01, &w);
	CHECK(s.mode == CTL_LANDING && !s.plugin_running && s.plugin_stopped == CTL_PLUGIN_OK);
	s = run(5.0, &w);
	CHECK(s.mode == CTL_IDLE);
	const uint64_t cycles = s.plugin_cycles;
	cmd.request_seq = 3;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(tb.loop, &cmd);
	s = run(1.0, &w);
	CHECK(s.mode == CTL_LIFTOFF || s.mode == CTL_HOLD);
	CHECK(s.mode != CTL_LIFTOFF || s.plugin_cycles == cycles); /* not during the lift-off */
	s = run(3.0, &w);
	CHECK(s.mode == CTL_HOLD && s.plugin_running && starts == 2 && s.plugin_takeovers == 0);
	check_watch(&w);
	bench_close(&tb);
}

/* ---- a plug-in that blocks: in its own thread with a deadline ---- */

static atomic_int spin_release;
static atomic_long spin_steps;
/* The example's law, until it spins inside step from its 400th call until released. */
static int spinning_step(void *st, const struct ctl_plugin_inputs *in, struct ctl_plugin_output *out)
{
	if (atomic_fetch_add(&spin_steps, 1) == 400)
		while (!atomic_load(&spin_release))
			; /* (no sleep: it imports nothing the loader refuses, and blocks the same) */
	return maglev_controller_plugin()->step(st, in, out);
}

static double wall_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The loop's thread runs; the plug-in, in a thread of its own, stops returning: its
 * cycles are the bench's own from the first late one, and after plugin_late_persist_s the
 * bench takes over for good. The truth never leaves the workspace, and the loop never
 * misses its rate because of it. */
TEST(a_plugin_that_blocks_is_late_and_taken_over_while_the_loop_runs_on)
{
	struct watch w = {0};
	struct maglev_snapshot s;
	struct ctl_plugin_ops ops = *maglev_controller_plugin();
	ops.name = "spinner";
	ops.step = spinning_step;

	hold_paper();
	atomic_store(&spin_release, 0);
	atomic_store(&spin_steps, 0);
	use(&ops);
	CHECK(loop_start(tb.loop) == 0);
	const double t0 = wall_s();
	uint64_t first_cycle = 0;
	while (wall_s() - t0 < 1.5) {
		if (loop_snapshot(tb.loop, &s)) {
			if (!first_cycle)
				first_cycle = s.cycle;
			watch_cycle(&w, &s);
		}
		const struct timespec ms = {0, 1000000};
		nanosleep(&ms, NULL);
	}
	while (!loop_snapshot(tb.loop, &s))
		;
	printf("spinner: %s after %llu cycles in time, %llu late; truth within %.2f um %.1f urad; "
	       "%llu cycles in %.2f s\n",
	       ctl_plugin_stop_name(s.plugin_stopped), (unsigned long long)s.plugin_cycles,
	       (unsigned long long)s.plugin_late, 1e6 * w.worst_trans_m, 1e6 * w.worst_rot_rad,
	       (unsigned long long)(s.cycle - first_cycle), wall_s() - t0);
	CHECK(s.plugin_stopped == CTL_PLUGIN_LATE && !s.plugin_running && s.plugin_takeovers == 1);
	CHECK(s.plugin_late >= (uint64_t)lround(tb.cfg.ctl.plugin_late_persist_s *
						  tb.cfg.loop.rate_hz));
	CHECK(s.mode == CTL_HOLD && s.faults == 0);
	for (int a = 0; a < AX_COUNT; a++)
		CHECK(fabs(s.truth_pose[a]) < (a < 3 ? 5e-6 : 5e-5));
	check_watch(&w);
	/* the loop went on cycling meanwhile: its thread never waited beyond the deadline (a
	 * loop that waited for the spinner would have stopped at its 400th step; the rate
	 * itself is the machine's, which a test under load does not measure) */
	CHECK(s.cycle - first_cycle > (uint64_t)(0.5 * 1.5 * tb.cfg.loop.rate_hz));
	atomic_store(&spin_release, 1); /* (so that the runner's thread can end) */
	bench_close(&tb);
}

/* ---- loading from a shared object ---- */

static const char *so(const char *name)
{
	static char path[512];
	snprintf(path, sizeof(path), "%s/%s.so", MAGLEV_BINARY_DIR, name);
	return path;
}

/* Wait (wall time, at most 2 s) until the loop thread has applied selection seq. */
static bool selected_within(uint32_t seq, int *active)
{
	const double t0 = wall_s();
	while (wall_s() - t0 < 2.0) {
		if (loop_plugin_selected(tb.loop, seq, active))
			return true;
		const struct timespec ms = {0, 1000000};
		nanosleep(&ms, NULL);
	}
	return false;
}

/* Switching while the loop's thread runs (also under ThreadSanitizer): back and forth
 * between two plug-ins and the bench's own, one added and one removed meanwhile, each
 * switch applied by the cycle within its period's reach; a plug-in that blocked and was
 * given up is refused when selected again, the others are not. */
TEST(switching_while_the_loop_thread_runs)
{
	struct watch w = {0};
	struct ctl_plugin_ops naive, spinner = *maglev_controller_plugin();
	struct maglev_snapshot s;
	char err[200];
	uint32_t seq;
	int active = -2;
	static _Alignas(16) unsigned char state_c[CTL_PLUGIN_STATE_MAX];

	/* healthy plug-ins late 0.5 s in a row only when the machine starves them (other
	 * real-time tests beside this one): they are not what is tested here */
	hold_offset_with_two(&naive, 0.5);
	CHECK(loop_start(tb.loop) == 0);
	const int order[] = {0, 1, -1, 1, 0, -1, 0};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(order); k++) {
		const int rc = loop_plugin_select(tb.loop, order[k], &seq);
		const bool took = rc == 0 && selected_within(seq, &active);
		if (!took || active != order[k]) /* (what the loop said, to see why) */
			if (loop_snapshot(tb.loop, &s))
				printf("switch %zu to %d: rc %d, took %d, active %d; %s, slot %d, "
				       "late %llu, mode %s\n",
				       k, order[k], rc, took, active,
				       ctl_plugin_stop_name(s.plugin_stopped), s.plugin_slot,
				       (unsigned long long)s.plugin_late, ctl_mode_name(s.mode));
		CHECK(rc == 0 && took && active == order[k]);
		const double t0 = wall_s();
		while (wall_s() - t0 < 0.1)
			if (loop_snapshot(tb.loop, &s))
				watch_cycle(&w, &s);
		if (k == 4) { /* the naive one, not selected, goes while running; the one
			       * selected does not; another comes, its thread made now */
			bool abandoned = true;
			CHECK(loop_plugin_remove(tb.loop, 0, &abandoned) == MAGLEV_EBUSY);
			const int rc_remove = loop_plugin_remove(tb.loop, 1, &abandoned);
			if (rc_remove != 0 || abandoned)
				printf("remove: rc %d, abandoned %d\n", rc_remove, abandoned);
			CHECK(rc_remove == 0 && !abandoned);
			const int k_add = loop_plugin_add(tb.loop, &naive, state_b, err, sizeof(err));
			if (k_add != 1)
				printf("add: %d (%s)\n", k_add, err);
			CHECK(k_add == 1);
		}
	}
	/* a spinner, given up once it blocked: not selected again */
	atomic_store(&spin_release, 0);
	atomic_store(&spin_steps, 0);
	spinner.name = "spinner";
	spinner.step = spinning_step;
	memset(state_c, 0, sizeof(state_c));
	const struct ctl_plugin_model m = model_of(&tb);
	CHECK(spinner.init(state_c, &m, NULL, err, sizeof(err)) == 0);
	CHECK(loop_plugin_add(tb.loop, &spinner, state_c, err, sizeof(err)) == 2);
	CHECK(loop_plugin_select(tb.loop, 2, &seq) == 0 && selected_within(seq, &active));
	const double t0 = wall_s();
	do {
		if (loop_snapshot(tb.loop, &s))
			watch_cycle(&w, &s);
	} while (wall_s() - t0 < 5.0 && !(s.plugin_slot == 2 && s.plugin_stopped));
	if (s.plugin_stopped != CTL_PLUGIN_LATE || s.mode != CTL_HOLD)
		printf("spinner: %s, slot %d, late %llu, mode %s, faults 0x%x\n",
		       ctl_plugin_stop_name(s.plugin_stopped), s.plugin_slot,
		       (unsigned long long)s.plugin_late, ctl_mode_name(s.mode), s.faults);
	CHECK(s.plugin_stopped == CTL_PLUGIN_LATE && s.mode == CTL_HOLD);
	CHECK(loop_plugin_select(tb.loop, 2, &seq) == MAGLEV_EBUSY);
	CHECK(loop_plugin_select(tb.loop, 0, &seq) == 0 && selected_within(seq, &active) &&
	      active == 0);
	/* (the selection is published as applied before that cycle's snapshot is: the one
	 * read must be of a cycle that had it) */
	const double t1 = wall_s();
	do {
		while (!loop_snapshot(tb.loop, &s))
			;
	} while (s.plugin_select_seq != seq && wall_s() - t1 < 2.0);
	if (!(s.mode == CTL_HOLD && s.faults == 0 && s.plugin_slot == 0))
		printf("back to 0: seq %u of %u, slot %d, %s, mode %s, faults 0x%x\n",
		       s.plugin_select_seq, seq, s.plugin_slot,
		       ctl_plugin_stop_name(s.plugin_stopped), ctl_mode_name(s.mode), s.faults);
	CHECK(s.plugin_select_seq == seq);
	CHECK(s.mode == CTL_HOLD && s.faults == 0 && s.plugin_slot == 0);
	check_watch(&w);
	loop_stop(tb.loop);
	CHECK(loop_plugin_abandoned(tb.loop)); /* the spinner's thread is still inside */
	atomic_store(&spin_release, 1);
	bench_close(&tb);
}


/* The example, built as a shared object, loads (it imports nothing the cycle forbids) and
 * holds the bench as the one built in. */
TEST(the_example_loads_from_its_shared_object_and_holds)
{
	struct plugin_lib lib;
	char err[600], bad[200];
	struct watch w = {0};

	CHECK(plugin_forbidden_imports(so("maglev_example_pid"), bad, sizeof(bad), err,
				       sizeof(err)) == 0);
	CHECK(bad[0] == '\0');
	CHECK(plugin_load(&lib, so("maglev_example_pid"), err, sizeof(err)) == 0);
	CHECK(lib.ops && strcmp(lib.ops->name, "example_pid") == 0 && lib.handle);
	CHECK(lib.ops != maglev_controller_plugin()); /* the shared object's, not the test's */
	hold_paper();
	use(lib.ops);
	const struct maglev_snapshot s = run(1.0, &w);
	CHECK(s.plugin_running && s.plugin_takeovers == 0 && s.mode == CTL_HOLD);
	CHECK(fabs(s.truth_pose[AX_Z]) < 5e-6);
	check_watch(&w);
	CHECK(loop_use_plugin(tb.loop, NULL, NULL) == 0); /* (before its code goes away) */
	bench_close(&tb);
	plugin_unload(&lib);
	CHECK(lib.handle == NULL && lib.ops == NULL);
}

/* Refused before any of its code runs, each with its reason. */
static void refused(const char *path, const char *words)
{
	struct plugin_lib lib;
	char err[600] = "";
	const int rc = plugin_load(&lib, path, err, sizeof(err));
	if (rc == 0 || !strstr(err, words))
		fprintf(stderr, "%s: rc %d, \"%s\"; wanted \"%s\"\n", path, rc, err, words);
	CHECK(rc < 0 && strstr(err, words) != NULL);
	CHECK(lib.handle == NULL && lib.ops == NULL);
}

TEST(a_plugin_that_imports_what_the_cycle_forbids_is_refused_with_the_names)
{
	refused(so("test_plugin_bad_malloc"), "forbids (allocation, locks, blocking or I/O): ");
	refused(so("test_plugin_bad_malloc"), "malloc");
	refused(so("test_plugin_bad_malloc"), "free");
	refused(so("test_plugin_bad_sleep"), ": usleep");
}

/* What the dynamic loader reads is what is checked: a section table forged to hide the
 * imports changes nothing; a thread-local variable, or a library that is not libc or libm,
 * is refused. */
TEST(the_check_reads_what_the_loader_binds)
{
	refused(so("test_plugin_bad_tls"), "thread-local variables");
	refused(so("test_plugin_bad_needed"), "needs the library libtest_plugin_helper.so");
	/* bad_malloc with its .dynsym section shrunk to the null symbol, and its type changed */
	FILE *f = fopen(so("test_plugin_bad_malloc"), "rb");
	static unsigned char elf[1 << 20];
	const size_t n = f ? fread(elf, 1, sizeof(elf), f) : 0;
	if (f)
		fclose(f);
	CHECK(n > 1000 && n < sizeof(elf));
	Elf64_Ehdr eh;
	memcpy(&eh, elf, sizeof(eh));
	int forged = 0;
	for (int k = 0; k < eh.e_shnum; k++) {
		Elf64_Shdr sh;
		memcpy(&sh, elf + eh.e_shoff + (size_t)k * sizeof(sh), sizeof(sh));
		if (sh.sh_type != SHT_DYNSYM)
			continue;
		sh.sh_size = sizeof(Elf64_Sym);
		sh.sh_type = SHT_PROGBITS;
		memcpy(elf + eh.e_shoff + (size_t)k * sizeof(sh), &sh, sizeof(sh));
		forged++;
	}
	CHECK(forged == 1);
	char path[] = "/tmp/maglev-plugin-XXXXXX";
	const int fd = mkstemp(path);
	CHECK(write(fd, elf, n) == (ssize_t)n);
	close(fd);
	refused(path, "malloc");
	unlink(path);
	/* a name without a '/' is not looked up along the library path */
	refused("maglev_example_pid.so", "is not a path");
}

TEST(a_plugin_of_another_version_without_its_entry_or_incomplete_is_refused)
{
	refused(so("test_plugin_bad_abi"), "interface version 100, the bench has 2");
	refused(so("test_plugin_bad_no_entry"), "has no maglev_controller_plugin()");
	refused(so("test_plugin_bad_no_step"), "lacks one of init, start, step, stop");
}

/* Files that are not one, or are one cut short or corrupted: refused, never a crash. */
TEST(a_file_that_is_not_a_shared_object_is_refused)
{
	char path[] = "/tmp/maglev-plugin-XXXXXX";
	refused("/nonexistent/plugin.so", "cannot read the plug-in");
	refused(MAGLEV_SOURCE_DIR "/CMakeLists.txt", "is not a shared object");
	/* the example, cut short at several lengths and with its header fields changed */
	FILE *f = fopen(so("maglev_example_pid"), "rb");
	CHECK(f != NULL);
	static unsigned char elf[1 << 20];
	const size_t n = f ? fread(elf, 1, sizeof(elf), f) : 0;
	if (f)
		fclose(f);
	CHECK(n > 1000 && n < sizeof(elf));
	/* where its loadable segments end (what dlopen maps): every cut before that is short
	 * of code or data the loader needs (a cut beyond it, in debug sections, is not) */
	const Elf64_Ehdr *eh = (const Elf64_Ehdr *)elf;
	size_t load_end = 0;
	for (int k = 0; k < eh->e_phnum; k++) {
		const Elf64_Phdr *ph = (const Elf64_Phdr *)(elf + eh->e_phoff + (size_t)k * eh->e_phentsize);
		if (ph->p_type == PT_LOAD && ph->p_offset + ph->p_filesz > load_end)
			load_end = ph->p_offset + ph->p_filesz;
	}
	CHECK(load_end > 200 && load_end <= n);
	const size_t cuts[] = {0, 16, 63, 64, 200, load_end / 2, load_end - 1};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(cuts); k++) {
		const int fd = mkstemp(path);
		CHECK(fd >= 0);
		CHECK(write(fd, elf, cuts[k]) == (ssize_t)cuts[k]);
		close(fd);
		struct plugin_lib lib;
		char err[600] = "";
		const int rc = plugin_load(&lib, path, err, sizeof(err));
		if (rc == 0)
			printf("a cut at %zu of %zu bytes (loadable to %zu) was loaded\n", cuts[k], n,
			       load_end);
		CHECK(rc < 0 && err[0]);
		unlink(path);
		strcpy(path, "/tmp/maglev-plugin-XXXXXX");
	}
	/* cut in its section headers alone, which the loader does not read: loaded, or
	 * refused, and never wrongly */
	{
		const int fd = mkstemp(path);
		CHECK(write(fd, elf, n - 1) == (ssize_t)(n - 1));
		close(fd);
		struct plugin_lib lib;
		char err[600] = "";
		if (plugin_load(&lib, path, err, sizeof(err)) == 0) {
			CHECK(strcmp(lib.ops->name, "example_pid") == 0);
			plugin_unload(&lib);
		}
		unlink(path);
		strcpy(path, "/tmp/maglev-plugin-XXXXXX");
	}
	/* every single byte of the ELF header set to 0xff in turn */
	for (size_t b = 0; b < 64; b++) {
		static unsigned char bad[1 << 20];
		memcpy(bad, elf, n);
		bad[b] = 0xff;
		const int fd = mkstemp(path);
		CHECK(write(fd, bad, n) == (ssize_t)n);
		close(fd);
		char names[200], err[600] = "";
		/* (some bytes do not matter to the checks: then the table is read as it is) */
		(void)plugin_forbidden_imports(path, names, sizeof(names), err, sizeof(err));
		unlink(path);
		strcpy(path, "/tmp/maglev-plugin-XXXXXX");
	}
	char longpath[400];
	memset(longpath, 'p', sizeof(longpath) - 1);
	longpath[sizeof(longpath) - 1] = '\0';
	refused(longpath, "a plug-in path of 399 characters");
}

/* ---- the external controller (ctl_external.h) and the bench's plug-ins by name ---- */

/* A controller outside the loop, as a ROS client would be: every `every` cycles it reads
 * the state (pose, rate) and posts a PD wrench of its own design (bandwidth bw_hz on every
 * axis, from the model's masses; it knows nothing of the bias nor the magnets' negative
 * stiffness, which its stiffness overcomes). Returns the last snapshot. */
static struct maglev_snapshot run_external(struct ctl_external *x, double t_s, int every,
					   double bw_hz, struct watch *w, bool post)
{
	struct maglev_snapshot s;
	char err[200];
	CHECK(loop_snapshot(tb.loop, &s));
	for (long n = 0; n < lround(t_s * tb.cfg.loop.rate_hz); n++) {
		if (post && n % every == 0) {
			struct ctl_external_cmd c = {.kind = CTL_PLUGIN_WRENCH};
			const double wn = 2.0 * MAGLEV_PI * bw_hz;
			for (int a = 0; a < AX_COUNT; a++)
				c.wrench[a] = tb.model.lin.inertia[a] *
					      (-2.0 * wn * s.vel[a] - wn * wn * (s.pose[a] - s.goal[a]));
			CHECK(ctl_external_post(x, &c, err, sizeof(err)) == 0);
		}
		loop_cycle(tb.loop);
		CHECK(loop_snapshot(tb.loop, &s));
		watch_cycle(w, &s);
	}
	return s;
}

/* The external controller holds the platform for 10 s on commands that come at 200 Hz
 * (every 10th cycle); commands with a NaN or for another number of coils are refused at
 * the door; when they stop, it gives up as stale after its deadline and the bench holds;
 * switched to again, it holds again. */
TEST(the_external_controller_holds_on_its_commands_and_is_taken_over_when_they_stop)
{
	struct watch w = {0};
	char err[300];
	struct maglev_snapshot s;

	hold_paper();
	const int k = bench_plugin_load(&tb, "external", NULL, false, err, sizeof(err));
	CHECK(k >= 0);
	struct ctl_external *x = bench_external(&tb);
	CHECK(x != NULL && x->deadline_s == 0.05);
	CHECK(bench_plugin_switch(&tb, "external", 1.0, err, sizeof(err)) == 0);
	s = run_external(x, 10.0, 10, 8.0, &w, true);
	printf("external at 200 Hz: %llu cycles, %llu limited, truth within %.2f um %.1f urad\n",
	       (unsigned long long)s.plugin_cycles, (unsigned long long)s.plugin_limited,
	       1e6 * w.worst_trans_m, 1e6 * w.worst_rot_rad);
	CHECK(s.plugin_running && s.plugin_takeovers == 0 && s.mode == CTL_HOLD);
	CHECK(strcmp(s.plugin_name, "external") == 0);
	CHECK(s.plugin_cycles >= (uint64_t)(9.99 * tb.cfg.loop.rate_hz));
	for (int a = 0; a < AX_COUNT; a++)
		CHECK(fabs(s.truth_pose[a]) < (a < 3 ? 20e-6 : 2e-4));
	/* bad commands: refused, nothing posted */
	const uint32_t posted = x->posted;
	struct ctl_external_cmd bad = {.kind = CTL_PLUGIN_WRENCH};
	bad.wrench[AX_Y] = NAN;
	CHECK(ctl_external_post(x, &bad, err, sizeof(err)) == MAGLEV_EINVAL && strstr(err, "NaN"));
	bad = (struct ctl_external_cmd){.kind = CTL_PLUGIN_CURRENTS, .n_coils = 3};
	CHECK(ctl_external_post(x, &bad, err, sizeof(err)) == MAGLEV_EINVAL && strstr(err, "3 currents"));
	bad.kind = 7;
	CHECK(ctl_external_post(x, &bad, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(x->posted == posted);
	/* the commands stop: stale after 50 ms (the cycle past it), the bench holds */
	const uint64_t cycles0 = s.plugin_cycles;
	s = run_external(x, 0.5, 10, 8.0, &w, false);
	CHECK(s.plugin_stopped == CTL_PLUGIN_STALE && !s.plugin_running && s.plugin_takeovers == 1);
	const uint64_t deadline_cycles = (uint64_t)lround(0.05 * tb.cfg.loop.rate_hz);
	/* (the last command came 0 to 9 cycles before: good for 100 cycles from then) */
	CHECK(s.plugin_cycles - cycles0 <= deadline_cycles + 1 &&
	      s.plugin_cycles - cycles0 >= deadline_cycles + 1 - 10);
	CHECK(strcmp(ctl_plugin_stop_name(s.plugin_stopped), "its commands stopped coming in time") == 0);
	CHECK(s.mode == CTL_HOLD && s.faults == 0);
	/* started again: it holds again */
	CHECK(bench_plugin_switch(&tb, "external", 1.0, err, sizeof(err)) == 0);
	s = run_external(x, 1.0, 10, 8.0, &w, true);
	CHECK(s.plugin_running && s.plugin_stopped == CTL_PLUGIN_OK && s.plugin_takeovers == 1);
	check_watch(&w);
	bench_close(&tb);
}

/* A command posted while the external controller was not selected (5 s before, ten times
 * the current limit) is never applied: switched to, it asks what the bench's own law asks
 * until a command comes, and without one it is stale after its deadline. */
TEST(the_external_controller_never_applies_a_command_from_before_its_start)
{
	struct watch w = {0};
	char err[300];
	hold_paper();
	CHECK(bench_plugin_load(&tb, "external", NULL, false, err, sizeof(err)) >= 0);
	struct ctl_external *x = bench_external(&tb);
	struct ctl_external_cmd old = {.kind = CTL_PLUGIN_CURRENTS, .n_coils = tb.cfg.rig.n_coils};
	for (int j = 0; j < old.n_coils; j++)
		old.current_a[j] = 10.0 * tb.model.lin.limit_a[j];
	CHECK(ctl_external_post(x, &old, err, sizeof(err)) == 0);
	run(5.0, &w);
	CHECK(bench_plugin_switch(&tb, "external", 1.0, err, sizeof(err)) == 0);
	const struct maglev_snapshot s = run_external(x, 0.2, 10, 8.0, &w, false);
	CHECK(s.plugin_stopped == CTL_PLUGIN_STALE && s.plugin_takeovers == 1);
	CHECK(s.plugin_clamped == 0 && s.plugin_limited == 0);
	for (int a = 0; a < 3; a++)
		CHECK(fabs(s.truth_pose[a]) < 2e-6);
	check_watch(&w);
	bench_close(&tb);
}

/* A plug-in's thread answers the first request even when it was posted before the thread
 * first ran: each of 50 threads is asked at once after its creation (posted within a
 * microsecond, before a new thread usually runs). Its first version took the request
 * then pending as seen and never answered it (199 of 200 here): under ASan a plug-in added while the loop
 * ran and selected at once was given up as late without one call. */
TEST(a_plugins_thread_answers_a_request_posted_before_it_first_ran)
{
	struct ctl_plugin_ops ops = *maglev_controller_plugin();
	char err[200];
	int late = 0;

	hold_paper();
	const struct ctl_plugin_model m = model_of(&tb);
	memset(state, 0, sizeof(state));
	CHECK(ops.init(state, &m, NULL, err, sizeof(err)) == 0);
	struct ctl_plugin_inputs in;
	memset(&in, 0, sizeof(in));
	in.n_coils = tb.model.lin.n_coils;
	for (int k = 0; k < 50; k++) {
		struct ctl_runner *r = NULL;
		struct ctl_plugin_output out;
		int rc = -1;
		int64_t took_ns = 0;
		CHECK(ctl_runner_create(&r, &ops, state, 0, err, sizeof(err)) == 0 && r);
		if (ctl_runner_step(r, true, &in, &out, &rc, 0.2, &took_ns) != CTL_RUNNER_DONE)
			late++;
		ctl_runner_stop(r);
		CHECK(!ctl_runner_destroy(r) || late); /* (one never answered is left: stuck) */
	}
	if (late)
		printf("%d of 50 first requests not answered within 0.2 s\n", late);
	CHECK(late == 0);
	bench_close(&tb);
}

/* Which thread a plug-in's step runs in, by its name (the loop's is "maglev_loop", a
 * runner's "maglev_plugin"): the last step's, set by thread_step. */
static _Atomic int step_thread; /* 0 none yet, 1 the loop's, 2 a runner's, 3 another */
static int (*inner_step)(void *, const struct ctl_plugin_inputs *, struct ctl_plugin_output *);

static int thread_step(void *st, const struct ctl_plugin_inputs *in, struct ctl_plugin_output *out)
{
	char name[16] = "";
	pthread_getname_np(pthread_self(), name, sizeof(name));
	atomic_store(&step_thread, strcmp(name, "maglev_loop") == 0	? 1
				   : strcmp(name, "maglev_plugin") == 0 ? 2
									: 3);
	return inner_step(st, in, out);
}

static _Atomic int probe_stops; /* its stop()s */
static void (*inner_stop)(void *);

static void counting_stop(void *st)
{
	atomic_fetch_add(&probe_stops, 1);
	inner_stop(st);
}

/* Wait (wall time, at most 3 s) until a step has run in a thread since step_thread was
 * zeroed, and say which. */
static int step_thread_within(void)
{
	const double t0 = wall_s();
	while (wall_s() - t0 < 3.0 && !atomic_load(&step_thread)) {
		const struct timespec ms = {0, 1000000};
		nanosleep(&ms, NULL);
	}
	return atomic_load(&step_thread);
}

/* external/deadline_s 1 s: this test's poster is a normal thread of a loaded machine */
static int deadline_1_s(void *ctx, const char *key, double *out)
{
	(void)ctx;
	if (strcmp(key, "external/deadline_s") != 0)
		return MAGLEV_ENOENT;
	*out = 1.0;
	return 0;
}

/* The external controller's calls only read a mailbox: added in the cycle, it runs in the
 * loop's own thread, so that a starved thread of its own (CI once took it over as late,
 * after 21 cycles on a loaded machine) cannot stop it; every other plug-in runs in a
 * thread of its own. The bench puts "external" in the cycle: with the loop's thread
 * running it holds on commands posted meanwhile, and no call of it is timed (a runner's
 * calls are, every one). */
TEST(the_external_controller_is_called_in_the_loops_cycle_and_others_in_their_thread)
{
	struct watch w = {0};
	char err[300];
	uint32_t seq;
	int active = -2;
	struct maglev_snapshot s;
	static _Alignas(64) unsigned char state_b2[CTL_PLUGIN_STATE_MAX];
	struct ctl_plugin_ops probe = *maglev_controller_plugin();
	inner_step = probe.step;
	inner_stop = probe.stop;
	probe.name = "probe";
	probe.step = thread_step;
	probe.stop = counting_stop;
	atomic_store(&probe_stops, 0);

	/* (the probe in its thread late 1 s in a row only when the machine starves it: ctest
	 * -j2 did for 10 ms, and so took it over; not what is tested here) */
	static struct bench_config cfg;
	struct ctl_command cmd = {.request_seq = 1, .request = CTL_REQ_LEVITATE};
	test_bench_config(&cfg, "paper");
	cfg.ctl.plugin_late_persist_s = 1.0;
	CHECK(bench_open(&tb, &cfg, err, sizeof(err)) == 0);
	loop_post(tb.loop, &cmd);
	for (long n = 0; n < lround(3.0 * tb.cfg.loop.rate_hz); n++)
		loop_cycle(tb.loop);
	const struct ctl_plugin_model m = model_of(&tb);
	memset(state_b2, 0, sizeof(state_b2));
	CHECK(probe.init(state_b2, &m, NULL, err, sizeof(err)) == 0);
	const int k_cycle = loop_plugin_add_in_cycle(tb.loop, &probe, state_b2, err, sizeof(err));
	CHECK(k_cycle >= 0);
	CHECK(loop_start(tb.loop) == 0);
	atomic_store(&step_thread, 0);
	CHECK(loop_plugin_select(tb.loop, k_cycle, &seq) == 0 && selected_within(seq, &active) &&
	      active == k_cycle);
	CHECK(step_thread_within() == 1);
	CHECK(atomic_load(&probe_stops) == 0);
	/* the same added as any other, after the loop's thread started: in a thread of its own */
	CHECK(loop_plugin_select(tb.loop, -1, &seq) == 0 && selected_within(seq, &active));
	bool abandoned = true;
	CHECK(loop_plugin_remove(tb.loop, k_cycle, &abandoned) == 0 && !abandoned);
	const int k_thread = loop_plugin_add(tb.loop, &probe, state_b2, err, sizeof(err));
	CHECK(k_thread >= 0);
	atomic_store(&step_thread, 0);
	CHECK(loop_plugin_select(tb.loop, k_thread, &seq) == 0 && selected_within(seq, &active) &&
	      active == k_thread);
	const int in_thread = step_thread_within();
	if (in_thread != 2) {
		while (!loop_snapshot(tb.loop, &s))
			;
		printf("probe in its thread: stepped in %d; %s, %llu late, running %d\n", in_thread,
		       ctl_plugin_stop_name(s.plugin_stopped), (unsigned long long)s.plugin_late,
		       s.plugin_running);
	}
	CHECK(in_thread == 2);
	struct lat_window lw;
	CHECK(loop_latency_take(tb.loop, LOOP_LATENCY_PLUGIN, &lw) == 0 && lw.samples > 0);
	while (!loop_snapshot(tb.loop, &s))
		;
	CHECK(s.plugin_in_cycle == 0 && s.plugin_time_max_s > 0.0);
	CHECK(loop_plugin_select(tb.loop, -1, &seq) == 0 && selected_within(seq, &active));
	CHECK(loop_plugin_remove(tb.loop, k_thread, &abandoned) == 0 && !abandoned);
	/* the bench's external, with the loop's thread running: a PD posted at about 500 Hz
	 * from here for 1 s holds, and no call is timed (its deadline 1 s: a poster starved
	 * for 50 ms would make it stale, which is not what is tested here) */
	const struct param_source deadline = {.get = deadline_1_s};
	CHECK(bench_plugin_load(&tb, "external", &deadline, false, err, sizeof(err)) >= 0);
	struct ctl_external *x = bench_external(&tb);
	CHECK(x != NULL && x->deadline_s == 1.0);
	CHECK(loop_latency_take(tb.loop, LOOP_LATENCY_PLUGIN, &lw) == 0); /* (emptied) */
	while (!loop_snapshot(tb.loop, &s))
		;
	const uint64_t late0 = s.plugin_late, takeovers0 = s.plugin_takeovers,
		       cycles0 = s.plugin_cycles;
	CHECK(bench_plugin_switch(&tb, "external", 1.0, err, sizeof(err)) == 0);
	uint64_t c0 = 0;
	const double t0 = wall_s();
	while (wall_s() - t0 < 1.0) {
		if (loop_snapshot(tb.loop, &s)) {
			watch_cycle(&w, &s);
			if (!c0)
				c0 = s.cycle;
			struct ctl_external_cmd c = {.kind = CTL_PLUGIN_WRENCH};
			const double wn = 2.0 * MAGLEV_PI * 8.0;
			for (int a = 0; a < AX_COUNT; a++)
				c.wrench[a] = tb.model.lin.inertia[a] *
					      (-2.0 * wn * s.vel[a] - wn * wn * (s.pose[a] - s.goal[a]));
			CHECK(ctl_external_post(x, &c, err, sizeof(err)) == 0);
		}
		const struct timespec ms = {0, 2000000};
		nanosleep(&ms, NULL);
	}
	while (!loop_snapshot(tb.loop, &s))
		;
	CHECK(loop_latency_take(tb.loop, LOOP_LATENCY_PLUGIN, &lw) == 0);
	printf("external in the cycle: %llu cycles of it in %llu, %llu late, %llu calls timed, "
	       "%s; truth within %.2f um\n",
	       (unsigned long long)(s.plugin_cycles - cycles0), (unsigned long long)(s.cycle - c0),
	       (unsigned long long)(s.plugin_late - late0), (unsigned long long)lw.samples,
	       s.plugin_running ? "running" : ctl_plugin_stop_name(s.plugin_stopped),
	       1e6 * w.worst_trans_m);
	CHECK(strcmp(s.plugin_name, "external") == 0);
	CHECK(s.plugin_running && s.plugin_takeovers == takeovers0 && s.plugin_late == late0);
	CHECK(s.plugin_cycles - cycles0 > (uint64_t)(0.5 * tb.cfg.loop.rate_hz));
	CHECK(lw.samples == 0 && s.plugin_in_cycle == 1 && s.plugin_time_max_s == 0.0);
	CHECK(s.mode == CTL_HOLD && s.faults == 0);
	check_watch(&w);
	/* each start() of one in the cycle gets its stop(): switched away (twice above, once
	 * in its thread), and holding when the loop's thread stops */
	if (atomic_load(&probe_stops) != 2)
		printf("probe: %d stop()s\n", atomic_load(&probe_stops));
	CHECK(atomic_load(&probe_stops) == 2);
	CHECK(bench_plugin_switch(&tb, "builtin", 1.0, err, sizeof(err)) == 0);
	const int k_again = loop_plugin_add_in_cycle(tb.loop, &probe, state_b2, err, sizeof(err));
	CHECK(k_again >= 0);
	atomic_store(&step_thread, 0);
	CHECK(loop_plugin_select(tb.loop, k_again, &seq) == 0 && selected_within(seq, &active) &&
	      active == k_again);
	CHECK(step_thread_within() == 1);
	loop_stop(tb.loop);
	CHECK(atomic_load(&probe_stops) == 3);
	bench_close(&tb);
}

/* A plug-in started again after a take-over owes nothing to its last stint: held to its
 * authority from its first cycle (ten times the current limit), it gets the whole
 * persistence again before the next take-over. */
TEST(a_plugin_started_again_gets_the_whole_persistence_again)
{
	struct watch w = {0};
	uint32_t seq;
	hold_paper();
	nan_cycles = 0;
	const struct ctl_plugin_ops ops = bad_ops("tenfold", tenfold_step);
	use(&ops);
	struct maglev_snapshot s = run(1.0, &w);
	const uint64_t persist = (uint64_t)lround(tb.cfg.ctl.plugin_limited_persist_s *
						  tb.cfg.loop.rate_hz) + 1;
	CHECK(s.plugin_stopped == CTL_PLUGIN_LIMITED && s.plugin_limited == persist);
	CHECK(loop_plugin_select(tb.loop, s.plugin_slot, &seq) == 0); /* start it again */
	s = run(1.0, &w);
	CHECK(s.plugin_stopped == CTL_PLUGIN_LIMITED && s.plugin_takeovers == 2);
	CHECK(s.plugin_limited == 2 * persist);
	check_watch(&w);
	bench_close(&tb);
}

/* ---- the campaign: random bad plug-ins, switches and goals (property) ---- */

static uint64_t chaos_rng = 1;
static double chaos_u(void) /* uniform in [0, 1) */
{
	chaos_rng ^= chaos_rng << 13;
	chaos_rng ^= chaos_rng >> 7;
	chaos_rng ^= chaos_rng << 17;
	return (double)(chaos_rng >> 11) * (1.0 / 9007199254740992.0);
}

/* Anything a plug-in can return: a wrench or currents of any size (1 mN to 10 kN, 1 mA to
 * 10 kA, log-uniform), now and then a NaN, an infinity, an unknown kind, or giving up. */
static int chaos_step(void *st, const struct ctl_plugin_inputs *in, struct ctl_plugin_output *out)
{
	(void)st;
	const double r = chaos_u();
	out->kind = r < 0.002 ? 7 : r < 0.5 ? CTL_PLUGIN_WRENCH : CTL_PLUGIN_CURRENTS;
	for (int a = 0; a < AX_COUNT; a++)
		out->wrench[a] = (chaos_u() < 0.5 ? -1 : 1) * pow(10.0, -3.0 + 7.0 * chaos_u());
	for (int j = 0; j < in->n_coils; j++)
		out->current_a[j] = (chaos_u() < 0.5 ? -1 : 1) * pow(10.0, -3.0 + 7.0 * chaos_u());
	const double bad = chaos_u();
	if (bad < 0.001)
		out->wrench[(int)(chaos_u() * AX_COUNT)] = NAN;
	else if (bad < 0.002)
		out->current_a[0] = INFINITY;
	return chaos_u() < 0.0005 ? -1 : 0;
}

/* The example's law a little wrong: its wrench 1.3 x on one axis (a plausible bug). */
static int skewed_step(void *st, const struct ctl_plugin_inputs *in, struct ctl_plugin_output *out)
{
	const int rc = maglev_controller_plugin()->step(st, in, out);
	out->wrench[AX_Y] *= 1.3;
	return rc;
}

struct campaign {
	long episodes, cycles, switches, goals, takeovers, landings;
	double worst_trans_m, worst_rot_rad, worst_current_ratio;
};

/* One episode: the paper bench in hold with five plug-ins (the example, a skewed one, an
 * unstable one, ten times the current limit, chaos), then 3 s of switches between them
 * and the bench's own and goals anywhere in the workspace, at random cycles. */
static void one_campaign_episode(struct campaign *c)
{
	static _Alignas(64) unsigned char st[5][4096];
	static struct ctl_plugin_ops ops[5];
	hold_paper();
	const struct ctl_plugin_model m = model_of(&tb);
	char err[200];
	struct watch w = {0};
	struct ctl_command cmd = {.request_seq = 1, .request = CTL_REQ_LEVITATE};
	int (*steps[5])(void *, const struct ctl_plugin_inputs *, struct ctl_plugin_output *) = {
		NULL, skewed_step, unstable_step, tenfold_step, chaos_step};
	const char *names[5] = {"example_pid", "skewed", "unstable", "tenfold", "chaos"};
	for (int k = 0; k < 5; k++) {
		ops[k] = *maglev_controller_plugin();
		ops[k].name = names[k];
		if (steps[k])
			ops[k].step = steps[k];
		memset(st[k], 0, sizeof(st[k]));
		CHECK(ops[k].init(st[k], &m, NULL, err, sizeof(err)) == 0);
		if (k < 4)
			CHECK(loop_plugin_add(tb.loop, &ops[k], st[k], err, sizeof(err)) == k);
	}
	/* (four slots: chaos takes the slot of whichever is removed first) */
	int slots[5] = {0, 1, 2, 3, -1};
	struct maglev_snapshot s;
	uint64_t takeovers0 = 0;
	long next = 1 + (long)(chaos_u() * 400);
	for (long n = 0; n < lround(3.0 * tb.cfg.loop.rate_hz); n++) {
		if (n == next) {
			next = n + 1 + (long)(chaos_u() * 400);
			const double r = chaos_u();
			uint32_t seq;
			if (r < 0.6) {
				int k = (int)(chaos_u() * 6) - 1; /* -1: the bench's own */
				if (k == 4 && slots[4] < 0) { /* chaos in for another */
					const int out = (int)(chaos_u() * 4);
					bool abandoned;
					if (loop_plugin_remove(tb.loop, slots[out], &abandoned) == 0) {
						slots[4] = loop_plugin_add(tb.loop, &ops[4], st[4], err,
									   sizeof(err));
						slots[out] = -1;
					}
				}
				const int slot = k < 0 ? -1 : slots[k];
				if (k < 0 || slot >= 0) {
					CHECK(loop_plugin_select(tb.loop, slot, &seq) == 0);
					c->switches++;
				}
			} else if (r < 0.95) {
				cmd.goal_seq++;
				for (int a = 0; a < AX_COUNT; a++)
					cmd.goal[a] = (2.0 * chaos_u() - 1.0) *
						      (a < 3 ? 0.8 * tb.cfg.ctl.workspace_trans_m
							     : 0.8 * tb.cfg.ctl.workspace_rot_rad);
				loop_post(tb.loop, &cmd);
				c->goals++;
			} else { /* (a landing's fault or an estop: lift off again) */
				cmd.request_seq++;
				cmd.request = CTL_REQ_RESET;
				loop_post(tb.loop, &cmd);
			}
		}
		loop_cycle(tb.loop);
		CHECK(loop_snapshot(tb.loop, &s));
		watch_cycle(&w, &s);
		if (s.plugin_takeovers != takeovers0) {
			c->takeovers += (long)(s.plugin_takeovers - takeovers0);
			takeovers0 = s.plugin_takeovers;
		}
		if (s.faults && s.mode == CTL_LANDING)
			c->landings++;
		c->cycles++;
	}
	check_watch(&w);
	c->worst_trans_m = fmax(c->worst_trans_m, w.worst_trans_m);
	c->worst_rot_rad = fmax(c->worst_rot_rad, w.worst_rot_rad);
	c->worst_current_ratio = fmax(c->worst_current_ratio, w.worst_current_ratio);
	c->episodes++;
	CHECK(loop_use_plugin(tb.loop, NULL, NULL) == 0);
	bench_close(&tb);
}

/* The bad-plug-in campaign: in every cycle of random episodes (MAGLEV_PROPERTY_EPISODES
 * sets how many: the long form; 20 by default), the simulated truth within the workspace
 * plus the envelope's margin and every current within its limit, whatever the plug-ins
 * return and whenever the switches come. */
TEST(property_random_bad_plugins_and_switches_keep_the_envelope)
{
	const char *n_env = getenv("MAGLEV_PROPERTY_EPISODES");
	const long n = n_env ? strtol(n_env, NULL, 10) : 20;
	struct campaign c = {0};
	const int failures_before = test_failures;
	chaos_rng = 0x2545F4914F6CDD1DULL;
	for (long i = 0; i < n && test_failures - failures_before < 20; i++)
		one_campaign_episode(&c);
	printf("%ld episodes, %ld cycles: %ld switches, %ld goals, %ld take-overs, %ld cycles "
	       "landing on a fault; truth within %.1f um %.1f urad, currents at %.3f of their "
	       "limits\n",
	       c.episodes, c.cycles, c.switches, c.goals, c.takeovers, c.landings,
	       1e6 * c.worst_trans_m, 1e6 * c.worst_rot_rad, c.worst_current_ratio);
	CHECK(c.episodes == n);
	CHECK(c.takeovers > n); /* the bad ones did get the coils */
}

/* The bench's plug-ins by name, as the switching service uses them: load (the package's
 * by name; a path only where allowed), switch, unload; each refusal says why and changes
 * nothing. */
TEST(plugins_load_switch_and_unload_by_name_and_refuse_with_why)
{
	char err[600];
	struct watch w = {0};
	struct maglev_snapshot s;

	hold_paper();
	CHECK(bench_plugin_load(&tb, so("maglev_example_pid"), NULL, false, err, sizeof(err)) ==
	      MAGLEV_EINVAL);
	CHECK(strstr(err, "by its name only") != NULL);
	CHECK(bench_plugin_load(&tb, "../../etc/passwd", NULL, false, err, sizeof(err)) < 0);
	CHECK(bench_plugin_load(&tb, "Example PID", NULL, false, err, sizeof(err)) < 0);
	CHECK(strstr(err, "[a-z0-9_]") != NULL);
	CHECK(bench_plugin_load(&tb, "no_such_plugin", NULL, false, err, sizeof(err)) < 0);
	const int k = bench_plugin_load(&tb, so("maglev_example_pid"), NULL, true, err, sizeof(err));
	CHECK(k >= 0 && bench_plugin_find(&tb, "example_pid") == k);
	CHECK(bench_plugin_load(&tb, so("maglev_example_pid"), NULL, true, err, sizeof(err)) ==
	      MAGLEV_EINVAL);
	CHECK(strstr(err, "loaded already") != NULL);
	CHECK(bench_plugin_switch(&tb, "nothing", 1.0, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "load it first") != NULL);
	CHECK(loop_snapshot(tb.loop, &s) && s.plugin_slot == -1);
	CHECK(bench_plugin_switch(&tb, "example_pid", 1.0, err, sizeof(err)) == 0);
	s = run(0.5, &w);
	CHECK(s.plugin_running && strcmp(s.plugin_name, "example_pid") == 0);
	CHECK(bench_plugin_unload(&tb, "example_pid", err, sizeof(err)) == MAGLEV_EBUSY);
	CHECK(strstr(err, "switch to another first") != NULL);
	CHECK(bench_plugin_switch(&tb, "builtin", 1.0, err, sizeof(err)) == 0);
	s = run(0.5, &w);
	CHECK(!s.plugin_running && s.plugin_slot == -1 && s.mode == CTL_HOLD);
	CHECK(bench_plugin_unload(&tb, "example_pid", err, sizeof(err)) == 0);
	CHECK(bench_plugin_find(&tb, "example_pid") < 0);
	CHECK(bench_plugin_unload(&tb, "example_pid", err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(bench_external(&tb) == NULL);
	check_watch(&w);
	bench_close(&tb);
}

static const struct test_case cases[] = {
	{"a_plugin_of_another_interface_or_incomplete_is_refused_with_why",
	 test_a_plugin_of_another_interface_or_incomplete_is_refused_with_why},
	{"the_example_pid_holds_and_moves_half_a_millimetre",
	 test_the_example_pid_holds_and_moves_half_a_millimetre},
	{"an_unstable_plugin_is_held_to_its_authority_and_taken_over",
	 test_an_unstable_plugin_is_held_to_its_authority_and_taken_over},
	{"an_unstable_plugin_with_a_large_authority_is_taken_over_as_diverging",
	 test_an_unstable_plugin_with_a_large_authority_is_taken_over_as_diverging},
	{"a_plugin_that_returns_nan_is_taken_over_in_that_cycle",
	 test_a_plugin_that_returns_nan_is_taken_over_in_that_cycle},
	{"a_plugin_that_gives_up_is_taken_over", test_a_plugin_that_gives_up_is_taken_over},
	{"ten_times_the_current_limit_is_clamped_held_to_its_authority_and_taken_over",
	 test_ten_times_the_current_limit_is_clamped_held_to_its_authority_and_taken_over},
	{"a_plugin_that_blocks_is_late_and_taken_over_while_the_loop_runs_on",
	 test_a_plugin_that_blocks_is_late_and_taken_over_while_the_loop_runs_on},
	{"the_example_loads_from_its_shared_object_and_holds",
	 test_the_example_loads_from_its_shared_object_and_holds},
	{"a_plugin_that_imports_what_the_cycle_forbids_is_refused_with_the_names",
	 test_a_plugin_that_imports_what_the_cycle_forbids_is_refused_with_the_names},
	{"the_check_reads_what_the_loader_binds", test_the_check_reads_what_the_loader_binds},
	{"a_plugin_of_another_version_without_its_entry_or_incomplete_is_refused",
	 test_a_plugin_of_another_version_without_its_entry_or_incomplete_is_refused},
	{"a_file_that_is_not_a_shared_object_is_refused",
	 test_a_file_that_is_not_a_shared_object_is_refused},
	{"the_builtin_law_as_a_plugin_does_what_the_bench_does",
	 test_the_builtin_law_as_a_plugin_does_what_the_bench_does},
	{"a_switch_while_holding_is_bumpless", test_a_switch_while_holding_is_bumpless},
	{"switching_while_the_loop_thread_runs", test_switching_while_the_loop_thread_runs},
	{"a_plugins_thread_answers_a_request_posted_before_it_first_ran",
	 test_a_plugins_thread_answers_a_request_posted_before_it_first_ran},
	{"the_external_controller_is_called_in_the_loops_cycle_and_others_in_their_thread",
	 test_the_external_controller_is_called_in_the_loops_cycle_and_others_in_their_thread},
	{"the_external_controller_holds_on_its_commands_and_is_taken_over_when_they_stop",
	 test_the_external_controller_holds_on_its_commands_and_is_taken_over_when_they_stop},
	{"the_external_controller_never_applies_a_command_from_before_its_start",
	 test_the_external_controller_never_applies_a_command_from_before_its_start},
	{"a_plugin_started_again_gets_the_whole_persistence_again",
	 test_a_plugin_started_again_gets_the_whole_persistence_again},
	{"property_random_bad_plugins_and_switches_keep_the_envelope",
	 test_property_random_bad_plugins_and_switches_keep_the_envelope},
	{"plugins_load_switch_and_unload_by_name_and_refuse_with_why",
	 test_plugins_load_switch_and_unload_by_name_and_refuse_with_why},
	{"switching_refuses_what_it_cannot_do_and_changes_nothing",
	 test_switching_refuses_what_it_cannot_do_and_changes_nothing},
	{"lift_off_and_landing_are_the_benchs_own_and_hold_starts_the_plugin_again",
	 test_lift_off_and_landing_are_the_benchs_own_and_hold_starts_the_plugin_again},
};

TEST_MAIN(cases)
