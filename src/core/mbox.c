/* mbox.c - single-producer seqlock (see mbox.h). */
#include "maglev/mbox.h"

/* the layout C++ sees through std::atomic (mbox.h) */
_Static_assert(sizeof(_Atomic uint32_t) == 4 && _Alignof(_Atomic uint32_t) == 4 &&
		       sizeof(_Atomic uint64_t) == 8 && _Alignof(_Atomic uint64_t) == 8,
	       "struct mbox: C11 _Atomic laid out as std::atomic");

#include <string.h>

int mbox_init(struct mbox *mb, size_t size)
{
	if (size == 0 || size > MBOX_MAX_BYTES)
		return MAGLEV_EINVAL;
	atomic_init(&mb->seq, 0);
	mb->size = size;
	for (size_t i = 0; i < MAGLEV_ARRAY_SIZE(mb->word); i++)
		atomic_init(&mb->word[i], 0);
	return 0;
}

void mbox_write(struct mbox *mb, const void *data)
{
	const unsigned char *src = data;
	uint32_t s = atomic_load_explicit(&mb->seq, memory_order_relaxed);
	size_t n = (mb->size + 7) / 8;

	atomic_store_explicit(&mb->seq, s + 1, memory_order_relaxed);
	atomic_thread_fence(memory_order_release);
	for (size_t i = 0; i < n; i++) {
		uint64_t w = 0;
		size_t len = (i * 8 + 8 <= mb->size) ? 8 : mb->size - i * 8;
		memcpy(&w, src + i * 8, len);
		atomic_store_explicit(&mb->word[i], w, memory_order_relaxed);
	}
	atomic_store_explicit(&mb->seq, s + 2, memory_order_release);
}

bool mbox_try_read(struct mbox *mb, void *data)
{
	unsigned char *dst = data;
	uint32_t s1 = atomic_load_explicit(&mb->seq, memory_order_acquire);
	size_t n = (mb->size + 7) / 8;
	uint64_t tmp[MBOX_MAX_BYTES / 8];

	if (s1 == 0 || (s1 & 1u))
		return false;
	for (size_t i = 0; i < n; i++)
		tmp[i] = atomic_load_explicit(&mb->word[i], memory_order_relaxed);
	atomic_thread_fence(memory_order_acquire);
	if (atomic_load_explicit(&mb->seq, memory_order_relaxed) != s1)
		return false;
	memcpy(dst, tmp, mb->size);
	return true;
}

uint32_t mbox_version(struct mbox *mb)
{
	return atomic_load_explicit(&mb->seq, memory_order_acquire) / 2;
}
