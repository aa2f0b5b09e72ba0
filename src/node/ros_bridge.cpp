// ros_bridge.cpp - the roscpp side of the bench (see ros_bridge.h).
#include "ros_bridge.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <ctime>

#include <geometry_msgs/TransformStamped.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <visualization_msgs/MarkerArray.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include "maglev_bench/MaglevState.h"

extern "C" {
#include "maglev/cansock.h"
#include "maglev/linalg.h"
#include "maglev/params.h"
#include "maglev/rig_urdf.h"
}

namespace maglev {

namespace {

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
	p.position.x = q[AX_X];
	p.position.y = q[AX_Y];
	p.position.z = q[AX_Z];
	p.orientation.x = quat[0];
	p.orientation.y = quat[1];
	p.orientation.z = quat[2];
	p.orientation.w = quat[3];
	return p;
}

std::string fault_names(uint32_t f)
{
	char buf[120];
	health_fault_names(f, buf, sizeof(buf));
	return buf;
}

// " (backend: sensor timeout, bus fault)" for the backend's latched faults, "" for none
std::string backend_fault_names(uint32_t f)
{
	char buf[240];
	health_backend_fault_names(f, buf, sizeof(buf));
	return buf;
}

} // namespace

Bench::Bench(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

Bench::~Bench()
{
	stop();
}

bool Bench::load_node_config()
{
	pnh_.param("frame_prefix", cfg_.frame_prefix, cfg_.frame_prefix);
	pnh_.param("base_frame", cfg_.base_frame, cfg_.frame_prefix + cfg_.base_frame);
	pnh_.param("platform_frame", cfg_.platform_frame, cfg_.frame_prefix + cfg_.platform_frame);
	pnh_.param("backend", cfg_.backend, cfg_.backend);
	pnh_.param("record_path", cfg_.record_path, cfg_.record_path);
	char err[256];
	struct param_source src = {&pnh_, ros_get, ros_get_str};
	struct node_params &p = cfg_;
	if (params_load(&node_param_table, &p, &src, err, sizeof(err)) ||
	    node_params_check(&p, err, sizeof(err))) {
		error_ = std::string("~") + err;
		return false;
	}
	{
		// the record directory: $ROS_HOME/maglev/records (ROS_HOME: ~/.ros), unless set
		const char *ros_home = std::getenv("ROS_HOME"), *home = std::getenv("HOME");
		std::string def = ros_home && *ros_home ? std::string(ros_home)
				  : std::string(home && *home ? home : "/tmp") + "/.ros";
		cfg_.record_dir = def + "/maglev/records";
	}
	pnh_.param("record_dir", cfg_.record_dir, cfg_.record_dir);
	if (cfg_.record_dir.empty() || cfg_.record_dir[0] != '/' || cfg_.record_dir.size() > 200) {
		error_ = "~record_dir: must be an absolute path (of at most 200 characters)";
		return false;
	}
	char why[128];
	if (bench_backend_check(cfg_.backend.c_str(), why, sizeof(why))) {
		error_ = std::string("~backend: ") + why;
		return false;
	}
	return true;
}

bool Bench::build_core()
{
	char err[320] = "";
	std::string urdf;
	if (!nh_.getParam("robot_description", urdf)) {
		error_ = "robot_description: missing (load urdf/maglev.urdf)";
		return false;
	}
	struct param_source src = {&nh_, ros_get, ros_get_str};
	struct bench_config bc;
	if (bench_config_load(&bc, urdf.c_str(), cfg_.frame_prefix.c_str(), &src,
			      cfg_.backend.c_str(), err, sizeof(err))) {
		// a parameter's reason starts with its key; the URDF's and the rig's say so
		const bool param = std::strncmp(err, "robot_description", 17) != 0 &&
				   std::strncmp(err, "rig: ", 5) != 0;
		error_ = param ? std::string("parameter ") + nh_.getNamespace() + "/" + err : err;
		return false;
	}
	// the recorder's ring: allocated now, filled by the loop only while a recording runs
	if (recorder_create(&rec_, static_cast<uint64_t>(cfg_.record_buffer_s * bc.loop.rate_hz),
		       err, sizeof(err))) {
		error_ = err;
		return false;
	}
	bc.rec = recorder_ring(rec_);
	if (bench_open(&bench_, &bc, err, sizeof(err))) {
		error_ = err;
		return false;
	}
	bench_opened_ = true;
	model_ = ctl_model_kind_name(bench_.model.kind);
	if (bench_.note[0])
		ROS_WARN("maglev bench: %s", bench_.note);
	if (const struct plant *plant = bench_plant(&bench_)) {
		plant_ = plant_kind_name(plant->kind);
		if (const struct field_poly *fp = plant->poly)
			ROS_INFO("maglev bench: field plant forces as degree-%d pose polynomials, "
				 "fitted to the tables: RMS error %.2g, largest %.3g N/A, %.3g N at "
				 "the bias currents",
				 fp->degree, fp->fit.rms_rel, fp->fit.max_force_n_per_a,
				 fp->fit.max_wrench_n);
	}
	if (bench_.can)
		ROS_INFO("maglev bench: socketcan backend on %s, %s layout, bus load %.1f %%",
			 bench_.cfg.can.interface, can_layout_name((int)bench_.cfg.can.layout),
			 100.0 * hw_socketcan_bus_load(bench_.can));
	return true;
}

namespace {
void to_config(const struct ctl_tuning &t, maglev_bench::ControllerConfig &c);
}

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
		for (ros::ServiceServer *srv : {&levitate_srv_, &land_srv_, &estop_srv_, &reset_srv_,
						&inject_srv_, &release_srv_, &record_start_srv_,
						&record_stop_srv_})
			srv->shutdown();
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
	goal_sub_ = nh_.subscribe("pose_goal", 100, &Bench::on_goal, this);
	levitate_srv_ = nh_.advertiseService("levitate", &Bench::on_levitate, this);
	land_srv_ = nh_.advertiseService("land", &Bench::on_land, this);
	estop_srv_ = nh_.advertiseService("estop", &Bench::on_estop, this);
	reset_srv_ = nh_.advertiseService("reset", &Bench::on_reset, this);
	move_srv_.reset(new actionlib::SimpleActionServer<maglev_bench::MoveToAction>(
		nh_, "move_to", false));
	move_srv_->registerGoalCallback([this] { on_move_goal(); });
	move_srv_->registerPreemptCallback([this] { on_move_preempt(); });
	move_srv_->start();
	inject_srv_ = nh_.advertiseService("sim/inject_fault", &Bench::on_inject, this);
	release_srv_ = nh_.advertiseService("release", &Bench::on_release, this);
	record_start_srv_ = nh_.advertiseService("record/start", &Bench::on_record_start, this);
	record_stop_srv_ = nh_.advertiseService("record/stop", &Bench::on_record_stop, this);
	std::unique_ptr<diagnostic_updater::Updater> diag(new diagnostic_updater::Updater(nh_, pnh_));
	diag->setHardwareID("maglev_bench/" + cfg_.backend);
	diag->add("loop", this, &Bench::diag_loop);
	diag->add("backend", this, &Bench::diag_backend);
	diag->add("coils", this, &Bench::diag_coils);
	diag->add("sensors", this, &Bench::diag_sensors);
	diag->add("controller", this, &Bench::diag_controller);
	diag->add("ros names", this, &Bench::diag_names);
	// dynamic_reconfigure in controller/: it starts from config/controller.yaml's values
	reconfigure_.reset(
		new ControllerReconfigure(reconfigure_mutex_, ros::NodeHandle(nh_, "controller")));
	reconfigure_->setCallback(
		[this](maglev_bench::ControllerConfig &c, uint32_t level) { on_reconfigure(c, level); });
	ros::Publisher marker_pub = nh_.advertise<visualization_msgs::MarkerArray>("markers", 2);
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
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	maglev_snapshot s;
	if (move_.active && snapshot(&s))
		end_move(maglev_bench::MoveToResult::PREEMPTED,
			 "the ROS master restarted; the node registered again", s);
	advertise();
	master_registrations_++;
	ROS_WARN("maglev bench: the ROS master had forgotten this node (restarted): every "
		 "topic, service and server registered again (%d time(s))", master_registrations_);
}

// The bench's own service names, as the master maps them (getSystemState's third list):
// a service another node registered under one of them takes it from the bench (the master
// keeps the latest registration), and when that node leaves, the name is gone. Each one
// taken is reported (an ERROR on /diagnostics, for names_error_hold_s) and registered
// again, which maps it back to the bench; the other node's unregistration then no longer
// matches and changes nothing.
void Bench::check_service_owners(XmlRpc::XmlRpcValue &payload)
{
	if (payload.getType() != XmlRpc::XmlRpcValue::TypeArray || payload.size() < 3)
		return;
	const std::string me = ros::this_node::getName();
	std::vector<std::string> taken;
	for (ros::ServiceServer *srv : {&levitate_srv_, &land_srv_, &estop_srv_, &reset_srv_,
					&inject_srv_, &release_srv_, &record_start_srv_,
					&record_stop_srv_}) {
		const std::string name = srv->getService();
		if (name.empty())
			continue;
		std::string owner;
		for (int i = 0; i < payload[2].size(); i++) {
			if (std::string(payload[2][i][0]) != name)
				continue;
			for (int j = 0; j < payload[2][i][1].size(); j++)
				owner = std::string(payload[2][i][1][j]);
		}
		if (owner == me)
			continue;
		taken.push_back(name + (owner.empty() ? " (unregistered)" : " (taken by " + owner + ")"));
		// taken back at once when nobody has it; from another node at most once in
		// kNamesErrorHoldS, so that two nodes claiming one name (a second bench in the
		// same namespace) do not fight every second (each re-registration drops calls)
		ros::WallTime &last = names_retaken_at_[name];
		const ros::WallTime now = ros::WallTime::now();
		const bool retake = owner.empty() || last.isZero() ||
				    (now - last).toSec() >= kNamesErrorHoldS;
		if (retake) {
			ROS_ERROR("maglev bench: the service %s is %s: registering it again",
				  name.c_str(),
				  owner.empty() ? "no longer registered"
						: ("registered by " + owner).c_str());
			last = now;
			readvertise_service(srv);
		}
	}
	if (!taken.empty()) {
		std::lock_guard<std::recursive_mutex> io(io_mutex_);
		names_taken_.clear();
		for (const std::string &t : taken)
			names_taken_ += (names_taken_.empty() ? "" : ", ") + t;
		names_taken_at_ = ros::WallTime::now();
		names_taken_count_ += taken.size();
	}
}

void Bench::readvertise_service(ros::ServiceServer *srv)
{
	srv->shutdown();
	if (srv == &levitate_srv_)
		levitate_srv_ = nh_.advertiseService("levitate", &Bench::on_levitate, this);
	else if (srv == &land_srv_)
		land_srv_ = nh_.advertiseService("land", &Bench::on_land, this);
	else if (srv == &estop_srv_)
		estop_srv_ = nh_.advertiseService("estop", &Bench::on_estop, this);
	else if (srv == &reset_srv_)
		reset_srv_ = nh_.advertiseService("reset", &Bench::on_reset, this);
	else if (srv == &inject_srv_)
		inject_srv_ = nh_.advertiseService("sim/inject_fault", &Bench::on_inject, this);
	else if (srv == &release_srv_)
		release_srv_ = nh_.advertiseService("release", &Bench::on_release, this);
	else if (srv == &record_start_srv_)
		record_start_srv_ = nh_.advertiseService("record/start", &Bench::on_record_start, this);
	else if (srv == &record_stop_srv_)
		record_stop_srv_ = nh_.advertiseService("record/stop", &Bench::on_record_stop, this);
}

bool Bench::start()
{
	if (!load_node_config() || !build_core())
		return false;
	advertise();
	// tf, state, diagnostics, markers, the status line and MoveTo's supervision have a
	// callback queue and a thread of their own: a service that waits (levitate, land,
	// reset with its CAN recovery, a reconfigure) or a flood of goals on the main queue
	// never stops them. What both threads touch (the publishers, the action server, the
	// move) is under io_mutex_, never held while waiting.
	fast_nh_ = ros::NodeHandle(nh_);
	fast_nh_.setCallbackQueue(&fast_queue_);
	fast_spinner_.reset(new ros::AsyncSpinner(1, &fast_queue_));
	fast_spinner_->start();
	move_timer_ = fast_nh_.createWallTimer(ros::WallDuration(0.01), &Bench::on_move_timer, this);
	move_deliver_timer_ =
		nh_.createWallTimer(ros::WallDuration(0.01), &Bench::on_move_deliver, this);
	if (!cfg_.record_path.empty()) {
		bool ok = false;
		std::string msg = start_recording(cfg_.record_path, &ok);
		if (!ok) {
			error_ = "~record_path: " + msg;
			return false;
		}
		ROS_INFO("maglev bench: %s", msg.c_str());
	}
	diag_timer_ = fast_nh_.createWallTimer(ros::WallDuration(cfg_.diagnostic_period_s),
					  &Bench::on_diag_timer, this);
	master_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), &Bench::on_master_timer, this);
	if (cfg_.marker_rate_hz > 0.0)
		marker_timer_ = fast_nh_.createWallTimer(ros::WallDuration(1.0 / cfg_.marker_rate_hz),
						    &Bench::on_marker_timer, this);
	const int lrc = loop_start(bench_.loop);
	if (lrc == MAGLEV_EINVAL) {
		error_ = "loop/cpu: CPU " + std::to_string(bench_.cfg.loop.cpu) +
			 " is not a CPU of this machine the loop may run on";
		return false;
	}
	if (lrc != 0) {
		error_ = "could not start the loop thread";
		return false;
	}
	bool rt = false, locked = false;
	loop_realtime(bench_.loop, &rt, &locked);
	if (!rt && bench_.cfg.loop.rt_priority > 0)
		ROS_WARN("real-time scheduling (SCHED_FIFO %d) was not granted: the loop runs "
			 "with normal priority (see README.md, Real-time)",
			 bench_.cfg.loop.rt_priority);
	if (!locked && bench_.cfg.loop.lock_memory)
		ROS_WARN("mlockall failed: the loop's memory may be paged out");
	ROS_INFO("maglev bench: %d coils, %d gap sensors, loop %.0f Hz, backend %s%s%s, "
		 "controller model %s",
		 bench_.cfg.rig.n_coils, bench_.cfg.rig.n_sensors, bench_.cfg.loop.rate_hz,
		 cfg_.backend.c_str(), plant_.empty() ? "" : ", plant ", plant_.c_str(),
		 model_.c_str());
	tf_timer_ = fast_nh_.createWallTimer(ros::WallDuration(1.0 / cfg_.tf_rate_hz),
					&Bench::on_tf_timer, this);
	state_timer_ = fast_nh_.createWallTimer(ros::WallDuration(1.0 / cfg_.state_rate_hz),
					   &Bench::on_state_timer, this);
	if (cfg_.print_status)
		status_timer_ = fast_nh_.createWallTimer(ros::WallDuration(cfg_.status_period_s),
						    &Bench::on_status_timer, this);
	if (ros::Time::isSimTime())
		clock_check_timer_ = fast_nh_.createWallTimer(
			ros::WallDuration(kClockWaitS),
			[](const ros::WallTimerEvent &) {
				if (ros::Time::now().isZero())
					ROS_WARN("use_sim_time is set, but no /clock has arrived in %.0f s: "
						 "tf and state stamps stay at 0 until one does",
						 kClockWaitS);
			},
			true);
	if (cfg_.auto_levitate)
		request(CTL_REQ_LEVITATE);
	return true;
}

void Bench::post(const ctl_command &cmd)
{
	loop_post(bench_.loop, &cmd);
}

void Bench::request(int req)
{
	std::lock_guard<std::mutex> lock(cmd_mutex_);
	cmd_.request_seq++;
	cmd_.request = req;
	post(cmd_);
}

bool Bench::snapshot(maglev_snapshot *out)
{
	// A failed try means the loop was writing at that instant; it writes for well under a
	// microsecond, so a few retries always succeed.
	for (int i = 0; i < 1000; i++)
		if (loop_snapshot(bench_.loop, out))
			return true;
	return false;
}

namespace {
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
LogLimiter g_goal_log;

// A client's string in a reply or a log: at most 64 characters of it, and its length.
std::string client_str(const std::string &s)
{
	if (s.size() <= 64)
		return "'" + s + "'";
	return "'" + s.substr(0, 64) + "...' (" + std::to_string(s.size()) + " characters)";
}
} // namespace

std::string Bench::resolve_goal(const geometry_msgs::PoseStamped &msg, double q[AX_COUNT],
				std::string *note, double wait_s)
{
	// the core's checks (ctl_goal_pose_check, ctl_goal_from_pose: also fuzzed), tf2 between them
	char why[200] = "";
	const auto &p = msg.pose.position;
	const auto &o = msg.pose.orientation;
	const double pm[3] = {p.x, p.y, p.z}, quat[4] = {o.x, o.y, o.z, o.w};
	if (note)
		note->clear();
	if (ctl_goal_pose_check(pm, quat, cfg_.quaternion_tolerance, why, sizeof(why)))
		return why;
	if (msg.header.frame_id.empty())
		return "the goal has no frame_id";
	// a frame name from a client is bounded before anything looks it up (tf2 would
	// search and quote the whole of it)
	if (msg.header.frame_id.size() > kMaxFrameIdChars)
		return "frame_id of " + std::to_string(msg.header.frame_id.size()) +
		       " characters: longer than " + std::to_string(kMaxFrameIdChars);

	const double qn = std::sqrt(o.x * o.x + o.y * o.y + o.z * o.z + o.w * o.w);
	geometry_msgs::PoseStamped in = msg, goal;
	in.pose.orientation.x /= qn;
	in.pose.orientation.y /= qn;
	in.pose.orientation.z /= qn;
	in.pose.orientation.w /= qn;
	std::string frame = in.header.frame_id;
	if (!frame.empty() && frame[0] == '/')
		frame = frame.substr(1);
	if (frame == cfg_.base_frame) {
		goal = in;
	} else {
		// tf2's convention: at the goal's stamp (waiting up to wait_s of wall time for it:
		// tf2's own timeout runs on ros::Time, which under use_sim_time without a /clock
		// never advances), the latest transform for a zero stamp; when the stamp's is not
		// to be had but a latest one is, that one, and the reply says so
		ros::Time at = msg.header.stamp;
		std::string tf_why;
		bool at_stamp = at.isZero() || tf_buffer_.canTransform(cfg_.base_frame, frame, at);
		const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(wait_s);
		while (!at_stamp && ros::WallTime::now() < until) {
			ros::WallDuration(0.002).sleep();
			at_stamp = tf_buffer_.canTransform(cfg_.base_frame, frame, at);
		}
		if (!at_stamp) {
			if (tf_buffer_.canTransform(cfg_.base_frame, frame, ros::Time(0))) {
				if (note)
					*note = "no transform from " + client_str(frame) + " at the goal's stamp " +
						std::to_string(at.toSec()) + " s: the latest one was used";
				at = ros::Time(0);
			}
		}
		if (!tf_buffer_.canTransform(cfg_.base_frame, frame, at, &tf_why))
			return "unknown frame " + client_str(frame) + ": no transform to " +
			       cfg_.base_frame;
		try {
			geometry_msgs::TransformStamped t =
				tf_buffer_.lookupTransform(cfg_.base_frame, frame, at);
			tf2::doTransform(in, goal, t);
		} catch (const tf2::TransformException &e) {
			return "cannot transform from " + client_str(frame) + ": " +
			       std::string(e.what()).substr(0, 200);
		}
	}
	const auto &gp = goal.pose.position;
	const auto &go = goal.pose.orientation;
	const double gpm[3] = {gp.x, gp.y, gp.z}, gquat[4] = {go.x, go.y, go.z, go.w};
	if (ctl_goal_from_pose(&bench_.cfg.ctl, gpm, gquat, q, why, sizeof(why)))
		return why;
	int pad = 0;
	const double gap = model_pad_gap_min_m(&bench_.cfg.rig, q, &pad);
	if (!(gap >= bench_.cfg.ctl.pad_clearance_m)) {
		std::snprintf(why, sizeof(why),
			      "landing foot %d would be %.3f mm above its pad, closer than "
			      "pad_clearance_m (%.3f mm): low and tilted, a corner of the platform "
			      "reaches the pads",
			      pad + 1, gap * 1e3, bench_.cfg.ctl.pad_clearance_m * 1e3);
		return why;
	}
	return "";
}

void Bench::post_goal(const double q[AX_COUNT])
{
	std::lock_guard<std::mutex> lock(cmd_mutex_);
	cmd_.goal_seq++;
	std::memcpy(cmd_.goal, q, sizeof(cmd_.goal));
	post(cmd_);
}

std::string Bench::take_goal(const geometry_msgs::PoseStamped &msg)
{
	double q[AX_COUNT];
	std::string note;
	std::string why = resolve_goal(msg, q, &note, 0.0); // a stream: no waiting
	if (why.empty() && !note.empty())
		ROS_WARN_THROTTLE(5.0, "pose goal: %s", note.c_str());
	if (!why.empty())
		return why;
	// a goal on the topic replaces an action's goal: the action ends as superseded
	post_goal(q);
	return "";
}

void Bench::on_goal(const geometry_msgs::PoseStamped::ConstPtr &msg)
{
	std::string why = take_goal(*msg);
	if (!why.empty()) {
		node_goals_rejected_++;
		uint64_t more = 0;
		if (g_goal_log.allow(&more))
			ROS_WARN("pose goal rejected: %s; the platform stays where it is%s",
				 why.c_str(),
				 more ? (" (" + std::to_string(more) +
					 " more rejected before, not logged)").c_str()
				      : "");
	}
}

void Bench::on_tf_timer(const ros::WallTimerEvent &)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	ros::Time stamp = ros::Time::now();
	// never the same stamp twice; but a clock that jumped back (wall or /clock, by more
	// than a second) resets the guard, or one stray /clock far ahead would stamp every
	// transform after it with its time
	if (!last_tf_stamp_.isZero() && stamp + ros::Duration(1.0) < last_tf_stamp_) {
		ROS_WARN("the clock jumped back %.3f s (to %.3f s): tf stamps follow it",
			 (last_tf_stamp_ - stamp).toSec(), stamp.toSec());
		last_tf_stamp_ = ros::Time();
	}
	if (stamp <= last_tf_stamp_)
		stamp = last_tf_stamp_ + ros::Duration(0, 1000);
	last_tf_stamp_ = stamp;
	geometry_msgs::TransformStamped t;
	geometry_msgs::Pose p = to_pose(s.pose);
	t.header.stamp = stamp;
	t.header.frame_id = cfg_.base_frame;
	t.child_frame_id = cfg_.platform_frame;
	t.transform.translation.x = p.position.x;
	t.transform.translation.y = p.position.y;
	t.transform.translation.z = p.position.z;
	t.transform.rotation = p.orientation;
	if (tf_broadcaster_) // (none while advertise() registers again)
		tf_broadcaster_->sendTransform(t);
}

void Bench::on_state_timer(const ros::WallTimerEvent &)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	maglev_bench::MaglevState m;
	m.header.stamp = ros::Time::now();
	m.header.frame_id = cfg_.base_frame;
	m.loop_time_s = s.t_s;
	m.cycle = s.cycle;
	m.mode = static_cast<uint8_t>(s.mode);
	m.mode_name = ctl_mode_name(s.mode);
	m.faults = s.faults;
	m.backend_faults = s.hw_faults;
	m.pose = to_pose(s.pose);
	m.twist.linear.x = s.vel[AX_X];
	m.twist.linear.y = s.vel[AX_Y];
	m.twist.linear.z = s.vel[AX_Z];
	m.twist.angular.x = s.vel[AX_PSI];
	m.twist.angular.y = s.vel[AX_PHI];
	m.twist.angular.z = s.vel[AX_THETA];
	m.goal = to_pose(s.goal);
	for (int a = 0; a < AX_COUNT; a++) {
		m.reference[a] = s.ref[a];
		m.pose_error[a] = s.err[a];
	}
	for (int j = 0; j < s.n_coils; j++) {
		m.coil_names.push_back(bench_.cfg.rig.coil[j].name);
		m.coil_current_a.push_back(s.current_a[j]);
		m.coil_current_measured_a.push_back(s.current_meas_a[j]);
	}
	m.coil_current_max_abs_a = s.current_max_abs_a;
	m.currents_saturated = s.saturated != 0;
	for (int k = 0; k < s.n_sensors; k++) {
		m.sensor_names.push_back(bench_.cfg.rig.sensor[k].name);
		m.gap_m.push_back(s.gap_m[k]);
	}
	m.gap_valid_mask = s.est_used_mask;
	m.goals_accepted = s.goals_accepted;
	m.goals_rejected = s.goals_rejected + node_goals_rejected_;
	m.requests_refused = s.requests_refused;
	m.loop_rate_hz = s.loop_rate_hz;
	m.loop_overruns = s.overruns;
	m.loop_wake_latency_max_s = s.wake_latency_max_s;
	static_assert(LOOP_LATENCY_BINS == 17, "MaglevState.msg has 17 latency bins");
	for (int k = 0; k < LOOP_LATENCY_BINS; k++)
		m.loop_wake_latency_histogram[k] = s.wake_latency_hist[k];
	m.loop_cycle_time_max_s = s.cycle_time_max_s;
	m.realtime_scheduling = s.rt_sched != 0;
	m.memory_locked = s.mlocked != 0;
	if (state_pub_)
		state_pub_.publish(m);
}

// The services' decisions and waits are the application layer's (request.h): the node
// posts, polls and answers. In the main thread: the fast one publishes meanwhile.
bool Bench::run_request(int kind, std_srvs::Trigger::Response &res)
{
	maglev_snapshot s;
	bool ok = false;
	char msg[REQ_MESSAGE_MAX];
	struct req_wait w;
	const bool have = snapshot(&s);
	const int act = req_begin(&w, kind, have ? &s : nullptr, bench_.can != nullptr,
				  ros::WallTime::now().toSec(), &ok, msg, sizeof(msg));
	return finish_request(&w, act, ok, msg, res);
}

// What request.c asks of the node until it is done: recover the CAN backend, post the
// loop's request (a release: the command's mask), poll. ok and msg: begin's answer when
// act is REQ_DONE already.
bool Bench::finish_request(struct req_wait *w, int act, bool ok, const char *begin_msg,
			   std_srvs::Trigger::Response &res)
{
	maglev_snapshot s;
	char msg[REQ_MESSAGE_MAX];
	std::snprintf(msg, sizeof(msg), "%s", begin_msg);
	while (act != REQ_DONE) {
		if (act == REQ_RECOVER) {
			char err[256] = "";
			const int rc = hw_socketcan_recover(bench_.can, 2.0, err, sizeof(err));
			act = req_recovered(w, rc, err, ros::WallTime::now().toSec(), &ok, msg,
					    sizeof(msg));
			continue;
		}
		if (act == REQ_POST && w->kind == REQ_RELEASE) {
			std::lock_guard<std::mutex> lock(cmd_mutex_);
			cmd_.release_seq++;
			cmd_.release_mask = w->release_mask;
			post(cmd_);
		} else if (act == REQ_POST) {
			request(req_loop_request(w->kind));
		} else {
			ros::WallDuration(0.002).sleep();
		}
		const bool fresh = snapshot(&s);
		act = req_step(w, fresh ? &s : nullptr, ros::WallTime::now().toSec(), &ok, msg,
			       sizeof(msg));
	}
	res.success = ok;
	res.message = msg;
	return true;
}

bool Bench::on_levitate(std_srvs::Trigger::Request &, std_srvs::Trigger::Response &res)
{
	return run_request(REQ_LEVITATE, res);
}

bool Bench::on_land(std_srvs::Trigger::Request &, std_srvs::Trigger::Response &res)
{
	return run_request(REQ_LAND, res);
}

bool Bench::on_estop(std_srvs::Trigger::Request &, std_srvs::Trigger::Response &res)
{
	return run_request(REQ_ESTOP, res);
}

bool Bench::on_reset(std_srvs::Trigger::Request &, std_srvs::Trigger::Response &res)
{
	return run_request(REQ_RESET, res);
}


// ---- MoveTo ---------------------------------------------------------------------------
// The action only converts and watches: the goal goes to the loop like a pose_goal, and a
// 100 Hz wall timer compares the loop's snapshots with it.

maglev_bench::MoveToResult Bench::move_result(uint8_t status, const std::string &message,
					      const maglev_snapshot &s)
{
	using R = maglev_bench::MoveToResult;
	R r;
	r.status = status;
	r.message = message;
	if (!move_note_.empty() && status != R::INVALID_GOAL)
		r.message += " (" + move_note_ + ")";
	for (int a = 0; a < AX_COUNT; a++) // NaN: there was no valid target to compare with
		r.final_error[a] = status == R::INVALID_GOAL ? NAN : s.pose[a] - move_.goal[a];
	r.final_pose = to_pose(s.pose);
	r.elapsed_s = ros::WallTime::now().toSec() - move_.start_s;
	move_.active = false;
	return r;
}

// The main thread only (actionlib's locks are taken in its callbacks there: the fast
// thread never calls into actionlib, or the two would deadlock).
void Bench::end_move(uint8_t status, const std::string &message, const maglev_snapshot &s)
{
	pending_end_.valid = false; // this ending replaces one the supervision had decided
	deliver_end(move_result(status, message, s));
}

// From the fast thread (on_move_timer), under io_mutex_: the ending, handed to the main
// thread's on_move_deliver.
void Bench::defer_end(uint8_t status, const std::string &message, const maglev_snapshot &s)
{
	pending_end_.r = move_result(status, message, s);
	pending_end_.gen = move_gen_;
	pending_end_.valid = true;
}

void Bench::deliver_pending()
{
	std::unique_lock<std::recursive_mutex> io(io_mutex_);
	Pending end = pending_end_;
	PendingFeedback fb = pending_fb_;
	const uint64_t gen = move_gen_;
	pending_end_.valid = false;
	pending_fb_.valid = false;
	io.unlock();
	if (!move_srv_ || !move_srv_->isActive())
		return;
	if (fb.valid && fb.gen == gen && !(end.valid && end.gen == gen))
		move_srv_->publishFeedback(fb.f);
	if (end.valid && end.gen == gen)
		deliver_end(end.r);
}

void Bench::on_move_deliver(const ros::WallTimerEvent &)
{
	deliver_pending();
}

void Bench::deliver_end(const maglev_bench::MoveToResult &r)
{
	using R = maglev_bench::MoveToResult;
	const uint8_t status = r.status;
	const std::string &message = r.message;
	// a flood of bad goals must not flood the log
	static LogLimiter limiter;
	uint64_t more = 0;
	const bool log = limiter.allow(&more);
	if (status == R::SUCCEEDED) {
		if (log)
			ROS_INFO("move_to: %s", message.c_str());
		move_srv_->setSucceeded(r, message);
	} else if (status == R::PREEMPTED) {
		if (log)
			ROS_INFO("move_to: %s", message.c_str());
		move_srv_->setPreempted(r, message);
	} else {
		if (log)
			ROS_WARN("move_to aborted: %s%s", message.substr(0, 400).c_str(),
				 more ? (" (" + std::to_string(more) + " more not logged)").c_str() : "");
		move_srv_->setAborted(r, message);
	}
}

// move.h's statuses are MoveTo.action's result codes
static_assert(int(MOVE_SUCCEEDED) == maglev_bench::MoveToResult::SUCCEEDED &&
		      int(MOVE_INVALID_GOAL) == maglev_bench::MoveToResult::INVALID_GOAL &&
		      int(MOVE_NOT_LEVITATING) == maglev_bench::MoveToResult::NOT_LEVITATING &&
		      int(MOVE_TIMED_OUT) == maglev_bench::MoveToResult::TIMED_OUT &&
		      int(MOVE_FAULT) == maglev_bench::MoveToResult::FAULT &&
		      int(MOVE_LANDED) == maglev_bench::MoveToResult::LANDED &&
		      int(MOVE_PREEMPTED) == maglev_bench::MoveToResult::PREEMPTED &&
		      int(MOVE_SUPERSEDED) == maglev_bench::MoveToResult::SUPERSEDED &&
		      int(MOVE_AXES_RELEASED) == maglev_bench::MoveToResult::AXES_RELEASED,
	      "move_status and MoveTo.action's result codes");

void Bench::on_move_goal()
{
	using R = maglev_bench::MoveToResult;
	deliver_pending(); // an ending the supervision decided for the goal this one replaces
	std::unique_lock<std::recursive_mutex> io(io_mutex_); // see start()
	const auto g = move_srv_->acceptNewGoal();
	move_ = move_watch(); // not active: the supervision leaves it alone
	move_gen_++;
	pending_end_.valid = pending_fb_.valid = false;
	io.unlock();
	// (the transform may wait for the goal's stamp: not while holding the publishers)
	struct move_request req = {};
	std::string note;
	const std::string why = resolve_goal(g->target, req.goal, &note, cfg_.goal_tf_timeout_s);
	io.lock();
	for (int a = 0; a < AX_COUNT; a++)
		req.tolerance[a] = g->tolerance[a];
	req.time_limit_s = g->time_limit_s;
	req.settle_s = g->settle_s;
	move_note_ = note;
	maglev_snapshot s;
	if (!snapshot(&s)) {
		std::memset(&s, 0, sizeof(s));
		std::memcpy(move_.goal, req.goal, sizeof(move_.goal));
		move_.start_s = ros::WallTime::now().toSec();
		end_move(R::FAULT, "no state from the loop", s);
		return;
	}
	if (!move_note_.empty())
		ROS_WARN("MoveTo: %s", move_note_.c_str());
	const struct move_defaults d = {cfg_.move_tolerance_trans_m, cfg_.move_tolerance_rot_rad,
					cfg_.move_time_limit_s, cfg_.move_settle_s};
	char msg[MOVE_MESSAGE_MAX];
	// (the transform's wait does not count in the move's time)
	const int st = move_begin(&move_, &req, why.c_str(), &d, &s, ros::WallTime::now().toSec(),
				  msg, sizeof(msg));
	std::string text = msg;
	if (st == MOVE_INVALID_GOAL && move_preempted_moving_) {
		// a MoveTo it preempted was still moving: stop that one where its reference is
		if (ctl_goal_check(&bench_.cfg.ctl, s.ref, nullptr) == 0) {
			post_goal(s.ref);
			text += "; the move it preempted stops where its reference was";
		}
	}
	move_preempted_moving_ = false;
	if (st != MOVE_GOING) {
		end_move(static_cast<uint8_t>(st), text, s);
		return;
	}
	post_goal(move_.goal);
}

void Bench::on_move_preempt()
{
	deliver_pending(); // an ending already decided goes first
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	maglev_snapshot s;
	if (!move_.active || !snapshot(&s)) {
		if (move_srv_->isActive())
			move_srv_->setPreempted();
		move_.active = false;
		return;
	}
	const bool new_goal = move_srv_->isNewGoalAvailable();
	bool stop = false;
	char msg[MOVE_MESSAGE_MAX];
	move_watch w = move_; // move_result() reads the goal; move_cancel() ends the watch
	const int st = move_cancel(&w, &s, &bench_.cfg.ctl, new_goal, &stop, msg, sizeof(msg));
	if (new_goal)
		move_preempted_moving_ = true; // the new goal's callback comes next
	if (stop) // the reference brakes to rest and returns to where it was now
		post_goal(s.ref);
	end_move(static_cast<uint8_t>(st), msg, s);
}

void Bench::on_move_timer(const ros::WallTimerEvent &)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	if (!move_.active)
		return;
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	const double now = ros::WallTime::now().toSec();
	bool feedback = false;
	char msg[MOVE_MESSAGE_MAX];
	move_watch w = move_;
	const int st = move_step(&w, &s, now, &feedback, msg, sizeof(msg));
	if (st != MOVE_GOING) {
		defer_end(static_cast<uint8_t>(st), msg, s); // (reads move_'s goal and start)
		move_ = w;
		return;
	}
	move_ = w;
	if (feedback) { // 20 Hz
		maglev_bench::MoveToFeedback f;
		for (int a = 0; a < AX_COUNT; a++) {
			f.pose_error[a] = s.pose[a] - move_.goal[a];
			f.remaining[a] = s.ref[a] - move_.goal[a];
		}
		f.pose = to_pose(s.pose);
		f.elapsed_s = now - move_.start_s;
		pending_fb_.f = f; // delivered by the main thread (on_move_deliver)
		pending_fb_.gen = move_gen_;
		pending_fb_.valid = true;
	}
}

// ---- dynamic_reconfigure -------------------------------------------------------------------
// The node only converts: the core checks the safe bounds (loop_tune) and the loop applies
// the values at a cycle's start; the reply shows the loop's own values afterwards.

namespace {
void to_config(const struct ctl_tuning &t, maglev_bench::ControllerConfig &c)
{
	c.bandwidth_trans_hz = t.value[CTL_TUNE_BANDWIDTH_TRANS];
	c.bandwidth_rot_hz = t.value[CTL_TUNE_BANDWIDTH_ROT];
	c.speed_trans_m_s = t.value[CTL_TUNE_SPEED_TRANS];
	c.speed_rot_rad_s = t.value[CTL_TUNE_SPEED_ROT];
	c.accel_trans_m_s2 = t.value[CTL_TUNE_ACCEL_TRANS];
	c.accel_rot_rad_s2 = t.value[CTL_TUNE_ACCEL_ROT];
	c.jerk_trans_m_s3 = t.value[CTL_TUNE_JERK_TRANS];
	c.jerk_rot_rad_s3 = t.value[CTL_TUNE_JERK_ROT];
	c.max_error_trans_m = t.value[CTL_TUNE_MAX_ERROR_TRANS];
	c.max_error_rot_rad = t.value[CTL_TUNE_MAX_ERROR_ROT];
}

void from_config(const maglev_bench::ControllerConfig &c, struct ctl_tuning &t)
{
	t.value[CTL_TUNE_BANDWIDTH_TRANS] = c.bandwidth_trans_hz;
	t.value[CTL_TUNE_BANDWIDTH_ROT] = c.bandwidth_rot_hz;
	t.value[CTL_TUNE_SPEED_TRANS] = c.speed_trans_m_s;
	t.value[CTL_TUNE_SPEED_ROT] = c.speed_rot_rad_s;
	t.value[CTL_TUNE_ACCEL_TRANS] = c.accel_trans_m_s2;
	t.value[CTL_TUNE_ACCEL_ROT] = c.accel_rot_rad_s2;
	t.value[CTL_TUNE_JERK_TRANS] = c.jerk_trans_m_s3;
	t.value[CTL_TUNE_JERK_ROT] = c.jerk_rot_rad_s3;
	t.value[CTL_TUNE_MAX_ERROR_TRANS] = c.max_error_trans_m;
	t.value[CTL_TUNE_MAX_ERROR_ROT] = c.max_error_rot_rad;
}
} // namespace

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
	if (!reconfigure_started_) {
		// the first call: the server's values from controller.yaml, clamped to its own
		// ranges; the loop keeps what it was configured with, and the server shows it
		reconfigure_started_ = true;
		struct ctl_tuning shown;
		from_config(c, shown);
		for (int k = 0; k < CTL_TUNING_COUNT; k++)
			if (shown.value[k] != s.tuning.value[k]) {
				untunable_ |= 1u << k;
				ROS_WARN("controller/%s = %g is outside what dynamic_reconfigure may set "
					 "(%g .. %g); it stays as configured and cannot be tuned",
					 ctl_tuning_bounds[k].name, s.tuning.value[k],
					 ctl_tuning_bounds[k].min, ctl_tuning_bounds[k].max);
			}
		to_config(s.tuning, c);
		return;
	}
	struct ctl_tuning t;
	from_config(c, t);
	for (int k = 0; k < CTL_TUNING_COUNT; k++) // configured outside the tunable range
		if (untunable_ & (1u << k))
			t.value[k] = s.tuning.value[k];
	t.seq = ++tune_seq_;
	char err[256] = "";
	if (untunable_ && ctl_tuning_check(&t, 1.0 / bench_.cfg.loop.rate_hz, nullptr, 0)) {
		// only the configured out-of-range values are off: keep everything as it is
		ROS_ERROR("controller tuning refused: %s", "a value configured outside the tunable "
							   "range cannot be tuned (see the warning at "
							   "start-up)");
		to_config(s.tuning, c);
		return;
	}
	if (loop_tune(bench_.loop, &t, err, sizeof(err))) {
		ROS_ERROR("controller tuning refused, the values before stay: %s", err);
		to_config(s.tuning, c);
		return;
	}
	ros::WallTime end = ros::WallTime::now() + ros::WallDuration(0.5);
	while (ros::WallTime::now() < end && !(snapshot(&s) && s.tuning_seq == t.seq))
		ros::WallDuration(0.002).sleep();
	if (s.tuning_seq != t.seq) {
		ROS_ERROR("controller tuning: the loop did not take it within 0.5 s");
		return;
	}
	to_config(s.tuning, c);
	ROS_INFO("controller tuned: bandwidth %.3g / %.3g Hz, speed %.3g m/s %.3g rad/s, "
		 "tracking limit %.3g m %.3g rad",
		 c.bandwidth_trans_hz, c.bandwidth_rot_hz, c.speed_trans_m_s, c.speed_rot_rad_s,
		 c.max_error_trans_m, c.max_error_rot_rad);
}

// ---- rviz markers ------------------------------------------------------------------------
// coil_current: each coil as a cylinder on its axis, its height |I| / limit of the coil's
// length (at least a sliver), red for positive and blue for negative current, brighter
// with |I| / limit, grey when off. coil_force: an arrow at each magnet, the force its
// coil exerts on the platform (the linear model's B column times the setpoint; the other
// coils' share on that magnet is 1e-2 .. 1e-4 of it), marker_force_scale_m_per_n long.

void Bench::on_marker_timer(const ros::WallTimerEvent &)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	if (marker_pub_.getNumSubscribers() == 0)
		return;
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	static struct view_coil v[MAGLEV_MAX_COILS]; // this timer's only
	view_coils(&bench_, &s, cfg_.marker_force_scale_m_per_n, v);
	visualization_msgs::MarkerArray arr;
	const ros::Time stamp = ros::Time::now();
	for (int j = 0; j < bench_.cfg.rig.n_coils; j++) {
		visualization_msgs::Marker m;
		m.header.frame_id = cfg_.base_frame;
		m.header.stamp = stamp;
		m.ns = "coil_current";
		m.id = j;
		m.type = visualization_msgs::Marker::CYLINDER;
		m.action = visualization_msgs::Marker::ADD;
		m.pose.position.x = v[j].center_m[0];
		m.pose.position.y = v[j].center_m[1];
		m.pose.position.z = v[j].center_m[2];
		m.pose.orientation.x = v[j].quat_xyzw[0];
		m.pose.orientation.y = v[j].quat_xyzw[1];
		m.pose.orientation.z = v[j].quat_xyzw[2];
		m.pose.orientation.w = v[j].quat_xyzw[3];
		m.scale.x = m.scale.y = v[j].diameter_m;
		m.scale.z = v[j].height_m;
		m.color.a = 0.8f;
		m.color.r = v[j].rgb[0];
		m.color.g = v[j].rgb[1];
		m.color.b = v[j].rgb[2];
		arr.markers.push_back(m);

		visualization_msgs::Marker f;
		f.header = m.header;
		f.ns = "coil_force";
		f.id = j;
		f.type = visualization_msgs::Marker::ARROW;
		f.action = visualization_msgs::Marker::ADD;
		f.pose.orientation.w = 1.0;
		geometry_msgs::Point p0, p1;
		p0.x = v[j].force_from_m[0];
		p0.y = v[j].force_from_m[1];
		p0.z = v[j].force_from_m[2];
		p1.x = v[j].force_to_m[0];
		p1.y = v[j].force_to_m[1];
		p1.z = v[j].force_to_m[2];
		f.points.push_back(p0);
		f.points.push_back(p1);
		f.scale.x = 0.0005; // shaft diameter
		f.scale.y = 0.001;  // head diameter
		f.scale.z = 0.001;  // head length
		f.color.a = 1.0f;
		f.color.g = 0.8f;
		f.color.r = 0.9f;
		arr.markers.push_back(f);
	}
	if (marker_pub_)
		marker_pub_.publish(arr);
}

// ---- the full-rate recorder ----------------------------------------------------------------

// name: relative to ~record_dir (an absolute path only inside it; the core refuses the
// rest, ".." and symlinks: recorder_start), "" for maglev-<date>-<time>.rec.
std::string Bench::start_recording(const std::string &name_in, bool *ok)
{
	*ok = false;
	std::string name = name_in;
	if (name.size() > 255)
		return "not recording: a name of " + std::to_string(name.size()) +
		       " characters (at most 255)";
	if (name.empty()) {
		char stamp[64];
		std::time_t now = std::time(nullptr);
		std::strftime(stamp, sizeof(stamp), "maglev-%Y%m%d-%H%M%S.rec", std::localtime(&now));
		name = stamp;
	}
	struct recorder_header h;
	recorder_header_init(&h, &bench_.cfg.rig, bench_.cfg.loop.rate_hz);
	h.start_unix_s = ros::WallTime::now().toSec();
	char err[320] = "";
	const uint64_t max_bytes = static_cast<uint64_t>(cfg_.record_max_mb * 1e6);
	if (recorder_start(rec_, cfg_.record_dir.c_str(), name.c_str(), max_bytes, &h, err,
		      sizeof(err)))
		return std::string("not recording: ") + err;
	*ok = true;
	struct recorder_stats st;
	recorder_get_stats(rec_, &st);
	return "recording every cycle (" + std::to_string(static_cast<int>(bench_.cfg.loop.rate_hz)) +
	       " Hz) to " + st.path + " (at most " + std::to_string((long long)cfg_.record_max_mb) +
	       " MB)";
}

bool Bench::on_record_start(maglev_bench::RecordStart::Request &req,
			    maglev_bench::RecordStart::Response &res)
{
	bool ok = false;
	res.message = start_recording(req.path, &ok);
	res.success = ok;
	struct recorder_stats st;
	recorder_get_stats(rec_, &st);
	res.path = ok ? st.path : ""; // a failed start wrote nothing anywhere
	if (!ok)
		ROS_WARN_THROTTLE(1.0, "record/start: %s", res.message.substr(0, 300).c_str());
	if (ok)
		ROS_INFO("maglev bench: %s", res.message.c_str());
	return true;
}

bool Bench::on_record_stop(maglev_bench::RecordStop::Request &,
			   maglev_bench::RecordStop::Response &res)
{
	struct recorder_stats st;
	recorder_get_stats(rec_, &st);
	if (!st.active) {
		res.message = "not recording";
		return true;
	}
	int rc = recorder_stop(rec_, &st);
	res.path = st.path;
	res.samples = st.written;
	res.first_cycle = st.first_cycle;
	res.last_cycle = st.last_cycle;
	res.dropped = st.dropped;
	res.write_errors = st.write_errors;
	res.success = rc == 0;
	char buf[400];
	std::snprintf(buf, sizeof(buf),
		      "%s: %llu samples in the file, cycles %llu .. %llu, %llu dropped, %llu lost "
		      "to write errors (a full disk), %llu past the size limit%s",
		      st.path, (unsigned long long)st.written, (unsigned long long)st.first_cycle,
		      (unsigned long long)st.last_cycle, (unsigned long long)st.dropped,
		      (unsigned long long)st.write_errors, (unsigned long long)st.over_limit,
		      rc ? " (closing the file failed)" : "");
	res.message = buf;
	if (st.dropped || st.write_errors || st.over_limit || rc)
		ROS_WARN("recording stopped: %s", buf);
	else
		ROS_INFO("recording stopped: %s", buf);
	return true;
}

// ---- the free-vibration experiment: releasing axes ------------------------------------------

bool Bench::on_release(maglev_bench::Release::Request &req, maglev_bench::Release::Response &res)
{
	uint32_t mask = 0;
	for (const std::string &n : req.axes) {
		int a = -1;
		for (int k = 0; k < AX_COUNT; k++)
			if (n == req_ros_axis_name(k))
				a = k;
		if (a < 0) {
			res.message = client_str(n) + " is not an axis (x y z roll pitch yaw)";
			return true;
		}
		mask |= 1u << a;
	}
	maglev_snapshot s;
	bool ok = false;
	char msg[REQ_MESSAGE_MAX];
	struct req_wait w;
	const bool have = snapshot(&s);
	const int act = req_release_begin(&w, mask, &bench_.model.lin, model_.c_str(),
					  have ? &s : nullptr, ros::WallTime::now().toSec(), &ok, msg,
					  sizeof(msg));
	std_srvs::Trigger::Response r;
	finish_request(&w, act, ok, msg, r);
	res.success = r.success;
	res.message = r.message;
	if (r.success)
		ROS_INFO("maglev bench: %s", r.message.c_str());
	return true;
}

// ---- fault injection (simulated rig) -----------------------------------------------------

bool Bench::on_inject(maglev_bench::InjectFault::Request &req,
		      maglev_bench::InjectFault::Response &res)
{
	if (cfg_.backend != "sim") {
		res.message = "fault injection is the simulated rig's (~backend: sim); on the CAN "
			      "backend, use maglev_rig_emulator's fault options";
		return true;
	}
	struct sim_faults f = {};
	f.silent_mask = req.silent_sensor_mask;
	f.stuck_mask = req.stuck_sensor_mask;
	f.noisy_mask = req.noisy_sensor_mask;
	f.noise_factor = req.noisy_sensor_mask ? req.noise_factor : 1.0;
	f.sample_loss = req.sample_loss;
	f.offset_mask = req.offset_sensor_mask;
	f.offset_m = req.offset_m;
	f.amp_overtemp_mask = req.amp_overtemp_mask;
	f.amp_overcurrent_mask = req.amp_overcurrent_mask;
	char err[200];
	if (bench_sim_faults(&bench_, &f, err, sizeof(err)) != 0) {
		res.message = err;
		return true;
	}
	{
		std::lock_guard<std::recursive_mutex> io(io_mutex_); // diag_backend reads it
		sim_faults_ = f;
	}
	auto names = [](uint32_t mask, int n, auto name) {
		std::string out;
		for (int k = 0; k < n; k++)
			if (mask & (1u << k))
				out += std::string(out.empty() ? "" : ", ") + name(k);
		return out;
	};
	auto sensor = [this](int k) { return std::string(bench_.cfg.rig.sensor[k].name); };
	auto coil = [this](int k) { return std::string(bench_.cfg.rig.coil[k].name); };
	std::string what;
	auto add = [&what](const std::string &label, const std::string &list) {
		if (!list.empty())
			what += (what.empty() ? "" : "; ") + label + ": " + list;
	};
	add("silent sensors", names(f.silent_mask, bench_.cfg.rig.n_sensors, sensor));
	add("stuck sensors", names(f.stuck_mask, bench_.cfg.rig.n_sensors, sensor));
	add("noisy sensors (x" + std::to_string(f.noise_factor) + ")",
	    names(f.noisy_mask, bench_.cfg.rig.n_sensors, sensor));
	add("sensors offset by " + std::to_string(1e6 * f.offset_m) + " um",
	    names(f.offset_mask, bench_.cfg.rig.n_sensors, sensor));
	if (f.sample_loss > 0.0)
		what += (what.empty() ? "" : "; ") + std::string("sensor samples lost: ") +
			std::to_string(100.0 * f.sample_loss) + " %";
	add("amplifiers over-temperature", names(f.amp_overtemp_mask, bench_.cfg.rig.n_coils, coil));
	add("amplifiers over-current (off)", names(f.amp_overcurrent_mask, bench_.cfg.rig.n_coils, coil));
	res.success = true;
	res.message = what.empty() ? "no fault injected: every sensor answers" : what;
	const bool none = what.empty();
	if (none)
		ROS_INFO("fault injection: %s", res.message.c_str());
	else
		ROS_WARN("fault injection: %s", res.message.c_str());
	return true;
}

// ---- /diagnostics ------------------------------------------------------------------------
// Levels: ERROR when the bench cannot do its job (a latched fault, a backend fault, the
// loop far off its rate); WARN when it does it with less margin (overruns, a sensor left
// out, currents at their limits, frames refused, no real-time scheduling); OK otherwise.

void Bench::on_diag_timer(const ros::WallTimerEvent &e)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	Diag &d = diag_s_;
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	d.have_prev = d.s.cycle > 0;
	d.prev = d.s;
	d.s = s;
	d.can_prev = d.can;
	if (bench_.can)
		hw_socketcan_stats(bench_.can, &d.can);
	d.period_s = (e.current_real - e.last_real).toSec();
	if (diag_)
		diag_->force_update();
}

// The five parts' health is the application layer's (health.h); the node copies it.
struct health_input Bench::health_input_of(struct recorder_stats *rs) const
{
	const Diag &d = diag_s_;
	struct health_input in = {};
	in.bench = &bench_;
	in.s = &d.s;
	in.prev = d.have_prev ? &d.prev : nullptr;
	in.can = bench_.can ? &d.can : nullptr;
	in.can_prev = bench_.can && d.have_prev ? &d.can_prev : nullptr;
	if (rs && rec_) {
		recorder_get_stats(rec_, rs);
		in.rec = rs;
	}
	in.injected = bench_.can ? nullptr : &sim_faults_;
	in.node_goals_rejected = node_goals_rejected_;
	return in;
}

namespace {
void copy_health(const struct health_status &h, diagnostic_updater::DiagnosticStatusWrapper &st)
{
	using D = diagnostic_msgs::DiagnosticStatus;
	static_assert(int(HEALTH_OK) == int(D::OK) && int(HEALTH_WARN) == int(D::WARN) &&
			      int(HEALTH_ERROR) == int(D::ERROR),
		      "health levels are diagnostic_msgs' levels");
	st.summary(static_cast<unsigned char>(h.level), h.message);
	for (int k = 0; k < h.n; k++)
		st.add(h.values[k].key, h.values[k].value);
}
} // namespace

void Bench::diag_loop(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	struct recorder_stats rs;
	const struct health_input in = health_input_of(&rs);
	health_loop(&in, &health_);
	copy_health(health_, st);
}

void Bench::diag_backend(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	const struct health_input in = health_input_of(nullptr);
	health_backend(&in, &health_);
	copy_health(health_, st);
}

void Bench::diag_coils(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	const struct health_input in = health_input_of(nullptr);
	health_coils(&in, &health_);
	copy_health(health_, st);
}

void Bench::diag_sensors(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	const struct health_input in = health_input_of(nullptr);
	health_sensors(&in, &health_);
	copy_health(health_, st);
}

void Bench::diag_controller(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	const struct health_input in = health_input_of(nullptr);
	health_controller(&in, &health_);
	copy_health(health_, st);
}

// The bench's service names: ERROR for a while after one was found taken by another
// node (check_service_owners), with which and by whom; it was registered again.
void Bench::diag_names(diagnostic_updater::DiagnosticStatusWrapper &st)
{
	using diagnostic_msgs::DiagnosticStatus;
	st.add("services taken and registered again", names_taken_count_);
	const bool recent = names_taken_count_ > 0 &&
			    (ros::WallTime::now() - names_taken_at_).toSec() < kNamesErrorHoldS;
	if (recent)
		st.summary(DiagnosticStatus::ERROR, "another node registered the bench's service " +
							    names_taken_ + "; registered again");
	else
		st.summary(DiagnosticStatus::OK, "every service of the bench is its own");
}

void Bench::on_status_timer(const ros::WallTimerEvent &)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	double et = std::sqrt(s.err[0] * s.err[0] + s.err[1] * s.err[1] + s.err[2] * s.err[2]);
	double er = std::sqrt(s.err[3] * s.err[3] + s.err[4] * s.err[4] + s.err[5] * s.err[5]);
	std::printf("maglev t=%7.1fs mode=%-8s err=%7.2f um %7.2f urad  z=%+8.4f mm  "
		    "imax=%.3f A  loop=%6.1f Hz overruns=%llu faults=%s\n",
		    s.t_s, ctl_mode_name(s.mode), et * 1e6, er * 1e6, s.pose[AX_Z] * 1e3,
		    s.current_max_abs_a, s.loop_rate_hz, (unsigned long long)s.overruns,
		    (fault_names(s.faults) + backend_fault_names(s.hw_faults)).c_str());
	std::fflush(stdout);
}

bool Bench::land_and_wait(double timeout_s)
{
	if (!bench_.loop)
		return true;
	request(CTL_REQ_LAND);
	ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
	maglev_snapshot s;
	// give the loop a few cycles to take the request
	ros::WallDuration(0.05).sleep();
	while (ros::WallTime::now() < end) {
		if (snapshot(&s) && s.mode == CTL_IDLE)
			return true;
		ros::spinOnce();
		ros::WallDuration(0.01).sleep();
	}
	return false;
}

void Bench::stop()
{
	if (fast_spinner_) {
		fast_spinner_->stop(); // no timer of the fast queue runs from here on
		fast_spinner_.reset();
	}
	if (bench_opened_) {
		bench_close(&bench_); // stops the loop's thread; the backend is stopped safely
		bench_opened_ = false;
	}
	if (rec_) {
		struct recorder_stats st;
		recorder_get_stats(rec_, &st);
		const bool was_recording = st.active;
		recorder_stop(rec_, &st);
		if (was_recording)
			std::printf("maglev bench: recording closed: %s, %llu samples, %llu dropped\n",
				    st.path, (unsigned long long)st.written,
				    (unsigned long long)st.dropped);
		recorder_destroy(rec_);
		rec_ = nullptr;
	}
}

} // namespace maglev
