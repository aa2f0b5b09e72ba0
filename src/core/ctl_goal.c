/* ctl_goal.c - the checks of goals from outside: finite, a unit quaternion, inside the
 * workspace (controller.h). ctl_goal_check() also runs in the cycle (a goal is checked
 * again when the loop takes it); the other two format their reasons and are for the node. */
#include "maglev/controller.h"

#include <math.h>
#include <stdbool.h>

#include "maglev/linalg.h"

int ctl_goal_check(const struct ctl_config *cfg, const double goal[AX_COUNT], int *bad_axis)
{
	for (int a = 0; a < AX_COUNT; a++) {
		double lim = a < 3 ? cfg->workspace_trans_m : cfg->workspace_rot_rad;
		if (!isfinite(goal[a]) || fabs(goal[a]) > lim * (1.0 + 1e-9)) {
			if (bad_axis)
				*bad_axis = a;
			return MAGLEV_ERANGE;
		}
	}
	return 0;
}

int ctl_goal_pose_check(const double p_m[3], const double quat_xyzw[4], double quat_tolerance,
		   char *why, size_t whylen)
{
	if (!isfinite(p_m[0]) || !isfinite(p_m[1]) || !isfinite(p_m[2]))
		return maglev_errf(why, whylen, MAGLEV_EINVAL,
				   "the position has a NaN or infinite value");
	for (int k = 0; k < 4; k++)
		if (!isfinite(quat_xyzw[k]))
			return maglev_errf(why, whylen, MAGLEV_EINVAL,
					   "the orientation has a NaN or infinite value");
	const double qn = sqrt(quat_xyzw[0] * quat_xyzw[0] + quat_xyzw[1] * quat_xyzw[1] +
			       quat_xyzw[2] * quat_xyzw[2] + quat_xyzw[3] * quat_xyzw[3]);
	if (!(fabs(qn - 1.0) <= quat_tolerance)) /* (an infinite square sum: not within) */
		return maglev_errf(why, whylen, MAGLEV_EINVAL,
				   "the orientation quaternion has length %.6g, not 1 (tolerance "
				   "%.3g)",
				   qn, quat_tolerance);
	return 0;
}

int ctl_goal_from_pose(const struct ctl_config *cfg, const double p_m[3],
		       const double quat_xyzw[4], double q[AX_COUNT], char *why, size_t whylen)
{
	int rc = ctl_goal_pose_check(p_m, quat_xyzw, 0.5, why, whylen); /* a transform keeps |q| */
	if (rc)
		return rc;
	const double qn = sqrt(quat_xyzw[0] * quat_xyzw[0] + quat_xyzw[1] * quat_xyzw[1] +
			       quat_xyzw[2] * quat_xyzw[2] + quat_xyzw[3] * quat_xyzw[3]);
	const double u[4] = {quat_xyzw[0] / qn, quat_xyzw[1] / qn, quat_xyzw[2] / qn,
			     quat_xyzw[3] / qn};
	q[AX_X] = p_m[0];
	q[AX_Y] = p_m[1];
	q[AX_Z] = p_m[2];
	la_quat_to_angles(u, &q[AX_PSI], &q[AX_PHI], &q[AX_THETA]);
	int bad = 0;
	if (ctl_goal_check(cfg, q, &bad) != 0) {
		const bool trans = bad < 3;
		const double lim = trans ? cfg->workspace_trans_m : cfg->workspace_rot_rad;
		const double k = trans ? 1e3 : 180.0 / MAGLEV_PI;
		return maglev_errf(why, whylen, MAGLEV_ERANGE,
				   trans ? "outside the workspace: %s = %.4g mm (limit +-%.4g mm)"
					 : "outside the workspace: %s = %.4g deg (limit +-%.4g deg)",
				   maglev_axis_name(bad), q[bad] * k, lim * k);
	}
	return 0;
}
