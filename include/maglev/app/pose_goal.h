/* pose_goal.h - a pose goal from outside (the pose_goal topic, a MoveTo) as the core's goal:
 * the checks before the frame transform and those after it, which the node runs around
 * tf2. No ROS: the node converts the message and transforms it; these decide whether the
 * goal is taken and say why not. Not for the cycle (they format text).
 */
#ifndef MAGLEV_APP_POSE_GOAL_H
#define MAGLEV_APP_POSE_GOAL_H

#include <stddef.h>

#include "maglev/app/bench.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A frame name from a client is bounded before anything looks it up (tf2 would search
 * and quote the whole of it). */
#define POSE_GOAL_FRAME_MAX 256
#define POSE_GOAL_WHY_MAX 200

/* Before the transform: position p_m and quaternion (x y z w) finite, the quaternion's
 * length within quat_tolerance of 1 (ctl_goal_pose_check), and a frame name of frame_len
 * characters (a ROS string's length) that is neither empty nor longer than
 * POSE_GOAL_FRAME_MAX. 0, or a negative code with why. */
int pose_goal_check(const double p_m[3], const double quat_xyzw[4], double quat_tolerance,
		    size_t frame_len, char *why, size_t whylen);

/* After the transform into the base frame: the core's goal q from the pose
 * (ctl_goal_from_pose: inside the workspace), whose landing feet are all at least the
 * controller's pad_clearance_m above their pads (low and tilted, a corner reaches them).
 * 0 and q, or a negative code with why. */
int pose_goal_to_q(const struct bench *b, const double p_m[3], const double quat_xyzw[4],
		   double q[AX_COUNT], char *why, size_t whylen);

#ifdef __cplusplus
}
#endif

#endif
