// controllers.cpp - switching the controller while levitating (the services
// controller/list, load, switch, unload, registered with the bench's others: the bench's
// plug-ins, bench.h), the external controller's command
// topics, the standard pose and twist topics it reads, and the latency histograms.
// The decisions are the application layer's; this converts and answers.
#include "node.h"

#include <cmath>

#include "convert.h"

namespace maglev {

// What a client's name may be said as in an answer (client_str: bounded, printable).
static std::string said(const std::string &name)
{
	return client_str(name);
}

// A name with a NUL (C would read another name), a control character or a byte outside
// ASCII is refused before anything reads it, and never echoed: "" when fine, else why.
static std::string bad_name(const std::string &name)
{
	for (unsigned char ch : name)
		if (ch < 0x20 || ch > 0x7e)
			return "a name with a NUL, a control character or a byte outside ASCII: the "
			       "controllers' names are [a-z0-9_]";
	return "";
}

void Bench::advertise_controllers(bool again)
{
	// (the services are the bench's others', advertise_service(): their names are kept
	// the bench's like the others', names.cpp)
	if (again) { // (roscpp registers a topic it already has only once: shut down first)
		ext_wrench_sub_.shutdown();
		ext_currents_sub_.shutdown();
		ros::Publisher old[5];
		{
			std::lock_guard<std::recursive_mutex> io(io_mutex_);
			old[0] = pose_pub_, old[1] = twist_pub_, old[2] = latency_pub_,
			old[3] = plugin_latency_pub_, old[4] = wrench_pub_;
			pose_pub_ = twist_pub_ = latency_pub_ = plugin_latency_pub_ = wrench_pub_ =
				ros::Publisher();
		}
		for (ros::Publisher &p : old)
			p.shutdown();
	}
	ros::NodeHandle c(nh_, "controller");
	// the external controller's commands on a queue and thread of their own: a service
	// that waits on the main queue must not make them late
	ros::NodeHandle e(ext_nh_, "controller/external");
	ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
	ext_wrench_sub_ = e.subscribe("wrench", 10, &Bench::on_ext_wrench, this, hints);
	ext_currents_sub_ = e.subscribe("currents", 10, &Bench::on_ext_currents, this, hints);
	ros::Publisher pose = nh_.advertise<geometry_msgs::PoseStamped>("pose", 10);
	ros::Publisher twist = nh_.advertise<geometry_msgs::TwistStamped>("twist", 10);
	ros::Publisher wrench = nh_.advertise<geometry_msgs::WrenchStamped>("wrench_commanded", 10);
	ros::Publisher lat = nh_.advertise<maglev_bench::LatencyHistogram>("latency", 2);
	ros::Publisher plat = c.advertise<maglev_bench::LatencyHistogram>("latency", 2);
	std::lock_guard<std::recursive_mutex> io(io_mutex_);
	pose_pub_ = pose;
	twist_pub_ = twist;
	wrench_pub_ = wrench;
	latency_pub_ = lat;
	plugin_latency_pub_ = plat;
}

bool Bench::on_ctl_list(maglev_bench::ListControllers::Request &,
			maglev_bench::ListControllers::Response &res)
{
	std::lock_guard<std::mutex> lock(plugin_mutex_);
	maglev_snapshot s;
	const bool have = snapshot(&s);
	const int active = have ? s.plugin_slot : -1;
	res.names.push_back(BENCH_PLUGIN_BUILTIN);
	res.paths.push_back("");
	res.states.push_back(active < 0 ? (have && s.mode == CTL_HOLD ? "holding" : "selected")
					: "loaded");
	res.active = BENCH_PLUGIN_BUILTIN;
	for (int k = 0; k < LOOP_PLUGINS_MAX; k++) {
		const auto &p = bench_.plugins[k];
		if (!p.ops)
			continue;
		res.names.push_back(p.ops->name);
		res.paths.push_back(p.lib.path);
		std::string state = "loaded";
		if (bench_plugin_given_up(&bench_, k))
			state = "given up (its thread is stuck in its code: never run again; "
				"unload it)";
		else if (have && p.slot == active) {
			res.active = p.ops->name;
			state = s.plugin_running ? "holding"
				: s.plugin_stopped ? std::string("stopped: ") +
							 ctl_plugin_stop_name(s.plugin_stopped)
						   : "selected";
		}
		res.states.push_back(state);
	}
	return true;
}

bool Bench::on_ctl_load(maglev_bench::LoadController::Request &req,
			maglev_bench::LoadController::Response &res)
{
	std::lock_guard<std::mutex> lock(plugin_mutex_);
	char err[700];
	struct param_source src = {&nh_, ros_get, ros_get_str, ros_get_list};
	if (!(res.message = bad_name(req.name)).empty()) {
		res.success = false;
		return true;
	}
	const int k = bench_plugin_load(&bench_, req.name.c_str(), &src, false, err, sizeof(err));
	res.success = k >= 0;
	res.message = k >= 0 ? std::string("loaded ") + bench_.plugins[k].ops->name +
				       (bench_.plugins[k].lib.path[0]
						? std::string(" (") + bench_.plugins[k].lib.path + ")"
						: std::string(" (the bench's topic-driven one)"))
			     : std::string(err);
	if (k >= 0)
		ROS_INFO("maglev bench: %s", res.message.c_str());
	return true;
}

bool Bench::on_ctl_switch(maglev_bench::SwitchController::Request &req,
			  maglev_bench::SwitchController::Response &res)
{
	std::lock_guard<std::mutex> lock(plugin_mutex_);
	char err[400];
	if (!(res.message = bad_name(req.name)).empty()) {
		res.success = false;
		return true;
	}
	const int rc = bench_plugin_switch(&bench_, req.name.c_str(), REQ_TAKE_TIMEOUT_S, err,
					   sizeof(err));
	res.success = rc == 0;
	if (rc) {
		res.message = err;
		return true;
	}
	maglev_snapshot s;
	const int mode = snapshot(&s) ? s.mode : -1;
	const std::string name = req.name.empty() ? BENCH_PLUGIN_BUILTIN : req.name;
	res.message = "the hold is " + name + "'s" + // (a name loaded, or builtin)
		      (mode == CTL_HOLD	     ? " from now on"
		       : mode == CTL_LIFTOFF ? ", once this lift-off holds"
					     : ", from the next lift-off's hold on");
	// (a client switching in a loop must not flood the log)
	ROS_INFO_THROTTLE(1.0, "maglev bench: %s", res.message.c_str());
	return true;
}

bool Bench::on_ctl_unload(maglev_bench::UnloadController::Request &req,
			  maglev_bench::UnloadController::Response &res)
{
	std::lock_guard<std::mutex> lock(plugin_mutex_);
	char err[400];
	if (!(res.message = bad_name(req.name)).empty()) {
		res.success = false;
		return true;
	}
	const int rc = bench_plugin_unload(&bench_, req.name.c_str(), err, sizeof(err));
	res.success = rc == 0;
	res.message = rc ? std::string(err) : "unloaded " + said(req.name);
	return true;
}

// A command for the external controller: refused (counted, said once a while) when it is
// not one, or no external controller is loaded; the bench applies it within its limits.
void Bench::post_external(struct ctl_external_cmd &c)
{
	char err[200];
	std::lock_guard<std::mutex> lock(plugin_mutex_);
	struct ctl_external *x = bench_external(&bench_);
	if (!x) {
		ext_refused_++;
		ROS_WARN_THROTTLE(5.0, "maglev bench: a command on controller/external, but the "
				  "external controller is not loaded (controller/load external): "
				  "dropped (%llu so far)", (unsigned long long)ext_refused_);
		return;
	}
	if (ctl_external_post(x, &c, err, sizeof(err))) {
		ext_refused_++;
		ROS_WARN_THROTTLE(5.0, "maglev bench: controller/external: %s: dropped (%llu so far)",
				  err, (unsigned long long)ext_refused_);
	}
}

void Bench::on_ext_wrench(const geometry_msgs::WrenchStamped::ConstPtr &m)
{
	struct ctl_external_cmd c = {};
	c.kind = CTL_PLUGIN_WRENCH;
	// (in the base frame, about the platform's centre: the core's axes, torques about
	// x, y, z)
	if (!m->header.frame_id.empty() && m->header.frame_id != cfg_.base_frame) {
		ext_refused_++;
		ROS_WARN_THROTTLE(5.0, "maglev bench: controller/external/wrench in frame %s: "
				  "only %s is taken; dropped",
				  said(m->header.frame_id).c_str(), cfg_.base_frame.c_str());
		return;
	}
	const double w[AX_COUNT] = {m->wrench.force.x,  m->wrench.force.y,  m->wrench.force.z,
				    m->wrench.torque.x, m->wrench.torque.y, m->wrench.torque.z};
	for (int a = 0; a < AX_COUNT; a++)
		c.wrench[a] = w[a];
	post_external(c);
}

void Bench::on_ext_currents(const maglev_bench::CoilCurrents::ConstPtr &m)
{
	struct ctl_external_cmd c = {};
	c.kind = CTL_PLUGIN_CURRENTS;
	c.n_coils = m->current_a.size() > MAGLEV_MAX_COILS ? -1
							   : static_cast<int32_t>(m->current_a.size());
	for (size_t j = 0; j < m->current_a.size() && j < MAGLEV_MAX_COILS; j++)
		c.current_a[j] = m->current_a[j];
	post_external(c);
}

// The standard topics at the state's rate: the pose, and the twist with the angular
// velocity (view_angular_velocity), both in the base frame. Under io_mutex_.
void Bench::publish_pose_twist(const maglev_snapshot &s, const ros::Time &stamp)
{
	geometry_msgs::PoseStamped p;
	p.header.stamp = stamp;
	p.header.frame_id = cfg_.base_frame;
	p.pose = to_pose(s.pose);
	geometry_msgs::TwistStamped t;
	t.header = p.header;
	t.twist.linear = to_vector3(&s.vel[AX_X]);
	double w[3];
	view_angular_velocity(s.pose, s.vel, w);
	t.twist.angular = to_vector3(w);
	geometry_msgs::WrenchStamped wr;
	wr.header = p.header;
	wr.wrench = to_wrench(s.wrench_cmd);
	if (wrench_pub_)
		wrench_pub_.publish(wr);
	if (pose_pub_)
		pose_pub_.publish(p);
	if (twist_pub_)
		twist_pub_.publish(t);
}

static maglev_bench::LatencyHistogram to_msg(const struct lat_window &w, const char *name,
					     double window_s)
{
	maglev_bench::LatencyHistogram m;
	m.header.stamp = ros::Time::now();
	m.name = name;
	m.window_s = window_s;
	m.samples = w.samples;
	m.samples_total = w.samples_total;
	m.p50_s = w.p50_s;
	m.p99_s = w.p99_s;
	m.max_s = w.max_s;
	m.max_total_s = w.max_total_s;
	m.bin_width_s = LAT_HIST_BIN_S;
	m.counts.assign(w.counts, w.counts + w.n_bins);
	return m;
}

// Once a second: each histogram's window (loop_latency_take; this timer is their one
// reader).
void Bench::on_latency_timer(const ros::WallTimerEvent &)
{
	const ros::WallTime now = ros::WallTime::now();
	const double window_s = latency_t0_.isZero() ? 1.0 : (now - latency_t0_).toSec();
	latency_t0_ = now;
	loop_latency_take(bench_.loop, LOOP_LATENCY_WAKE, &lat_window_);
	maglev_bench::LatencyHistogram wake = to_msg(lat_window_, "wake_up", window_s);
	loop_latency_take(bench_.loop, LOOP_LATENCY_PLUGIN, &lat_window_);
	maglev_snapshot s;
	const char *name = snapshot(&s) && s.plugin_name[0] ? s.plugin_name : "";
	maglev_bench::LatencyHistogram plug = to_msg(lat_window_, name, window_s);
	plugin_p99_s_ = lat_window_.samples ? lat_window_.p99_s : NAN;
	std::lock_guard<std::recursive_mutex> io(io_mutex_);
	if (latency_pub_)
		latency_pub_.publish(wake);
	if (plugin_latency_pub_)
		plugin_latency_pub_.publish(plug);
}

} // namespace maglev
