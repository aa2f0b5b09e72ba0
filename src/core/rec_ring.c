/* rec_ring.c - the recorder's single-producer single-consumer ring (rec_ring.h). */
#include "maglev/rec_ring.h"

#include <string.h>

int rec_ring_init(struct rec_ring *r, struct rec_sample *slots, uint64_t capacity)
{
	if (!slots || capacity < 2 || (capacity & (capacity - 1)))
		return MAGLEV_EINVAL;
	r->slot = slots;
	r->mask = capacity - 1;
	atomic_init(&r->head, 0);
	atomic_init(&r->tail, 0);
	atomic_init(&r->dropped, 0);
	atomic_init(&r->enabled, false);
	atomic_init(&r->in_push, 0);
	return 0;
}

void rec_ring_push(struct rec_ring *r, const struct rec_sample *s)
{
	/* in_push before the check: a stop that clears enabled, then sees in_push == 0, knows
	 * no push is still to commit (both seq_cst) */
	atomic_store(&r->in_push, 1);
	if (atomic_load(&r->enabled)) {
		uint64_t h = atomic_load_explicit(&r->head, memory_order_relaxed);
		uint64_t t = atomic_load_explicit(&r->tail, memory_order_acquire);
		if (h - t > r->mask) {
			atomic_fetch_add_explicit(&r->dropped, 1, memory_order_relaxed);
		} else {
			memcpy(&r->slot[h & r->mask], s, sizeof(*s));
			atomic_store_explicit(&r->head, h + 1, memory_order_release);
		}
	}
	atomic_store(&r->in_push, 0);
}

uint64_t rec_ring_peek(struct rec_ring *r, const struct rec_sample **first)
{
	uint64_t t = atomic_load_explicit(&r->tail, memory_order_relaxed);
	uint64_t h = atomic_load_explicit(&r->head, memory_order_acquire);
	uint64_t n = h - t, start = t & r->mask;

	if (n > r->mask + 1 - start) /* up to the end of the buffer; the rest next time */
		n = r->mask + 1 - start;
	*first = &r->slot[start];
	return n;
}

void rec_ring_release(struct rec_ring *r, uint64_t n)
{
	uint64_t t = atomic_load_explicit(&r->tail, memory_order_relaxed);

	atomic_store_explicit(&r->tail, t + n, memory_order_release);
}

bool rec_ring_enabled(struct rec_ring *r)
{
	return atomic_load_explicit(&r->enabled, memory_order_relaxed);
}
