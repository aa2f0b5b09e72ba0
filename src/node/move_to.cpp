// move_to.cpp - the MoveTo action (the class: ros_bridge.h). The action only converts and
// watches: the goal goes to the loop like a pose_goal, and a 100 Hz wall timer compares the
// loop's snapshots with it (move.h decides).
#include "ros_bridge.h"

#include "convert.h"

namespace maglev {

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

// The main thread (move_deliver_timer_): what the fast thread's supervision decided
void Bench::deliver_pending()
{
	std::unique_lock<std::recursive_mutex> io(io_mutex_);
	move_outcome end;
	move_feedback fb;
	const int took = move_outbox_take(&outbox_, &end, &fb);
	io.unlock();
	if (!took || !move_srv_ || !move_srv_->isActive())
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
	move_srv_->publishFeedback(f);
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
	deliver_pending(); // an ending the supervision decided for the goal this one replaces
	std::unique_lock<std::recursive_mutex> io(io_mutex_); // see start()
	const auto g = move_srv_->acceptNewGoal();
	move_ = move_watch(); // not active: the supervision leaves it alone
	move_outbox_new_goal(&outbox_);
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
	const maglev_snapshot *have = snapshot(&s) ? &s : nullptr;
	if (have && !move_note_.empty())
		ROS_WARN("MoveTo: %s", move_note_.c_str());
	const struct move_defaults d = {cfg_.move_tolerance_trans_m, cfg_.move_tolerance_rot_rad,
					cfg_.move_time_limit_s, cfg_.move_settle_s};
	char msg[MOVE_MESSAGE_MAX + MOVE_NOTE_MAX];
	// (the transform's wait does not count in the move's time)
	const int st = move_begin(&move_, &req, why.c_str(), &d, have,
				  ros::WallTime::now().toSec(), msg, MOVE_MESSAGE_MAX);
	// a MoveTo it preempted was still moving: that one stops where its reference is
	if (st == MOVE_INVALID_GOAL && move_preempted_moving_ &&
	    move_stop_preempted(&s, &bench_.cfg.ctl, msg, sizeof(msg)))
		bench_cmd_goal(&cmd_, s.ref);
	move_preempted_moving_ = false;
	if (st != MOVE_GOING)
		end_move(st, msg, have);
	else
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
	const int st = move_cancel(&move_, &s, &bench_.cfg.ctl, new_goal, &stop, msg, sizeof(msg));
	if (new_goal)
		move_preempted_moving_ = true; // the new goal's callback comes next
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

} // namespace maglev
