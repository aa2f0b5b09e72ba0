/* recording.h - the node's full-rate recordings in words: the name a recording gets, and
 * what its start and stop tell the client. No ROS and no file: the recorder
 * (recorder.h) opens, writes and closes; the node calls these around it.
 */
#ifndef MAGLEV_APP_RECORDING_H
#define MAGLEV_APP_RECORDING_H

#include <stdbool.h>
#include <stddef.h>
#include <time.h>

#include "maglev/recorder.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RECORDING_NAME_MAX 255      /* a client's name, characters */
#define RECORDING_MESSAGE_MAX 640

/* A recording's name from a client's name_in of name_len characters (a ROS string's
 * length), relative to the record directory (recorder_start refuses the rest): at most
 * RECORDING_NAME_MAX characters, and "" gives maglev-<date>-<time>.rec at local time now.
 * 0 and the name in out (RECORDING_NAME_MAX + 1 bytes), or MAGLEV_ERANGE (too long) or
 * MAGLEV_EINVAL (a NUL within name_len) and why. */
int recording_name(const char *name_in, size_t name_len, time_t now, char *out,
		   size_t outlen, char *why, size_t whylen);

/* "recording every cycle (5000 Hz) to <path> (at most 4000 MB)" */
void recording_started(const char *path, double rate_hz, double max_mb, char *buf,
		       size_t len);

/* A stopped recording st (rc: recorder_stop's code) in words: its samples, cycles and losses.
 * True when something was lost or closing the file failed (worth a warning). */
bool recording_stopped(const struct recorder_stats *st, int rc, char *buf, size_t len);

#ifdef __cplusplus
}
#endif

#endif
