/* move.c - MoveTo's supervision (see move.h). */
#include "maglev/app/move.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "maglev/app/health.h"
#include "maglev/app/request.h"

static int end(struct move_watch *w, int status)
{
	w->active = false;
	return status;
}

int move_begin(struct move_watch *w, const struct move_request *r, const char *goal_why,
	       const struct move_defaults *d, const struct maglev_snapshot *s, double now_s,
	       char *msg, size_t msglen)
{
	char why[MOVE_MESSAGE_MAX - 64] = "";

	memset(w, 0, sizeof(*w));
	w->start_s = now_s;
	memcpy(w->goal, r->goal, sizeof(w->goal));
	if (!s) { /* the loop has not published a state (not started) */
		snprintf(msg, msglen, "no state from the loop");
		return end(w, MOVE_FAULT);
	}
	if (goal_why && goal_why[0])
		snprintf(why, sizeof(why), "%s", goal_why);
	for (int a = 0; a < AX_COUNT && !why[0]; a++) {
		const double t = r->tolerance[a];
		if (!isfinite(t) || t < 0.0)
			snprintf(why, sizeof(why), "tolerance of %s must be >= 0 (0: the default)",
				 req_ros_axis_name(a));
		else
			w->tol[a] = t > 0.0 ? t : a < 3 ? d->tolerance_trans_m : d->tolerance_rot_rad;
	}
	if (!why[0] && (!isfinite(r->time_limit_s) || r->time_limit_s < 0.0))
		snprintf(why, sizeof(why), "time_limit_s must be >= 0 (0: the default)");
	if (!why[0] && (!isfinite(r->settle_s) || r->settle_s < 0.0))
		snprintf(why, sizeof(why), "settle_s must be >= 0 (0: the default)");
	w->time_limit_s = r->time_limit_s > 0.0 ? r->time_limit_s : d->time_limit_s;
	w->settle_s = r->settle_s > 0.0 ? r->settle_s : d->settle_s;
	if (!why[0] && w->settle_s >= w->time_limit_s)
		snprintf(why, sizeof(why),
			 "settle_s must be shorter than the time limit: %g s%s against %g s%s",
			 w->settle_s, r->settle_s > 0.0 ? "" : " (the default)", w->time_limit_s,
			 r->time_limit_s > 0.0 ? "" : " (the default)");
	if (why[0]) {
		snprintf(msg, msglen, "invalid goal, the platform does not go there: %s", why);
		return end(w, MOVE_INVALID_GOAL);
	}
	if (s->faults) {
		char names[120];
		health_fault_names(s->faults, names, sizeof(names));
		snprintf(msg, msglen, "latched fault (%s): call /maglev/reset first", names);
		return end(w, MOVE_FAULT);
	}
	if (s->released_mask) {
		snprintf(msg, msglen, "axes are released (free vibration): call /maglev/release "
				      "with no axes first");
		return end(w, MOVE_AXES_RELEASED);
	}
	if (s->mode != CTL_HOLD && s->mode != CTL_LIFTOFF) {
		snprintf(msg, msglen, "the platform is %s: call /maglev/levitate first",
			 s->mode == CTL_IDLE ? "landed" : "landing");
		return end(w, MOVE_NOT_LEVITATING);
	}
	msg[0] = '\0';
	w->active = true;
	return MOVE_GOING;
}

int move_step(struct move_watch *w, const struct maglev_snapshot *s, double now_s,
	      bool *feedback, char *msg, size_t msglen)
{
	const double elapsed = now_s - w->start_s;
	bool ours = true, within = true;

	*feedback = false;
	msg[0] = '\0';
	if (!w->active)
		return MOVE_GOING;
	for (int a = 0; a < AX_COUNT; a++) {
		ours = ours && s->goal[a] == w->goal[a]; /* copied bit for bit through the mailbox */
		within = within && fabs(s->pose[a] - w->goal[a]) <= w->tol[a] &&
			 fabs(s->ref[a] - w->goal[a]) <= 1e-3 * w->tol[a];
	}
	if (!w->taken && ours) {
		w->taken = true;
	} else if (!w->taken) {
		if (elapsed > MOVE_TAKE_TIMEOUT_S) {
			snprintf(msg, msglen, "the loop did not take the goal (mode %s)",
				 ctl_mode_name(s->mode));
			return end(w, MOVE_FAULT);
		}
		return MOVE_GOING;
	} else if (!ours) {
		snprintf(msg, msglen, "replaced by a goal on pose_goal");
		return end(w, MOVE_SUPERSEDED);
	}
	if (s->faults) {
		char names[120], hw[240];
		health_fault_names(s->faults, names, sizeof(names));
		health_backend_fault_names(s->hw_faults, hw, sizeof(hw));
		snprintf(msg, msglen, "fault latched during the move (%s%s); the bench lands", names,
			 hw);
		return end(w, MOVE_FAULT);
	}
	if (s->mode == CTL_LANDING || s->mode == CTL_IDLE) {
		snprintf(msg, msglen, "the platform is landing (a land or e-stop request)");
		return end(w, MOVE_LANDED);
	}
	if (s->released_mask) { /* (as at its beginning: a released axis is not moved to) */
		snprintf(msg, msglen, "axes were released during the move (free vibration); the "
				      "other axes go on to the goal");
		return end(w, MOVE_AXES_RELEASED);
	}
	if (within && !w->within)
		w->within_since_s = now_s;
	w->within = within;
	if (within && now_s - w->within_since_s >= w->settle_s) {
		snprintf(msg, msglen, "within the tolerance after %.3f s", elapsed);
		return end(w, MOVE_SUCCEEDED);
	}
	if (elapsed > w->time_limit_s) {
		int worst = 0;
		double worst_ratio = 0;
		for (int a = 0; a < AX_COUNT; a++) {
			const double r = fabs(s->pose[a] - w->goal[a]) / w->tol[a];
			if (r > worst_ratio) {
				worst_ratio = r;
				worst = a;
			}
		}
		const bool trans = worst < 3;
		snprintf(msg, msglen,
			 "not within the tolerance after %.2f s (%s off by %.3g %s, %.3g times its "
			 "tolerance of %.3g %s); the goal stays set",
			 elapsed, maglev_axis_name(worst),
			 1e6 * fabs(s->pose[worst] - w->goal[worst]), trans ? "um" : "urad",
			 worst_ratio, 1e6 * w->tol[worst], trans ? "um" : "urad");
		return end(w, MOVE_TIMED_OUT);
	}
	*feedback = w->ticks++ % 5 == 0;
	return MOVE_GOING;
}

int move_cancel(struct move_watch *w, const struct maglev_snapshot *s,
		const struct ctl_config *ctl, bool new_goal, bool *stop_at_ref, char *msg,
		size_t msglen)
{
	*stop_at_ref = false;
	if (new_goal) {
		snprintf(msg, msglen, "preempted by a new goal");
	} else if (ctl_goal_check(ctl, s->ref, NULL) == 0) {
		/* stop: the reference brakes to rest and returns to where it was now */
		*stop_at_ref = true;
		snprintf(msg, msglen, "cancelled; stopping where the reference was");
	} else {
		snprintf(msg, msglen, "cancelled during the lift-off, which cannot stop half-way: "
				      "the platform rises to the goal it has");
	}
	return end(w, MOVE_PREEMPTED);
}

void move_end(struct move_watch *w, int status, const char *msg, const char *tf_note,
	      const struct maglev_snapshot *s, double now_s, struct move_outcome *out)
{
	static const struct maglev_snapshot none; /* no state: zeros */
	const struct maglev_snapshot *at = s ? s : &none;

	memset(out, 0, sizeof(*out));
	out->status = status;
	if (tf_note && tf_note[0] && status != MOVE_INVALID_GOAL)
		snprintf(out->message, sizeof(out->message), "%s (%.*s)", msg,
			 MOVE_TF_NOTE_MAX - 1, tf_note);
	else
		snprintf(out->message, sizeof(out->message), "%s", msg);
	for (int a = 0; a < AX_COUNT; a++) {
		out->final_error[a] =
			status == MOVE_INVALID_GOAL ? NAN : at->pose[a] - w->goal[a];
		out->final_pose[a] = at->pose[a];
	}
	out->elapsed_s = now_s - w->start_s;
	w->active = false;
}

void move_feedback_of(const struct move_watch *w, const struct maglev_snapshot *s,
		      double now_s, struct move_feedback *out)
{
	for (int a = 0; a < AX_COUNT; a++) {
		out->pose_error[a] = s->pose[a] - w->goal[a];
		out->remaining[a] = s->ref[a] - w->goal[a];
		out->pose[a] = s->pose[a];
	}
	out->elapsed_s = now_s - w->start_s;
}

void move_outbox_new_goal(struct move_outbox *o)
{
	o->end_valid = o->feedback_valid = false;
}

void move_outbox_put_end(struct move_outbox *o, const struct move_outcome *end)
{
	o->end = *end;
	o->end_valid = true;
}

void move_outbox_put_feedback(struct move_outbox *o, const struct move_feedback *f)
{
	o->feedback = *f;
	o->feedback_valid = true;
}

void move_outbox_drop_end(struct move_outbox *o)
{
	o->end_valid = false;
}

int move_outbox_take(struct move_outbox *o, struct move_outcome *end, struct move_feedback *f)
{
	int took = 0;

	if (o->end_valid) {
		*end = o->end;
		took = MOVE_TAKE_END;
	} else if (o->feedback_valid) {
		*f = o->feedback;
		took = MOVE_TAKE_FEEDBACK;
	}
	o->end_valid = o->feedback_valid = false;
	return took;
}
