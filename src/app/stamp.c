/* stamp.c - strictly increasing tf stamps that follow the clock (see stamp.h). */
#include "maglev/app/stamp.h"

uint64_t stamp_next(struct stamp_guard *g, uint64_t now_ns, uint64_t *jumped_back_ns)
{
	*jumped_back_ns = 0;
	if (g->last_ns != 0 && now_ns + STAMP_JUMP_BACK_NS < g->last_ns) {
		*jumped_back_ns = g->last_ns - now_ns;
		g->last_ns = 0;
	}
	g->last_ns = now_ns <= g->last_ns ? g->last_ns + STAMP_STEP_NS : now_ns;
	if (g->last_ns > STAMP_MAX_NS) /* a ros::Time holds 32-bit seconds: saturate there */
		g->last_ns = STAMP_MAX_NS;
	return g->last_ns;
}
