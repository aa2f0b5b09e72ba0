// services.cpp - what clients ask of the bench: pose goals (through tf2 into the base
// frame), the MoveTo action, the services (levitate, land, estop, reset, release, the
// recorder's, fault injection) and the controller's tuning. What each decides is the
// application layer's (pose_goal.h, move.h, request.h, recording.h, inject.h, tuning.h);
// here it is converted, posted and answered.
#include "node.h"

#include <ctime>

#include <geometry_msgs/TransformStamped.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include "convert.h"

namespace maglev {

// ---- pose goals ----------------------------------------------------------------------

namespace {
struct ratelimit g_goal_log; // the pose goals' rejections
} // namespace

std::string Bench::resolve_goal(const geometry_msgs::PoseStamped &msg, double q[AX_COUNT],
				std::string *note, double wait_s)
{
	// the application layer's checks (pose_goal.h; the core's are also fuzzed), tf2
	// between them
	char why[POSE_GOAL_WHY_MAX] = "";
	const auto &p = msg.pose.position;
	const auto &o = msg.pose.orientation;
	const double pm[3] = {p.x, p.y, p.z}, quat[4] = {o.x, o.y, o.z, o.w};
	if (note)
		note->clear();
	geometry_msgs::PoseStamped in = msg, goal;
	double unit[4];
	if (pose_goal_check(pm, quat, cfg_.quaternion_tolerance, msg.header.frame_id.data(),
			    msg.header.frame_id.size(), unit, why, sizeof(why)))
		return why;
	in.pose.orientation = to_quat(unit);
	const char *name;
	const bool base = pose_goal_frame(msg.header.frame_id.c_str(), cfg_.base_frame.c_str(), &name);
	const std::string frame = name;
	if (base) {
		goal = in;
	} else {
		// tf2's convention: at the goal's stamp (waiting up to wait_s of wall time for it:
		// tf2's own timeout runs on ros::Time, which under use_sim_time without a /clock
		// never advances), the latest transform for a zero stamp; when the stamp's is not
		// to be had but a latest one is, that one, and the reply says so
		ros::Time at = msg.header.stamp;
		std::string tf_why;
		bool at_stamp = at.isZero() || tf_buffer_.canTransform(cfg_.base_frame, frame, at);
		// a frame tf has never heard of will not come in the next 50 ms either: no wait
		// (a flood of such goals would hold the main thread, its services and the lease
		// renewals, 50 ms each)
		if (!at_stamp && !tf_buffer_._frameExists(frame))
			wait_s = 0.0;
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
	if (pose_goal_to_q(&bench_, gpm, gquat, q, why, sizeof(why)))
		return why;
	return "";
}

void Bench::on_goal(const geometry_msgs::PoseStamped::ConstPtr &msg)
{
	double q[AX_COUNT];
	std::string note;
	std::string why = resolve_goal(*msg, q, &note, 0.0); // a stream: no waiting
	maglev_snapshot s;
	if (why.empty() && snapshot(&s) && s.released_mask) // (the loop refuses it too)
		why = "axes are released (free vibration): call /maglev/release with no axes first";
	if (why.empty()) {
		if (!note.empty())
			ROS_WARN_THROTTLE(5.0, "pose goal: %s", note.c_str());
		// a goal on the topic replaces an action's goal: the action ends as superseded
		bench_cmd_goal(&cmd_, q);
		return;
	}
	node_goals_rejected_++;
	uint64_t more = 0;
	if (ratelimit_allow(&g_goal_log, ros::WallTime::now().toSec(), &more))
		ROS_WARN("pose goal rejected: %s; the platform stays where it is%s", why.c_str(),
			 more ? (" (" + std::to_string(more) + " more rejected before, not logged)")
					.c_str()
			      : "");
}

// ---- the MoveTo action: the goal goes to the loop like a pose goal, and a wall timer on
// the fast thread watches it (move.h decides) ----------------------------------------

static maglev_bench::MoveToResult to_result(const move_outcome &o)
{
	maglev_bench::MoveToResult r;
	r.status = static_cast<uint8_t>(o.status);
	r.message = o.message;
	for (int a = 0; a < AX_COUNT; a++)
		r.final_error[a] = o.final_error[a];
	r.final_pose = to_pose(o.final_pose);
	r.elapsed_s = o.elapsed_s;
	return r;
}

// The main thread only (actionlib's locks are taken in its callbacks there: the fast
// thread never calls into actionlib, or the two would deadlock), under io_mutex_.
void Bench::end_move(int status, const char *message, const maglev_snapshot *s)
{
	move_outcome o;
	move_end(&move_, status, message, move_note_.c_str(), s, ros::WallTime::now().toSec(), &o);
	move_outbox_drop_end(&outbox_); // this ending replaces one the supervision had decided
	deliver_end(to_result(o));
}

bool Bench::move_goal_active()
{
	if (!move_gh_.getGoal()) // (no goal yet, or the handle was dropped)
		return false;
	const uint8_t st = move_gh_.getGoalStatus().status;
	return st == actionlib_msgs::GoalStatus::ACTIVE ||
	       st == actionlib_msgs::GoalStatus::PREEMPTING;
}

// The main thread (move_deliver_timer_): what the fast thread's supervision decided
void Bench::deliver_pending()
{
	std::unique_lock<std::recursive_mutex> io(io_mutex_);
	move_outcome end;
	move_feedback fb;
	const int took = move_outbox_take(&outbox_, &end, &fb);
	io.unlock();
	if (!took || !move_srv_ || !move_goal_active())
		return;
	if (took == MOVE_TAKE_END) {
		deliver_end(to_result(end));
		return;
	}
	maglev_bench::MoveToFeedback f;
	for (int a = 0; a < AX_COUNT; a++) {
		f.pose_error[a] = fb.pose_error[a];
		f.remaining[a] = fb.remaining[a];
	}
	f.pose = to_pose(fb.pose);
	f.elapsed_s = fb.elapsed_s;
	move_gh_.publishFeedback(f);
}

// The goal being moved to ends: SUCCEEDED, PREEMPTED (a new goal or a cancel), or ABORTED
// with its reason (it began, then something else happened).
void Bench::deliver_end(const maglev_bench::MoveToResult &r)
{
	using R = maglev_bench::MoveToResult;
	const uint8_t status = r.status;
	const std::string &message = r.message;
	if (!move_goal_active())
		return;
	// a flood of bad goals must not flood the log
	static struct ratelimit limiter;
	uint64_t more = 0;
	const bool log = ratelimit_allow(&limiter, ros::WallTime::now().toSec(), &more);
	if (status == R::SUCCEEDED) {
		if (log)
			ROS_INFO("move_to: %s", message.c_str());
		move_gh_.setSucceeded(r, message);
	} else if (status == R::PREEMPTED) {
		if (log)
			ROS_INFO("move_to: %s", message.c_str());
		move_gh_.setCanceled(r, message); // (PREEMPTED: it was active)
	} else {
		if (log)
			ROS_WARN("move_to aborted: %s%s", message.substr(0, 400).c_str(),
				 more ? (" (" + std::to_string(more) + " more not logged)").c_str() : "");
		move_gh_.setAborted(r, message);
	}
	move_gh_ = MoveServer::GoalHandle();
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

// A new goal: checked before anything changes. One the bench cannot begin (invalid, not
// levitating, axes released, a latched fault) is REJECTED with its reason and the move
// under way, if any, goes on; one it can preempts that move and is accepted.
void Bench::on_move_goal(MoveServer::GoalHandle gh)
{
	deliver_pending(); // an ending the supervision decided for the goal moved to now
	const auto g = gh.getGoal();
	// (the transform may wait for the goal's stamp: not while holding the publishers)
	struct move_request req = {};
	std::string note;
	const std::string why = resolve_goal(g->target, req.goal, &note, cfg_.goal_tf_timeout_s);
	std::unique_lock<std::recursive_mutex> io(io_mutex_); // see start()
	for (int a = 0; a < AX_COUNT; a++)
		req.tolerance[a] = g->tolerance[a];
	req.time_limit_s = g->time_limit_s;
	req.settle_s = g->settle_s;
	maglev_snapshot s;
	const maglev_snapshot *have = snapshot(&s) ? &s : nullptr;
	const struct move_defaults d = {cfg_.move_tolerance_trans_m, cfg_.move_tolerance_rot_rad,
					cfg_.move_time_limit_s, cfg_.move_settle_s};
	char msg[MOVE_MESSAGE_MAX + MOVE_NOTE_MAX];
	struct move_watch w;
	// (the transform's wait does not count in the move's time)
	const double now = ros::WallTime::now().toSec();
	const int st = move_begin(&w, &req, why.c_str(), &d, have, now, msg, MOVE_MESSAGE_MAX);
	if (st != MOVE_GOING) {
		move_outcome o;
		move_end(&w, st, msg, note.c_str(), have, now, &o);
		static struct ratelimit limiter; // (a flood of bad goals, one line a while)
		uint64_t more = 0;
		if (ratelimit_allow(&limiter, now, &more))
			ROS_WARN("move_to rejected: %s%s", o.message,
				 more ? (" (" + std::to_string(more) + " more not logged)").c_str() : "");
		gh.setRejected(to_result(o), o.message);
		return;
	}
	if (!note.empty())
		ROS_WARN("MoveTo: %s", note.c_str());
	if (move_goal_active()) { // the move under way ends preempted; this one goes on from
				  // where the reference is
		bool stop = false;
		char pmsg[MOVE_MESSAGE_MAX];
		const int pst = move_cancel(&move_, have, &bench_.cfg.ctl, true, &stop, pmsg,
					    sizeof(pmsg));
		end_move(pst, pmsg, have);
	}
	move_ = w;
	move_note_ = note;
	move_outbox_new_goal(&outbox_);
	move_gh_ = gh;
	gh.setAccepted("moving");
	bench_cmd_goal(&cmd_, move_.goal);
}

// A cancel: the goal moved to stops where its reference is (PREEMPTED); one not moved to
// (pending, or ended) has nothing to stop.
void Bench::on_move_cancel(MoveServer::GoalHandle gh)
{
	deliver_pending(); // an ending already decided goes first
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	maglev_snapshot s;
	if (!move_goal_active() || !(gh == move_gh_) || !move_.active || !snapshot(&s)) {
		const uint8_t st = gh.getGoalStatus().status;
		using GS = actionlib_msgs::GoalStatus;
		if (st == GS::PENDING || st == GS::RECALLING || st == GS::ACTIVE ||
		    st == GS::PREEMPTING) {
			maglev_bench::MoveToResult r;
			r.status = maglev_bench::MoveToResult::PREEMPTED;
			r.message = "cancelled";
			gh.setCanceled(r, r.message);
		}
		if (gh == move_gh_) {
			move_.active = false;
			move_gh_ = MoveServer::GoalHandle();
		}
		return;
	}
	bool stop = false;
	char msg[MOVE_MESSAGE_MAX];
	const int st = move_cancel(&move_, &s, &bench_.cfg.ctl, false, &stop, msg, sizeof(msg));
	if (stop) // the reference brakes to rest and returns to where it was now
		bench_cmd_goal(&cmd_, s.ref);
	end_move(st, msg, &s);
}

// The fast thread: decides, and leaves the telling to the main thread (deliver_pending)
void Bench::on_move_timer(const ros::WallTimerEvent &)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	maglev_snapshot s;
	if (!move_.active || !snapshot(&s))
		return;
	const double now = ros::WallTime::now().toSec();
	bool feedback = false;
	char msg[MOVE_MESSAGE_MAX];
	const int st = move_step(&move_, &s, now, &feedback, msg, sizeof(msg));
	if (st != MOVE_GOING) {
		move_outcome o;
		move_end(&move_, st, msg, move_note_.c_str(), &s, now, &o);
		move_outbox_put_end(&outbox_, &o);
	} else if (feedback) { // 20 Hz
		move_feedback f;
		move_feedback_of(&move_, &s, now, &f);
		move_outbox_put_feedback(&outbox_, &f);
	}
}

// ---- the services ----------------------------------------------------------------------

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
	res.success = req_run_release(mask, req.duration_s, req.renew, &bench_, &cmd_, &req_wall_clock,
				      msg);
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

// ---- dynamic_reconfigure: the core checks the safe bounds, the loop applies them at a
// cycle's start, and the reply shows the loop's own values ------------------------------

void Bench::on_reconfigure(maglev_bench::ControllerConfig &c, uint32_t)
{
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	struct ctl_tuning t, now;
	from_config(c, t);
	if (!tuning_.started) {
		// the first call: the server's values from controller.yaml, clamped to its own
		// ranges; the loop keeps what it was configured with, and the server shows it
		const uint32_t untunable = tuning_begin(&tuning_, &t, &s.tuning);
		char note[TUNING_MESSAGE_MAX];
		for (int k = 0; k < CTL_TUNING_COUNT; k++)
			if (untunable & (1u << k)) {
				tuning_untunable_note(&s.tuning, k, note, sizeof(note));
				ROS_WARN("%s", note);
			}
		to_config(s.tuning, c);
		return;
	}
	char msg[TUNING_MESSAGE_MAX];
	const int rc = tuning_apply(&tuning_, &bench_, &t, &req_wall_clock, &now, msg, sizeof(msg));
	if (rc)
		ROS_ERROR("%s", msg);
	else
		ROS_INFO("%s", msg);
	to_config(now, c);
}

} // namespace maglev
