// move_to.cpp - the MoveTo action (the class: ros_bridge.h). The action only converts and
// watches: the goal goes to the loop like a pose_goal, and a 100 Hz wall timer compares the
// loop's snapshots with it (move.h decides).
#include "ros_bridge.h"

#include <cmath>
#include <cstring>

#include "convert.h"

namespace maglev {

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
// thread (deliver_pending(), from move_deliver_timer_).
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

void Bench::deliver_end(const maglev_bench::MoveToResult &r)
{
	using R = maglev_bench::MoveToResult;
	const uint8_t status = r.status;
	const std::string &message = r.message;
	// a flood of bad goals must not flood the log
	static struct ratelimit limiter;
	uint64_t more = 0;
	const bool log = ratelimit_allow(&limiter, ros::WallTime::now().toSec(), &more);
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
	char msg[MOVE_MESSAGE_MAX + MOVE_NOTE_MAX];
	// (the transform's wait does not count in the move's time)
	const int st = move_begin(&move_, &req, why.c_str(), &d, &s, ros::WallTime::now().toSec(),
				  msg, MOVE_MESSAGE_MAX);
	// a MoveTo it preempted was still moving: that one stops where its reference is
	if (st == MOVE_INVALID_GOAL && move_preempted_moving_ &&
	    move_stop_preempted(&s, &bench_.cfg.ctl, msg, sizeof(msg)))
		bench_cmd_goal(&cmd_, s.ref);
	move_preempted_moving_ = false;
	if (st != MOVE_GOING) {
		end_move(static_cast<uint8_t>(st), msg, s);
		return;
	}
	bench_cmd_goal(&cmd_, move_.goal);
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
		bench_cmd_goal(&cmd_, s.ref);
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
		pending_fb_.f = f; // delivered by the main thread (deliver_pending)
		pending_fb_.gen = move_gen_;
		pending_fb_.valid = true;
	}
}

} // namespace maglev
