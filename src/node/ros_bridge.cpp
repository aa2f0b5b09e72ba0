// ros_bridge.cpp - the node's life: its settings, the core's assembly, start-up, the loop's
// landing and shutdown (the class: ros_bridge.h).
#include "ros_bridge.h"

#include <cstdlib>
#include <cstdio>
#include <cstring>

#include "convert.h"

extern "C" {
#include "maglev/cansock.h"
#include "maglev/params.h"
}

namespace maglev {

Bench::Bench(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh)
{
	bench_cmd_init(&cmd_, nullptr);
}

Bench::~Bench()
{
	stop();
	bench_cmd_destroy(&cmd_);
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
	// the record directory: ~record_dir, or $ROS_HOME/maglev/records (ROS_HOME: ~/.ros)
	std::string dir;
	const bool dir_set = pnh_.getParam("record_dir", dir);
	char dir_buf[NODE_RECORD_DIR_MAX + 2];
	if (node_params_record_dir(dir_set ? dir.c_str() : nullptr, std::getenv("ROS_HOME"),
				   std::getenv("HOME"), dir_buf, sizeof(dir_buf), err, sizeof(err))) {
		error_ = std::string("~") + err;
		return false;
	}
	cfg_.record_dir = dir_buf;
	cfg_.coil_temp_file_set = pnh_.getParam("coil_temp_file", cfg_.coil_temp_file);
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
	bench_cmd_attach(&cmd_, bench_.loop);
	// the coils' heat of the last run on this rig, cooled since (heat_memory.h)
	char heat_path[NODE_RECORD_DIR_MAX + 2], note[512];
	if (node_params_heat_file(cfg_.coil_temp_file_set ? cfg_.coil_temp_file.c_str() : nullptr,
				  !bench_.sim_open, nh_.getNamespace().c_str(), std::getenv("ROS_HOME"),
				  std::getenv("HOME"), heat_path, sizeof(heat_path), err, sizeof(err)) ||
	    heat_keeper_open(&heat_, heat_path, &bench_, ros::WallTime::now().toSec(), note,
			     sizeof(note), err, sizeof(err))) {
		error_ = std::string("~") + err;
		return false;
	}
	if (note[0])
		ROS_INFO("maglev bench: %s", note);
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
			 bench_.cfg.can.interface, can_layout_name(bench_.cfg.can.layout),
			 100.0 * hw_socketcan_bus_load(bench_.can));
	return true;
}

bool Bench::start()
{
	if (!load_node_config() || !build_core())
		return false;
	estop_nh_ = ros::NodeHandle(nh_);
	estop_nh_.setCallbackQueue(&estop_queue_);
	estop_spinner_.reset(new ros::AsyncSpinner(1, &estop_queue_));
	estop_spinner_->start();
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
		nh_.createWallTimer(ros::WallDuration(0.01),
				    [this](const ros::WallTimerEvent &) { deliver_pending(); });
	if (!cfg_.record_path.empty()) {
		bool ok = false;
		std::string msg = start_recording(cfg_.record_path, &ok);
		if (!ok) {
			error_ = "~record_path: " + msg;
			return false;
		}
		ROS_INFO("maglev bench: %s", msg.c_str());
	}
	heat_timer_ = fast_nh_.createWallTimer(ros::WallDuration(HEAT_MEMORY_PERIOD_S),
					       [this](const ros::WallTimerEvent &) { save_heat(false); });
	diag_timer_ = fast_nh_.createWallTimer(ros::WallDuration(cfg_.diagnostic_period_s),
					  &Bench::on_diag_timer, this);
	master_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), &Bench::on_master_timer, this);
	if (cfg_.marker_rate_hz > 0.0)
		marker_timer_ = fast_nh_.createWallTimer(ros::WallDuration(1.0 / cfg_.marker_rate_hz),
						    &Bench::on_marker_timer, this);
	char err[160], warn[200];
	if (bench_start(&bench_, err, sizeof(err), warn, sizeof(warn))) {
		error_ = err;
		return false;
	}
	if (warn[0])
		ROS_WARN("maglev bench: %s", warn);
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
	if (cfg_.auto_levitate) { // as the levitate service: a refusal says why
		char msg[REQ_MESSAGE_MAX];
		if (req_run(REQ_LEVITATE, &bench_, &cmd_, &req_wall_clock, msg))
			ROS_INFO("maglev bench: auto_levitate: %s", msg);
		else
			ROS_WARN("maglev bench: auto_levitate: %s", msg);
	}
	return true;
}

// The coils' temperatures to ~coil_temp_file (the fast thread's timer; last: at the stop).
void Bench::save_heat(bool last)
{
	maglev_snapshot s;
	char err[320];
	if (snapshot(&s) &&
	    heat_keeper_step(&heat_, &bench_.cfg.rig, &s, ros::WallTime::now().toSec(),
			     ros::WallTime::now().toSec(), last, err, sizeof(err)) &&
	    heat_.errors == 1)
		ROS_WARN("maglev bench: the coils' temperatures are not kept: %s", err);
}

bool Bench::land_and_wait(double timeout_s)
{
	if (!bench_.loop)
		return true;
	bench_cmd_request(&cmd_, CTL_REQ_LAND);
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
	if (estop_spinner_) {
		estop_spinner_->stop();
		estop_spinner_.reset();
	}
	if (fast_spinner_) {
		fast_spinner_->stop(); // no timer of the fast queue runs from here on
		fast_spinner_.reset();
	}
	if (bench_opened_) {
		save_heat(true); // after the landing: what the next start cools from
		bench_cmd_attach(&cmd_, nullptr);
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
