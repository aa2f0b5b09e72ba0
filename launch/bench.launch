<!-- The simulated maglev bench, headless by default.
     roslaunch maglev_bench bench.launch [rviz:=true] [print_status:=true] [ns:=maglev]
     roslaunch's ros-args option (two dashes) lists the
     arguments with their meaning and defaults. -->
<launch>
  <arg name="rviz" default="false" doc="start rviz on this bench (its namespace and frame prefix; scripts/maglev_rviz)"/>
  <arg name="print_status" default="false" doc="print a one-line status every second on the console"/>
  <arg name="auto_levitate" default="true" doc="lift off as soon as the bench is up"/>
  <arg name="loop_rate_hz" default="2000" doc="the real-time loop's rate, Hz (500 to 10000)"/>
  <arg name="tf_rate_hz" default="100" doc="the base to platform tf broadcast rate, Hz"/>
  <arg name="state_rate_hz" default="50" doc="the rate of state, pose, twist and wrench_commanded, Hz"/>
  <arg name="ns" default="maglev" doc="the namespace of the bench's topics, services and parameters"/>
  <arg name="plant" default="field" doc="the simulated plant and the controller's model: field (first principles) or paper (Table 3 in (48)-(53), at the paper's biases, with the forced cooling they need)"/>
  <arg name="sim_rate_hz" default="10000" doc="the plant's integration rate, Hz"/>
  <arg name="record" default="off" doc="record every cycle from the start into this file, a new name in record_dir; off: no (record/start and record/stop at any time; maglev_rec2csv converts)"/>
  <arg name="record_dir" default="auto" doc="where recordings go, an absolute directory; auto: $ROS_HOME/maglev/records"/>
  <arg name="frame_prefix" default="none" doc="put before every frame of this bench, e.g. bench_a/ (with ns:=bench_a two benches run side by side in one ROS graph); none: maglev_base, maglev_platform, ..."/>
  <arg name="windings" default="derived" doc="derived (the wire that fills each coil's window, a 72 V supply) or paper (the paper's printed 0.5 mm wire, 24 V and 1 A centering bias, which start-up refuses with the reasons)"/>
  <arg name="coil_temp_file" default="auto" doc="where the coils' estimated temperatures are kept across restarts; auto: none on the simulated rig; an absolute path keeps them there"/>
  <arg name="calibration" default="none" doc="a calibration file of this rig (maglev_calibrate --out FILE; docs/calibration.md): its coil scales into the controller's model, its sensors' gains and offsets into the estimator; start-up refuses one made for another description; none: the description's model"/>
  <arg name="controller_plugin" default="builtin" doc="hold with a controller of one's own (docs/controllers.md): a plug-in's name (example_pid) or a shared object's path; builtin: the bench's own controller"/>

  <group ns="$(arg ns)">
    <param name="robot_description" textfile="$(find maglev_bench)/urdf/maglev.urdf"/>
    <rosparam file="$(find maglev_bench)/config/rig.yaml" command="load"/>
    <rosparam file="$(find maglev_bench)/config/sensors.yaml" command="load"/>
    <rosparam file="$(find maglev_bench)/config/limits.yaml" command="load"/>
    <rosparam file="$(find maglev_bench)/config/controller.yaml" command="load"/>
    <rosparam file="$(find maglev_bench)/config/sim.yaml" command="load"/>
    <rosparam if="$(eval windings == 'paper')" command="load"
              file="$(find maglev_bench)/config/paper_windings.yaml"/>
    <!-- the paper's model runs at the paper's biases: they need forced cooling -->
    <rosparam if="$(eval plant == 'paper')" command="load"
              file="$(find maglev_bench)/config/paper_cooling.yaml"/>
    <param name="loop/rate_hz" value="$(arg loop_rate_hz)" type="double"/>
    <param name="sim/plant" value="$(arg plant)"/>
    <param name="ctl_model/model" value="$(arg plant)"/>
    <param name="sim/rate_hz" value="$(arg sim_rate_hz)" type="double"/>

    <!-- the rig's fixed frames; with a frame prefix, robot_state_publisher's own tf_prefix
         puts it before each (it takes the prefix without its last /) -->
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
      <param name="tf_prefix" value="$(eval ('' if frame_prefix in ('', 'none') else frame_prefix).rstrip('/'))"/>
    </node>

    <node pkg="maglev_bench" type="maglev_node" name="maglev_node" output="screen"
          required="true">
      <param name="backend" value="sim"/>
      <param name="print_status" value="$(arg print_status)"/>
      <param name="auto_levitate" value="$(arg auto_levitate)"/>
      <param name="tf_rate_hz" value="$(arg tf_rate_hz)" type="double"/>
      <param name="state_rate_hz" value="$(arg state_rate_hz)" type="double"/>
      <param name="record_path" value="$(eval '' if record in ('', 'off') else record)" type="str"/>
      <!-- (always set: a master kept from an earlier launch must not keep its value) -->
      <param name="record_dir" value="$(arg record_dir)" type="str"/>
      <param name="coil_temp_file" value="$(arg coil_temp_file)" type="str"/>
      <param name="controller_plugin" value="$(eval '' if controller_plugin in ('', 'builtin') else controller_plugin)" type="str"/>
      <param name="calibration" value="$(eval '' if calibration in ('', 'none') else calibration)" type="str"/>
      <!-- which windings were loaded; a value other than the two is refused here
           (roslaunch names it), not silently taken for the default -->
      <param name="windings" type="str"
             value="$(eval windings if windings in ('derived', 'paper') else arg('windings must be derived or paper, not ' + windings))"/>
      <param name="frame_prefix" value="$(eval '' if frame_prefix in ('', 'none') else frame_prefix)" type="str"/>
    </node>

    <!-- rviz/maglev.rviz with this bench's frames, in its namespace (scripts/maglev_rviz) -->
    <node if="$(arg rviz)" pkg="maglev_bench" type="maglev_rviz" name="rviz"
          args="$(eval '' if frame_prefix in ('', 'none') else frame_prefix)"/>
  </group>
</launch>
