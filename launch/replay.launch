<!-- A bag of a bench session played back into rviz, as the live bench showed it:
     roslaunch maglev_bench replay.launch bag:=/path/to/session.bag
  Record the session with
     rosbag record /tf /tf_static /maglev/state /maglev/markers /diagnostics
  The bag is played with its clock (rosbag play's clock option) and every node here runs
  on it (use_sim_time), so its transforms are current to rviz; the rig description is
  loaded into the bench's namespace and robot_state_publisher gives its fixed frames (also
  when the bag has no /tf_static). Run it without a live bench in the same ROS graph: both
  would publish the same frames. roslaunch's ros-args option (two dashes) lists the
  arguments with their meaning and defaults. -->
<launch>
  <arg name="bag" doc="the bag to play, a path (rosbag record of the bench's topics)"/>
  <arg name="ns" default="maglev" doc="the namespace the bench was recorded in"/>
  <arg name="frame_prefix" default="none" doc="the frame prefix the bench was recorded with, e.g. bench_a/; none: no prefix"/>
  <arg name="rate" default="1" doc="the playback speed, a factor"/>
  <arg name="loop" default="false" doc="play the bag again and again"/>
  <arg name="rviz" default="true" doc="start rviz on the played bench"/>

  <param name="use_sim_time" value="true"/>
  <node pkg="rosbag" type="play" name="rosbag_play" required="true"
        args="$(eval '--clock --rate %s%s %s' % (rate, ' --loop' if str(loop).lower() in ('true', '1') else '', bag))"/>
  <group ns="$(arg ns)">
    <param name="robot_description" textfile="$(find maglev_bench)/urdf/maglev.urdf"/>
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
      <param name="tf_prefix" value="$(eval ('' if frame_prefix in ('', 'none') else frame_prefix).rstrip('/'))"/>
    </node>
    <node if="$(arg rviz)" pkg="maglev_bench" type="maglev_rviz" name="rviz"
          args="$(eval '' if frame_prefix in ('', 'none') else frame_prefix)"/>
  </group>
</launch>
