<!-- Hardware in the loop: the server on the socketcan backend and maglev_rig_emulator playing
     the rig on a (virtual) CAN interface, two processes that meet only on the bus.
     roslaunch maglev_bench hil.launch [interface:=vcan0] [layout:=fd] [rviz:=true]
  Needs a CAN interface that is up (on a Linux with vcan:
  sudo modprobe vcan; sudo ip link add dev vcan0 type vcan; sudo ip link set vcan0 mtu 72 up).
  roslaunch's ros-args option (two dashes) lists the arguments with their meaning and defaults. -->
<launch>
  <arg name="interface" default="vcan0" doc="the (virtual) CAN interface the server and the emulator meet on"/>
  <arg name="layout" default="fd" doc="fd (CAN FD) or classic (then loop_rate_hz 1000 with exchange_divider 2)"/>
  <arg name="loop_rate_hz" default="2000" doc="the loop's rate, Hz"/>
  <arg name="exchange_divider" default="1" doc="one CAN exchange every N loop cycles"/>
  <arg name="plant" default="field" doc="the emulator's physics and the controller's model: field or paper"/>
  <arg name="watchdog_s" default="0.020" doc="the emulator's amplifier watchdog, s"/>
  <arg name="emulator_args" default=" " doc="more emulator options, e.g. its fault injection (maglev_rig_emulator -h)"/>
  <arg name="emulator_prefix" default=" " doc="a command the emulator runs under, e.g. chrt -f 85"/>
  <arg name="sensor_timeout_exchanges" default="20" doc="exchanges without gap readings before the backend faults (config/can.yaml)"/>
  <arg name="amp_timeout_s" default="0.05" doc="the amplifiers' heartbeat timeout, s (config/can.yaml)"/>
  <arg name="rt_priority" default="80" doc="the loop's SCHED_FIFO priority; 0: normal scheduling"/>
  <arg name="loop_cpu" default="-1" doc="the CPU the loop thread is pinned to, e.g. an isolcpus one; -1: none"/>
  <arg name="rviz" default="false" doc="start rviz on this bench (its namespace and frame prefix; scripts/maglev_rviz)"/>
  <arg name="print_status" default="false" doc="print a one-line status every second on the console"/>
  <arg name="auto_levitate" default="true" doc="lift off as soon as the bench is up"/>
  <arg name="ns" default="maglev" doc="the namespace of the bench's topics, services and parameters"/>
  <arg name="record" default="off" doc="record every cycle from the start into this file, a new name in record_dir; off: no"/>
  <arg name="record_dir" default="auto" doc="where recordings go, an absolute directory; auto: $ROS_HOME/maglev/records"/>
  <arg name="frame_prefix" default="none" doc="put before every frame of this bench, e.g. bench_a/; none: no prefix"/>
  <arg name="coil_temp_file" default="auto" doc="where the coils' estimated temperatures are kept across restarts, so that a restart after a hot run starts from them, cooled since; auto: $ROS_HOME/maglev/coil-temperatures-NS.txt; an empty value: not kept"/>

  <node pkg="maglev_bench" type="maglev_rig_emulator" name="maglev_rig_emulator"
        output="screen" required="true" launch-prefix="$(arg emulator_prefix)"
        args="--dir $(find maglev_bench) --interface $(arg interface) --layout $(arg layout) --plant $(arg plant) --watchdog-s $(arg watchdog_s) $(arg emulator_args)"/>

  <include file="$(find maglev_bench)/launch/rig.launch">
    <arg name="interface" value="$(arg interface)"/>
    <arg name="layout" value="$(arg layout)"/>
    <arg name="loop_rate_hz" value="$(arg loop_rate_hz)"/>
    <arg name="exchange_divider" value="$(arg exchange_divider)"/>
    <arg name="plant" value="$(arg plant)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="print_status" value="$(arg print_status)"/>
    <arg name="auto_levitate" value="$(arg auto_levitate)"/>
    <arg name="ns" value="$(arg ns)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="record_dir" value="$(arg record_dir)"/>
    <arg name="frame_prefix" value="$(arg frame_prefix)"/>
    <arg name="coil_temp_file" value="$(arg coil_temp_file)"/>
    <arg name="sensor_timeout_exchanges" value="$(arg sensor_timeout_exchanges)"/>
    <arg name="amp_timeout_s" value="$(arg amp_timeout_s)"/>
    <arg name="rt_priority" value="$(arg rt_priority)"/>
    <arg name="loop_cpu" value="$(arg loop_cpu)"/>
    <!-- the emulator builds its field model at start: wait for it -->
    <arg name="startup_timeout_s" value="30"/>
  </include>
  <!-- the emulated rig runs the paper's model with the cooling its biases need (the
       emulator loads it too); after rig.launch's files, so that it wins. A real rig's
       cooling is its own: rig.launch never loads this -->
  <group if="$(eval plant == 'paper')" ns="$(arg ns)">
    <rosparam command="load" file="$(find maglev_bench)/config/paper_cooling.yaml"/>
  </group>
</launch>
