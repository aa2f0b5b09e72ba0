// main.cpp - the bench server's ROS 1 node: its settings, the core's assembly (bench.h),
// start-up, then publishing until SIGINT/SIGTERM, the landing and shutdown.
#include "node.h"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "convert.h"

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
	pnh_.param("controller_plugin", cfg_.controller_plugin, cfg_.controller_plugin);
	pnh_.param("calibration", cfg_.calibration, cfg_.calibration);
	char err[256];
	struct param_source src = {&pnh_, ros_get, ros_get_str, ros_get_list};
	struct node_params &p = cfg_;
	if (params_load(&node_param_table, &p, &src, err, sizeof(err)) ||
	    node_params_check(&p, err, sizeof(err))) {
		error_ = private_param_error(err);
		return false;
	}
	// the record directory: ~record_dir, or $ROS_HOME/maglev/records (ROS_HOME: ~/.ros)
	std::string dir;
	// ("auto", or empty: the default)
	const bool dir_set = pnh_.getParam("record_dir", dir) && !dir.empty() && dir != "auto";
	char dir_buf[NODE_RECORD_DIR_MAX + 2];
	if (node_params_record_dir(dir_set ? dir.c_str() : nullptr, std::getenv("ROS_HOME"),
				   std::getenv("HOME"), dir_buf, sizeof(dir_buf), err, sizeof(err))) {
		error_ = private_param_error(err);
		return false;
	}
	cfg_.record_dir = dir_buf;
	cfg_.coil_temp_file_set = pnh_.getParam("coil_temp_file", cfg_.coil_temp_file);
	char why[160];
	if (node_params_frame_prefix_check(cfg_.frame_prefix.data(), cfg_.frame_prefix.size(), err,
					   sizeof(err))) {
		error_ = private_param_error(err);
		return false;
	}
	if (bench_backend_check(cfg_.backend.c_str(), why, sizeof(why))) {
		error_ = private_param_error("backend: " + std::string(why));
		return false;
	}
	return true;
}

bool Bench::build_core()
{
	char err[320] = "";
	std::string urdf;
	if (!nh_.getParam("robot_description", urdf)) {
		error_ = "parameter " + nh_.resolveName("robot_description") +
			 ": missing (load urdf/maglev.urdf)";
		return false;
	}
	struct param_source src = {&nh_, ros_get, ros_get_str, ros_get_list};
	struct bench_config bc;
	// the description as robot_state_publisher takes it: its links without the frame
	// prefix (its tf_prefix adds that), or a description whose links all carry it
	const bool prefixed = !cfg_.frame_prefix.empty() &&
			      urdf.find("\"" + cfg_.frame_prefix + "maglev_base\"") != std::string::npos;
	if (bench_config_load(&bc, urdf.c_str(), prefixed ? cfg_.frame_prefix.c_str() : "", &src,
			      cfg_.backend.c_str(), err, sizeof(err))) {
		// (room for the whole of a namespace however long: the reason comes after it)
		std::vector<char> said(sizeof(err) + nh_.getNamespace().size() + 32);
		bench_config_error(err, nh_.getNamespace().c_str(), said.data(), said.size());
		error_ = said.data();
		return false;
	}
	// a calibration of this description (docs/calibration.md): refused, with the reason,
	// when made for another or not a calibration at all
	if (!cfg_.calibration.empty() &&
	    calib_file_load(cfg_.calibration.c_str(), calib_description_hash(&bc), bc.rig.n_coils,
			    bc.rig.n_sensors, &bc.calib, err, sizeof(err))) {
		error_ = private_param_error("calibration: " + std::string(err));
		return false;
	}
	if (recording_open(&rec_, cfg_.record_buffer_s, bc.loop.rate_hz, err, sizeof(err))) {
		error_ = err;
		return false;
	}
	bc.rec = recorder_ring(rec_);
	// a controller plug-in holds instead of the bench's own feedback: its parameters are
	// the node's namespace's (e.g. example_pid/bandwidth_trans_hz)
	if (!cfg_.controller_plugin.empty()) {
		if (plugin_resolve(cfg_.controller_plugin.c_str(), bc.plugin_path,
				   sizeof(bc.plugin_path), err, sizeof(err))) {
			error_ = private_param_error("controller_plugin: " + std::string(err));
			return false;
		}
		bc.plugin_params = &src;
	}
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
		error_ = private_param_error(err);
		return false;
	}
	if (note[0])
		ROS_INFO("maglev bench: %s", note);
	if (bench_.note[0])
		ROS_WARN("maglev bench: %s", bench_.note);
	char line[400];
	for (int i = 0; bench_describe(&bench_, i, line, sizeof(line)); i++)
		ROS_INFO("maglev bench: %s", line);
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
	ext_nh_ = ros::NodeHandle(nh_);
	ext_nh_.setCallbackQueue(&ext_queue_);
	ext_spinner_.reset(new ros::AsyncSpinner(1, &ext_queue_));
	ext_spinner_->start();
	advertise_controllers(false);
	latency_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), &Bench::on_latency_timer, this);
	move_timer_ = fast_nh_.createWallTimer(ros::WallDuration(MOVE_STEP_PERIOD_S),
					       &Bench::on_move_timer, this);
	move_deliver_timer_ =
		nh_.createWallTimer(ros::WallDuration(MOVE_STEP_PERIOD_S),
				    [this](const ros::WallTimerEvent &) { deliver_pending(); });
	if (!cfg_.record_path.empty()) {
		char msg[RECORDING_MESSAGE_MAX];
		if (begin_recording(cfg_.record_path, msg, sizeof(msg))) {
			error_ = private_param_error("record_path: " + std::string(msg));
			return false;
		}
		ROS_INFO("maglev bench: %s", msg);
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
	char summary[320];
	bench_summary(&bench_, summary, sizeof(summary));
	ROS_INFO("maglev bench: %s", summary);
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

// The landing at shutdown, answering ROS (its services, actionlib) while it lasts
bool Bench::land_and_wait()
{
	static const struct req_clock spinning = {
		req_wall_clock.now_s,
		[](void *, double s) {
			ros::spinOnce();
			ros::WallDuration(s).sleep();
		},
		nullptr};
	return req_shutdown_land(&bench_, &cmd_, &spinning);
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
	if (ext_spinner_) { // no external command is posted from here on
		ext_spinner_->stop();
		ext_spinner_.reset();
	}
	if (bench_opened_) {
		save_heat(true); // after the landing: what the next start cools from
		bench_cmd_attach(&cmd_, nullptr);
		bench_close(&bench_); // stops the loop's thread; the backend is stopped safely
		bench_opened_ = false;
	}
	char msg[RECORDING_MESSAGE_MAX];
	if (recording_close(rec_, msg, sizeof(msg)))
		std::printf("maglev bench: %s\n", msg);
	rec_ = nullptr;
}

} // namespace maglev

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
