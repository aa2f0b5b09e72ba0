/* ratelimit.h - a limit on how often the node logs what a client keeps sending (a flood
 * of bad goals must not flood the log; the state message counts them all): at most
 * RATELIMIT_BURST messages a second, the rest counted and said with the next one. Explicit
 * time, no clock.
 */
#ifndef MAGLEV_APP_RATELIMIT_H
#define MAGLEV_APP_RATELIMIT_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define RATELIMIT_BURST 20

/* Zeroed: no message yet. */
struct ratelimit {
	double window_start_s;   /* the present one-second window's */
	int in_window;           /* messages allowed in it */
	uint64_t suppressed;     /* not allowed since the last allowed one */
};

/* May a message be logged at now_s (s, any monotonic or wall clock; a clock that went back
 * starts a new window)? When it may, *suppressed is how many were refused since the last
 * one allowed. */
bool ratelimit_allow(struct ratelimit *r, double now_s, uint64_t *suppressed);

#ifdef __cplusplus
}
#endif

#endif
