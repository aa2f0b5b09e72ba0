/* recorder.c - the full-rate recorder's file and writer thread (recorder.h). Not part of
 * the cycle: the loop only calls rec_ring_push() (rec_ring.c). recorder_start, recorder_stop and
 * recorder_get_stats are for one non-real-time thread at a time (the node's services). */
#define _GNU_SOURCE
#include "maglev/recorder.h"
#include "maglev/rec_ring.h"

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <time.h>
#include <unistd.h>

#define WRITER_NAP_NS 5000000L /* drain every 5 ms: at 10 kHz, 50 samples a time */

struct recorder {
	struct rec_ring ring;
	struct rec_sample *slots;
	int fd;
	pthread_t thread;
	bool thread_started;
	atomic_bool stop;
	pthread_mutex_t lock;       /* start, stop and stats from different threads */
	uint64_t max_samples;       /* the size limit, in whole samples */
	uint64_t file_bytes;        /* what the file holds: the header and whole samples */
	/* the writer thread's counts, read by recorder_get_stats from another thread */
	_Atomic uint64_t written, first_cycle, last_cycle, write_errors, over_limit;
	char path[256];
};

int recorder_create(struct recorder **out, uint64_t capacity, char *err, size_t errlen)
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
	atomic_init(&rec->over_limit, 0);
	rec->fd = -1;
	pthread_mutex_init(&rec->lock, NULL);
	*out = rec;
	return 0;
}

void recorder_destroy(struct recorder *rec)
{
	if (!rec)
		return;
	recorder_stop(rec, NULL);
	pthread_mutex_destroy(&rec->lock);
	free(rec->slots);
	free(rec);
}

struct rec_ring *recorder_ring(struct recorder *rec)
{
	return &rec->ring;
}

void recorder_header_init(struct recorder_header *h, const struct rig *rig, double rate_hz)
{
	memset(h, 0, sizeof(*h));
	memcpy(h->magic, REC_MAGIC, sizeof(h->magic));
	h->version = REC_VERSION;
	h->header_bytes = sizeof(struct recorder_header);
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

/* Write n samples; returns how many are whole in the file. A short write (a full disk)
 * leaves a piece of a sample: cut back to the last whole one, so the file never ends in
 * a torn sample and its size says what it holds. The writer thread only. */
static uint64_t write_samples(struct recorder *rec, const struct rec_sample *p, uint64_t n)
{
	const char *buf = (const char *)p;
	size_t left = n * sizeof(*p), done = 0;

	while (left > 0) {
		ssize_t w = write(rec->fd, buf + done, left);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0)
			break;
		done += (size_t)w;
		left -= (size_t)w;
	}
	uint64_t whole = done / sizeof(*p);
	if (done % sizeof(*p) != 0) {
		uint64_t keep = rec->file_bytes + whole * sizeof(*p);
		if (ftruncate(rec->fd, (off_t)keep) != 0 || lseek(rec->fd, (off_t)keep, SEEK_SET) < 0)
			whole = 0; /* cannot cut it back: count nothing more as written */
	}
	rec->file_bytes += whole * sizeof(*p);
	return whole;
}

/* Write whatever the ring holds. The writer thread only. */
static void drain(struct recorder *rec)
{
	const struct rec_sample *p;
	uint64_t n;

	while ((n = rec_ring_peek(&rec->ring, &p)) > 0) {
		uint64_t have = atomic_load_explicit(&rec->written, memory_order_relaxed);
		uint64_t take = have + n > rec->max_samples ? rec->max_samples - have : n;
		uint64_t w = take ? write_samples(rec, p, take) : 0;
		if (take < n) /* the size limit: the rest is counted, not written */
			atomic_fetch_add_explicit(&rec->over_limit, n - take, memory_order_relaxed);
		if (w > 0) {
			if (atomic_load_explicit(&rec->written, memory_order_relaxed) == 0)
				atomic_store_explicit(&rec->first_cycle, p[0].cycle,
						      memory_order_relaxed);
			atomic_store_explicit(&rec->last_cycle, p[w - 1].cycle, memory_order_relaxed);
			atomic_fetch_add_explicit(&rec->written, w, memory_order_relaxed);
		}
		if (w < take)
			atomic_fetch_add_explicit(&rec->write_errors, take - w, memory_order_relaxed);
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
	drain(rec); /* recorder_stop made sure no push is still to commit */
	return NULL;
}

/* mkdir -p dir (0755). */
static int make_dirs(const char *dir)
{
	char buf[256];
	size_t n = strlen(dir);

	if (n == 0 || n >= sizeof(buf))
		return -1;
	memcpy(buf, dir, n + 1);
	for (size_t i = 1; i <= n; i++) {
		if (buf[i] != '/' && buf[i] != '\0')
			continue;
		char c = buf[i];
		buf[i] = '\0';
		if (mkdir(buf, 0755) != 0 && errno != EEXIST)
			return -1;
		buf[i] = c;
	}
	return 0;
}

/* Open name's directory under dirfd, one component at a time, none a symlink; the last
 * component's name into *leaf. -1 and err when a component is empty, ".", "..", or not a
 * plain directory. */
static int open_parent(int dirfd, const char *name, const char **leaf, char *err, size_t errlen)
{
	int cur = dup(dirfd);
	const char *p = name;

	for (;;) {
		const char *slash = strchr(p, '/');
		size_t len = slash ? (size_t)(slash - p) : strlen(p);
		char comp[256];
		if (len == 0 || len >= sizeof(comp) || (len == 1 && p[0] == '.') ||
		    (len == 2 && p[0] == '.' && p[1] == '.')) {
			snprintf(err, errlen, "'%.64s': empty, '.' and '..' are not file names here",
				 name);
			close(cur);
			return -1;
		}
		if (!slash) {
			*leaf = p;
			return cur;
		}
		memcpy(comp, p, len);
		comp[len] = '\0';
		int next = openat(cur, comp, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
		if (next < 0) {
			snprintf(err, errlen, "'%.64s': %s is not a directory of the record directory "
					      "(%s; symlinks are not followed)",
				 name, comp, strerror(errno));
			close(cur);
			return -1;
		}
		close(cur);
		cur = next;
		p = slash + 1;
	}
}

static int start_locked(struct recorder *rec, const char *dir, const char *name,
			uint64_t max_bytes, const struct recorder_header *h, char *err, size_t errlen);

int recorder_start(struct recorder *rec, const char *dir, const char *name, uint64_t max_bytes,
	      const struct recorder_header *h, char *err, size_t errlen)
{
	pthread_mutex_lock(&rec->lock);
	int rc = start_locked(rec, dir, name, max_bytes, h, err, errlen);
	pthread_mutex_unlock(&rec->lock);
	return rc;
}

static int start_locked(struct recorder *rec, const char *dir, const char *name,
			uint64_t max_bytes, const struct recorder_header *h, char *err, size_t errlen)
{
	const uint64_t sample = sizeof(struct rec_sample);
	char dir_clean[256];
	const char *rel = name, *leaf = NULL;
	size_t dn = strlen(dir);

	if (rec->thread_started) {
		snprintf(err, errlen, "already recording to %s", rec->path);
		return MAGLEV_EBUSY;
	}
	while (dn > 1 && dir[dn - 1] == '/')
		dn--;
	if (dn == 0 || dir[0] != '/' || dn >= sizeof(dir_clean)) {
		snprintf(err, errlen, "the record directory must be an absolute path (of under %zu "
				      "characters)", sizeof(dir_clean));
		return MAGLEV_EINVAL;
	}
	memcpy(dir_clean, dir, dn);
	dir_clean[dn] = '\0';
	if (strstr(dir_clean, "//") || strstr(dir_clean, "/./") || strstr(dir_clean, "/../") ||
	    (dn >= 2 && !strcmp(dir_clean + dn - 2, "/.")) ||
	    (dn >= 3 && !strcmp(dir_clean + dn - 3, "/.."))) {
		snprintf(err, errlen, "the record directory %s: no '.', '..' or empty components",
			 dir_clean);
		return MAGLEV_EINVAL;
	}
	if (strlen(name) + dn + 2 > sizeof(rec->path)) {
		snprintf(err, errlen, "the path is longer than %zu characters", sizeof(rec->path) - 1);
		return MAGLEV_ERANGE;
	}
	if (name[0] == '/') { /* absolute: only inside the record directory */
		if (strncmp(name, dir_clean, dn) != 0 || name[dn] != '/') {
			snprintf(err, errlen, "'%.64s' is outside the record directory %s: give a "
					      "name relative to it", name, dir_clean);
			return MAGLEV_EINVAL;
		}
		rel = name + dn + 1;
	}
	if (make_dirs(dir_clean) != 0) {
		snprintf(err, errlen, "cannot create the record directory %s: %s", dir_clean,
			 strerror(errno));
		return MAGLEV_ESYS;
	}
	int dfd = open(dir_clean, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
	if (dfd < 0) {
		snprintf(err, errlen, "cannot open the record directory %s: %s", dir_clean,
			 strerror(errno));
		return MAGLEV_ESYS;
	}
	int pfd = open_parent(dfd, rel, &leaf, err, errlen);
	close(dfd);
	if (pfd < 0)
		return MAGLEV_EINVAL;
	/* room for the header and a second of samples, at least */
	struct statvfs vfs;
	uint64_t need = sizeof(*h) + (uint64_t)(h->rate_hz > 0 ? h->rate_hz : 1) * sample;
	if (fstatvfs(pfd, &vfs) == 0 && (uint64_t)vfs.f_bavail * vfs.f_frsize < need) {
		snprintf(err, errlen, "only %llu kB free in %s: a second of recording takes %llu kB",
			 (unsigned long long)((uint64_t)vfs.f_bavail * vfs.f_frsize / 1024), dir_clean,
			 (unsigned long long)(need / 1024));
		close(pfd);
		return MAGLEV_ESYS;
	}
	if (max_bytes < sizeof(*h) + sample) {
		snprintf(err, errlen, "a size limit of %llu bytes holds no sample",
			 (unsigned long long)max_bytes);
		close(pfd);
		return MAGLEV_EINVAL;
	}
	/* a new plain file, never over an existing one, never through a symlink */
	int fd = openat(pfd, leaf, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
	int open_errno = errno;
	close(pfd);
	/* (it fits: the length was checked above) */
	if (snprintf(rec->path, sizeof(rec->path), "%s/%s", dir_clean, rel) >= (int)sizeof(rec->path))
		rec->path[sizeof(rec->path) - 1] = '\0';
	if (fd < 0) {
		snprintf(err, errlen, "cannot create %s: %s", rec->path, strerror(open_errno));
		rec->path[0] = '\0';
		return MAGLEV_ESYS;
	}
	if (write(fd, h, sizeof(*h)) != (ssize_t)sizeof(*h)) {
		snprintf(err, errlen, "cannot write %s: %s", rec->path, strerror(errno));
		close(fd);
		unlinkat(AT_FDCWD, rec->path, 0);
		rec->path[0] = '\0';
		return MAGLEV_ESYS;
	}
	rec->fd = fd;
	rec->file_bytes = sizeof(*h);
	rec->max_samples = (max_bytes - sizeof(*h)) / sample;
	atomic_store(&rec->written, 0);
	atomic_store(&rec->first_cycle, 0);
	atomic_store(&rec->last_cycle, 0);
	atomic_store(&rec->write_errors, 0);
	atomic_store(&rec->over_limit, 0);
	atomic_store(&rec->ring.dropped, 0); /* the producer is disabled: nobody counts now */
	atomic_store(&rec->stop, false);
	if (pthread_create(&rec->thread, NULL, writer, rec) != 0) {
		snprintf(err, errlen, "cannot start the recorder's writer thread");
		close(fd);
		rec->fd = -1;
		unlink(rec->path); /* a failed start leaves nothing behind */
		rec->path[0] = '\0';
		return MAGLEV_ESYS;
	}
	pthread_setname_np(rec->thread, "maglev_rec");
	rec->thread_started = true;
	atomic_store(&rec->ring.enabled, true);
	return 0;
}

int recorder_stop(struct recorder *rec, struct recorder_stats *out)
{
	const struct timespec nap = {0, 50000};
	int rc = 0;

	pthread_mutex_lock(&rec->lock);
	if (rec->thread_started) {
		atomic_store(&rec->ring.enabled, false);
		while (atomic_load(&rec->ring.in_push)) /* a push between check and commit */
			nanosleep(&nap, NULL);
		atomic_store(&rec->stop, true);
		pthread_join(rec->thread, NULL);
		rec->thread_started = false;
		if (fsync(rec->fd) != 0 && errno != EINVAL)
			rc = MAGLEV_ESYS; /* the samples counted were written; the disk said no */
		if (close(rec->fd) != 0)
			rc = MAGLEV_ESYS;
		rec->fd = -1;
	}
	pthread_mutex_unlock(&rec->lock);
	if (out)
		recorder_get_stats(rec, out);
	return rc;
}

void recorder_get_stats(struct recorder *rec, struct recorder_stats *out)
{
	memset(out, 0, sizeof(*out));
	pthread_mutex_lock(&rec->lock);
	out->active = rec->thread_started;
	out->written = atomic_load_explicit(&rec->written, memory_order_relaxed);
	out->dropped = atomic_load_explicit(&rec->ring.dropped, memory_order_relaxed);
	out->first_cycle = atomic_load_explicit(&rec->first_cycle, memory_order_relaxed);
	out->last_cycle = atomic_load_explicit(&rec->last_cycle, memory_order_relaxed);
	out->write_errors = atomic_load_explicit(&rec->write_errors, memory_order_relaxed);
	out->over_limit = atomic_load_explicit(&rec->over_limit, memory_order_relaxed);
	snprintf(out->path, sizeof(out->path), "%s", rec->path);
	pthread_mutex_unlock(&rec->lock);
}
