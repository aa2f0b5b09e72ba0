<?xml version="1.0"?>
<package format="3">
  <name>maglev_bench</name>
  <version>0.1.0</version>
  <description>
    Hardware-in-the-loop bench server for a six-degree-of-freedom magnetically suspended
    micro-positioning manipulator: a C core (rig physics, real-time coil controller,
    simulated and SocketCAN backends) and a thin roscpp node that publishes the platform's
    pose on tf2 and accepts pose goals.
  </description>
  <maintainer email="maglev-bench@example.org">maglev_bench developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_depend>pkg-config</build_depend>
  <build_depend>yaml</build_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>urdfdom</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>dynamic_reconfigure</depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>rospy</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
</package>
