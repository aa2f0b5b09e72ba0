<!-- The server on the real rig: coil amplifiers and gap sensors on a CAN bus
     (docs/can-protocol.md).
     roslaunch maglev_bench rig.launch [interface:=can0] [layout:=fd] [rviz:=true]
  The interface must be up with the bus's bit rates, e.g.
    sudo ip link set can0 up type can bitrate 1000000 dbitrate 5000000 fd on
  Start-up fails with a clear message, nothing energised, when the interface is missing,
  down, not CAN, without CAN FD for layout fd, when the bus load would exceed 70 %, or when
  the rig does not answer. auto_levitate is false here: lift off with
  rosservice call /maglev/levitate.
  Arguments:
    interface         CAN interface (default can0)
    layout            fd (default) or classic
    loop_rate_hz      the loop (default 2000)
    exchange_divider  one CAN exchange every N loop cycles (default 1)
    plant             the controller's model (ctl_model/model): field (default) or paper;
                      no simulated rig runs here. The paper's model holds the centering
                      coils at 1 A: start-up refuses it unless the rig's cooling
                      (rig/winding/heat_transfer_w_per_m2_k) lets them carry it
    startup_timeout_s how long the rig may take to answer at start-up (default 2)
    sensor_timeout_exchanges, amp_timeout_s   the backend's timeouts (config/can.yaml)
    rt_priority       the loop's SCHED_FIFO priority (default 80; 0: normal scheduling)
    loop_cpu          the CPU the loop thread is pinned to, e.g. an isolcpus one (default -1: none)
    controller_plugin hold with a controller of one's own (docs/controllers.md): a plug-in's
                      name or a shared object's path (default "": the bench's own)
    coil_temp_file    where the coils' estimated temperatures are kept across restarts, so
                      that a restart after a hot run starts from them, cooled since (default
                      auto: $ROS_HOME/maglev/coil-temperatures-NS.txt; "": not kept)
    rviz, print_status, auto_levitate (default false), ns, record, record_dir, frame_prefix: as in
                      bench.launch -->
<launch>
  <arg name="interface" default="can0"/>
  <arg name="layout" default="fd"/>
  <arg name="loop_rate_hz" default="2000"/>
  <arg name="exchange_divider" default="1"/>
  <arg name="plant" default="field"/>
  <arg name="startup_timeout_s" default="2.0"/>
  <arg name="sensor_timeout_exchanges" default="20"/>
  <arg name="amp_timeout_s" default="0.05"/>
  <arg name="rt_priority" default="80"/>
  <arg name="loop_cpu" default="-1"/>
  <arg name="rviz" default="false"/>
  <arg name="print_status" default="false"/>
  <arg name="auto_levitate" default="false"/>
  <arg name="ns" default="maglev"/>
  <arg name="record" default=""/>
  <arg name="record_dir" default=""/>
  <arg name="frame_prefix" default=""/>
  <arg name="coil_temp_file" default="auto"/>
  <arg name="controller_plugin" default=""/>

  <group ns="$(arg ns)">
    <!-- with a frame prefix, every link of the URDF carries it (two benches, one graph) -->
    <param if="$(eval frame_prefix == '')" name="robot_description"
           textfile="$(find maglev_bench)/urdf/maglev.urdf"/>
    <param unless="$(eval frame_prefix == '')" name="robot_description"
           command="python3 $(find maglev_bench)/tools/prefix_urdf.py $(arg frame_prefix)"/>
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

    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>

    <node pkg="maglev_bench" type="maglev_node" name="maglev_node" output="screen"
          required="true">
      <param name="backend" value="socketcan"/>
      <param name="print_status" value="$(arg print_status)"/>
      <param name="record_path" value="$(arg record)"/>
      <param name="record_dir" value="$(arg record_dir)" if="$(eval arg('record_dir') != '')"/>
      <param name="frame_prefix" value="$(arg frame_prefix)"/>
      <param name="auto_levitate" value="$(arg auto_levitate)"/>
      <param name="coil_temp_file" value="$(arg coil_temp_file)" type="str"/>
      <param name="controller_plugin" value="$(arg controller_plugin)" type="str"/>
    </node>

    <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
          args="-d $(find maglev_bench)/rviz/maglev.rviz -f $(arg frame_prefix)maglev_base"/>
  </group>
</launch>
