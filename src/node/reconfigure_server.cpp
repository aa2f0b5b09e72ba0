// reconfigure_server.cpp - dynamic_reconfigure's server for the controller's tuning, but
// for an infinity, which keeps the value it had (reconfigure_server.h). Issue 13's.
#include "reconfigure_server.h"

#include <cmath>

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

} // namespace maglev
