/* ctl_external.h - the external controller: a plug-in (ctl_plugin.h) whose commands come
 * from outside the process's real-time part, for research code at up to a few hundred Hz
 * (the node feeds it from a ROS topic). Each cycle in hold it applies the latest command:
 * a wrench on top of the bias, or every coil's current. A command is good for deadline_s
 * of loop time from the cycle that first saw it; when none is newer by then (none came
 * since it took over, or they stopped), it gives up as stale (CTL_PLUGIN_RC_STALE) and the
 * bench takes over and holds. A command posted before it took over is never applied. Until its first command it asks what the bench's own law
 * asks (so the take-over is bumpless both ways). Everything the bench enforces on a
 * plug-in (current limits, authority, envelope) applies to it the same.
 */
#ifndef MAGLEV_CTL_EXTERNAL_H
#define MAGLEV_CTL_EXTERNAL_H

#include "maglev/ctl_plugin.h"
#include "maglev/mbox.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CTL_EXTERNAL_NAME "external"

/* One command from outside. */
struct ctl_external_cmd {
	int32_t kind;                          /* enum ctl_plugin_output_kind */
	int32_t n_coils;                       /* CTL_PLUGIN_CURRENTS: the rig's count */
	double wrench[AX_COUNT];               /* N, N m: the coils' wrench on top of the bias */
	double current_a[MAGLEV_MAX_COILS];
	uint32_t seq;                          /* (set by ctl_external_post) */
};

struct ctl_external {
	struct mbox box;                       /* struct ctl_external_cmd, from the poster */
	uint32_t posted;                       /* the poster's: commands posted */
	int n_coils;                           /* the rig's (init) */
	double deadline_s;                     /* external/deadline_s */
	/* the cycle's */
	struct ctl_external_cmd cmd;
	bool have;                             /* a command since start() */
	uint32_t seen;
	double fresh_t_s;                      /* loop time of the latest command's first cycle */
	double start_t_s;
};

/* The ops ("external", state struct ctl_external). Its parameter: external/deadline_s
 * (default 0.05 s; within [2 periods, 1 s]). */
const struct ctl_plugin_ops *ctl_external_ops(void);

/* Post a command (the one poster thread; any time, also before it is selected). 0, or
 * MAGLEV_EINVAL and why, nothing posted: a kind that is neither, a number that is not
 * finite, currents for another number of coils. (Currents beyond their limits are posted:
 * the bench clamps and counts them.) */
int ctl_external_post(struct ctl_external *x, struct ctl_external_cmd *cmd, char *err,
		      size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
