/* test_mailbox.c - the seqlock hand-over: round trip, no torn reads under concurrency. */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <string.h>
#include <time.h>

#include "maglev/mbox.h"
#include "testlib.h"

struct payload {
	uint64_t v[100];
	uint8_t tail[3]; /* a size that is not a multiple of 8 */
};

static struct mbox mb;
static atomic_bool stop;

TEST(round_trip)
{
	struct payload in, out;

	CHECK(mbox_init(&mb, sizeof(in)) == 0);
	CHECK(!mbox_try_read(&mb, &out)); /* nothing written yet */
	memset(&in, 0xA5, sizeof(in));
	in.tail[2] = 7;
	mbox_write(&mb, &in);
	CHECK(mbox_try_read(&mb, &out));
	CHECK(memcmp(&in, &out, sizeof(in)) == 0);
	CHECK(mbox_version(&mb) == 1);
	CHECK(mbox_init(&mb, MBOX_MAX_BYTES + 1) != 0);
}

static atomic_ulong writes;

/* Writes ever-increasing payloads until the reader has seen enough. */
static void *writer(void *arg)
{
	struct payload p;

	(void)arg;
	for (uint64_t k = 1; !atomic_load(&stop); k++) {
		for (int i = 0; i < 100; i++)
			p.v[i] = k;
		memset(p.tail, (int)(k & 0xFF), sizeof(p.tail));
		mbox_write(&mb, &p);
		atomic_store(&writes, k);
		if ((k & 63) == 0)
			sched_yield(); /* let a reader on the same core in */
	}
	return NULL;
}

TEST(no_torn_reads_under_concurrency)
{
	pthread_t th;
	struct payload p;
	uint64_t reads = 0, last = 0, attempts = 0;
	bool torn = false, backwards = false;
	struct timespec t0, t;

	CHECK(mbox_init(&mb, sizeof(p)) == 0);
	atomic_store(&stop, false);
	atomic_store(&writes, 0);
	CHECK(pthread_create(&th, NULL, writer, NULL) == 0);
	clock_gettime(CLOCK_MONOTONIC, &t0);
	/* until 20000 good reads concurrent with at least 200000 writes, or 20 s */
	for (;;) {
		attempts++;
		if (mbox_try_read(&mb, &p)) {
			reads++;
			for (int i = 1; i < 100; i++)
				if (p.v[i] != p.v[0])
					torn = true;
			if (p.tail[0] != (uint8_t)(p.v[0] & 0xFF))
				torn = true;
			if (p.v[0] < last)
				backwards = true;
			last = p.v[0];
		}
		if (reads >= 20000 && atomic_load(&writes) >= 200000)
			break;
		clock_gettime(CLOCK_MONOTONIC, &t);
		if (t.tv_sec - t0.tv_sec > 20)
			break;
	}
	atomic_store(&stop, true);
	pthread_join(th, NULL);
	printf("%llu good reads of %llu attempts during %lu writes\n", (unsigned long long)reads,
	       (unsigned long long)attempts, (unsigned long)atomic_load(&writes));
	CHECK(!torn);
	CHECK(!backwards);
	CHECK(reads >= 20000);
	CHECK(atomic_load(&writes) >= 200000);
	CHECK(mbox_try_read(&mb, &p) && p.v[0] == atomic_load(&writes));
}

static const struct test_case cases[] = {
	{"round_trip", test_round_trip},
	{"no_torn_reads_under_concurrency", test_no_torn_reads_under_concurrency},
};
TEST_MAIN(cases)
