// convert.h - the node's conversions between ROS and the C structs: a parameter source over
// ROS parameters, poses, fault names, a client's strings, the controller's tuning; and the
// rate limit of the node's rejection logs.
#ifndef MAGLEV_CONVERT_H
#define MAGLEV_CONVERT_H

#include <cstddef>
#include <cstdint>
#include <string>

#include <geometry_msgs/Pose.h>
#include <ros/ros.h>

#include "maglev_bench/ControllerConfig.h"

extern "C" {
#include "maglev/common.h"
#include "maglev/controller.h"
}

namespace maglev {

// struct param_source over ROS parameters below a node handle's namespace (ctx: the
// ros::NodeHandle)
int ros_get(void *ctx, const char *key, double *out);
int ros_get_str(void *ctx, const char *key, char *buf, size_t buflen);

geometry_msgs::Pose to_pose(const double q[AX_COUNT]);
std::string fault_names(uint32_t f);
std::string backend_fault_names(uint32_t f);
std::string client_str(const std::string &s);

// the controller's tuning and dynamic_reconfigure's Config, both ways
void to_config(const struct ctl_tuning &t, maglev_bench::ControllerConfig &c);
void from_config(const maglev_bench::ControllerConfig &c, struct ctl_tuning &t);

// At most kBurst (20) rejection logs a second; the rest are counted and said with the next one
// (a flood of bad goals must not flood the log: the state message counts them all).
class LogLimiter {
public:
	bool allow(uint64_t *suppressed)
	{
		const ros::WallTime now = ros::WallTime::now();
		if ((now - window_).toSec() >= 1.0) {
			window_ = now;
			in_window_ = 0;
		}
		if (in_window_ >= kBurst) {
			suppressed_++;
			return false;
		}
		in_window_++;
		*suppressed = suppressed_;
		suppressed_ = 0;
		return true;
	}

private:
	static constexpr int kBurst = 20;
	ros::WallTime window_;
	int in_window_ = 0;
	uint64_t suppressed_ = 0;
};

} // namespace maglev

#endif
