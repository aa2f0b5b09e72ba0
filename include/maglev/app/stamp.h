/* stamp.h - the stamps of the platform's tf frame: never the same twice (tf2 drops a
 * transform whose stamp it has, TF_REPEATED_DATA), yet following a clock that jumped back
 * (wall time set back, a /clock restarted), or one stray /clock far ahead would stamp
 * every transform after it with its time. Explicit time in nanoseconds, no clock.
 */
#ifndef MAGLEV_APP_STAMP_H
#define MAGLEV_APP_STAMP_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define STAMP_STEP_NS 1000ull             /* after a stamp the clock did not pass */
#define STAMP_JUMP_BACK_NS 1000000000ull  /* a clock this far behind the last stamp jumped */
/* the last stamp a ros::Time holds (32-bit seconds) */
#define STAMP_MAX_NS (4294967295ull * 1000000000ull + 999999999ull)

/* Zeroed: no stamp yet. */
struct stamp_guard {
	uint64_t last_ns;
};

/* The stamp for a transform sent at now_ns: now_ns when it is after the last stamp, else
 * STAMP_STEP_NS after the last; a clock more than STAMP_JUMP_BACK_NS behind the last stamp
 * starts the guard again from now_ns, and *jumped_back_ns says by how much (else 0). No
 * stamp is past STAMP_MAX_NS (a clock there gives that stamp, not one wrapped to 0). */
uint64_t stamp_next(struct stamp_guard *g, uint64_t now_ns, uint64_t *jumped_back_ns);

#ifdef __cplusplus
}
#endif

#endif
