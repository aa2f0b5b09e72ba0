// services.cpp - the bench's services: levitate, land, estop, reset, release, the recorder's, fault injection (the class: ros_bridge.h).
#include "ros_bridge.h"

#include <cstdio>
#include <ctime>

#include "convert.h"

namespace maglev {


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


// ---- the full-rate recorder ----------------------------------------------------------------

// name: relative to ~record_dir (an absolute path only inside it; the core refuses the
// rest, ".." and symlinks: rec_start), "" for maglev-<date>-<time>.rec.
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
	struct rec_header h;
	rec_header_init(&h, &bench_.cfg.rig, bench_.cfg.loop.rate_hz);
	h.start_unix_s = ros::WallTime::now().toSec();
	char err[320] = "";
	const uint64_t max_bytes = static_cast<uint64_t>(cfg_.record_max_mb * 1e6);
	if (rec_start(rec_, cfg_.record_dir.c_str(), name.c_str(), max_bytes, &h, err,
		      sizeof(err)))
		return std::string("not recording: ") + err;
	*ok = true;
	struct rec_stats st;
	rec_get_stats(rec_, &st);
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
	struct rec_stats st;
	rec_get_stats(rec_, &st);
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
	struct rec_stats st;
	rec_get_stats(rec_, &st);
	if (!st.active) {
		res.message = "not recording";
		return true;
	}
	int rc = rec_stop(rec_, &st);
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

} // namespace maglev
