/* inject.h - a fault injection into the simulated rig, and what it did in words: the
 * sensors and amplifiers it affects, by name. No ROS: the node converts the service's
 * request into a struct sim_faults, posts it (inject_post) and answers with its text.
 */
#ifndef MAGLEV_APP_INJECT_H
#define MAGLEV_APP_INJECT_H

#include <stdbool.h>
#include <stddef.h>

#include "maglev/app/bench.h"
#include "maglev/hw_sim.h"
#include "maglev/rig.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Room for every sensor and coil named in every list: each of the seven lists names at
 * most MAGLEV_MAX_COILS (>= MAGLEV_MAX_SENSORS) names of MAGLEV_NAME_LEN, with ", "
 * between them, plus the words and the numbers (under 400 characters). */
#define INJECT_MESSAGE_MAX (7 * MAGLEV_MAX_COILS * (MAGLEV_NAME_LEN + 2) + 512)

/* "silent sensors: a, b; noisy sensors (x3.000000): c; ..." for f on rig (the sensors'
 * and coils' names), or "no fault injected: every sensor answers". True when f injects
 * anything. */
bool inject_describe(const struct sim_faults *f, const struct rig *rig, char *buf,
		     size_t len);

/* Post f to b's simulated rig (bench_sim_faults), a noise factor of 1 where no sensor is
 * noisy (the request's field is then not a factor). 0: f as posted, msg inject_describe's
 * text, *any whether it injects anything. Negative, nothing changed, msg why: another
 * backend (its words name the emulator's options), or f not within the rig. */
int inject_post(struct bench *b, struct sim_faults *f, bool *any, char *msg, size_t len);

#ifdef __cplusplus
}
#endif

#endif
