/* tuning.h - the controller's tuning from dynamic_reconfigure: the server shows its values
 * clamped to Controller.cfg's ranges, so a value configured (controller.yaml) outside them
 * cannot be shown as it is; it stays as configured and is never tuned. No ROS: the node
 * converts the server's Config into a struct ctl_tuning and posts the result (loop_tune).
 */
#ifndef MAGLEV_APP_TUNING_H
#define MAGLEV_APP_TUNING_H

#include <stdint.h>

#include "maglev/controller.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The keys (bit k: enum ctl_tuning_key k) whose value the server first showed (shown)
 * differs from the loop's configured one: those it cannot tune. */
uint32_t tuning_untunable(const struct ctl_tuning *shown, const struct ctl_tuning *configured);

/* A client's tuning t, for a loop of period dt_s configured with configured: the untunable
 * keys keep their configured values. 0, or MAGLEV_ERANGE when with those the tuning is not
 * within the safe bounds (ctl_tuning_check): only the configured out-of-range values are
 * off, and everything is to stay as it is. (With no untunable key the loop checks it.) */
int tuning_request(struct ctl_tuning *t, const struct ctl_tuning *configured,
		   uint32_t untunable, double dt_s);

#ifdef __cplusplus
}
#endif

#endif
