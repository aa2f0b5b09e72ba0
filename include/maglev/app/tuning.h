/* tuning.h - the controller's tuning from dynamic_reconfigure: the server shows its values
 * clamped to Controller.cfg's ranges, so a value configured (controller.yaml) outside them
 * cannot be shown as it is; it stays as configured and is never tuned. No ROS: the node
 * converts the server's Config into a struct ctl_tuning, and tuning_apply() checks, posts
 * and waits for it.
 */
#ifndef MAGLEV_APP_TUNING_H
#define MAGLEV_APP_TUNING_H

#include <stdint.h>

#include "maglev/app/request.h"
#include "maglev/controller.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The keys (bit k: enum ctl_tuning_key k) whose value the server first showed (shown)
 * differs from the loop's configured one: those it cannot tune. */
uint32_t tuning_untunable(const struct ctl_tuning *shown, const struct ctl_tuning *configured);

/* A client's tuning t, for a loop of period dt_s configured with configured: the untunable
 * keys keep their configured values. 0, or MAGLEV_ERANGE when with those the tuning is not
 * within the safe bounds (ctl_tuning_check): only the configured out-of-range values are
 * off, and everything is to stay as it is. (With no untunable key the loop checks it.) */
int tuning_request(struct ctl_tuning *t, const struct ctl_tuning *configured,
		   uint32_t untunable, double dt_s);

/* One dynamic_reconfigure server's tuning of one bench: the keys it cannot tune, and the
 * sequence of what it posted. The server's callbacks call these, one at a time. */
struct tuning_session {
	bool started;       /* the server's first call was taken */
	uint32_t untunable; /* tuning_untunable() of the first call */
	uint32_t seq;       /* the last tuning posted */
};
#define TUNING_MESSAGE_MAX 320
/* The server's first call, showing shown, on a loop configured with configured: the
 * untunable keys (also in ts). The server is then to show configured. */
uint32_t tuning_begin(struct tuning_session *ts, const struct ctl_tuning *shown,
		      const struct ctl_tuning *configured);
/* Why key k of configured cannot be tuned (one line, for a warning at start-up). */
void tuning_untunable_note(const struct ctl_tuning *configured, int k, char *buf, size_t len);
/* A client's tuning t (its values; the seq is set here) for b's loop: the untunable keys
 * kept (tuning_request), checked and posted (loop_tune), then waited for (clk, up to
 * REQ_TAKE_TIMEOUT_S) until a snapshot shows it. *now: what the server is to show.
 * 0: taken, now the loop's values, msg "controller tuned: ...". MAGLEV_ERANGE: refused,
 * nothing changed, now the loop's values, msg why. MAGLEV_ETIMEDOUT: posted, not shown in
 * time (it may still be taken), now t. MAGLEV_EINVAL: no state from the loop, now t. */
int tuning_apply(struct tuning_session *ts, struct bench *b, struct ctl_tuning *t,
		 const struct req_clock *clk, struct ctl_tuning *now, char *msg, size_t len);

#ifdef __cplusplus
}
#endif

#endif
