/* ratelimit.c - the node's log rate limit (see ratelimit.h). */
#include "maglev/app/ratelimit.h"

bool ratelimit_allow(struct ratelimit *r, double now_s, uint64_t *suppressed)
{
	/* a new window after a second, or when the clock went back (a wall clock set back
	 * would otherwise mute every message until it caught up) */
	if (now_s - r->window_start_s >= 1.0 || now_s < r->window_start_s) {
		r->window_start_s = now_s;
		r->in_window = 0;
	}
	if (r->in_window >= RATELIMIT_BURST) {
		r->suppressed++;
		return false;
	}
	r->in_window++;
	*suppressed = r->suppressed;
	r->suppressed = 0;
	return true;
}
