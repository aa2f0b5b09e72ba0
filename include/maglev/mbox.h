/* mbox.h - a single-producer seqlock for handing a fixed-size struct between the
 * real-time loop and the ROS side without locks or allocation.
 *
 * The payload is stored as relaxed atomic 64-bit words between two updates of a sequence
 * counter (odd while a write is in progress), so readers never block the writer and never
 * see a torn value, and the code is free of data races in the C11 sense (ThreadSanitizer
 * clean). One thread writes; any thread may read.
 */
#ifndef MAGLEV_MBOX_H
#define MAGLEV_MBOX_H

#include "maglev/common.h"

/* C++ (the node) sees the same layout through std::atomic, which GCC and Clang lay out as
 * the C11 _Atomic of the same integer type; it never calls into the mailbox, it only holds
 * structs that contain one (hw_sim.h). */
#ifdef __cplusplus
extern "C++" {
#include <atomic>
static_assert(sizeof(std::atomic<uint32_t>) == 4 && alignof(std::atomic<uint32_t>) == 4 &&
		      sizeof(std::atomic<uint64_t>) == 8 && alignof(std::atomic<uint64_t>) == 8,
	      "struct mbox: std::atomic laid out as C11 _Atomic (mbox.c checks the C side)");
}
#define MBOX_ATOMIC(T) std::atomic<T>
extern "C" {
#else
#include <stdatomic.h>
#define MBOX_ATOMIC(T) _Atomic T
#endif

#define MBOX_MAX_BYTES 2048

struct mbox {
	MBOX_ATOMIC(uint32_t) seq;
	size_t size;
	MBOX_ATOMIC(uint64_t) word[MBOX_MAX_BYTES / 8];
};

/* size: payload bytes, at most MBOX_MAX_BYTES. Start-up only. */
int mbox_init(struct mbox *mb, size_t size);

/* Publish a new value. Wait-free; RT-safe. Only one thread may write. */
void mbox_write(struct mbox *mb, const void *data);

/* Copy the latest value into data. Returns false when nothing was written yet or a write
 * was in progress (the caller tries again later: the RT side next cycle). Never blocks. */
bool mbox_try_read(struct mbox *mb, void *data);

/* Number of completed writes so far. */
uint32_t mbox_version(struct mbox *mb);

#ifdef __cplusplus
}
#endif

#endif
