/* calibrate.c - the calibration's experiments on a running bench (see calibrate.h). */
#include "maglev/app/calibrate.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "maglev/controller.h"
#include "maglev/ctl_model.h"
#include "maglev/plant.h"
#include "maglev/rig.h"

void calib_plan_default(struct calib_plan *p)
{
	p->landed_s = 0.5;
	p->hold_settle_s = 1.0;
	p->excite_settle_s = 0.5;
	p->window_s = 4.0;
	p->f0_hz = 40.0;
	p->df_hz = 1.0;
	p->amp_fraction = 0.1;
	p->currents_commanded = false;
	p->pose_step_trans_m = 0.3e-3;
	p->pose_step_rot_rad = 6e-3;
	p->pose_settle_s = 0.3;
	p->pose_average_s = 0.4;
}

/* The pose holds the plan makes (0 or 2 per axis). */
static int pose_holds(const struct calib_plan *p)
{
	return p->pose_step_trans_m > 0.0 || p->pose_step_rot_rad > 0.0 ? 2 * AX_COUNT : 0;
}

int calib_plan_check(const struct calib_plan *p, int n_coils, double readings_rate_hz, char *err,
		     size_t errlen)
{
	if (!(p->window_s >= 1.0 && p->window_s <= 20.0))
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "the window: 1 to 20 s, not %g s",
				   p->window_s);
	if (!(p->amp_fraction > 0.0 && p->amp_fraction <= CTL_EXCITE_MAX_FRACTION))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "the amplitude: above 0, at most %g of each limit",
				   CTL_EXCITE_MAX_FRACTION);
	for (int j = 0; j < n_coils; j++) {
		const double f = p->f0_hz + j * p->df_hz, periods = f * p->window_s;
		if (!(periods >= 1.0 - 1e-9) || !(fabs(periods - nearbyint(periods)) < 1e-6))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "coil %d's %g Hz is not a whole number (at least 1) of periods "
					   "in the %g s window (f0 and df: multiples of 1 / window)",
					   j, f, p->window_s);
		if (!(f <= 0.25 * readings_rate_hz))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "coil %d's %g Hz is above a quarter of the readings' rate, "
					   "%g Hz (the loop's, or over CAN its exchanges')", j, f,
					   readings_rate_hz);
	}
	if (!(p->df_hz > 0.0))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "the coils' frequencies must differ (df above 0)");
	const bool no_holds = p->pose_step_trans_m == 0.0 && p->pose_step_rot_rad == 0.0;
	if (!no_holds && (!(p->pose_step_trans_m >= 20e-6 && p->pose_step_trans_m <= 0.5e-3) ||
			  !(p->pose_step_rot_rad >= 0.5e-3 && p->pose_step_rot_rad <= 10e-3)))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "the pose steps: 20 um to 0.5 mm and 0.5 to 10 mrad (smaller ones "
				   "carry too little of the stiffness), or both 0 (no pose holds), not "
				   "%g m and %g rad",
				   p->pose_step_trans_m, p->pose_step_rot_rad);
	if (pose_holds(p) && (!(p->pose_settle_s >= 0.1 && p->pose_settle_s <= 5.0) ||
			      !(p->pose_average_s >= 0.1 && p->pose_average_s <= 5.0)))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "each pose hold's settling and averaging: 0.1 to 5 s, not %g s "
				   "and %g s", p->pose_settle_s, p->pose_average_s);
	return 0;
}

struct run {
	struct bench *b;
	struct bench_cmd *cmd;
	const struct calib_io *io;
	const struct calib_plan *plan;
	struct calib_report *rep;
	struct maglev_snapshot s;
	double t_first_s;
	double total_s; /* the plan's rig time, for the progress */
};

static int step(struct run *r)
{
	int rc = r->io->next(r->io->ctx, &r->s);
	if (rc)
		return rc;
	if (isnan(r->t_first_s))
		r->t_first_s = r->s.t_s;
	if (r->s.current_max_abs_a > r->rep->current_max_abs_a)
		r->rep->current_max_abs_a = r->s.current_max_abs_a;
	r->rep->clamped = r->s.clamped;
	r->rep->rig_time_s = r->s.t_s - r->t_first_s;
	return 0;
}

static void progress(struct run *r, const char *phase)
{
	if (r->io->progress)
		r->io->progress(r->io->ctx, phase,
				!strcmp(phase, "done") ? 1.0
						       : fmin(0.99, r->rep->rig_time_s / r->total_s));
}

static bool aborted(const struct run *r)
{
	return r->io->abort && *r->io->abort;
}

/* End wherever it is: the excitation off, a landing, waited for in loop time. */
static void land(struct run *r)
{
	const double wait_s = 2.0 * loop_landing_time_max_s(r->b->loop) + 1.0;
	const double t0 = r->s.t_s;
	bench_cmd_excite(r->cmd, NULL, NULL, 0, 0.0);
	if (r->s.mode == CTL_IDLE)
		return;
	bench_cmd_request(r->cmd, CTL_REQ_LAND);
	while (r->s.mode != CTL_IDLE && r->s.t_s - t0 < wait_s)
		if (step(r))
			return;
}

static int fail(struct run *r, int rc, char *err, size_t errlen, const char *fmt, const char *what)
{
	char why[256];
	snprintf(why, sizeof(why), fmt, what);
	land(r);
	return maglev_errf(err, errlen, rc, "calibration: %s (%s)", why,
			   r->s.mode == CTL_IDLE ? "landed" : "landing");
}

/* Coil j's current as the experiments take it: the setpoint when the plan says so (a
 * backend that measures its currents less often than every cycle), else the measured one;
 * the tones, the hold and the pose holds alike. */
static double current_of(const struct run *r, int j)
{
	return r->plan->currents_commanded ? r->s.current_a[j] : r->s.current_meas_a[j];
}

/* Why the hold ended, for the messages. */
static const char *hold_lost(const struct maglev_snapshot *s)
{
	static char buf[96];
	snprintf(buf, sizeof(buf), "mode %s, faults 0x%x", ctl_mode_name(s->mode),
		 (unsigned)s->faults);
	return buf;
}

int calibrate_run(struct bench *b, struct bench_cmd *cmd, const struct calib_plan *plan,
		  const struct calib_io *io, struct calib_fit *fit, struct calib_report *rep,
		  char *err, size_t errlen)
{
	/* the readings' lock-in and the currents': a cycle without fresh readings is in the
	 * second only */
	static struct calib_lockin lk_gap, lk_cur;
	const struct rig *rig = &b->cfg.rig;
	const struct lin_model *m = &b->model.lin;
	const int nc = rig->n_coils, ns = rig->n_sensors;
	struct run r = {.b = b, .cmd = cmd, .io = io, .plan = plan, .rep = rep, .t_first_s = NAN};
	double f_hz[MAGLEV_MAX_COILS], amp_a[MAGLEV_MAX_COILS];
	int rc;

	memset(rep, 0, sizeof(*rep));
	memset(fit, 0, sizeof(*fit));
	/* (the lift-off and the landing: about 1.3 s each on the package's rig) */
	r.total_s = plan->landed_s + 1.3 + plan->hold_settle_s + plan->excite_settle_s +
		    plan->window_s + 0.25 +
		    pose_holds(plan) * (plan->pose_settle_s + plan->pose_average_s + 0.05) + 1.3;
	/* the readings come every exchange: over CAN every can/exchange_divider cycles */
	const int divider = !strcmp(b->cfg.backend, "socketcan") && b->cfg.can.exchange_divider > 1
				    ? b->cfg.can.exchange_divider
				    : 1;
	if ((rc = calib_plan_check(plan, nc, b->cfg.loop.rate_hz / divider, err, errlen)))
		return rc;
	/* the pose holds' goals inside the workspace (before anything is energised) */
	if (pose_holds(plan) && (plan->pose_step_trans_m > b->cfg.ctl.workspace_trans_m ||
				 plan->pose_step_rot_rad > b->cfg.ctl.workspace_rot_rad))
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "calibration: the pose steps (%g m, %g rad) reach beyond the "
				   "workspace (controller/workspace_trans_m %g m, _rot_rad %g rad): "
				   "smaller --pose-step", plan->pose_step_trans_m,
				   plan->pose_step_rot_rad, b->cfg.ctl.workspace_trans_m,
				   b->cfg.ctl.workspace_rot_rad);
	for (int j = 0; j < nc; j++) {
		f_hz[j] = plan->f0_hz + j * plan->df_hz;
		amp_a[j] = plan->amp_fraction * m->limit_a[j];
	}
	if ((rc = step(&r)))
		return maglev_errf(err, errlen, rc, "calibration: no state from the loop");
	if (r.s.mode != CTL_IDLE)
		return maglev_errf(err, errlen, MAGLEV_EBUSY,
				   "calibration: the bench must start landed and idle (%s)",
				   hold_lost(&r.s));

	/* 1. landed: the readings on the pads, the sensors' mechanical reference */
	progress(&r, "landed readings");
	double gap_sum[MAGLEV_MAX_SENSORS] = {0}, gap_sq[MAGLEV_MAX_SENSORS] = {0};
	long n_landed = 0;
	const double t_landed = r.s.t_s;
	while (r.s.t_s - t_landed < plan->landed_s) {
		if ((rc = step(&r)))
			return maglev_errf(err, errlen, rc, "calibration: the loop stopped");
		if (r.s.gap_valid_mask != (1u << ns) - 1)
			return maglev_errf(err, errlen, MAGLEV_EIO,
					   "calibration: a gap sensor is not valid landed (mask 0x%x)",
					   (unsigned)r.s.gap_valid_mask);
		for (int k = 0; k < ns; k++) {
			gap_sum[k] += r.s.gap_m[k];
			gap_sq[k] += r.s.gap_m[k] * r.s.gap_m[k];
		}
		n_landed++;
	}
	if (aborted(&r))
		return maglev_errf(err, errlen, MAGLEV_ECANCELED, "calibration: aborted (landed)");

	/* 2. lift-off, and the hold settles */
	progress(&r, "lift-off");
	bench_cmd_request(cmd, CTL_REQ_LEVITATE);
	const double t_lift = r.s.t_s;
	while (r.s.mode != CTL_HOLD) {
		if ((rc = step(&r)) || aborted(&r) || r.s.t_s - t_lift > 10.0 || r.s.faults)
			return fail(&r, rc ? rc : aborted(&r) ? MAGLEV_ECANCELED : MAGLEV_ETIMEDOUT, err,
				    errlen, "the lift-off did not reach hold (%s)",
				    aborted(&r) ? "aborted" : hold_lost(&r.s));
	}
	/* the hold's statics: the mean currents and readings over its second half */
	progress(&r, "hold");
	static struct calib_data data;
	memset(&data, 0, sizeof(data));
	long n_hold = 0;
	const double t_hold = r.s.t_s;
	while (r.s.t_s - t_hold < plan->hold_settle_s) {
		if ((rc = step(&r)) || aborted(&r) || r.s.mode != CTL_HOLD)
			return fail(&r, rc ? rc : aborted(&r) ? MAGLEV_ECANCELED : MAGLEV_EIO, err,
				    errlen, "the hold ended (%s)",
				    aborted(&r) ? "aborted" : hold_lost(&r.s));
		if (r.s.t_s - t_hold < 0.5 * plan->hold_settle_s)
			continue;
		for (int k = 0; k < ns; k++)
			data.hold_gap_m[k] += r.s.gap_m[k];
		for (int j = 0; j < nc; j++)
			data.hold_current_a[j] += current_of(&r, j);
		n_hold++;
	}

	/* 3. the multisine, one frequency per coil, and its lock-in */
	progress(&r, "excitation");
	const uint32_t seq = bench_cmd_excite(cmd, amp_a, f_hz, nc,
					      plan->excite_settle_s + plan->window_s + 0.25);
	/* (running, the tool reads the cycles some behind the loop: the bound is in their time,
	 * well beyond any lag the tool's ring allows; a refusal ends it at once) */
	const double t_post = r.s.t_s;
	const uint64_t refused = r.s.excites_refused;
	while (!(r.s.excite_seq == seq && r.s.exciting)) {
		if ((rc = step(&r)) || r.s.t_s - t_post > 20.0 || r.s.mode != CTL_HOLD ||
		    r.s.excites_refused != refused)
			return fail(&r, rc ? rc : MAGLEV_EINVAL, err, errlen,
				    r.s.excites_refused != refused
					    ? "the loop refused the excitation (%s)"
					    : "the loop did not take the excitation (%s)",
				    hold_lost(&r.s));
	}
	/* settled from the first excited cycle: from the post, the excitation would have been
	 * on for less by the tool's lag */
	const double t_ex = r.s.t_s;
	rep->excite_start_s = t_ex - t_post;
	while (r.s.t_s - t_ex < plan->excite_settle_s)
		if ((rc = step(&r)) || aborted(&r) || r.s.mode != CTL_HOLD || !r.s.exciting)
			return fail(&r, rc ? rc : aborted(&r) ? MAGLEV_ECANCELED : MAGLEV_EIO, err, errlen,
				    "the excitation ended (%s)",
				    aborted(&r) ? "aborted" : hold_lost(&r.s));
	calib_lockin_init(&lk_gap, nc, f_hz, ns, r.s.t_s);
	calib_lockin_init(&lk_cur, nc, f_hz, nc, r.s.t_s);
	/* (the window's samples: t_win + k dt for k < window / dt) */
	const long n_win = lround(plan->window_s * b->cfg.loop.rate_hz);
	/* A cycle whose readings are not its own (gap_stale: over CAN the rig's answer came
	 * after the cycle read it, or the cycle has no exchange) is left out of the readings'
	 * lock-in, which the least squares make no worse (calib_lockin). Taken as they came,
	 * such readings put each tone in at e^(-jwT) of itself, filled in on the line between
	 * the fresh ones around them at cos(wT) (0.81 at 50 Hz at 500 Hz): in process, 2 % of
	 * the excitation's cycles so biased the vertical gains 0.4 % and the vertical offsets
	 * 5-8 um. */
	while (rep->window_samples < n_win) {
		double x[CALIB_MAX_SIG];
		for (int j = 0; j < nc; j++)
			x[j] = current_of(&r, j);
		calib_lockin_add(&lk_cur, r.s.t_s, x);
		if (r.s.gap_stale) {
			rep->window_stale++;
		} else {
			for (int k = 0; k < ns; k++)
				x[k] = r.s.gap_m[k];
			calib_lockin_add(&lk_gap, r.s.t_s, x);
		}
		rep->window_samples++;
		if (rep->window_samples % 2000 == 0)
			progress(&r, "excitation");
		if ((rc = step(&r)) || aborted(&r) || r.s.mode != CTL_HOLD || !r.s.exciting ||
		    r.s.gap_valid_mask != (1u << ns) - 1)
			return fail(&r, rc ? rc : aborted(&r) ? MAGLEV_ECANCELED : MAGLEV_EIO, err, errlen,
				    "the excitation ended (%s)",
				    aborted(&r) ? "aborted" : hold_lost(&r.s));
	}
	/* too few readings of their own: the rig's answers came late more often than not */
	if (lk_gap.n < n_win / divider / 2) {
		char why[160];
		snprintf(why, sizeof(why), "only %ld of the window's %ld cycles had readings of "
					   "their own (the rig answered late)", lk_gap.n, n_win);
		return fail(&r, MAGLEV_EIO, err, errlen,
			    "%s: the bus or the rig's sensors are too slow for the loop", why);
	}

	/* 4. the static holds at displaced poses: +step then -step on each axis, each settled
	 * (the integral action takes the new statics) and averaged; the excitation has ended
	 * by its lease (it is taken in a still hold only) */
	if (pose_holds(plan)) {
		progress(&r, "pose holds");
		bench_cmd_excite(cmd, NULL, NULL, 0, 0.0);
		const double t_off = r.s.t_s;
		while (r.s.exciting)
			if ((rc = step(&r)) || aborted(&r) || r.s.mode != CTL_HOLD ||
			    r.s.t_s - t_off > 1.0)
				return fail(&r, rc ? rc : aborted(&r) ? MAGLEV_ECANCELED : MAGLEV_EIO,
					    err, errlen, "the excitation did not end (%s)",
					    aborted(&r) ? "aborted" : hold_lost(&r.s));
		double hold_pose[AX_COUNT];
		memcpy(hold_pose, r.s.goal, sizeof(hold_pose));
		for (int p = 0; p < pose_holds(plan); p++) {
			struct calib_pose_hold *ph = &data.pose_hold[p];
			const int axis = p / 2;
			const double step_size = axis < 3 ? plan->pose_step_trans_m
							  : plan->pose_step_rot_rad;
			double goal[AX_COUNT];
			memcpy(goal, hold_pose, sizeof(goal));
			ph->axis = axis;
			ph->delta = p % 2 ? -step_size : step_size;
			goal[axis] += ph->delta;
			const uint64_t refused0 = r.s.goals_rejected;
			bench_cmd_goal(cmd, goal);
			/* the move, then the settling: the reference at the goal for pose_settle_s */
			const double t_goal = r.s.t_s;
			double t_there = NAN;
			long n = 0;
			while (n < lround(plan->pose_average_s * b->cfg.loop.rate_hz)) {
				if ((rc = step(&r)) || aborted(&r) || r.s.mode != CTL_HOLD ||
				    r.s.faults || r.s.gap_valid_mask != (1u << ns) - 1)
					return fail(&r,
						    rc ? rc : aborted(&r) ? MAGLEV_ECANCELED : MAGLEV_EIO,
						    err, errlen, "a pose hold ended (%s)",
						    aborted(&r) ? "aborted" : hold_lost(&r.s));
				if (r.s.goals_rejected != refused0) {
					char why[96];
					snprintf(why, sizeof(why), "%s, %+g %s", maglev_axis_name(axis),
						 ph->delta, axis < 3 ? "m" : "rad");
					return fail(&r, MAGLEV_ERANGE, err, errlen,
						    "the bench refused the pose hold's goal (%s): "
						    "its workspace or move limits", why);
				}
				if (r.s.t_s - t_goal > 5.0 + plan->pose_settle_s + plan->pose_average_s) {
					char why[96];
					snprintf(why, sizeof(why), "%s, %llu goals refused",
						 maglev_axis_name(axis),
						 (unsigned long long)r.s.goals_rejected);
					return fail(&r, MAGLEV_ETIMEDOUT, err, errlen,
						    "the pose hold on %s was not reached in 5 s", why);
				}
				if (memcmp(r.s.goal, goal, sizeof(goal)))
					continue; /* (the loop has not taken it yet) */
				bool at_goal = true;
				for (int a = 0; a < AX_COUNT; a++)
					at_goal = at_goal && r.s.ref[a] == goal[a];
				if (!at_goal) {
					t_there = NAN;
					continue;
				}
				if (isnan(t_there))
					t_there = r.s.t_s;
				if (r.s.t_s - t_there < plan->pose_settle_s)
					continue;
				for (int k = 0; k < ns; k++)
					ph->gap_m[k] += r.s.gap_m[k];
				for (int j = 0; j < nc; j++)
					ph->current_a[j] += current_of(&r, j);
				n++;
			}
			for (int k = 0; k < ns; k++)
				ph->gap_m[k] /= (double)n;
			for (int j = 0; j < nc; j++)
				ph->current_a[j] /= (double)n;
			data.n_pose_holds++;
		}
		bench_cmd_goal(cmd, hold_pose);
	}

	/* 5. land */
	progress(&r, "landing");
	land(&r);
	if (r.s.mode != CTL_IDLE)
		return maglev_errf(err, errlen, MAGLEV_ETIMEDOUT,
				   "calibration: the landing did not end (%s)", hold_lost(&r.s));

	/* 6. the fit */
	progress(&r, "fit");
	data.n_tones = nc;
	for (int j = 0; j < nc; j++) {
		struct calib_tone *tn = &data.tone[j];
		tn->coil = j;
		tn->f_hz = f_hz[j];
		for (int k = 0; k < ns; k++)
			calib_lockin_phasor(&lk_gap, j, k, &tn->gap_re[k], &tn->gap_im[k]);
		for (int c = 0; c < nc; c++)
			calib_lockin_phasor(&lk_cur, j, c, &tn->i_re[c], &tn->i_im[c]);
	}
	for (int k = 0; k < ns; k++) {
		data.hold_gap_m[k] /= (double)n_hold;
		data.landed_gap_m[k] = gap_sum[k] / (double)n_landed;
	}
	for (int j = 0; j < nc; j++)
		data.hold_current_a[j] /= (double)n_hold;
	data.landed_samples = n_landed;
	data.landed_pose[AX_Z] = plant_rest_z_m(rig); /* (the description's: pads and mass) */
	/* the readings' noise as measured landed (the description's may be optimistic) */
	data.noise_m = rig->params.sensor_noise_m;
	for (int k = 0; k < ns; k++) {
		const double mean = gap_sum[k] / (double)n_landed; /* (gap_sum: the sums) */
		const double var = gap_sq[k] / (double)n_landed - mean * mean;
		data.noise_m = fmax(data.noise_m, sqrt(fmax(var, 0.0)));
	}
	data.delay0_s = rig->params.sensor_latency_s;
	data.period_s = loop_period_s(b->loop);
	data.currents_commanded = plan->currents_commanded;
	if ((rc = calib_fit(rig, m, &data, fit, err, errlen)))
		return rc;
	fit->excite_clamped = r.s.excite_clamped;
	progress(&r, "done");
	return 0;
}

/* ---- random rigs */

/* x in [-1, 1) from a 64-bit LCG */
static double uniform(uint64_t *s)
{
	*s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
	return (double)(*s >> 11) / (double)(1ULL << 53) * 2.0 - 1.0;
}

void calib_random_deviation(struct bench_config *cfg, uint64_t seed, bool gains)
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
		const double g = 1.0 + 0.03 * uniform(&s);
		cfg->sim.sensor_gain[k] = gains ? g : 1.0;
	}
	cfg->sim.n_sensor_offset_m = cfg->sim.n_sensor_gain = cfg->rig.n_sensors;
	cfg->sim.seed = (int)(seed % 2147483647);
}

/* ---- the description's hash and the file */
struct fnv {
	uint64_t h;
};

static void fnv_bytes(struct fnv *f, const void *p, size_t n)
{
	const unsigned char *b = p;
	for (size_t i = 0; i < n; i++) {
		f->h ^= b[i];
		f->h *= 0x100000001b3ULL;
	}
}

static void fnv_double(struct fnv *f, double v)
{
	if (v == 0.0)
		v = 0.0; /* (-0 and 0 alike) */
	fnv_bytes(f, &v, sizeof(v));
}

static void fnv_str(struct fnv *f, const char *s)
{
	fnv_bytes(f, s, strlen(s) + 1);
}

static void fnv_doubles(struct fnv *f, const double *v, int n)
{
	for (int i = 0; i < n; i++)
		fnv_double(f, v[i]);
}

/* Every entry of table t in obj: its key and value(s). */
static void fnv_table(struct fnv *f, const struct param_table *t, const void *obj)
{
	for (size_t i = 0; i < t->n; i++) {
		const struct param_desc *d = &t->desc[i];
		fnv_str(f, d->key);
		if (d->count > 0)
			fnv_doubles(f, (const double *)((const char *)obj + d->offset), d->count);
		else
			fnv_double(f, params_value(d, obj));
	}
}

uint64_t calib_description_hash(const struct bench_config *cfg)
{
	const struct rig *rig = &cfg->rig;
	struct fnv f = {0xcbf29ce484222325ULL};

	fnv_str(&f, "maglev_bench calibration 1");
	for (int j = 0; j < rig->n_coils; j++) {
		const struct rig_coil *c = &rig->coil[j];
		fnv_str(&f, c->name);
		fnv_doubles(&f, c->pos_m, 3);
		fnv_doubles(&f, c->axis, 3);
		fnv_doubles(&f, c->magnet_pos_m, 3);
		fnv_doubles(&f, c->magnet_axis, 3);
	}
	for (int k = 0; k < rig->n_sensors; k++) {
		const struct rig_sensor *s = &rig->sensor[k];
		fnv_str(&f, s->name);
		fnv_doubles(&f, s->pos_m, 3);
		fnv_doubles(&f, s->axis, 3);
		fnv_doubles(&f, s->target_m, 3);
		fnv_doubles(&f, s->target_normal, 3);
	}
	for (int p = 0; p < rig->n_pads; p++) {
		fnv_doubles(&f, rig->pad[p].pad_m, 3);
		fnv_doubles(&f, rig->pad[p].foot_m, 3);
	}
	fnv_double(&f, rig->body.mass_kg);
	fnv_doubles(&f, rig->body.com_m, 3);
	fnv_doubles(&f, &rig->body.inertia_kg_m2[0][0], 9);
	fnv_table(&f, &rig_param_table, &rig->params);
	fnv_table(&f, &ctl_param_table, &cfg->ctl);
	fnv_table(&f, &ctl_model_param_table, &cfg->model);
	return f.h;
}

/* A list: each value, or null where not identified (NaN). */
static void yaml_list(FILE *f, const char *key, const double *v, int n, const char *comment)
{
	fprintf(f, "  %s: [", key);
	for (int i = 0; i < n; i++)
		if (isfinite(v[i]))
			fprintf(f, "%s%.9g", i ? ", " : "", v[i]);
		else
			fprintf(f, "%snull", i ? ", " : "");
	fprintf(f, "]%s%s\n", comment[0] ? "  # " : "", comment);
}

int calib_write_yaml(FILE *f, const struct calib_fit *fit, const struct calib_report *rep,
		     uint64_t description_hash, const char *backend, const char *date_utc)
{
	fprintf(f, "# maglev_bench calibration, written by maglev_calibrate (docs/calibration.md).\n"
		   "# null: not identified (the description's value stands). The hash is of the\n"
		   "# URDF's rig and the rig/, controller/ and ctl_model/ parameters it was made\n"
		   "# against; bench.launch calibration:=FILE refuses it for another.\n"
		   "calibration:\n");
	fprintf(f, "  format: 2\n");
	fprintf(f, "  date: \"%s\"\n", date_utc);
	fprintf(f, "  description_hash: \"%016llx\"\n", (unsigned long long)description_hash);
	fprintf(f, "  backend: %s\n", backend);
	fprintf(f, "  rig_time_s: %.3f\n", rep->rig_time_s);
	fprintf(f, "  current_max_abs_a: %.4f\n", rep->current_max_abs_a);
	fprintf(f, "  excitation_clamped_cycles: %llu\n", (unsigned long long)fit->excite_clamped);
	fprintf(f, "  within_validated_range: %s  # false: a scale beyond %.2f .. %.2f, their "
		   "mean beyond %.2f .. %.2f or the stiffness beyond %.2f .. %.2f, where the sigmas "
		   "were not measured\n",
		fit->beyond_validated ? "false" : "true", CALIB_VALIDATED_SCALE_MIN,
		CALIB_VALIDATED_SCALE_MAX, CALIB_VALIDATED_MEAN_MIN, CALIB_VALIDATED_MEAN_MAX,
		CALIB_VALIDATED_STIFFNESS_MIN, CALIB_VALIDATED_STIFFNESS_MAX);
	yaml_list(f, "coil_accel_scale", fit->coil_accel_scale, fit->n_coils,
		  "each coil's current-to-acceleration scale, of the description's");
	yaml_list(f, "coil_accel_scale_sigma", fit->coil_accel_scale_sigma, fit->n_coils, "");
	yaml_list(f, "com_offset_m", fit->com_offset_m, 3, "the centre of mass in maglev_platform");
	yaml_list(f, "com_offset_m_sigma", fit->com_offset_m_sigma, 3, "");
	yaml_list(f, "sensor_gain", fit->sensor_gain, fit->n_sensors,
		  "each gap sensor's slope");
	yaml_list(f, "sensor_gain_sigma", fit->sensor_gain_sigma, fit->n_sensors, "");
	yaml_list(f, "sensor_offset_m", fit->sensor_offset_m, fit->n_sensors,
		  "each one's error at its nominal gap");
	yaml_list(f, "sensor_offset_m_sigma", fit->sensor_offset_m_sigma, fit->n_sensors, "");
	if (isfinite(fit->stiffness_scale))
		fprintf(f, "  stiffness_scale: %.9g  # the stiffness at the bias, of the calibrated "
			   "model's\n  stiffness_scale_sigma: %.9g\n",
			fit->stiffness_scale, fit->stiffness_scale_sigma);
	else
		fprintf(f, "  stiffness_scale: null  # not identified (no pose holds, or its sigma "
			   "above %g)\n  stiffness_scale_sigma: null\n", CALIB_STIFFNESS_SIGMA_MAX);
	fprintf(f, "  delay_s: %.9g  # the readings after the currents\n", fit->delay_s);
	fprintf(f, "  residual_rms_m_s2: %.6g\n", fit->residual_rms_m_s2);
	fprintf(f, "  redundancy_rms_m: %.6g\n", fit->redundancy_rms_m);
	return ferror(f) ? MAGLEV_EIO : 0;
}

/* ---- reading a calibration file */
/* One value's text (an element of a list, or a scalar) into *out: null or ~ for the
 * description's def; refused unless a finite number within lo .. hi. */
static int read_value(const char *path, const char *key, const char *text, double def,
		      double lo, double hi, double *out, char *err, size_t errlen)
{
	if (!strcmp(text, "null") || !strcmp(text, "~")) {
		*out = def; /* not identified: the description's */
		return 0;
	}
	/* YAML's own NaN and infinities (.nan, .inf, -.inf) are numbers, not finite ones */
	const char *t = text + (text[0] == '-' || text[0] == '+');
	if (!strcasecmp(t, ".nan") || !strcasecmp(t, ".inf"))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "calibration %.200s: %s: must be finite (null: not identified)",
				   path, key);
	char *end;
	errno = 0;
	const double v = strtod(text, &end);
	if (end == text || *end)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "calibration %.200s: %s: '%.32s' is not a number or null", path,
				   key, text);
	if (errno == ERANGE)
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "calibration %.200s: %s: '%.32s' is beyond a double's range", path,
				   key, text);
	if (!isfinite(v))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "calibration %.200s: %s: must be finite (null: not identified)",
				   path, key);
	if (v < lo || v > hi)
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "calibration %.200s: %s: %.9g is outside %g .. %g", path, key, v,
				   lo, hi);
	*out = v;
	return 0;
}

static int read_scalar(struct params_store *st, const char *path, const char *name,
		       double def, double lo, double hi, double *out, char *err, size_t errlen)
{
	char key[96], text[64];
	struct param_source src = params_store_source(st);
	snprintf(key, sizeof(key), "calibration/%s", name);
	if (params_store_list_len(st, key) >= 0)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "calibration %.200s: %s: must be one value, not a list", path, key);
	if (src.get_str(src.ctx, key, text, sizeof(text)))
		return maglev_errf(err, errlen, MAGLEV_ENOENT, "calibration %.200s: %s: missing",
				   path, key);
	return read_value(path, key, text, def, lo, hi, out, err, errlen);
}

static int read_list(struct params_store *st, const char *path, const char *name, int n,
		     double def, double lo, double hi, double *out, char *err, size_t errlen)
{
	char key[96], ek[112], text[64];
	struct param_source src = params_store_source(st);
	snprintf(key, sizeof(key), "calibration/%s", name);
	const int len = params_store_list_len(st, key);
	if (len == MAGLEV_ENOENT)
		return maglev_errf(err, errlen, MAGLEV_ENOENT, "calibration %.200s: %s: missing",
				   path, key);
	if (len < 0)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "calibration %.200s: %s: must be a list", path, key);
	if (len != n)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "calibration %.200s: %s: %d values for the rig's %d", path, key,
				   len, n);
	for (int i = 0; i < n; i++) {
		snprintf(ek, sizeof(ek), "%s[%d]", key, i);
		if (src.get_str(src.ctx, ek, text, sizeof(text)))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "calibration %.200s: %s: not a value", path, ek);
		int rc = read_value(path, ek, text, def, lo, hi, &out[i], err, errlen);
		if (rc)
			return rc;
	}
	return 0;
}

int calib_file_load(const char *path, uint64_t expect_hash, int n_coils, int n_sensors,
		    struct calib_correction *c, char *err, size_t errlen)
{
	static struct params_store st; /* start-up only: not reentrant */
	struct calib_correction x;
	char why[256], text[64];
	int rc;

	memset(c, 0, sizeof(*c));
	memset(&x, 0, sizeof(x));
	params_store_init(&st);
	if ((rc = params_store_load_yaml(&st, path, "", why, sizeof(why))))
		return maglev_errf(err, errlen, rc, "calibration: %s", why);
	struct param_source src = params_store_source(&st);
	if (src.get_str(src.ctx, "calibration/format", text, sizeof(text)) || strcmp(text, "2"))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "calibration %.200s: not a calibration of format 2 "
				   "(calibration/format%s)", path,
				   !strcmp(text, "1") ? " 1: made before the stiffness was identified; "
							"calibrate again" : "");
	if (src.get_str(src.ctx, "calibration/description_hash", text, sizeof(text)) ||
	    strlen(text) != 16 || strspn(text, "0123456789abcdef") != 16)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "calibration %.200s: calibration/description_hash: missing or not "
				   "16 hexadecimal digits", path);
	x.description_hash = strtoull(text, NULL, 16);
	if (x.description_hash != expect_hash)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "calibration %.200s: made for another rig description (hash %s; "
				   "this one's %016llx: the URDF's rig or the rig/, controller/ or "
				   "ctl_model/ parameters differ): calibrate again",
				   path, text, (unsigned long long)expect_hash);
	if (src.get_str(src.ctx, "calibration/date", x.date, sizeof(x.date)))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "calibration %.200s: calibration/date: missing", path);
	for (const char *p = x.date; *p; p++)
		if (!(*p >= '0' && *p <= '9') && !strchr("-:TZ", *p))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "calibration %.200s: calibration/date: not an ISO 8601 UTC "
					   "date", path);
	if ((rc = read_list(&st, path, "coil_accel_scale", n_coils, 1.0, 0.25, 4.0,
			    x.coil_accel_scale, err, errlen)) ||
	    (rc = read_list(&st, path, "com_offset_m", 3, 0.0, -2e-3, 2e-3, x.com_offset_m, err,
			    errlen)) ||
	    (rc = read_list(&st, path, "sensor_gain", n_sensors, 1.0, 0.8, 1.2, x.sensor_gain,
			    err, errlen)) ||
	    (rc = read_list(&st, path, "sensor_offset_m", n_sensors, 0.0, -1e-3, 1e-3,
			    x.sensor_offset_m, err, errlen)) ||
	    (rc = read_scalar(&st, path, "stiffness_scale", 1.0, 0.25, 4.0, &x.stiffness_scale,
			      err, errlen)))
		return rc;
	/* what the tool flagged (optional: reported, not refused) */
	if (!src.get_str(src.ctx, "calibration/within_validated_range", text, sizeof(text)))
		x.beyond_validated = !strcmp(text, "false");
	if (!src.get_str(src.ctx, "calibration/excitation_clamped_cycles", text, sizeof(text)))
		x.excite_clamped = strtoull(text, NULL, 10);
	for (int j = 0; j < n_coils; j++)
		x.largest_scale_correction = fmax(x.largest_scale_correction,
						  fabs(x.coil_accel_scale[j] - 1.0));
	for (int k = 0; k < n_sensors; k++)
		x.largest_offset_m = fmax(x.largest_offset_m, fabs(x.sensor_offset_m[k]));
	for (int j = n_coils; j < MAGLEV_MAX_COILS; j++)
		x.coil_accel_scale[j] = 1.0;
	for (int k = n_sensors; k < MAGLEV_MAX_SENSORS; k++)
		x.sensor_gain[k] = 1.0;
	snprintf(x.path, sizeof(x.path), "%s", path);
	x.loaded = true;
	*c = x;
	return 0;
}
