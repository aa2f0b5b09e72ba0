// reconfigure.cpp - dynamic_reconfigure of the controller's tuning (the class: ros_bridge.h).
// The node only converts: the core checks the safe bounds (loop_tune) and the loop applies
// the values at a cycle's start; the reply shows the loop's own values afterwards.
#include "ros_bridge.h"

#include <cmath>

#include "convert.h"

namespace maglev {

ControllerReconfigure::ControllerReconfigure(boost::recursive_mutex &mutex,
					     const ros::NodeHandle &nh)
	: nh_(nh), mutex_(mutex)
{
	boost::recursive_mutex::scoped_lock lock(mutex_);
	set_srv_ = nh_.advertiseService("set_parameters", &ControllerReconfigure::on_set, this);
	descr_pub_ = nh_.advertise<dynamic_reconfigure::ConfigDescription>("parameter_descriptions",
									   1, true);
	descr_pub_.publish(Config::__getDescriptionMessage__());
	update_pub_ = nh_.advertise<dynamic_reconfigure::Config>("parameter_updates", 1, true);
	Config c = Config::__getDefault__();
	c.__fromServer__(nh_);
	c.__clamp__();
	update(c);
}

void ControllerReconfigure::setCallback(const Callback &cb)
{
	boost::recursive_mutex::scoped_lock lock(mutex_);
	cb_ = cb;
	cb_(config_, ~0u); // the first call: everything has changed
	update(config_);
}

bool ControllerReconfigure::on_set(dynamic_reconfigure::Reconfigure::Request &req,
				   dynamic_reconfigure::Reconfigure::Response &res)
{
	boost::recursive_mutex::scoped_lock lock(mutex_);
	// an infinity: the value it has (a NaN goes through, and the core refuses it)
	dynamic_reconfigure::Config now;
	config_.__toMessage__(now);
	std::string kept;
	size_t n_kept = 0;
	for (auto &d : req.config.doubles) {
		if (!std::isinf(d.value))
			continue;
		for (const auto &n : now.doubles)
			if (n.name == d.name) {
				if (n_kept++ < 4)
					kept += (kept.empty() ? "" : ", ") + d.name.substr(0, 64);
				d.value = n.value;
			}
	}
	if (n_kept) // once per request, however many entries it has
		ROS_WARN("controller tuning: %zu infinite value(s) (%s%s) are not values; each "
			 "stays what it was", n_kept, kept.c_str(), n_kept > 4 ? ", ..." : "");
	Config c = config_;
	c.__fromMessage__(req.config);
	c.__clamp__();
	const uint32_t level = config_.__level__(c);
	if (cb_)
		cb_(c, level);
	update(c);
	c.__toMessage__(res.config);
	return true;
}

void ControllerReconfigure::update(const Config &c)
{
	config_ = c;
	config_.__toServer__(nh_);
	dynamic_reconfigure::Config msg;
	config_.__toMessage__(msg);
	update_pub_.publish(msg);
}

void Bench::on_reconfigure(maglev_bench::ControllerConfig &c, uint32_t)
{
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	struct ctl_tuning t, now;
	from_config(c, t);
	if (!tuning_.started) {
		// the first call: the server's values from controller.yaml, clamped to its own
		// ranges; the loop keeps what it was configured with, and the server shows it
		const uint32_t untunable = tuning_begin(&tuning_, &t, &s.tuning);
		char note[TUNING_MESSAGE_MAX];
		for (int k = 0; k < CTL_TUNING_COUNT; k++)
			if (untunable & (1u << k)) {
				tuning_untunable_note(&s.tuning, k, note, sizeof(note));
				ROS_WARN("%s", note);
			}
		to_config(s.tuning, c);
		return;
	}
	char msg[TUNING_MESSAGE_MAX];
	const int rc = tuning_apply(&tuning_, &bench_, &t, &req_wall_clock, &now, msg, sizeof(msg));
	if (rc)
		ROS_ERROR("%s", msg);
	else
		ROS_INFO("%s", msg);
	to_config(now, c);
}

} // namespace maglev
