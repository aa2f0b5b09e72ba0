// reconfigure_server.h - dynamic_reconfigure's server for the controller's tuning. Issue 13's.
#ifndef MAGLEV_RECONFIGURE_SERVER_H
#define MAGLEV_RECONFIGURE_SERVER_H

#include <functional>

#include <boost/thread/recursive_mutex.hpp>
#include <dynamic_reconfigure/Reconfigure.h>
#include <ros/ros.h>

#include "maglev_bench/ControllerConfig.h"

namespace maglev {

// dynamic_reconfigure's Server for the controller's tuning, but for one thing: a value sent
// as an infinity keeps the value it had (dynamic_reconfigure::Server clamps it to the
// range's end before any callback could tell it from a wish for the maximum, and so
// retunes the loop). Otherwise the same services, topics and callback contract.
class ControllerReconfigure {
public:
	using Config = maglev_bench::ControllerConfig;
	using Callback = std::function<void(Config &, uint32_t)>;
	ControllerReconfigure(boost::recursive_mutex &mutex, const ros::NodeHandle &nh);
	void setCallback(const Callback &cb);

private:
	bool on_set(dynamic_reconfigure::Reconfigure::Request &req,
		    dynamic_reconfigure::Reconfigure::Response &res);
	void update(const Config &c);
	ros::NodeHandle nh_;
	boost::recursive_mutex &mutex_;
	ros::ServiceServer set_srv_;
	ros::Publisher update_pub_, descr_pub_;
	Callback cb_;
	Config config_;
};

} // namespace maglev

#endif
