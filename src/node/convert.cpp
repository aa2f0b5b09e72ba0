// convert.cpp - the node's conversions (see convert.h).
#include "convert.h"

#include <cstdio>

#include <xmlrpcpp/XmlRpcValue.h>

extern "C" {
#include "maglev/linalg.h"
}

namespace maglev {

// struct param_source over ROS parameters below a node handle's namespace: the key
// "rig/levitating/turns" is the parameter <ns>/rig/levitating/turns.
int ros_get(void *ctx, const char *key, double *out)
{
	auto *nh = static_cast<ros::NodeHandle *>(ctx);
	XmlRpc::XmlRpcValue v;
	if (!nh->getParam(key, v))
		return MAGLEV_ENOENT;
	switch (v.getType()) {
	case XmlRpc::XmlRpcValue::TypeDouble:
		*out = static_cast<double>(v);
		return 0;
	case XmlRpc::XmlRpcValue::TypeInt:
		*out = static_cast<int>(v);
		return 0;
	case XmlRpc::XmlRpcValue::TypeBoolean:
		*out = static_cast<bool>(v) ? 1.0 : 0.0;
		return 0;
	default:
		return MAGLEV_EINVAL;
	}
}

// A ROS parameter's array of numbers (a YAML list loaded by rosparam, or a launch file's
// <rosparam>).
int ros_get_list(void *ctx, const char *key, double *out, int max, int *n)
{
	auto *nh = static_cast<ros::NodeHandle *>(ctx);
	XmlRpc::XmlRpcValue v;
	*n = -1;
	if (!nh->getParam(key, v))
		return MAGLEV_ENOENT;
	if (v.getType() != XmlRpc::XmlRpcValue::TypeArray)
		return MAGLEV_EINVAL;
	if (v.size() > max)
		return MAGLEV_ERANGE;
	for (int k = 0; k < v.size(); k++) {
		XmlRpc::XmlRpcValue &e = v[k];
		if (e.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
			out[k] = static_cast<double>(e);
		} else if (e.getType() == XmlRpc::XmlRpcValue::TypeInt) {
			out[k] = static_cast<int>(e);
		} else {
			*n = k;
			return MAGLEV_EINVAL;
		}
	}
	*n = v.size();
	return 0;
}

int ros_get_str(void *ctx, const char *key, char *buf, size_t buflen)
{
	auto *nh = static_cast<ros::NodeHandle *>(ctx);
	std::string s;
	if (!nh->getParam(key, s))
		return nh->hasParam(key) ? MAGLEV_EINVAL : MAGLEV_ENOENT;
	if (s.size() >= buflen)
		return MAGLEV_ERANGE;
	std::snprintf(buf, buflen, "%s", s.c_str());
	return 0;
}

geometry_msgs::Pose to_pose(const double q[AX_COUNT])
{
	geometry_msgs::Pose p;
	double quat[4];
	la_pose_to_quat(q, quat);
	p.position = to_point(q);
	p.orientation = to_quat(quat);
	return p;
}

geometry_msgs::Point to_point(const double v[3])
{
	geometry_msgs::Point p;
	p.x = v[0];
	p.y = v[1];
	p.z = v[2];
	return p;
}

geometry_msgs::Vector3 to_vector3(const double v[3])
{
	geometry_msgs::Vector3 r;
	r.x = v[0];
	r.y = v[1];
	r.z = v[2];
	return r;
}

geometry_msgs::Wrench to_wrench(const double w[AX_COUNT])
{
	geometry_msgs::Wrench m;
	m.force = to_vector3(&w[AX_X]);
	m.torque = to_vector3(&w[AX_PSI]);
	return m;
}

geometry_msgs::Quaternion to_quat(const double xyzw[4])
{
	geometry_msgs::Quaternion q;
	q.x = xyzw[0];
	q.y = xyzw[1];
	q.z = xyzw[2];
	q.w = xyzw[3];
	return q;
}

std_msgs::ColorRGBA to_color(const float rgba[4])
{
	std_msgs::ColorRGBA c;
	c.r = rgba[0];
	c.g = rgba[1];
	c.b = rgba[2];
	c.a = rgba[3];
	return c;
}

// A client's string in a reply or a log: at most 64 characters of it, and its length.
std::string client_str(const std::string &s)
{
	if (s.size() <= 64)
		return "'" + s + "'";
	return "'" + s.substr(0, 64) + "...' (" + std::to_string(s.size()) + " characters)";
}

namespace {
using Config = maglev_bench::ControllerConfig;
// the tuning's keys as dynamic_reconfigure's fields
const struct {
	int key; // enum ctl_tuning_key
	double Config::*field;
} config_fields[] = {
	{CTL_TUNE_BANDWIDTH_TRANS, &Config::bandwidth_trans_hz},
	{CTL_TUNE_BANDWIDTH_ROT, &Config::bandwidth_rot_hz},
	{CTL_TUNE_SPEED_TRANS, &Config::speed_trans_m_s},
	{CTL_TUNE_SPEED_ROT, &Config::speed_rot_rad_s},
	{CTL_TUNE_ACCEL_TRANS, &Config::accel_trans_m_s2},
	{CTL_TUNE_ACCEL_ROT, &Config::accel_rot_rad_s2},
	{CTL_TUNE_JERK_TRANS, &Config::jerk_trans_m_s3},
	{CTL_TUNE_JERK_ROT, &Config::jerk_rot_rad_s3},
	{CTL_TUNE_MAX_ERROR_TRANS, &Config::max_error_trans_m},
	{CTL_TUNE_MAX_ERROR_ROT, &Config::max_error_rot_rad},
};
static_assert(sizeof(config_fields) / sizeof(config_fields[0]) == CTL_TUNING_COUNT,
	      "every tunable value is in Controller.cfg");
} // namespace

void to_config(const struct ctl_tuning &t, Config &c)
{
	for (const auto &f : config_fields)
		c.*f.field = t.value[f.key];
}

void from_config(const Config &c, struct ctl_tuning &t)
{
	for (const auto &f : config_fields)
		t.value[f.key] = c.*f.field;
}

void to_diagnostic(const struct health_status &h, diagnostic_updater::DiagnosticStatusWrapper &st)
{
	using D = diagnostic_msgs::DiagnosticStatus;
	static_assert(int(HEALTH_OK) == int(D::OK) && int(HEALTH_WARN) == int(D::WARN) &&
			      int(HEALTH_ERROR) == int(D::ERROR),
		      "health levels are diagnostic_msgs' levels");
	st.summary(static_cast<unsigned char>(h.level), h.message);
	for (int k = 0; k < h.n; k++)
		st.add(h.values[k].key, h.values[k].value);
}

} // namespace maglev
