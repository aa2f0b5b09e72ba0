// markers.cpp - the coils' markers for rviz (the class: node.h), copied from view.h's
// geometry. coil_current: each coil as a cylinder on its axis, its height |I| / limit of
// the coil's length (at least a sliver), red for positive and blue for negative current,
// brighter with |I| / limit, grey when off. coil_force: an arrow at each magnet, the force its
// coil exerts on the platform (the linear model's B column times the setpoint; the other
// coils' share on that magnet is 1e-2 .. 1e-4 of it), marker_force_scale_m_per_n long.
#include "node.h"

#include <visualization_msgs/MarkerArray.h>

#include "convert.h"

namespace maglev {

void Bench::on_marker_timer(const ros::WallTimerEvent &)
{
	std::lock_guard<std::recursive_mutex> io(io_mutex_); // see start()
	if (marker_pub_.getNumSubscribers() == 0)
		return;
	maglev_snapshot s;
	if (!snapshot(&s))
		return;
	static struct view_coil v[MAGLEV_MAX_COILS]; // this timer's only
	view_coils(&bench_, &s, cfg_.marker_force_scale_m_per_n, v);
	visualization_msgs::MarkerArray arr;
	visualization_msgs::Marker m;
	m.header.frame_id = cfg_.base_frame;
	m.header.stamp = ros::Time::now();
	m.action = visualization_msgs::Marker::ADD;
	for (int j = 0; j < bench_.cfg.rig.n_coils; j++) {
		m.ns = "coil_current";
		m.id = j;
		m.type = visualization_msgs::Marker::CYLINDER;
		m.pose.position = to_point(v[j].center_m);
		m.pose.orientation = to_quat(v[j].quat_xyzw);
		m.scale.x = m.scale.y = v[j].diameter_m;
		m.scale.z = v[j].height_m;
		m.color = to_color(v[j].rgba);
		arr.markers.push_back(m);

		visualization_msgs::Marker f = m;
		f.ns = "coil_force";
		f.type = visualization_msgs::Marker::ARROW;
		f.pose = geometry_msgs::Pose();
		f.pose.orientation.w = 1.0;
		f.points = {to_point(v[j].force_from_m), to_point(v[j].force_to_m)};
		f.scale.x = v[j].arrow_shaft_d_m;
		f.scale.y = v[j].arrow_head_d_m;
		f.scale.z = v[j].arrow_head_len_m;
		f.color = to_color(v[j].arrow_rgba);
		arr.markers.push_back(f);
	}
	if (marker_pub_)
		marker_pub_.publish(arr);
}

} // namespace maglev
