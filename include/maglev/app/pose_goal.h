/* pose_goal.h - a pose goal from outside (the pose_goal topic, a MoveTo) as the core's goal:
 * the checks before the frame transform and those after it, which the node runs around
 * tf2. No ROS: the node converts the message and transforms it; these decide whether the
 * goal is taken and say why not. Not for the cycle (they format text).
 */
#ifndef MAGLEV_APP_POSE_GOAL_H
#define MAGLEV_APP_POSE_GOAL_H

#include <stdbool.h>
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
 * characters (a ROS string's length) that is neither empty, nor longer than
 * POSE_GOAL_FRAME_MAX, nor holding a NUL (C would read a shorter name: "maglev_base\0x"
 * as the base frame). 0 and the quaternion normalised in unit_xyzw, or a negative code
 * with why. */
int pose_goal_check(const double p_m[3], const double quat_xyzw[4], double quat_tolerance,
		    const char *frame, size_t frame_len, double unit_xyzw[4], char *why,
		    size_t whylen);

/* The frame a checked goal is looked up in: frame without a leading '/' (tf2's names
 * have none). True when that is base (the goal needs no transform). */
bool pose_goal_frame(const char *frame, const char *base, const char **name);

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
