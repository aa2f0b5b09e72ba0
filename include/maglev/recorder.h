/* recorder.h - the full-rate recorder: the loop pushes every cycle's sample (rec_ring.h)
 * while a recording runs; a writer thread of the recorder's own drains the ring into a
 * file every few milliseconds. Start, stop and the statistics are for a non-real-time
 * thread (the node's services). tools: maglev_rec2csv converts a file to CSV.
 *
 * File: a struct recorder_header, then struct rec_sample after struct rec_sample, as they are
 * in memory (little-endian; the header gives their sizes, so a reader checks them).
 */
#ifndef MAGLEV_RECORDER_H
#define MAGLEV_RECORDER_H

#include <stddef.h>
#include <stdint.h>

#include "maglev/rig.h"

struct rec_ring; /* rec_ring.h (C11 atomics: the C++ node includes this header only) */

#define REC_MAGIC "MGLVREC"  /* 8 bytes with its NUL */
#define REC_VERSION 2
#define REC_NAME_LEN 32

struct recorder_header {
	char magic[8];
	uint32_t version;
	uint32_t header_bytes, sample_bytes;
	uint32_t n_coils, n_sensors;
	uint32_t max_coils, max_sensors; /* the array sizes in a sample */
	uint32_t reserved;
	double rate_hz;
	double start_unix_s;             /* wall clock when the recording started */
	double inertia[AX_COUNT];        /* the platform's mass (kg) and inertia (kg m^2) */
	char coil_names[MAGLEV_MAX_COILS][REC_NAME_LEN];
	char sensor_names[MAGLEV_MAX_SENSORS][REC_NAME_LEN];
};

struct recorder_stats {
	int active;
	uint64_t written;               /* samples in the file */
	uint64_t dropped;               /* samples that found the ring full */
	uint64_t first_cycle, last_cycle; /* of the samples written (0, 0 when none) */
	uint64_t write_errors;          /* failed writes (a full disk); those samples are lost */
	uint64_t over_limit;            /* samples past the size limit, not written */
	char path[256];
};

struct recorder;

/* A recorder whose ring holds capacity samples (rounded up to a power of two). Start-up:
 * it allocates. */
int recorder_create(struct recorder **out, uint64_t capacity, char *err, size_t errlen);
void recorder_destroy(struct recorder *rec);

/* The ring the loop pushes into (loop_parts.rec). */
struct rec_ring *recorder_ring(struct recorder *rec);

/* The header for the package's rig at the loop's rate. */
void recorder_header_init(struct recorder_header *h, const struct rig *rig, double rate_hz);

/* Create name, a new plain file in the record directory dir (an absolute path, created
 * with its parents when missing), write the header, start the writer, enable the ring.
 * name is relative to dir (an absolute one only when inside it); its components are
 * opened from dir's descriptor one by one: none may be empty, "." or "..", or a symlink
 * (O_NOFOLLOW), and the file must not exist (O_EXCL). The file holds at most max_bytes
 * (samples past it are counted in over_limit); a directory without room for a second of
 * samples is refused. MAGLEV_EBUSY while a recording runs; MAGLEV_EINVAL for a name or
 * directory refused, MAGLEV_ESYS when the file cannot be written; err says why. Writes
 * are of whole samples: after a full disk the file ends at the last whole one, and
 * `written` is what it holds. */
int recorder_start(struct recorder *rec, const char *dir, const char *name, uint64_t max_bytes,
	      const struct recorder_header *h, char *err, size_t errlen);

/* Disable the ring, wait for a push under way, write what is left, close the file.
 * The recording's statistics in *out (may be NULL). */
int recorder_stop(struct recorder *rec, struct recorder_stats *out);

/* The statistics so far (of the running recording, or the last one). */
void recorder_get_stats(struct recorder *rec, struct recorder_stats *out);

#endif
