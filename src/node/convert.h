// convert.h - the node's conversions between ROS and the C structs: a parameter source over
// ROS parameters, poses, a client's strings, the controller's tuning.
#ifndef MAGLEV_CONVERT_H
#define MAGLEV_CONVERT_H

#include <cstddef>
#include <cstdint>
#include <string>

#include <diagnostic_updater/DiagnosticStatusWrapper.h>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Vector3.h>
#include <geometry_msgs/Wrench.h>
#include <std_msgs/ColorRGBA.h>
#include <ros/ros.h>

#include "maglev_bench/ControllerConfig.h"

extern "C" {
#include "maglev/common.h"
#include "maglev/app/health.h"
#include "maglev/controller.h"
}

namespace maglev {

// struct param_source over ROS parameters below a node handle's namespace (ctx: the
// ros::NodeHandle)
int ros_get(void *ctx, const char *key, double *out);
int ros_get_str(void *ctx, const char *key, char *buf, size_t buflen);
int ros_get_list(void *ctx, const char *key, double *out, int max, int *n);

geometry_msgs::Pose to_pose(const double q[AX_COUNT]);
geometry_msgs::Point to_point(const double p[3]);
geometry_msgs::Vector3 to_vector3(const double v[3]);
// force (N) then torque (N m), as the core's AX_* order has them
geometry_msgs::Wrench to_wrench(const double w[AX_COUNT]);
geometry_msgs::Quaternion to_quat(const double xyzw[4]);
std_msgs::ColorRGBA to_color(const float rgba[4]);
std::string client_str(const std::string &s);

// a part's health (health.h) as diagnostic_updater's status
void to_diagnostic(const struct health_status &h, diagnostic_updater::DiagnosticStatusWrapper &st);

// the controller's tuning and dynamic_reconfigure's Config, both ways
void to_config(const struct ctl_tuning &t, maglev_bench::ControllerConfig &c);
void from_config(const maglev_bench::ControllerConfig &c, struct ctl_tuning &t);

} // namespace maglev

#endif
