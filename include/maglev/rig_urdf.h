/* rig_urdf.h - the URDF side of the rig description: reads the URDF with urdfdom (no ROS
 * needed) into the named frames and platform inertia that rig_build() takes.
 *
 * Every link below maglev_base or maglev_platform through fixed joints becomes a rig_frame
 * expressed in that body; maglev_platform must hang from maglev_base by a floating joint
 * and carry the inertial. C-callable; implemented in C++ (src/urdf/rig_urdf.cpp).
 * Start-up only.
 */
#ifndef MAGLEV_RIG_URDF_H
#define MAGLEV_RIG_URDF_H

#include "maglev/rig.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RIG_URDF_MAX_FRAMES 128

/* Parse URDF text. On success *n_frames frames are filled (at most max_frames). */
int rig_urdf_parse(const char *xml, struct rig_frame *frames, int max_frames, int *n_frames,
		   struct rig_body *body, char *err, size_t errlen);

/* Parse URDF text whose every link name starts with prefix (e.g. "bench_a/": two benches in
 * one ROS graph); the frames are named without it. "" is rig_urdf_parse(). */
int rig_urdf_parse_prefixed(const char *xml, const char *prefix, struct rig_frame *frames,
			    int max_frames, int *n_frames, struct rig_body *body, char *err,
			    size_t errlen);

/* Same, from a file. */
int rig_urdf_parse_file(const char *path, struct rig_frame *frames, int max_frames,
			int *n_frames, struct rig_body *body, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
