/* move.h - MoveTo's supervision as step functions with explicit time: a goal the bench
 * moves to, watched against the loop's snapshots until it is within its tolerance for its
 * settling time, or something else ends it (a fault, a landing, a goal from elsewhere, the
 * time limit, a cancel). No ROS: the node converts the action's goal into a
 * move_request, calls these from its timers and turns the outcome into the action's
 * result. The status numbers are MoveTo.action's result codes.
 */
#ifndef MAGLEV_APP_MOVE_H
#define MAGLEV_APP_MOVE_H

#include "maglev/controller.h"
#include "maglev/loop.h"

#ifdef __cplusplus
extern "C" {
#endif

enum move_status {
	MOVE_SUCCEEDED = 0,
	MOVE_INVALID_GOAL = 1,
	MOVE_NOT_LEVITATING = 2,
	MOVE_TIMED_OUT = 3,
	MOVE_FAULT = 4,
	MOVE_LANDED = 5,
	MOVE_PREEMPTED = 6,
	MOVE_SUPERSEDED = 7,
	MOVE_AXES_RELEASED = 8,
	MOVE_GOING = 255,          /* not ended: go on watching */
};

#define MOVE_MESSAGE_MAX 400

/* The node's defaults for what a goal leaves at 0 (~move_tolerance_trans_m, ...). */
struct move_defaults {
	double tolerance_trans_m, tolerance_rot_rad;
	double time_limit_s, settle_s;
};

/* What a client asked for: the goal pose (the core's, base frame) and its margins; 0 in a
 * tolerance, the time limit or the settling time: the default. */
struct move_request {
	double goal[AX_COUNT];
	double tolerance[AX_COUNT];
	double time_limit_s, settle_s;
};

struct move_watch {
	bool active;                 /* a move is being watched */
	bool taken;                  /* the loop's goal became this one */
	bool within;                 /* within the tolerance at the last step */
	double goal[AX_COUNT], tol[AX_COUNT];
	double time_limit_s, settle_s;
	double start_s, within_since_s;
	unsigned ticks;
};

/* How often move_step() is to be called, s: its feedback every fifth step is 20 Hz. */
#define MOVE_STEP_PERIOD_S 0.01

/* The time the loop may take to show a posted goal before the move is a FAULT, s. */
#define MOVE_TAKE_TIMEOUT_S 0.5

/* Start watching r at now_s, given the bench's state s: MOVE_GOING when the caller is to
 * post r->goal to the loop, else the status the move ends with at once (an invalid number,
 * a latched fault, released axes, not levitating) and why in msg; w is then not active.
 * goal_why: the goal's own check (frame, workspace), "" when it passed. s NULL: there is
 * no state from the loop, MOVE_FAULT. */
int move_begin(struct move_watch *w, const struct move_request *r, const char *goal_why,
	       const struct move_defaults *d, const struct maglev_snapshot *s, double now_s,
	       char *msg, size_t msglen);

/* One supervision step at now_s with the latest snapshot: MOVE_GOING, or the status the
 * move ends with and why in msg (w is then not active). *feedback: a feedback message is due
 * (every fifth step). */
int move_step(struct move_watch *w, const struct maglev_snapshot *s, double now_s,
	      bool *feedback, char *msg, size_t msglen);

/* A cancel (new_goal false) or a new goal replacing this one (true), at snapshot s: ends
 * the move as MOVE_PREEMPTED with why in msg. *stop_at_ref: the caller is to post s->ref as
 * the goal (a cancel stops where the reference is; during the lift-off the reference is
 * below the workspace and cannot be a goal, so the platform rises to the goal it has). */
int move_cancel(struct move_watch *w, const struct maglev_snapshot *s,
		const struct ctl_config *ctl, bool new_goal, bool *stop_at_ref, char *msg,
		size_t msglen);

/* Room for a note appended to move_begin's message (MOVE_MESSAGE_MAX + MOVE_NOTE_MAX) */
#define MOVE_NOTE_MAX 64

/* ---- how a move ends and what its client is told on the way ---- */

/* The tf note (the goal's transform: the latest used instead of the stamp's), bytes. */
#define MOVE_TF_NOTE_MAX 320
#define MOVE_OUTCOME_MAX (MOVE_MESSAGE_MAX + MOVE_NOTE_MAX + MOVE_TF_NOTE_MAX + 4)

/* A move's end, as MoveTo's result. */
struct move_outcome {
	int status;                    /* enum move_status */
	char message[MOVE_OUTCOME_MAX];
	double final_error[AX_COUNT];  /* estimate - goal; NaN for MOVE_INVALID_GOAL (no valid target) */
	double final_pose[AX_COUNT];   /* the estimate */
	double elapsed_s;              /* since move_begin's now_s */
};

/* End w (no longer active) with status and why (msg) at now_s on snapshot s (NULL: no
 * state from the loop, read as all zeros). tf_note ("" or NULL: none) is appended in
 * brackets, except to an invalid goal's message, whose goal was never transformed. */
void move_end(struct move_watch *w, int status, const char *msg, const char *tf_note,
	      const struct maglev_snapshot *s, double now_s, struct move_outcome *out);

/* MoveTo's feedback at now_s on snapshot s. */
struct move_feedback {
	double pose_error[AX_COUNT];   /* estimate - goal */
	double remaining[AX_COUNT];    /* reference - goal: the path the reference has left */
	double pose[AX_COUNT];
	double elapsed_s;
};
void move_feedback_of(const struct move_watch *w, const struct maglev_snapshot *s,
		      double now_s, struct move_feedback *out);

/* The hand-over from the thread that supervises (move_step) to the one that tells the
 * client: the latest feedback and the end, of the present goal only. The caller holds one
 * lock around each call. */
struct move_outbox {
	bool end_valid, feedback_valid;
	struct move_outcome end;
	struct move_feedback feedback;
};
/* A new goal: what waits for the one before is dropped (it is answered by then). */
void move_outbox_new_goal(struct move_outbox *o);
void move_outbox_put_end(struct move_outbox *o, const struct move_outcome *end);
void move_outbox_put_feedback(struct move_outbox *o, const struct move_feedback *f);
/* The end was told some other way (a cancel, a replacement): it is not told twice. */
void move_outbox_drop_end(struct move_outbox *o);
enum { MOVE_TAKE_FEEDBACK = 1, MOVE_TAKE_END = 2 };
/* Take what waits, once: MOVE_TAKE_END with *end, or else MOVE_TAKE_FEEDBACK with *f (a
 * move that ended gets no more feedback), or 0. */
int move_outbox_take(struct move_outbox *o, struct move_outcome *end, struct move_feedback *f);

#ifdef __cplusplus
}
#endif

#endif
