// maglev_node.cpp - the bench server's ROS 1 node: configure the core, start the loop,
// publish until SIGINT/SIGTERM, then land the platform and exit.
#include <csignal>
#include <cstdio>

#include <ros/ros.h>

#include "ros_bridge.h"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
} // namespace

int main(int argc, char **argv)
{
	// Our own SIGINT handler: Ctrl-C must land the platform before the node goes away.
	ros::init(argc, argv, "maglev_node", ros::init_options::NoSigintHandler);
	std::signal(SIGINT, on_signal);
	std::signal(SIGTERM, on_signal);
	ros::NodeHandle nh, pnh("~");

	maglev::Bench bench(nh, pnh);
	if (!bench.start()) {
		ROS_FATAL("maglev bench not started, nothing energised: %s", bench.error().c_str());
		return 1;
	}
	ros::WallRate rate(500.0);
	while (ros::ok() && !g_stop) {
		ros::spinOnce();
		rate.sleep();
	}
	// (ROS_INFO goes to rosout too, which a shutdown through the master's API, rosnode
	// kill, has closed already: the console line is the one that stays)
	std::printf("maglev bench: %s: landing before shutdown\n",
		    g_stop ? "SIGINT/SIGTERM" : "ROS shutdown requested (rosnode kill or the master)");
	std::fflush(stdout);
	const bool landed = bench.land_and_wait();
	std::printf("maglev bench: %s\n", landed ? "landed, coils off"
						   : "landing did not finish in time; coils switched off");
	std::fflush(stdout);
	if (!landed)
		ROS_ERROR("maglev bench: landing did not finish in time; coils switched off");
	bench.stop();
	ros::shutdown();
	return 0;
}
