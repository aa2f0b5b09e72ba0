<!-- Hardware in the loop: the server on the socketcan backend and maglev_rig_emulator playing
     the rig on a (virtual) CAN interface, two processes that meet only on the bus.
     roslaunch maglev_bench hil.launch [interface:=vcan0] [layout:=fd] [rviz:=true]
  Needs a CAN interface that is up (on a Linux with vcan:
  sudo modprobe vcan; sudo ip link add dev vcan0 type vcan; sudo ip link set vcan0 mtu 72 up).
  Arguments:
    interface      CAN interface (default vcan0)
    layout         fd (CAN FD, the default) or classic (then loop_rate_hz 1000 with
                   exchange_divider 2: a 500 Hz exchange)
    loop_rate_hz   the server's loop (default 2000)
    exchange_divider  one CAN exchange every N loop cycles (default 1)
    plant          the emulator's physics and the controller's model: field or paper
    watchdog_s     the emulator's amplifier watchdog (default 0.020)
    emulator_args  more emulator options, e.g. its fault injection (maglev_rig_emulator -h
                   lists them with their units and defaults)
    emulator_prefix   a command the emulator runs under, e.g. "chrt -f 85" for real-time
                   priority above the loop's rt_priority, as the rig's electronics answer
                   whatever the PC does (needs the rtprio limit; see README.md, Real-time)
    sensor_timeout_exchanges, amp_timeout_s, rt_priority, loop_cpu, coil_temp_file: as in
                   rig.launch
    rviz, print_status, auto_levitate, ns, record, record_dir, frame_prefix: as in bench.launch -->
<launch>
  <arg name="interface" default="vcan0"/>
  <arg name="layout" default="fd"/>
  <arg name="loop_rate_hz" default="2000"/>
  <arg name="exchange_divider" default="1"/>
  <arg name="plant" default="field"/>
  <arg name="watchdog_s" default="0.020"/>
  <arg name="emulator_args" default=""/>
  <arg name="emulator_prefix" default=""/>
  <arg name="sensor_timeout_exchanges" default="20"/>
  <arg name="amp_timeout_s" default="0.05"/>
  <arg name="rt_priority" default="80"/>
  <arg name="loop_cpu" default="-1"/>
  <arg name="rviz" default="false"/>
  <arg name="print_status" default="false"/>
  <arg name="auto_levitate" default="true"/>
  <arg name="ns" default="maglev"/>
  <arg name="record" default=""/>
  <arg name="record_dir" default=""/>
  <arg name="frame_prefix" default=""/>
  <arg name="coil_temp_file" default="auto"/>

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
