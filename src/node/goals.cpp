// goals.cpp - pose goals: checked, through tf2 into the base frame, posted to the loop (the
// class: ros_bridge.h).
#include "ros_bridge.h"

#include <geometry_msgs/TransformStamped.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include "convert.h"

namespace maglev {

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
	const std::string why = resolve_goal(*msg, q, &note, 0.0); // a stream: no waiting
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

} // namespace maglev
