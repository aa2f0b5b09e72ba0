/* heat_memory.h - the windings' heat across restarts of the bench on one real rig.
 *
 * The core's estimate of each coil's temperature (thermal.h) starts at rig/winding/start_c.
 * A rig's coils keep their heat when the server stops: restarted after an over-temperature
 * landing, the estimate would take 118 C coils for 25 C ones, and the thresholds that
 * protect them would be off by the difference. So the bench saves each coil's estimate
 * with the wall time while it runs and when it stops, and a bench that starts on the same
 * rig starts from the saved temperatures, cooled since then by each winding's own
 * Newton cooling, T = Ta + (T0 - Ta) exp(-t / (C R_th)) (winding.h): between the two runs
 * its coils carried no current (the server landed, or the amplifiers' watchdog switched
 * them off when it died). Never below rig/winding/start_c.
 *
 * What is saved errs hot: each coil's estimate plus what it gained since the last save
 * (the next period's heating, were the server to die before it saves again). A file that
 * is not one of these, or names no coil of this rig, is refused with the line: a start-up
 * error, with the hint to delete it when the coils are known to be cold.
 *
 * File: text, "maglev_bench coil temperatures 1", then "saved_unix_s T", then one line
 * per coil "NAME TEMP_C". Start-up and a non-real-time thread only.
 */
#ifndef MAGLEV_APP_HEAT_MEMORY_H
#define MAGLEV_APP_HEAT_MEMORY_H

#include <stddef.h>

#include "maglev/rig.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How often a running bench saves (s), and the largest file read (bytes). */
#define HEAT_MEMORY_PERIOD_S 0.1
#define HEAT_MEMORY_MAX_BYTES 16384

/* Read path for rig at now_unix_s into temp_c[] (one per coil). 0: read, each coil cooled
 * since the save (a coil the file does not name starts at start_c), note says from when;
 * 1: there is no such file (temp_c[] at start_c, note empty); < 0: a file that is not one
 * (err names the line). */
int heat_memory_load(const char *path, const struct rig *rig, double now_unix_s,
		     double temp_c[], char *note, size_t notelen, char *err, size_t errlen);

/* Write temp_c[] of rig's coils at now_unix_s to path (through path.tmp and a rename: a
 * reader never sees half a file). prev_c[]: the last save's (NULL: none); each coil is
 * saved at temp_c + max(0, temp_c - prev_c). 0, or < 0 with err. */
int heat_memory_save(const char *path, const struct rig *rig, const double temp_c[],
		     const double prev_c[], double now_unix_s, char *err, size_t errlen);

/* Each coil's temperature t_s after it was at from_c with no current (never below
 * start_c). */
double heat_memory_cooled_c(const struct rig *rig, int coil, double from_c, double t_s);

/* What a running bench keeps: its file, and the last save (the node, maglev_headless). */
struct bench;
struct maglev_snapshot;
struct heat_keeper {
	char path[256];             /* "": none kept */
	double prev_c[MAGLEV_MAX_COILS];
	bool have_prev;
	double next_save_s;         /* of now_s's clock */
	unsigned errors;            /* saves that failed */
};

/* Keep path ("" or NULL: nothing) for bench b: read it and start b's loop's estimate from
 * it (before the loop runs: loop_seed_coil_temps). 0, with note saying what was read (""
 * when there was no file yet); < 0 with err (a file that is not one, a path too long). */
int heat_keeper_open(struct heat_keeper *k, const char *path, struct bench *b,
		     double now_unix_s, char *note, size_t notelen, char *err, size_t errlen);

/* Save s's estimates when HEAT_MEMORY_PERIOD_S has passed since the last save (now_s, any
 * clock), or now when last (at shutdown, after the landing). 0: saved or not due; < 0 with
 * err: the save failed (each failure counted; the caller says so once). */
int heat_keeper_step(struct heat_keeper *k, const struct rig *rig,
		     const struct maglev_snapshot *s, double now_s, double now_unix_s, bool last,
		     char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
