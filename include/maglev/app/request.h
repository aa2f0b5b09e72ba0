/* request.h - the bench's service requests (levitate, land, e-stop, reset) as step
 * functions with explicit time: whether a request makes sense in the loop's present state,
 * what the caller is to do (recover the backend, post the request to the loop), and when
 * the loop's snapshots show it took effect or the wait is over. No ROS and no sleeping:
 * the node calls req_step() with a fresh snapshot until it is done, then answers.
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

struct req_wait {
	int kind;                 /* enum req_kind */
	int phase;                /* (req.c) */
	double deadline_s;        /* of the phase */
	uint32_t faults_before;   /* reset: what was latched */
	bool backend_recovered;   /* reset: the backend was recovered first */
};

/* The loop's request (enum ctl_request) of a service's. */
int req_loop_request(int kind);

/* Begin kind at now_s on snapshot s (NULL: none from the loop yet). can_recover: the
 * backend can be recovered (the CAN backend; reset then first asks for REQ_RECOVER when
 * the backend has latched faults). */
int req_begin(struct req_wait *w, int kind, const struct maglev_snapshot *s,
	      bool can_recover, double now_s, bool *success, char *msg, size_t msglen);
/* The caller's recovery ended: rc 0, or its error in why. */
int req_recovered(struct req_wait *w, int rc, const char *why, double now_s, bool *success,
		  char *msg, size_t msglen);
/* After REQ_POST or REQ_WAIT: the latest snapshot (NULL: none could be read). */
int req_step(struct req_wait *w, const struct maglev_snapshot *s, double now_s,
	     bool *success, char *msg, size_t msglen);

#ifdef __cplusplus
}
#endif

#endif
