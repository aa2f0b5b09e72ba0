// markers.cpp - the coils' markers for rviz (the class: ros_bridge.h), copied from view.h's
// geometry. coil_current: each coil as a cylinder on its axis, its height |I| / limit of
// the coil's length (at least a sliver), red for positive and blue for negative current,
// brighter with |I| / limit, grey when off. coil_force: an arrow at each magnet, the force its
// coil exerts on the platform (the linear model's B column times the setpoint; the other
// coils' share on that magnet is 1e-2 .. 1e-4 of it), marker_force_scale_m_per_n long.
#include "ros_bridge.h"

#include <visualization_msgs/MarkerArray.h>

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
	const ros::Time stamp = ros::Time::now();
	for (int j = 0; j < bench_.cfg.rig.n_coils; j++) {
		visualization_msgs::Marker m;
		m.header.frame_id = cfg_.base_frame;
		m.header.stamp = stamp;
		m.ns = "coil_current";
		m.id = j;
		m.type = visualization_msgs::Marker::CYLINDER;
		m.action = visualization_msgs::Marker::ADD;
		m.pose.position.x = v[j].center_m[0];
		m.pose.position.y = v[j].center_m[1];
		m.pose.position.z = v[j].center_m[2];
		m.pose.orientation.x = v[j].quat_xyzw[0];
		m.pose.orientation.y = v[j].quat_xyzw[1];
		m.pose.orientation.z = v[j].quat_xyzw[2];
		m.pose.orientation.w = v[j].quat_xyzw[3];
		m.scale.x = m.scale.y = v[j].diameter_m;
		m.scale.z = v[j].height_m;
		m.color.a = 0.8f;
		m.color.r = v[j].rgb[0];
		m.color.g = v[j].rgb[1];
		m.color.b = v[j].rgb[2];
		arr.markers.push_back(m);

		visualization_msgs::Marker f;
		f.header = m.header;
		f.ns = "coil_force";
		f.id = j;
		f.type = visualization_msgs::Marker::ARROW;
		f.action = visualization_msgs::Marker::ADD;
		f.pose.orientation.w = 1.0;
		geometry_msgs::Point p0, p1;
		p0.x = v[j].force_from_m[0];
		p0.y = v[j].force_from_m[1];
		p0.z = v[j].force_from_m[2];
		p1.x = v[j].force_to_m[0];
		p1.y = v[j].force_to_m[1];
		p1.z = v[j].force_to_m[2];
		f.points.push_back(p0);
		f.points.push_back(p1);
		f.scale.x = 0.0005; // shaft diameter
		f.scale.y = 0.001;  // head diameter
		f.scale.z = 0.001;  // head length
		f.color.a = 1.0f;
		f.color.g = 0.8f;
		f.color.r = 0.9f;
		arr.markers.push_back(f);
	}
	if (marker_pub_)
		marker_pub_.publish(arr);
}

} // namespace maglev
