/* recorder.c - the full-rate recorder's file and writer thread (recorder.h). Not part of
 * the cycle: the loop only calls rec_ring_push() (rec_ring.c). rec_start, rec_stop and
 * rec_get_stats are for one non-real-time thread at a time (the node's services). */
#define _GNU_SOURCE
#include "maglev/recorder.h"
#include "maglev/rec_ring.h"

#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define WRITER_NAP_NS 5000000L /* drain every 5 ms: at 10 kHz, 50 samples a time */

struct recorder {
	struct rec_ring ring;
	struct rec_sample *slots;
	FILE *f;
	pthread_t thread;
	bool thread_started;
	atomic_bool stop;
	/* the writer thread's counts, read by rec_get_stats from another thread */
	_Atomic uint64_t written, first_cycle, last_cycle, write_errors;
	char path[256];
};

int rec_create(struct recorder **out, uint64_t capacity, char *err, size_t errlen)
{
	uint64_t cap = 2;

	*out = NULL;
	if (capacity > (1ull << 17)) { /* 131072 samples, about 90 MB: 13 s at 10 kHz */
		snprintf(err, errlen, "recorder: a ring of %llu samples is too large",
			 (unsigned long long)capacity);
		return MAGLEV_ERANGE;
	}
	while (cap < capacity)
		cap <<= 1;
	struct recorder *rec = calloc(1, sizeof(*rec));
	struct rec_sample *slots = calloc(cap, sizeof(*slots));
	if (!rec || !slots) {
		free(rec);
		free(slots);
		snprintf(err, errlen, "recorder: out of memory for %llu samples",
			 (unsigned long long)cap);
		return MAGLEV_ESYS;
	}
	/* touch every page now: the loop's first pass must not page-fault (calloc's pages may
	 * not be backed yet, and mlockall may have been refused) */
	memset(slots, 0, cap * sizeof(*slots));
	rec->slots = slots;
	rec_ring_init(&rec->ring, slots, cap);
	atomic_init(&rec->stop, false);
	atomic_init(&rec->written, 0);
	atomic_init(&rec->first_cycle, 0);
	atomic_init(&rec->last_cycle, 0);
	atomic_init(&rec->write_errors, 0);
	*out = rec;
	return 0;
}

void rec_destroy(struct recorder *rec)
{
	if (!rec)
		return;
	rec_stop(rec, NULL);
	free(rec->slots);
	free(rec);
}

struct rec_ring *rec_ring_of(struct recorder *rec)
{
	return &rec->ring;
}

void rec_header_init(struct rec_header *h, const struct rig *rig, double rate_hz)
{
	memset(h, 0, sizeof(*h));
	memcpy(h->magic, REC_MAGIC, sizeof(h->magic));
	h->version = REC_VERSION;
	h->header_bytes = sizeof(struct rec_header);
	h->sample_bytes = sizeof(struct rec_sample);
	h->n_coils = (uint32_t)rig->n_coils;
	h->n_sensors = (uint32_t)rig->n_sensors;
	h->max_coils = MAGLEV_MAX_COILS;
	h->max_sensors = MAGLEV_MAX_SENSORS;
	h->rate_hz = rate_hz;
	for (int a = 0; a < 3; a++) {
		h->inertia[a] = rig->body.mass_kg;
		h->inertia[3 + a] = rig->body.inertia_kg_m2[a][a];
	}
	for (int j = 0; j < rig->n_coils; j++)
		snprintf(h->coil_names[j], REC_NAME_LEN, "%s", rig->coil[j].name);
	for (int k = 0; k < rig->n_sensors; k++)
		snprintf(h->sensor_names[k], REC_NAME_LEN, "%s", rig->sensor[k].name);
}

/* Write whatever the ring holds. The writer thread only. */
static void drain(struct recorder *rec)
{
	const struct rec_sample *p;
	uint64_t n;

	while ((n = rec_ring_peek(&rec->ring, &p)) > 0) {
		size_t w = fwrite(p, sizeof(*p), n, rec->f);
		if (w > 0) {
			if (atomic_load_explicit(&rec->written, memory_order_relaxed) == 0)
				atomic_store_explicit(&rec->first_cycle, p[0].cycle,
						      memory_order_relaxed);
			atomic_store_explicit(&rec->last_cycle, p[w - 1].cycle, memory_order_relaxed);
			atomic_fetch_add_explicit(&rec->written, w, memory_order_relaxed);
		}
		if (w < n)
			atomic_fetch_add_explicit(&rec->write_errors, n - w, memory_order_relaxed);
		rec_ring_release(&rec->ring, n);
	}
}

static void *writer(void *arg)
{
	struct recorder *rec = arg;
	const struct timespec nap = {0, WRITER_NAP_NS};

	while (!atomic_load(&rec->stop)) {
		drain(rec);
		nanosleep(&nap, NULL);
	}
	drain(rec); /* rec_stop made sure no push is still to commit */
	return NULL;
}

int rec_start(struct recorder *rec, const char *path, const struct rec_header *h, char *err,
	      size_t errlen)
{
	if (rec->thread_started) {
		snprintf(err, errlen, "already recording to %s", rec->path);
		return MAGLEV_EBUSY;
	}
	if (strlen(path) >= sizeof(rec->path)) {
		snprintf(err, errlen, "the path is longer than %zu characters", sizeof(rec->path) - 1);
		return MAGLEV_ERANGE;
	}
	FILE *f = fopen(path, "wbx"); /* never over an existing file */
	if (!f) {
		snprintf(err, errlen, "cannot create %s: %s", path, strerror(errno));
		return MAGLEV_ESYS;
	}
	if (fwrite(h, sizeof(*h), 1, f) != 1 || fflush(f) != 0) {
		snprintf(err, errlen, "cannot write %s: %s", path, strerror(errno));
		fclose(f);
		return MAGLEV_ESYS;
	}
	rec->f = f;
	snprintf(rec->path, sizeof(rec->path), "%s", path);
	atomic_store(&rec->written, 0);
	atomic_store(&rec->first_cycle, 0);
	atomic_store(&rec->last_cycle, 0);
	atomic_store(&rec->write_errors, 0);
	atomic_store(&rec->ring.dropped, 0); /* the producer is disabled: nobody counts now */
	atomic_store(&rec->stop, false);
	if (pthread_create(&rec->thread, NULL, writer, rec) != 0) {
		snprintf(err, errlen, "cannot start the recorder's writer thread");
		fclose(f);
		rec->f = NULL;
		return MAGLEV_ESYS;
	}
	pthread_setname_np(rec->thread, "maglev_rec");
	rec->thread_started = true;
	atomic_store(&rec->ring.enabled, true);
	return 0;
}

int rec_stop(struct recorder *rec, struct rec_stats *out)
{
	const struct timespec nap = {0, 50000};
	int rc = 0;

	if (rec->thread_started) {
		atomic_store(&rec->ring.enabled, false);
		while (atomic_load(&rec->ring.in_push)) /* a push between check and commit */
			nanosleep(&nap, NULL);
		atomic_store(&rec->stop, true);
		pthread_join(rec->thread, NULL);
		rec->thread_started = false;
		if (fclose(rec->f) != 0) {
			atomic_fetch_add(&rec->write_errors, 1);
			rc = MAGLEV_ESYS;
		}
		rec->f = NULL;
	}
	if (out)
		rec_get_stats(rec, out);
	return rc;
}

void rec_get_stats(struct recorder *rec, struct rec_stats *out)
{
	memset(out, 0, sizeof(*out));
	out->active = rec->thread_started;
	out->written = atomic_load_explicit(&rec->written, memory_order_relaxed);
	out->dropped = atomic_load_explicit(&rec->ring.dropped, memory_order_relaxed);
	out->first_cycle = atomic_load_explicit(&rec->first_cycle, memory_order_relaxed);
	out->last_cycle = atomic_load_explicit(&rec->last_cycle, memory_order_relaxed);
	out->write_errors = atomic_load_explicit(&rec->write_errors, memory_order_relaxed);
	snprintf(out->path, sizeof(out->path), "%s", rec->path);
}
