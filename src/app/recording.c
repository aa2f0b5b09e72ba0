/* recording.c - the node's recordings (see recording.h). */
#define _POSIX_C_SOURCE 200809L /* localtime_r */
#include "maglev/app/recording.h"

#include <stdio.h>
#include <string.h>

#include "maglev/common.h"
#include "maglev/rig.h"

int recording_name(const char *name_in, size_t name_len, time_t now, char *out,
		   size_t outlen, char *why, size_t whylen)
{
	if (name_len > RECORDING_NAME_MAX)
		return maglev_errf(why, whylen, MAGLEV_ERANGE,
				   "not recording: a name of %zu characters (at most %d)", name_len,
				   RECORDING_NAME_MAX);
	if (memchr(name_in, '\0', name_len)) /* it would be cut there, silently */
		return maglev_errf(why, whylen, MAGLEV_EINVAL,
				   "not recording: the name holds a NUL character");
	if (name_len > 0) {
		snprintf(out, outlen, "%s", name_in);
		return 0;
	}
	struct tm local;
	if (!localtime_r(&now, &local) ||
	    strftime(out, outlen, "maglev-%Y%m%d-%H%M%S.rec", &local) == 0)
		snprintf(out, outlen, "maglev.rec");
	return 0;
}

void recording_started(const char *path, double rate_hz, double max_mb, char *buf,
		       size_t len)
{
	snprintf(buf, len, "recording every cycle (%d Hz) to %s (at most %lld MB)", (int)rate_hz,
		 path, (long long)max_mb);
}

bool recording_stopped(const struct recorder_stats *st, int rc, char *buf, size_t len)
{
	snprintf(buf, len,
		 "%s: %llu samples in the file, cycles %llu .. %llu, %llu dropped, %llu lost "
		 "to write errors (a full disk), %llu past the size limit%s",
		 st->path, (unsigned long long)st->written, (unsigned long long)st->first_cycle,
		 (unsigned long long)st->last_cycle, (unsigned long long)st->dropped,
		 (unsigned long long)st->write_errors, (unsigned long long)st->over_limit,
		 rc ? " (closing the file failed)" : "");
	return st->dropped || st->write_errors || st->over_limit || rc;
}

int recording_open(struct recorder **rec, double buffer_s, double rate_hz, char *err,
		   size_t errlen)
{
	return recorder_create(rec, (uint64_t)(buffer_s * rate_hz), err, errlen);
}

int recording_begin(struct recorder *rec, const struct rig *rig, double rate_hz,
		    const char *dir, const char *name_in, size_t name_len, time_t now,
		    double start_unix_s, double max_mb, char *msg, size_t msglen)
{
	char name[RECORDING_NAME_MAX + 1], err[320] = "";
	int rc = recording_name(name_in, name_len, now, name, sizeof(name), msg, msglen);
	if (rc)
		return rc;
	struct recorder_header h;
	recorder_header_init(&h, rig, rate_hz);
	h.start_unix_s = start_unix_s;
	rc = recorder_start(rec, dir, name, (uint64_t)(max_mb * 1e6), &h, err, sizeof(err));
	if (rc)
		return maglev_errf(msg, msglen, rc, "not recording: %s", err);
	struct recorder_stats st;
	recorder_get_stats(rec, &st);
	recording_started(st.path, rate_hz, max_mb, msg, msglen);
	return 0;
}

bool recording_close(struct recorder *rec, char *msg, size_t msglen)
{
	if (msglen)
		msg[0] = '\0';
	if (!rec)
		return false;
	struct recorder_stats st;
	recorder_get_stats(rec, &st);
	const bool was_recording = st.active;
	recorder_stop(rec, &st);
	if (was_recording)
		snprintf(msg, msglen, "recording closed: %s, %llu samples, %llu dropped", st.path,
			 (unsigned long long)st.written, (unsigned long long)st.dropped);
	recorder_destroy(rec);
	return was_recording;
}
