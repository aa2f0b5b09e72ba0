/* common.c - error texts and axis names (see common.h). */
#include "maglev/common.h"

#include <stdarg.h>
#include <stdio.h>

const char *maglev_strerror(int err)
{
	switch (err) {
	case MAGLEV_OK:
		return "success";
	case MAGLEV_EINVAL:
		return "invalid argument or configuration";
	case MAGLEV_ERANGE:
		return "value out of range";
	case MAGLEV_ENOENT:
		return "required item missing";
	case MAGLEV_ESINGULAR:
		return "singular matrix";
	case MAGLEV_EIO:
		return "backend input/output error";
	case MAGLEV_ESYS:
		return "operating-system call failed";
	case MAGLEV_EBUSY:
		return "already running";
	case MAGLEV_ENOTSUP:
		return "not supported";
	case MAGLEV_ETIMEDOUT:
		return "timed out";
	case MAGLEV_ECANCELED:
		return "canceled";
	default:
		return "unknown error";
	}
}

const char *maglev_axis_name(int axis)
{
	static const char *const names[AX_COUNT] = {"x", "y", "z", "roll", "pitch", "yaw"};

	return (axis >= 0 && axis < AX_COUNT) ? names[axis] : "?";
}

int maglev_errf(char *err, size_t errlen, int code, const char *fmt, ...)
{
	va_list ap;

	if (err && errlen) {
		va_start(ap, fmt);
		vsnprintf(err, errlen, fmt, ap);
		va_end(ap);
	}
	return code;
}
