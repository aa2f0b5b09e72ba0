/* recording.h - the node's full-rate recordings: the name a recording gets, its ring's
 * size, its start and its close, and what each tells the client. No ROS: the recorder
 * (recorder.h) opens, writes and closes the file; the node calls these and says their text.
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

/* The recorder's ring for buffer_s of samples at rate_hz, allocated at start-up (the loop
 * fills it only while a recording runs). 0, or a negative code and why in err. */
int recording_open(struct recorder **rec, double buffer_s, double rate_hz, char *err,
		   size_t errlen);

/* Start recording into dir under a client's name (recording_name; its clock: now, and
 * start_unix_s for the header), every cycle at rate_hz of the rig, at most max_mb MB.
 * 0 and recording_started's text in msg; or a negative code and why ("not recording: ..."),
 * and nothing was written anywhere. */
int recording_begin(struct recorder *rec, const struct rig *rig, double rate_hz,
		    const char *dir, const char *name_in, size_t name_len, time_t now,
		    double start_unix_s, double max_mb, char *msg, size_t msglen);

/* Stop a recording that runs and free rec (NULL: nothing to do). True when one was open,
 * and then msg: "recording closed: <path>, N samples, N dropped". */
bool recording_close(struct recorder *rec, char *msg, size_t msglen);

#ifdef __cplusplus
}
#endif

#endif
