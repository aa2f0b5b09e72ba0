/* request.h - the bench's service requests (levitate, land, e-stop, reset) as step
 * functions with explicit time: whether a request makes sense in the loop's present state,
 * what the caller is to do (recover the backend, post the request to the loop), and when
 * the loop's snapshots show it took effect or the wait is over. No ROS and no sleeping:
 * the node calls req_step() with a fresh snapshot until it is done, then answers; or
 * req_run() and req_serve() do the whole wait, on a clock the caller gives (the node: the
 * wall clock; the tests: one whose sleep steps the loop).
 */
#ifndef MAGLEV_APP_REQUEST_H
#define MAGLEV_APP_REQUEST_H

#include "maglev/loop.h"

#ifdef __cplusplus
extern "C" {
#endif

enum req_kind {
	REQ_LEVITATE,
	REQ_LAND,
	REQ_ESTOP,
	REQ_RESET,
	REQ_RELEASE,         /* axes released for free vibration (req_release_begin) */
};

/* What the caller is to do after a step. */
enum req_action {
	REQ_DONE = 0,        /* answer with success and msg */
	REQ_WAIT = 1,        /* poll again soon (a few ms) with a fresh snapshot */
	REQ_POST = 2,        /* post the loop's request (ctl_request_of(kind)), then poll */
	REQ_RECOVER = 3,     /* recover the backend (CAN: a new socket), then req_recovered() */
};

/* The loop takes a request within a cycle or two; this covers a loaded machine. */
#define REQ_TAKE_TIMEOUT_S 0.5
/* After a reset, a cause that persists latches again at once: the answer looks again
 * this much later. */
#define REQ_RESET_SETTLE_S 0.02
#define REQ_MESSAGE_MAX 320
/* The wait's poll, and how long a reset may take to recover the CAN backend (a new
 * socket, the amplifiers answering again: hw_socketcan_recover). */
#define REQ_POLL_S 0.002
/* The shortest lease a release may have: a few of the loop's cycles at the slowest rate, and
 * longer than the answer's wait for the loop to show it */
#define REQ_RELEASE_MIN_S 0.05
#define REQ_RECOVER_TIMEOUT_S 2.0

struct req_wait {
	int kind;                 /* enum req_kind */
	int phase;                /* (req.c) */
	double deadline_s;        /* of the phase */
	uint32_t faults_before;   /* reset: what was latched */
	bool backend_recovered;   /* reset: the backend was recovered first */
	uint32_t release_mask;    /* release: the axes (bit AX_*) to release, 0: hold all */
	double release_lease_s;   /* release: for how long (loop time) */
	bool release_renew;       /* release: a renewal of exactly these axes, released now */
	uint32_t release_seq;     /* release: the command's, once posted */
};

/* The axes' names as ROS users know them (REP 103, the action's and services' order):
 * x y z roll pitch yaw; the core's own names (maglev_axis_name) stay in its messages. */
const char *req_ros_axis_name(int axis);
/* The axis of such a name of len characters (a ROS string's length: one holding a NUL is
 * none), AX_*, or -1 for none. */
int req_ros_axis_of(const char *name, size_t len);

/* The loop's request (enum ctl_request) of a service's. */
int req_loop_request(int kind);

/* Begin kind at now_s on snapshot s (NULL: none from the loop yet) of a bench on rig (its
 * coils' names, for messages). can_recover: the backend can be recovered (the CAN backend;
 * reset then first asks for REQ_RECOVER when the backend has latched faults). */
int req_begin(struct req_wait *w, int kind, const struct maglev_snapshot *s,
	      const struct rig *rig, bool can_recover, double now_s, bool *success, char *msg,
	      size_t msglen);
/* Release the axes in mask (0: hold every axis again) for lease_s of loop time (renewed
 * by the same release again before it runs out; with renew, only that: refused when
 * exactly these axes are not released now) at now_s on snapshot s: refused with why
 * when lease_s is not within [REQ_RELEASE_MIN_S, CTL_RELEASE_MAX_S] (a release without a lease: the
 * lease is required; an empty mask needs none), an axis is not passively stable on the
 * controller's model lin (its restoring stiffness K[a][a] at the bias currents is not
 * positive: released, it would fall away) or the bench is not holding; else REQ_POST
 * (post the command with release_mask = mask), then req_step() until the loop shows it.
 * model_name: "paper" or "field", for messages. */
int req_release_begin(struct req_wait *w, uint32_t mask, double lease_s, bool renew,
		      const struct lin_model *lin,
		      const char *model_name, const struct maglev_snapshot *s, double now_s,
		      bool *success, char *msg, size_t msglen);
/* The caller's recovery ended: rc 0, or its error in why. */
int req_recovered(struct req_wait *w, int rc, const char *why, double now_s, bool *success,
		  char *msg, size_t msglen);
/* After REQ_POST or REQ_WAIT: the latest snapshot (NULL: none could be read). Every wait
 * ends: at the latest REQ_TAKE_TIMEOUT_S after the post, a reset's look again after
 * REQ_RESET_SETTLE_S more (and REQ_TAKE_TIMEOUT_S more without a snapshot). */
int req_step(struct req_wait *w, const struct maglev_snapshot *s, double now_s,
	     bool *success, char *msg, size_t msglen);

struct bench;
struct bench_cmd;

/* What the blocking runners below wait on: now (s, any epoch) and a sleep. */
struct req_clock {
	double (*now_s)(void *ctx);
	void (*sleep_s)(void *ctx, double s);
	void *ctx;
};
/* CLOCK_MONOTONIC and nanosleep. */
extern const struct req_clock req_wall_clock;

/* Serve a request that req_begin() or req_release_begin() began (act, and their ok and
 * msg) to its answer: recover b's backend when asked (b->can, REQ_RECOVER_TIMEOUT_S), post
 * through c (a release: its mask), poll the loop every REQ_POLL_S of clk. Returns the
 * answer's success, its message in msg. Blocks for at most about REQ_TAKE_TIMEOUT_S
 * (plus a recovery): not from the cycle, nor a thread that must not wait. */
bool req_serve(struct req_wait *w, int act, bool ok, struct bench *b, struct bench_cmd *c,
	       const struct req_clock *clk, char msg[REQ_MESSAGE_MAX]);
/* kind (REQ_LEVITATE .. REQ_RESET) from its beginning on the loop's snapshot (waited for up
 * to REQ_TAKE_TIMEOUT_S when the loop has shown none yet) to its answer (req_begin, then
 * req_serve). */
bool req_run(int kind, struct bench *b, struct bench_cmd *c, const struct req_clock *clk,
	     char msg[REQ_MESSAGE_MAX]);
/* The release of mask for lease_s (req_release_begin on b's controller model), to its
 * answer. */
bool req_run_release(uint32_t mask, double lease_s, bool renew, struct bench *b,
		     struct bench_cmd *c,
		     const struct req_clock *clk, char msg[REQ_MESSAGE_MAX]);

/* The landing a shutdown waits for, in the loop's own time (its cycles: a loop that runs
 * slower than its rate lands slower in wall time, as far): twice the longest landing the
 * controller makes from hold (loop_landing_time_max_s), and REQ_TAKE_TIMEOUT_S for the
 * loop to take it, s. */
double req_shutdown_land_timeout_s(const struct bench *b);
/* And in wall time, for a loop that hardly runs at all: REQ_SHUTDOWN_STALL_FACTOR times
 * that, s. */
#define REQ_SHUTDOWN_STALL_FACTOR 4.0
/* Shutdown: land and wait, polling every REQ_POLL_S of clk, until a snapshot of a cycle
 * after the request shows the coils off (idle). False when the loop's time since the
 * request passed req_shutdown_land_timeout_s(b), or the clock's passed
 * REQ_SHUTDOWN_STALL_FACTOR times that (the caller then stops the loop anyway:
 * bench_close() switches the coils off). True at once without a loop. */
bool req_shutdown_land(struct bench *b, struct bench_cmd *c, const struct req_clock *clk);

#ifdef __cplusplus
}
#endif

#endif
