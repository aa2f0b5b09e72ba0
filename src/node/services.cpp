// services.cpp - the bench's services: levitate, land, estop, reset, release, the
// recorder's, fault injection (the class: ros_bridge.h). What each decides is the
// application layer's (request.h, recording.h, inject.h); here it is converted and posted.
#include "ros_bridge.h"

#include <ctime>

#include "convert.h"

namespace maglev {

// The services' decisions and waits are the application layer's (request.h): the node
// converts and answers. In the main thread: the fast one publishes meanwhile.
bool Bench::run_request(int kind, std_srvs::Trigger::Response &res)
{
	char msg[REQ_MESSAGE_MAX];
	res.success = req_run(kind, &bench_, &cmd_, &req_wall_clock, msg);
	res.message = msg;
	return true;
}

// ---- the full-rate recorder ----------------------------------------------------------------

// name: relative to ~record_dir (an absolute path only inside it; the core refuses the
// rest, ".." and symlinks: recorder_start), "" for maglev-<date>-<time>.rec.
int Bench::begin_recording(const std::string &name, char *msg, size_t len)
{
	return recording_begin(rec_, &bench_.cfg.rig, bench_.cfg.loop.rate_hz,
			       cfg_.record_dir.c_str(), name.c_str(), name.size(), std::time(nullptr),
			       ros::WallTime::now().toSec(), cfg_.record_max_mb, msg, len);
}

bool Bench::on_record_start(maglev_bench::RecordStart::Request &req,
			    maglev_bench::RecordStart::Response &res)
{
	char msg[RECORDING_MESSAGE_MAX];
	const bool ok = begin_recording(req.path, msg, sizeof(msg)) == 0;
	res.message = msg;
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
	char buf[RECORDING_MESSAGE_MAX];
	const bool lost = recording_stopped(&st, rc, buf, sizeof(buf));
	res.message = buf;
	if (lost)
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
		const int a = req_ros_axis_of(n.data(), n.size());
		if (a < 0) {
			res.message = client_str(n) + " is not an axis (x y z roll pitch yaw)";
			return true;
		}
		mask |= 1u << a;
	}
	char msg[REQ_MESSAGE_MAX];
	res.success = req_run_release(mask, &bench_, &cmd_, &req_wall_clock, msg);
	res.message = msg;
	if (res.success)
		ROS_INFO("maglev bench: %s", msg);
	return true;
}

// ---- fault injection (simulated rig) -----------------------------------------------------

bool Bench::on_inject(maglev_bench::InjectFault::Request &req,
		      maglev_bench::InjectFault::Response &res)
{
	struct sim_faults f = {};
	f.silent_mask = req.silent_sensor_mask;
	f.stuck_mask = req.stuck_sensor_mask;
	f.noisy_mask = req.noisy_sensor_mask;
	f.noise_factor = req.noise_factor;
	f.sample_loss = req.sample_loss;
	f.offset_mask = req.offset_sensor_mask;
	f.offset_m = req.offset_m;
	f.amp_overtemp_mask = req.amp_overtemp_mask;
	f.amp_overcurrent_mask = req.amp_overcurrent_mask;
	char msg[INJECT_MESSAGE_MAX];
	bool any = false;
	res.success = inject_post(&bench_, &f, &any, msg, sizeof(msg)) == 0;
	res.message = msg;
	if (!res.success)
		return true;
	{
		std::lock_guard<std::recursive_mutex> io(io_mutex_); // the diagnostics read it
		sim_faults_ = f;
	}
	if (any)
		ROS_WARN("fault injection: %s", msg);
	else
		ROS_INFO("fault injection: %s", msg);
	return true;
}

} // namespace maglev
