// node.h - the roscpp side of the bench: configures the C core from ROS parameters and the
// URDF, starts the real-time loop, and converts between ROS messages and the application
// layer's structs (src/app/, which decides). It never runs inside the cycle: it reads the
// loop's snapshots and posts commands. One class; docs/architecture.md maps its files.
#ifndef MAGLEV_NODE_H
#define MAGLEV_NODE_H

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include <actionlib/server/action_server.h>
#include <boost/thread/recursive_mutex.hpp>
#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <sensor_msgs/JointState.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "maglev_bench/CoilCurrents.h"
#include "maglev_bench/InjectFault.h"
#include "maglev_bench/LatencyHistogram.h"
#include "maglev_bench/ListControllers.h"
#include "maglev_bench/LoadController.h"
#include "maglev_bench/SwitchController.h"
#include "maglev_bench/UnloadController.h"
#include "maglev_bench/MoveToAction.h"
#include "maglev_bench/RecordStart.h"
#include "maglev_bench/RecordStop.h"
#include "maglev_bench/Release.h"
#include "reconfigure_server.h"

extern "C" {
#include "maglev/app/bench.h"
#include "maglev/app/calibrate.h"
#include "maglev/app/command.h"
#include "maglev/app/heat_memory.h"
#include "maglev/app/health.h"
#include "maglev/app/inject.h"
#include "maglev/app/move.h"
#include "maglev/app/node_params.h"
#include "maglev/app/pose_goal.h"
#include "maglev/app/ratelimit.h"
#include "maglev/app/recording.h"
#include "maglev/app/request.h"
#include "maglev/app/stamp.h"
#include "maglev/app/tuning.h"
#include "maglev/app/view.h"
#include "maglev/ctl_external.h"
#include "maglev/lat_hist.h"
}

namespace maglev {

// Node-level settings (private parameters ~name): the numbers and flags from the node's
// parameter table (node_params.h), the strings here.
struct NodeConfig : node_params {
	std::string frame_prefix;         // "bench_a/": before each frame (robot_state_publisher's
	                                  // tf_prefix puts it before the URDF's)
	std::string base_frame = "maglev_base";
	std::string platform_frame = "maglev_platform";
	std::string backend = "sim";
	std::string record_path;        // "": not at start-up; else a name in record_dir
	std::string controller_plugin;  // "": the bench's own; a plug-in's name or path
	std::string calibration;        // "": none; a calibration file (docs/calibration.md)
	std::string record_dir;         // the only place files are written: $ROS_HOME/maglev/records
	std::string coil_temp_file;     // ~coil_temp_file (node_params_heat_file())
	bool coil_temp_file_set = false;
	NodeConfig() : node_params() {}
};

class Bench {
public:
	Bench(ros::NodeHandle nh, ros::NodeHandle pnh);
	~Bench();

	// Read parameters and the URDF, build the core, start the loop. On failure the reason
	// is in error() and nothing is energised.
	bool start();
	const std::string &error() const { return error_; }

	// Ask the loop to land and wait (spinning ROS) until idle (req_shutdown_land).
	bool land_and_wait();
	void stop();

	static constexpr double kClockWaitS = 3.0; // use_sim_time: a /clock expected by then

private:
	// Check a goal and convert it to the core's pose in the base frame; "" when valid,
	// else why not. Posts nothing.
	// note (may be NULL): set when the latest transform was used instead of the stamp's.
	// wait_s: how long (wall time) to wait for the transform at the goal's stamp.
	std::string resolve_goal(const geometry_msgs::PoseStamped &msg, double q[AX_COUNT],
				 std::string *note = nullptr, double wait_s = 0.0);
	bool load_node_config();
	// "parameter /maglev/maglev_node/KEY: why" of "KEY: why": errors name a parameter by
	// its full resolved name, as the bench's own (bench_config_error) do
	std::string private_param_error(const std::string &key_and_why) const
	{
		return "parameter " + pnh_.getNamespace() + "/" + key_and_why;
	}
	bool build_core();
	void on_goal(const geometry_msgs::PoseStamped::ConstPtr &msg);
	void on_tf_timer(const ros::WallTimerEvent &);
	void on_state_timer(const ros::WallTimerEvent &);
	void on_status_timer(const ros::WallTimerEvent &);
	bool snapshot(maglev_snapshot *out) { return bench_snapshot(bench_.loop, out); }
	// A service's request, posted and waited for (bounded) until it is answered (request.h)
	bool run_request(int kind, std_srvs::Trigger::Response &res);
	// MoveTo (actionlib's full ActionServer, which can reject): goal and cancel callbacks,
	// and a wall timer that watches the move
	using MoveServer = actionlib::ActionServer<maglev_bench::MoveToAction>;
	void on_move_goal(MoveServer::GoalHandle gh);
	void on_move_cancel(MoveServer::GoalHandle gh);
	bool move_goal_active(); // move_gh_ is the goal being moved to, not ended yet
	void on_move_timer(const ros::WallTimerEvent &);
	void end_move(int status, const char *message, const maglev_snapshot *s);
	void deliver_end(const maglev_bench::MoveToResult &r);
	void deliver_pending();
	bool on_record_start(maglev_bench::RecordStart::Request &req,
			     maglev_bench::RecordStart::Response &res);
	bool on_record_stop(maglev_bench::RecordStop::Request &req,
			    maglev_bench::RecordStop::Response &res);
	int begin_recording(const std::string &name, char *msg, size_t len);
	bool on_release(maglev_bench::Release::Request &req, maglev_bench::Release::Response &res);
	bool on_inject(maglev_bench::InjectFault::Request &req,
		       maglev_bench::InjectFault::Response &res);
	// /diagnostics: one snapshot per period, then every task reads it (and the period's
	// differences of the counters)
	void on_diag_timer(const ros::WallTimerEvent &);
	void on_marker_timer(const ros::WallTimerEvent &);
	void on_master_timer(const ros::WallTimerEvent &);
	void advertise();
	void check_service_owners(XmlRpc::XmlRpcValue &payload);
	ros::ServiceServer advertise_service(int id);
	void diag_names(diagnostic_updater::DiagnosticStatusWrapper &st);
	void on_reconfigure(maglev_bench::ControllerConfig &c, uint32_t level);
	void diag_part(void (*fn)(const struct health_input *, struct health_status *),
		       diagnostic_updater::DiagnosticStatusWrapper &st);

	ros::NodeHandle nh_, pnh_;
	ros::NodeHandle fast_nh_;           // nh_ on fast_queue_ (start())
	ros::CallbackQueue fast_queue_;
	std::unique_ptr<ros::AsyncSpinner> fast_spinner_;
	// estop on a queue and thread of its own: a service that waits, or a flood of MoveTo
	// goals that each wait for their transform, on the main queue never delays it
	ros::NodeHandle estop_nh_;          // nh_ on estop_queue_ (start())
	ros::CallbackQueue estop_queue_;
	std::unique_ptr<ros::AsyncSpinner> estop_spinner_;
	std::recursive_mutex io_mutex_;     // publishers, action server, move_: both threads
	NodeConfig cfg_;
	std::string error_;

	// the core, assembled once at start-up (bench.h): rig, controller model, backend, loop
	struct bench bench_{}; // zeroed; bench_open() fills it
	bool bench_opened_ = false;

	struct bench_cmd cmd_{}; // what is posted to the loop, one poster at a time (command.h)
	struct heat_keeper heat_{}; // the coils' temperatures across restarts (heat_memory.h)
	void save_heat(bool last);

	tf2_ros::Buffer tf_buffer_;
	std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
	std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
	ros::Subscriber goal_sub_;
	// the bench's services (advertise_service() registers each)
	enum { SRV_LEVITATE, SRV_LAND, SRV_ESTOP, SRV_RESET, SRV_INJECT, SRV_RELEASE,
	       SRV_CTL_LIST, SRV_CTL_LOAD, SRV_CTL_SWITCH, SRV_CTL_UNLOAD, // (controllers.cpp)
	       SRV_RECORD_START, SRV_RECORD_STOP, SRV_COUNT };
	static_assert(SRV_COUNT <= HEALTH_NAMES_MAX, "health_names keeps each service's retakes");
	ros::ServiceServer srv_[SRV_COUNT];
	ros::Publisher state_pub_;
	ros::Publisher joint_states_pub_; // latched, empty: the rig has no joint robot_state_publisher moves
	ros::WallTimer tf_timer_, state_timer_, status_timer_, move_timer_, diag_timer_,
		marker_timer_, master_timer_, clock_check_timer_, heat_timer_;
	bool master_up_ = true;
	int master_registrations_ = 0; // times a restarted master got every registration again
	struct health_names names_ = {}; // the service names' checks (health.h)
	ros::Publisher marker_pub_;
	struct recorder *rec_ = nullptr;
	boost::recursive_mutex reconfigure_mutex_;
	std::unique_ptr<ControllerReconfigure> reconfigure_;
	struct tuning_session tuning_ = {}; // dynamic_reconfigure's (tuning.h)
	struct sim_faults sim_faults_ = {}; // what /maglev/sim/inject_fault injected last
	std::unique_ptr<diagnostic_updater::Updater> diag_;
	struct health_period period_ = {}; // the diagnostics' snapshots (health.h)
	struct health_status health_{}; // the part being published (diagnostics' thread)
	std::unique_ptr<MoveServer> move_srv_;
	MoveServer::GoalHandle move_gh_; // the goal moved to (accepted), until it ends
	struct move_watch move_{}; // MoveTo's supervision (move.h)
	std::string move_note_;    // the goal's transform: the latest used instead of the stamp's
	struct move_outbox outbox_{}; // decided on the fast thread, told on the main thread
	ros::WallTimer move_deliver_timer_;
	struct stamp_guard tf_stamp_ = {}; // the last tf stamp (stamp.h)
	// controllers.cpp: switching, the external controller, pose/twist, latency
	void advertise_controllers(bool again);
	bool on_ctl_list(maglev_bench::ListControllers::Request &req,
			 maglev_bench::ListControllers::Response &res);
	bool on_ctl_load(maglev_bench::LoadController::Request &req,
			 maglev_bench::LoadController::Response &res);
	bool on_ctl_switch(maglev_bench::SwitchController::Request &req,
			   maglev_bench::SwitchController::Response &res);
	bool on_ctl_unload(maglev_bench::UnloadController::Request &req,
			   maglev_bench::UnloadController::Response &res);
	void post_external(struct ctl_external_cmd &c);
	void on_ext_wrench(const geometry_msgs::WrenchStamped::ConstPtr &m);
	void on_ext_currents(const maglev_bench::CoilCurrents::ConstPtr &m);
	void publish_pose_twist(const maglev_snapshot &s, const ros::Time &stamp);
	void on_latency_timer(const ros::WallTimerEvent &);
	ros::NodeHandle ext_nh_;            // nh_ on ext_queue_: the external commands
	ros::CallbackQueue ext_queue_;
	std::unique_ptr<ros::AsyncSpinner> ext_spinner_;
	ros::Subscriber ext_wrench_sub_, ext_currents_sub_;
	ros::Publisher pose_pub_, twist_pub_, wrench_pub_, latency_pub_, plugin_latency_pub_;
	std::mutex plugin_mutex_;           // the bench's plug-ins: services and the commands
	uint64_t ext_refused_ = 0;          // external commands dropped (under plugin_mutex_)
	ros::WallTimer latency_timer_;
	ros::WallTime latency_t0_;
	struct lat_window lat_window_ = {};
	std::atomic<double> plugin_p99_s_{NAN};
	std::atomic<uint64_t> node_goals_rejected_{0};
};

} // namespace maglev

#endif
