// master.cpp - the node's registrations with the ROS master: everything at start-up, and
// again after a master restart.
#include "node.h"

#include <algorithm>

#include <visualization_msgs/MarkerArray.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include "convert.h"
#include "maglev_bench/MaglevState.h"

namespace maglev {

// Everything of the node the ROS master knows: topics, services, the action server,
// diagnostics, dynamic_reconfigure, tf. Called at start-up, and again when a restarted
// master has forgotten the node (on_master_timer): each is shut down first, since roscpp
// does not register a second advertisement of a topic it already has.
void Bench::advertise()
{
	const bool again = static_cast<bool>(move_srv_);
	// What the fast thread publishes with is taken out of its reach under the lock, briefly;
	// the master calls (unregister, register: they wait for the master) are made without
	// it, and the new ones swapped in at the end.
	ros::Publisher old_state, old_marker;
	std::unique_ptr<diagnostic_updater::Updater> old_diag;
	std::unique_ptr<tf2_ros::TransformBroadcaster> old_tfb;
	{
		std::lock_guard<std::recursive_mutex> io(io_mutex_);
		old_state = state_pub_;
		old_marker = marker_pub_;
		state_pub_ = ros::Publisher();
		marker_pub_ = ros::Publisher();
		old_diag = std::move(diag_);
		old_tfb = std::move(tf_broadcaster_);
	}
	if (again) {
		old_state.shutdown();
		old_marker.shutdown();
		goal_sub_.shutdown();
		for (ros::ServiceServer &srv : srv_)
			srv.shutdown();
		move_gh_ = MoveServer::GoalHandle(); // (its server's: ended above, or none)
		move_srv_.reset();
		old_diag.reset();
		old_tfb.reset();
		tf_listener_.reset();
		reconfigure_.reset();
		// the new server reads its values from the (new) parameter server: give it the
		// loop's present tuning, so that registering again changes nothing
		maglev_snapshot s;
		if (snapshot(&s)) {
			maglev_bench::ControllerConfig c = maglev_bench::ControllerConfig::__getDefault__();
			to_config(s.tuning, c);
			c.__toServer__(ros::NodeHandle(nh_, "controller"));
		}
	}
	tf_listener_.reset(new tf2_ros::TransformListener(tf_buffer_, nh_));
	std::unique_ptr<tf2_ros::TransformBroadcaster> tfb(new tf2_ros::TransformBroadcaster());
	ros::Publisher state_pub = nh_.advertise<maglev_bench::MaglevState>("state", 10);
	// robot_state_publisher listens on joint_states; the platform's joint is floating, which
	// it does not publish (the node's tf does): one empty message, latched, so that its
	// subscription has a publisher (roswtf) and nothing is waited for
	joint_states_pub_.shutdown();
	joint_states_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 1, true);
	{
		sensor_msgs::JointState js;
		js.header.stamp = ros::Time::now();
		joint_states_pub_.publish(js);
	}
	goal_sub_ = nh_.subscribe("pose_goal", 100, &Bench::on_goal, this);
	// the order of registration as before the node's split: the four Trigger services, the
	// MoveTo action, then the others (a client may wait for the last as the node's "up")
	for (int id = 0; id <= SRV_RESET; id++)
		srv_[id] = advertise_service(id);
	move_srv_.reset(new MoveServer(
		nh_, "move_to", [this](MoveServer::GoalHandle gh) { on_move_goal(gh); },
		[this](MoveServer::GoalHandle gh) { on_move_cancel(gh); }, false));
	move_srv_->start();
	for (int id = SRV_RESET + 1; id < SRV_COUNT; id++)
		srv_[id] = advertise_service(id);
	std::unique_ptr<diagnostic_updater::Updater> diag(new diagnostic_updater::Updater(nh_, pnh_));
	diag->setHardwareID("maglev_bench/" + cfg_.backend);
	using Status = diagnostic_updater::DiagnosticStatusWrapper;
	auto part = [this](auto fn) { return [this, fn](Status &st) { diag_part(fn, st); }; };
	diag->add("loop", part(health_loop));
	diag->add("backend", part(health_backend));
	diag->add("coils", part(health_coils));
	diag->add("sensors", part(health_sensors));
	diag->add("controller", part(health_controller));
	diag->add("calibration", part(health_calibration));
	diag->add("ros names", this, &Bench::diag_names);
	// dynamic_reconfigure in controller/: it starts from config/controller.yaml's values
	reconfigure_.reset(
		new ControllerReconfigure(reconfigure_mutex_, ros::NodeHandle(nh_, "controller")));
	reconfigure_->setCallback(
		[this](maglev_bench::ControllerConfig &c, uint32_t level) { on_reconfigure(c, level); });
	ros::Publisher marker_pub = nh_.advertise<visualization_msgs::MarkerArray>("markers", 2);
	if (again)
		advertise_controllers(true);
	std::lock_guard<std::recursive_mutex> io(io_mutex_);
	tf_broadcaster_ = std::move(tfb);
	state_pub_ = state_pub;
	marker_pub_ = marker_pub;
	diag_ = std::move(diag);
}

// The ROS master, once a second. The loop never depends on it: while it is gone the
// platform holds and the topics already connected go on (they are peer to peer). A
// master that no longer lists this node (restarted) gets every registration again;
// ROS 1 nodes do not do that by themselves (roslaunch's other nodes do not).
void Bench::on_master_timer(const ros::WallTimerEvent &)
{
	// not ros::master::getNodes(): it waits (in this, the spinner's thread) until a
	// master answers, which would stop the state and tf while none does
	XmlRpc::XmlRpcValue args, result, payload;
	args[0] = ros::this_node::getName();
	ros::V_string nodes;
	const bool up = ros::master::execute("getSystemState", args, result, payload, false);
	for (int kind = 0; up && payload.getType() == XmlRpc::XmlRpcValue::TypeArray &&
			   kind < payload.size(); kind++) // publishers, subscribers, services
		for (int i = 0; i < payload[kind].size(); i++)
			for (int j = 0; j < payload[kind][i][1].size(); j++)
				nodes.push_back(std::string(payload[kind][i][1][j]));
	if (!up) {
		if (master_up_)
			ROS_WARN("maglev bench: the ROS master is unreachable; the loop goes on, the "
				 "node registers again when it is back");
		master_up_ = false;
		return;
	}
	master_up_ = true;
	if (std::find(nodes.begin(), nodes.end(), ros::this_node::getName()) != nodes.end()) {
		check_service_owners(payload);
		return;
	}
	{
		std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
		maglev_snapshot s;
		if (move_.active && snapshot(&s))
			end_move(MOVE_PREEMPTED, "the ROS master restarted; the node registered again",
				 &s);
	}
	// not under io_mutex_: registering waits for the master, and a master that goes
	// again meanwhile must not stop the fast thread's tf, state and diagnostics
	// (advertise() takes the lock itself where it swaps the publishers; the action
	// server is this, the main thread's, alone)
	advertise();
	master_registrations_++;
	ROS_WARN("maglev bench: the ROS master had forgotten this node (restarted): every "
		 "topic, service and server registered again (%d time(s))", master_registrations_);
}

// The bench's service id, registered: at start-up, after a master restart, and when
// another node took its name.
ros::ServiceServer Bench::advertise_service(int id)
{
	using Trigger = std_srvs::Trigger;
	auto trigger = [this](const char *name, int kind) {
		// (posting and waiting are safe from any thread: command.h, the snapshots)
		ros::NodeHandle &nh = kind == REQ_ESTOP ? estop_nh_ : nh_;
		return nh.advertiseService<Trigger::Request, Trigger::Response>(
			name, [this, kind](Trigger::Request &, Trigger::Response &res) {
				return run_request(kind, res);
			});
	};
	switch (id) {
	case SRV_LEVITATE:
		return trigger("levitate", REQ_LEVITATE);
	case SRV_LAND:
		return trigger("land", REQ_LAND);
	case SRV_ESTOP:
		return trigger("estop", REQ_ESTOP);
	case SRV_RESET:
		return trigger("reset", REQ_RESET);
	case SRV_INJECT:
		return nh_.advertiseService("sim/inject_fault", &Bench::on_inject, this);
	case SRV_RELEASE:
		return nh_.advertiseService("release", &Bench::on_release, this);
	case SRV_CTL_LIST:
		return nh_.advertiseService("controller/list", &Bench::on_ctl_list, this);
	case SRV_CTL_LOAD:
		return nh_.advertiseService("controller/load", &Bench::on_ctl_load, this);
	case SRV_CTL_SWITCH:
		return nh_.advertiseService("controller/switch", &Bench::on_ctl_switch, this);
	case SRV_CTL_UNLOAD:
		return nh_.advertiseService("controller/unload", &Bench::on_ctl_unload, this);
	case SRV_RECORD_START:
		return nh_.advertiseService("record/start", &Bench::on_record_start, this);
	default:
		return nh_.advertiseService("record/stop", &Bench::on_record_stop, this);
	}
}

} // namespace maglev
