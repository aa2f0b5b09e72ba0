/* common.h - sizes, axis names and error codes shared by every module of the core.
 *
 * The core is plain C11 with no ROS dependency. Every quantity is SI and carries its unit
 * in its name (current_a, force_n, gap_m, dt_s). Commands return 0 or a negative MAGLEV_E*
 * code; maglev_strerror() turns a code into a static string.
 */
#ifndef MAGLEV_COMMON_H
#define MAGLEV_COMMON_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Fixed capacities: state that the cycle touches lives in fixed-size arrays sized here,
 * filled at configuration; nothing is allocated once the loop runs. */
#define MAGLEV_MAX_COILS 16
#define MAGLEV_MAX_SENSORS 16
#define MAGLEV_MAX_PADS 8
#define MAGLEV_NAME_LEN 32

/* Generalised coordinates of the platform, in the paper's order (PAPER_NOTES.md):
 * X, Y, Z translations of the platform centre in maglev_base, then psi about x, phi about
 * y and theta about z, with R = Rz(theta) Ry(phi) Rx(psi). */
enum maglev_axis {
	AX_X = 0,
	AX_Y,
	AX_Z,
	AX_PSI,
	AX_PHI,
	AX_THETA,
	AX_COUNT
};

enum maglev_err {
	MAGLEV_OK = 0,
	MAGLEV_EINVAL = -1,   /* an argument or configuration value is invalid */
	MAGLEV_ERANGE = -2,   /* a value is outside its permitted range */
	MAGLEV_ENOENT = -3,   /* a required item (frame, parameter) is missing */
	MAGLEV_ESINGULAR = -4, /* a matrix that must be invertible is not */
	MAGLEV_EIO = -5,      /* a backend failed to read or write */
	MAGLEV_ESYS = -6,     /* an operating-system call failed (errno is kept) */
	MAGLEV_EBUSY = -7,    /* the object is already running */
	MAGLEV_ENOTSUP = -8,  /* not supported by this backend or build */
	MAGLEV_ETIMEDOUT = -9, /* what was waited for did not happen in time */
	MAGLEV_ECANCELED = -10, /* the caller ended it (an abort) */
};

/* A static, human-readable text for an error code. Any thread. */
const char *maglev_strerror(int err);

/* Write a formatted reason into err (errlen bytes; err may be NULL) and return code.
 * Start-up only (it formats with vsnprintf). */
int maglev_errf(char *err, size_t errlen, int code, const char *fmt, ...)
	__attribute__((format(printf, 4, 5)));

/* Axis name for messages ("x", "psi", ...). Any thread. */
const char *maglev_axis_name(int axis);

#define MAGLEV_PI 3.14159265358979323846

#define MAGLEV_ARRAY_SIZE(a) (sizeof(a) / sizeof((a)[0]))

/* container_of: reach a backend's own state from its embedded struct hw (Klipper style). */
#define maglev_container_of(ptr, type, member) \
	((type *)(void *)((char *)(ptr) - offsetof(type, member)))

#endif
