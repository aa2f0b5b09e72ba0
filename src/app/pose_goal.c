/* pose_goal.c - a pose goal's checks around the frame transform (see pose_goal.h). */
#include "maglev/app/pose_goal.h"

#include <math.h>
#include <string.h>

#include "maglev/controller.h"
#include "maglev/model.h"

int pose_goal_check(const double p_m[3], const double quat_xyzw[4], double quat_tolerance,
		    const char *frame, size_t frame_len, double unit_xyzw[4], char *why,
		    size_t whylen)
{
	int rc = ctl_goal_pose_check(p_m, quat_xyzw, quat_tolerance, why, whylen);

	if (rc)
		return rc;
	if (frame_len == 0)
		return maglev_errf(why, whylen, MAGLEV_EINVAL, "the goal has no frame_id");
	if (frame_len > POSE_GOAL_FRAME_MAX)
		return maglev_errf(why, whylen, MAGLEV_ERANGE,
				   "frame_id of %zu characters: longer than %d", frame_len,
				   POSE_GOAL_FRAME_MAX);
	if (memchr(frame, '\0', frame_len))
		return maglev_errf(why, whylen, MAGLEV_EINVAL, "frame_id holds a NUL character");
	const double n = sqrt(quat_xyzw[0] * quat_xyzw[0] + quat_xyzw[1] * quat_xyzw[1] +
			      quat_xyzw[2] * quat_xyzw[2] + quat_xyzw[3] * quat_xyzw[3]);
	for (int k = 0; k < 4; k++) /* (n is within quat_tolerance of 1: checked above) */
		unit_xyzw[k] = quat_xyzw[k] / n;
	return 0;
}

bool pose_goal_frame(const char *frame, const char *base, const char **name)
{
	*name = frame[0] == '/' ? frame + 1 : frame;
	return strcmp(*name, base) == 0;
}

int pose_goal_to_q(const struct bench *b, const double p_m[3], const double quat_xyzw[4],
		   double q[AX_COUNT], char *why, size_t whylen)
{
	const struct ctl_config *ctl = &b->cfg.ctl;
	int rc = ctl_goal_from_pose(ctl, p_m, quat_xyzw, q, why, whylen);
	int pad = 0;

	if (rc)
		return rc;
	const double gap = model_pad_gap_min_m(&b->cfg.rig, q, &pad);
	if (!(gap >= ctl->pad_clearance_m))
		return maglev_errf(why, whylen, MAGLEV_ERANGE,
				   "landing foot %d would be %.3f mm above its pad, closer than "
				   "pad_clearance_m (%.3f mm): low and tilted, a corner of the "
				   "platform reaches the pads",
				   pad + 1, gap * 1e3, ctl->pad_clearance_m * 1e3);
	return 0;
}
