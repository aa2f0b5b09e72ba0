<!-- The server on the real rig: coil amplifiers and gap sensors on a CAN bus
     (docs/can-protocol.md).
     roslaunch maglev_bench rig.launch [interface:=can0] [layout:=fd] [rviz:=true]
  The interface must be up with the bus's bit rates, e.g.
    sudo ip link set can0 up type can bitrate 1000000 dbitrate 5000000 fd on
  Start-up fails with a clear message, nothing energised, when the interface is missing,
  down, not CAN, without CAN FD for layout fd, when the bus load would exceed 70 %, or when
  the rig does not answer. auto_levitate is false here: lift off with
  rosservice call /maglev/levitate. The paper's model (plant:=paper) holds the centering
  coils at 1 A: start-up refuses it unless the rig's cooling
  (rig/winding/heat_transfer_w_per_m2_k) lets them carry it.
  roslaunch's ros-args option (two dashes) lists the arguments with their meaning and defaults. -->
<launch>
  <arg name="interface" default="can0" doc="the CAN interface; it must be up with the bus's bit rates"/>
  <arg name="layout" default="fd" doc="the CAN layout: fd (CAN FD) or classic"/>
  <arg name="loop_rate_hz" default="2000" doc="the loop's rate, Hz"/>
  <arg name="exchange_divider" default="1" doc="one CAN exchange every N loop cycles"/>
  <arg name="plant" default="field" doc="the controller's model (ctl_model/model): field or paper; no simulated rig runs here"/>
  <arg name="startup_timeout_s" default="2.0" doc="how long the rig may take to answer at start-up, s"/>
  <arg name="sensor_timeout_exchanges" default="20" doc="exchanges without gap readings before the backend faults (config/can.yaml)"/>
  <arg name="amp_timeout_s" default="0.05" doc="the amplifiers' heartbeat timeout, s (config/can.yaml)"/>
  <arg name="rt_priority" default="80" doc="the loop's SCHED_FIFO priority; 0: normal scheduling"/>
  <arg name="loop_cpu" default="-1" doc="the CPU the loop thread is pinned to, e.g. an isolcpus one; -1: none"/>
  <arg name="rviz" default="false" doc="start rviz on this bench (its namespace and frame prefix; scripts/maglev_rviz)"/>
  <arg name="print_status" default="false" doc="print a one-line status every second on the console"/>
  <arg name="auto_levitate" default="false" doc="lift off as soon as the bench is up (on a real rig: rosservice call /maglev/levitate)"/>
  <arg name="ns" default="maglev" doc="the namespace of the bench's topics, services and parameters"/>
  <arg name="record" default="off" doc="record every cycle from the start into this file, a new name in record_dir; off: no"/>
  <arg name="record_dir" default="auto" doc="where recordings go, an absolute directory; auto: $ROS_HOME/maglev/records"/>
  <arg name="frame_prefix" default="none" doc="put before every frame of this bench, e.g. bench_a/; none: no prefix"/>
  <arg name="coil_temp_file" default="auto" doc="where the coils' estimated temperatures are kept across restarts, so that a restart after a hot run starts from them, cooled since; auto: $ROS_HOME/maglev/coil-temperatures-NS.txt; an empty value: not kept"/>
  <arg name="calibration" default="none" doc="a calibration file of this rig (maglev_calibrate --backend socketcan --out FILE; docs/calibration.md); start-up refuses one made for another description; none: the description's model"/>
  <arg name="controller_plugin" default="builtin" doc="hold with a controller of one's own (docs/controllers.md): a plug-in's name or a shared object's path; builtin: the bench's own"/>

  <group ns="$(arg ns)">
    <param name="robot_description" textfile="$(find maglev_bench)/urdf/maglev.urdf"/>
    <rosparam file="$(find maglev_bench)/config/rig.yaml" command="load"/>
    <rosparam file="$(find maglev_bench)/config/sensors.yaml" command="load"/>
    <rosparam file="$(find maglev_bench)/config/limits.yaml" command="load"/>
    <rosparam file="$(find maglev_bench)/config/controller.yaml" command="load"/>
    <rosparam file="$(find maglev_bench)/config/can.yaml" command="load"/>
    <param name="loop/rate_hz" value="$(arg loop_rate_hz)" type="double"/>
    <param name="ctl_model/model" value="$(arg plant)"/>
    <param name="can/interface" value="$(arg interface)" type="str"/>
    <param name="can/layout" value="$(arg layout)" type="str"/>
    <param name="can/exchange_divider" value="$(arg exchange_divider)" type="double"/>
    <param name="can/startup_timeout_s" value="$(arg startup_timeout_s)" type="double"/>
    <param name="can/sensor_timeout_exchanges" value="$(arg sensor_timeout_exchanges)"
           type="double"/>
    <param name="can/amp_timeout_s" value="$(arg amp_timeout_s)" type="double"/>
    <param name="loop/rt_priority" value="$(arg rt_priority)" type="double"/>
    <param name="loop/cpu" value="$(arg loop_cpu)" type="double"/>

    <!-- the rig's fixed frames; with a frame prefix, robot_state_publisher's own tf_prefix
         puts it before each (it takes the prefix without its last /) -->
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
      <param name="tf_prefix" value="$(eval ('' if frame_prefix in ('', 'none') else frame_prefix).rstrip('/'))"/>
    </node>

    <node pkg="maglev_bench" type="maglev_node" name="maglev_node" output="screen"
          required="true">
      <param name="backend" value="socketcan"/>
      <param name="print_status" value="$(arg print_status)"/>
      <param name="record_path" value="$(eval '' if record in ('', 'off') else record)" type="str"/>
      <!-- (always set: a master kept from an earlier launch must not keep its value) -->
      <param name="record_dir" value="$(arg record_dir)" type="str"/>
      <param name="frame_prefix" value="$(eval '' if frame_prefix in ('', 'none') else frame_prefix)" type="str"/>
      <param name="auto_levitate" value="$(arg auto_levitate)"/>
      <param name="coil_temp_file" value="$(arg coil_temp_file)" type="str"/>
      <param name="controller_plugin" value="$(eval '' if controller_plugin in ('', 'builtin') else controller_plugin)" type="str"/>
      <param name="calibration" value="$(eval '' if calibration in ('', 'none') else calibration)" type="str"/>
    </node>

    <!-- rviz/maglev.rviz with this bench's frames, in its namespace (scripts/maglev_rviz) -->
    <node if="$(arg rviz)" pkg="maglev_bench" type="maglev_rviz" name="rviz"
          args="$(eval '' if frame_prefix in ('', 'none') else frame_prefix)"/>
  </group>
</launch>
