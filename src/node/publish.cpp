// publish.cpp - what the node publishes from the loop's snapshots: the platform's tf frame,
// the state topic, the status line, and /diagnostics, whose levels are health.h's: ERROR
// when the bench cannot do its job (a latched fault, a backend fault, the loop far off its
// rate), WARN when it does it with less margin, OK otherwise.
#include "node.h"

#include <cstdio>

#include <geometry_msgs/TransformStamped.h>

#include "convert.h"
#include "maglev_bench/MaglevState.h"

namespace maglev {

void Bench::on_tf_timer(const ros::WallTimerEvent &)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	// never the same stamp twice, but following a clock that jumped back (stamp.h)
	const ros::Time now = ros::Time::now();
	uint64_t back_ns = 0;
	ros::Time stamp;
	stamp.fromNSec(stamp_next(&tf_stamp_, now.toNSec(), &back_ns));
	if (back_ns)
		ROS_WARN("the clock jumped back %.3f s (to %.3f s): tf stamps follow it",
			 1e-9 * static_cast<double>(back_ns), now.toSec());
	geometry_msgs::TransformStamped t;
	const geometry_msgs::Pose p = to_pose(s.pose);
	t.header.stamp = stamp;
	t.header.frame_id = cfg_.base_frame;
	t.child_frame_id = cfg_.platform_frame;
	t.transform.translation = to_vector3(s.pose); // (x, y, z first)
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
	m.twist.linear = to_vector3(&s.vel[AX_X]);
	double w[3];
	view_angular_velocity(s.pose, s.vel, w); // (the base frame's, REP 103)
	m.twist.angular = to_vector3(w);
	for (int k = 0; k < 3; k++)
		m.euler_rates[k] = s.vel[AX_PSI + k]; // roll, pitch, yaw rates
	m.wrench_commanded = to_wrench(s.wrench_cmd);
	for (int a = 0; a < AX_COUNT; a++)
		if (s.released_mask & (1u << a))
			m.released_axes.push_back(req_ros_axis_name(a));
	m.release_left_s = s.release_left_s;
	m.releases_expired = s.releases_expired;
	m.goal = to_pose(s.goal);
	for (int a = 0; a < AX_COUNT; a++) {
		m.reference[a] = s.ref[a];
		m.pose_error[a] = s.err[a];
	}
	for (int j = 0; j < s.n_coils; j++) {
		m.coil_names.push_back(bench_.cfg.rig.coil[j].name);
		m.coil_current_a.push_back(s.current_a[j]);
		m.coil_current_measured_a.push_back(s.current_meas_a[j]);
		m.coil_temperature_c.push_back(s.coil_temp_c[j]);
	}
	m.coil_temperature_land_c = s.coil_temp_land_c;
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
	m.controller_plugin = s.plugin_name;
	m.controller_plugin_running = s.plugin_running != 0;
	m.controller_plugin_stopped = s.plugin_stopped ? ctl_plugin_stop_name(s.plugin_stopped) : "";
	m.controller_plugin_cycles = s.plugin_cycles;
	m.controller_plugin_limited = s.plugin_limited;
	m.controller_plugin_clamped = s.plugin_clamped;
	m.controller_plugin_takeovers = s.plugin_takeovers;
	m.controller_plugin_late = s.plugin_late;
	m.controller_plugin_time_max_s = s.plugin_time_max_s;
	m.controller_plugin_time_p99_s = plugin_p99_s_;
	if (state_pub_)
		state_pub_.publish(m);
	publish_pose_twist(s, m.header.stamp);
}

void Bench::on_status_timer(const ros::WallTimerEvent &)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	char line[HEALTH_STATUS_LINE_MAX];
	const std::string &ns = nh_.getNamespace(); // (the bench's, e.g. /bench_a)
	health_status_line(&s, ns.c_str() + (ns.size() > 1 && ns[0] == '/' ? 1 : 0), line,
			   sizeof(line));
	std::printf("%s\n", line);
	std::fflush(stdout);
}

// ---- /diagnostics ----------------------------------------------------------------------

void Bench::on_diag_timer(const ros::WallTimerEvent &)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	if (health_period_take(&period_, &bench_) && diag_)
		diag_->force_update();
}


// One of the five parts (health_loop, ...), from the period's snapshots.
void Bench::diag_part(void (*fn)(const struct health_input *, struct health_status *),
		      diagnostic_updater::DiagnosticStatusWrapper &st)
{
	// the recorder's counters only for the loop's part, the one that reports them (each
	// read takes the recorder's lock)
	struct recorder_stats rs;
	const bool rec = fn == health_loop && rec_;
	if (rec)
		recorder_get_stats(rec_, &rs);
	struct health_input in;
	health_input_of(&in, &period_, &bench_, rec ? &rs : nullptr, &sim_faults_,
			node_goals_rejected_);
	in.plugin_time_p99_s = plugin_p99_s_;
	fn(&in, &health_);
	to_diagnostic(health_, st);
}

} // namespace maglev
