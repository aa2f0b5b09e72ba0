/* request.c - the bench's service requests as step functions (see request.h). */
#define _POSIX_C_SOURCE 200809L
#include "maglev/app/request.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "maglev/app/bench.h"
#include "maglev/app/command.h"
#include "maglev/app/health.h"

enum phase {
	PHASE_TAKE,      /* posted: waiting for the loop to show the request's effect */
	PHASE_RECOVER,   /* reset: the caller recovers the backend */
	PHASE_SETTLE,    /* reset: looking again a little later */
};

static const char *const ros_axis_name[AX_COUNT] = {"x", "y", "z", "roll", "pitch", "yaw"};

const char *req_ros_axis_name(int axis)
{
	return axis >= 0 && axis < AX_COUNT ? ros_axis_name[axis] : "?";
}

int req_ros_axis_of(const char *name, size_t len)
{
	for (int k = 0; k < AX_COUNT; k++)
		if (len == strlen(ros_axis_name[k]) && memcmp(name, ros_axis_name[k], len) == 0)
			return k;
	return -1;
}

int req_loop_request(int kind)
{
	switch (kind) {
	case REQ_LEVITATE: return CTL_REQ_LEVITATE;
	case REQ_LAND: return CTL_REQ_LAND;
	case REQ_ESTOP: return CTL_REQ_ESTOP;
	default: return CTL_REQ_RESET;
	}
}

static int done(bool ok, bool *success, char *msg, size_t msglen, const char *fmt, ...)
	__attribute__((format(printf, 5, 6)));

static int done(bool ok, bool *success, char *msg, size_t msglen, const char *fmt, ...)
{
	va_list ap;

	*success = ok;
	va_start(ap, fmt);
	vsnprintf(msg, msglen, fmt, ap);
	va_end(ap);
	return REQ_DONE;
}

static int post(struct req_wait *w, double now_s)
{
	w->phase = PHASE_TAKE;
	w->deadline_s = now_s + REQ_TAKE_TIMEOUT_S;
	return REQ_POST;
}

int req_begin(struct req_wait *w, int kind, const struct maglev_snapshot *s,
	      const struct rig *rig, bool can_recover, double now_s, bool *success, char *msg,
	      size_t msglen)
{
	char names[120];

	memset(w, 0, sizeof(*w));
	w->kind = kind;
	*success = false;
	msg[0] = '\0';
	if (kind == REQ_ESTOP) /* whatever the state: the loop latches it */
		return post(w, now_s);
	if (!s)
		return done(false, success, msg, msglen, "no state from the loop");
	switch (kind) {
	case REQ_LEVITATE:
		health_fault_names(s->faults, names, sizeof(names));
		if (s->faults)
			return done(false, success, msg, msglen,
				    "not lifting off: latched fault (%s); call reset first", names);
		if (s->mode == CTL_LANDING)
			return done(false, success, msg, msglen,
				    "not lifting off: the platform is landing; call levitate once "
				    "it is down");
		/* (answered as land answers a landed bench: done already, nothing posted) */
		if (s->mode == CTL_HOLD)
			return done(true, success, msg, msglen, "already levitating");
		if (s->mode == CTL_LIFTOFF)
			return done(true, success, msg, msglen, "already lifting off");
		{
			/* the hottest coil (one whose estimate is not a number first) */
			int hot = 0;
			for (int j = 1; j < s->n_coils && !isnan(s->coil_temp_c[hot]); j++)
				if (isnan(s->coil_temp_c[j]) || s->coil_temp_c[j] > s->coil_temp_c[hot])
					hot = j;
			if (s->n_coils > 0 && !(s->coil_temp_c[hot] < s->coil_temp_liftoff_c))
				return done(false, success, msg, msglen,
					    "not lifting off: %s is at %.1f C (estimated, the hottest); "
					    "a lift-off waits until every coil is below %.0f C",
					    rig && hot < rig->n_coils ? rig->coil[hot].name : "a coil",
					    s->coil_temp_c[hot], s->coil_temp_liftoff_c);
		}
		return post(w, now_s);
	case REQ_LAND:
		if (s->mode == CTL_IDLE)
			return done(true, success, msg, msglen, "already landed");
		if (s->mode == CTL_LANDING)
			return done(true, success, msg, msglen, "already landing");
		return post(w, now_s);
	default: /* reset */
		if (!s->faults)
			return done(true, success, msg, msglen, "no latched fault");
		w->faults_before = s->faults;
		if (can_recover && s->hw_faults) {
			/* the backend's faults first: a new socket, swapped in by the loop */
			w->phase = PHASE_RECOVER;
			return REQ_RECOVER;
		}
		return post(w, now_s);
	}
}

int req_release_begin(struct req_wait *w, uint32_t mask, double lease_s, bool renew,
		      const struct lin_model *lin, const char *model_name,
		      const struct maglev_snapshot *s, double now_s, bool *success, char *msg,
		      size_t msglen)
{
	char names[120];

	memset(w, 0, sizeof(*w));
	w->kind = REQ_RELEASE;
	w->release_mask = mask;
	w->release_lease_s = mask ? lease_s : 0.0;
	w->release_renew = mask && renew;
	if (mask && !(lease_s >= REQ_RELEASE_MIN_S && lease_s <= CTL_RELEASE_MAX_S))
		return done(false, success, msg, msglen,
			    "a release needs its lease: duration_s within [%g, %g] s, renewed by "
			    "releasing the same axes again before it runs out (got %.9g); every "
			    "axis stays as it was",
			    REQ_RELEASE_MIN_S, CTL_RELEASE_MAX_S, lease_s);
	for (int a = 0; a < AX_COUNT; a++) {
		/* restoring stiffness of the bias currents, the model's diagonal */
		const double k = lin->K[a][a];
		if ((mask & (1u << a)) && !(k > 0.0))
			return done(false, success, msg, msglen,
				    "%s is not passively stable on the %s model (stiffness %.3g %s): "
				    "released, it would fall away; it stays held",
				    ros_axis_name[a], model_name, k, a < 3 ? "N/m" : "N m/rad");
	}
	if (!s)
		return done(false, success, msg, msglen, "no state from the loop");
	if (w->release_renew && s && s->released_mask != mask)
		return done(false, success, msg, msglen,
			    "not renewed: %s (the lease ran out, or another release replaced it)",
			    s->released_mask ? "other axes are released now"
					     : "every axis is held again");
	if (mask && (s->mode != CTL_HOLD || s->faults)) {
		health_fault_names(s->faults, names, sizeof(names));
		return done(false, success, msg, msglen, "not holding (mode %s%s%s)",
			    ctl_mode_name(s->mode), s->faults ? ", latched fault " : "",
			    s->faults ? names : "");
	}
	return post(w, now_s);
}

int req_recovered(struct req_wait *w, int rc, const char *why, double now_s, bool *success,
		  char *msg, size_t msglen)
{
	if (rc)
		return done(false, success, msg, msglen,
			    "the CAN backend could not be recovered: %s", why ? why : "");
	w->backend_recovered = true;
	return post(w, now_s);
}

/* Whether the loop shows the request's effect. */
static bool taken(const struct req_wait *w, const struct maglev_snapshot *s)
{
	switch (w->kind) {
	case REQ_LEVITATE: return s->mode != CTL_IDLE;
	case REQ_LAND: return s->mode == CTL_LANDING || s->mode == CTL_IDLE;
	case REQ_ESTOP: return (s->faults & CTL_FAULT_ESTOP) != 0;
	case REQ_RELEASE: /* taken, and what it did: (req_step) */
		return s->release_seq == w->release_seq;
	default: return s->faults == 0;
	}
}

int req_step(struct req_wait *w, const struct maglev_snapshot *s, double now_s,
	     bool *success, char *msg, size_t msglen)
{
	char was[120], now[120], hw[240];
	const char *note = w->backend_recovered ? " (CAN socket re-opened)" : "";

	if (w->phase == PHASE_TAKE) {
		const bool ok = s && taken(w, s);
		if (!ok && now_s < w->deadline_s)
			return REQ_WAIT;
		switch (w->kind) {
		case REQ_LEVITATE:
			return ok ? done(true, success, msg, msglen, "lifting off")
				  : done(false, success, msg, msglen,
					 "the loop refused the lift-off (the pose may be unknown)");
		case REQ_LAND:
			return ok ? done(true, success, msg, msglen, "landing")
				  : done(false, success, msg, msglen,
					 "the loop did not start the landing");
		case REQ_ESTOP:
			return ok ? done(true, success, msg, msglen, "%s",
					 s->mode == CTL_IDLE ? "e-stop latched; coils are off"
							     : "e-stop latched; landing")
				  : done(false, success, msg, msglen, "the loop did not take the e-stop");
		case REQ_RELEASE: {
			char list[120] = "";
			for (int a = 0; a < AX_COUNT; a++)
				if (w->release_mask & (1u << a)) {
					size_t n = strlen(list);
					snprintf(list + n, sizeof(list) - n, "%s%s", n ? ", " : "",
						 ros_axis_name[a]);
				}
			if (!ok)
				return done(false, success, msg, msglen, "the loop did not take it");
			if (s->released_mask != w->release_mask) { /* taken, and then? */
				char names[120];
				health_fault_names(s->faults, names, sizeof(names));
				return done(false, success, msg, msglen,
					    "%s: mode %s%s%s",
					    w->release_renew ? "not renewed: the lease had run out"
					    : w->release_mask ? "taken, but the axes are not released now"
							      : "taken, but axes are released now",
					    ctl_mode_name(s->mode), s->faults ? ", latched fault " : "",
					    s->faults ? names : "");
			}
			return w->release_mask
				       ? done(true, success, msg, msglen,
					      "released: %s for %.3g s, renewed by releasing them "
					      "again (the other axes held)",
					      list, w->release_lease_s)
				       : done(true, success, msg, msglen, "every axis held again");
		}
		default:
			/* cleared or not: a cause that persists latches again at once, so the
			 * answer looks a few cycles later */
			w->phase = PHASE_SETTLE;
			w->deadline_s = now_s + REQ_RESET_SETTLE_S;
			return REQ_WAIT;
		}
	}
	if (w->phase != PHASE_SETTLE || now_s < w->deadline_s)
		return REQ_WAIT;
	if (!s) /* no snapshot to look at: a while more, then say so */
		return now_s < w->deadline_s + REQ_TAKE_TIMEOUT_S
			       ? REQ_WAIT
			       : done(false, success, msg, msglen,
				      "reset asked, but no state from the loop to tell whether it cleared");
	health_fault_names(w->faults_before, was, sizeof(was));
	if (s->faults) {
		health_fault_names(s->faults, now, sizeof(now));
		health_backend_fault_names(s->hw_faults, hw, sizeof(hw));
		return done(false, success, msg, msglen, "cleared %s%s, but it latched again: %s%s",
			    was, note, now, hw);
	}
	return done(true, success, msg, msglen, "cleared: %s%s", was, note);
}

/* ---- the blocking runners (not the cycle's) ---- */

static double wall_now_s(void *ctx)
{
	struct timespec ts;
	(void)ctx;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void wall_sleep_s(void *ctx, double s)
{
	(void)ctx;
	const struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
	nanosleep(&ts, NULL);
}

const struct req_clock req_wall_clock = {wall_now_s, wall_sleep_s, NULL};

bool req_serve(struct req_wait *w, int act, bool ok, struct bench *b, struct bench_cmd *c,
	       const struct req_clock *clk, char msg[REQ_MESSAGE_MAX])
{
	struct maglev_snapshot s;

	while (act != REQ_DONE) {
		if (act == REQ_RECOVER) {
			char err[256] = "";
			const int rc = b->can ? hw_socketcan_recover(b->can, REQ_RECOVER_TIMEOUT_S,
								     err, sizeof(err))
					      : MAGLEV_EINVAL;
			if (!b->can)
				snprintf(err, sizeof(err), "the backend cannot be recovered");
			act = req_recovered(w, rc, err, clk->now_s(clk->ctx), &ok, msg,
					    REQ_MESSAGE_MAX);
			continue;
		}
		if (act == REQ_POST && w->kind == REQ_RELEASE)
			w->release_seq = bench_cmd_release(c, w->release_mask, w->release_lease_s,
							   w->release_renew);
		else if (act == REQ_POST)
			bench_cmd_request(c, req_loop_request(w->kind));
		else
			clk->sleep_s(clk->ctx, REQ_POLL_S);
		const bool fresh = bench_snapshot(b->loop, &s);
		act = req_step(w, fresh ? &s : NULL, clk->now_s(clk->ctx), &ok, msg,
			       REQ_MESSAGE_MAX);
	}
	return ok;
}

bool req_run(int kind, struct bench *b, struct bench_cmd *c, const struct req_clock *clk,
	     char msg[REQ_MESSAGE_MAX])
{
	struct maglev_snapshot s;
	struct req_wait w;
	bool ok = false;
	bool have = bench_snapshot(b->loop, &s);
	/* a loop just started shows its first state within a cycle or two */
	for (const double t0 = clk->now_s(clk->ctx);
	     !have && b->loop && clk->now_s(clk->ctx) - t0 < REQ_TAKE_TIMEOUT_S;) {
		clk->sleep_s(clk->ctx, REQ_POLL_S);
		have = bench_snapshot(b->loop, &s);
	}
	const int act = req_begin(&w, kind, have ? &s : NULL, &b->cfg.rig, b->can != NULL,
				  clk->now_s(clk->ctx), &ok, msg, REQ_MESSAGE_MAX);
	return req_serve(&w, act, ok, b, c, clk, msg);
}

bool req_run_release(uint32_t mask, double lease_s, bool renew, struct bench *b,
		     struct bench_cmd *c,
		     const struct req_clock *clk, char msg[REQ_MESSAGE_MAX])
{
	const char *model_name = ctl_model_kind_name(b->model.kind);
	struct maglev_snapshot s;
	struct req_wait w;
	bool ok = false;
	const bool have = bench_snapshot(b->loop, &s);
	const int act = req_release_begin(&w, mask, lease_s, renew, &b->model.lin, model_name,
					  have ? &s : NULL,
					  clk->now_s(clk->ctx), &ok, msg, REQ_MESSAGE_MAX);
	return req_serve(&w, act, ok, b, c, clk, msg);
}

double req_shutdown_land_timeout_s(const struct bench *b)
{
	return 2.0 * loop_landing_time_max_s(b->loop) + REQ_TAKE_TIMEOUT_S;
}

bool req_shutdown_land(struct bench *b, struct bench_cmd *c, const struct req_clock *clk)
{
	struct maglev_snapshot s;

	if (!b->loop)
		return true;
	bench_cmd_request(c, CTL_REQ_LAND);
	/* a snapshot two cycles after the one now is of a cycle that began after the post: it
	 * took the request */
	const bool have = bench_snapshot(b->loop, &s);
	const uint64_t taken = (have ? s.cycle : 0) + 2;
	double loop_from_s = have ? s.t_s : NAN; /* the loop's time at the request */
	const double timeout_s = req_shutdown_land_timeout_s(b);
	const double wall_end_s = clk->now_s(clk->ctx) + REQ_SHUTDOWN_STALL_FACTOR * timeout_s;
	for (;;) {
		if (bench_snapshot(b->loop, &s)) {
			if (s.cycle >= taken && s.mode == CTL_IDLE)
				return true;
			if (isnan(loop_from_s))
				loop_from_s = s.t_s;
			if (s.t_s - loop_from_s > timeout_s)
				return false;
		}
		if (clk->now_s(clk->ctx) >= wall_end_s)
			return false;
		clk->sleep_s(clk->ctx, REQ_POLL_S);
	}
}
