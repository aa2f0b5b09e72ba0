<!-- The simulated maglev bench, headless by default.
     roslaunch maglev_bench bench.launch [rviz:=true] [print_status:=true] [ns:=maglev]
  Arguments:
    rviz           start rviz with rviz/maglev.rviz (default false)
    print_status   print a one-line status every second on the console (default false)
    auto_levitate  lift off as soon as the bench is up (default true)
    loop_rate_hz   real-time loop rate, Hz (default 2000; 500 to 10000)
    tf_rate_hz     base -> platform tf broadcast rate, Hz (default 100)
    state_rate_hz  ~/state publish rate, Hz (default 50)
    ns             namespace of the bench's topics and parameters (default maglev)
    plant          simulated plant: field (first principles, the default) or paper (Table 3
                   in (48)-(53), at the paper's biases, with the forced cooling they need:
                   config/paper_cooling.yaml)
    sim_rate_hz    plant integration rate, Hz (default 10000; the field plant runs about
                   30 times faster than real time at 10 kHz, docs/benchmarks.md)
    record         record every cycle from the start into this file, a name in the node's
                   ~record_dir ($ROS_HOME/maglev/records; default "": no;
                   /maglev/record/start and /maglev/record/stop at any time; maglev_rec2csv
                   converts a recording to CSV)
    record_dir     where recordings go, an absolute path (default "": $ROS_HOME/maglev/records)
    frame_prefix   put before every frame of this bench (default "": maglev_base, ...); with
                   ns, two benches run side by side in one ROS graph, e.g. ns:=bench_a
                   frame_prefix:=bench_a/
    controller_plugin  hold with a controller of one's own (docs/controllers.md): a plug-in's
                   name (example_pid: the package's maglev_example_pid.so) or a shared
                   object's path; its parameters in the node's namespace (default "": the
                   bench's own controller)
    coil_temp_file where the coils' estimated temperatures are kept across restarts (default
                   auto: none on the simulated rig, which starts afresh with the server; an
                   absolute path keeps them there, as rig.launch does for a real rig)
    windings       derived (default: the wire that fills each coil's window, a 72 V supply)
                   or paper: the paper's printed 0.5 mm wire, 24 V and 1 A centering bias
                   (config/paper_windings.yaml), which start-up refuses with the reasons -->
<launch>
  <arg name="rviz" default="false"/>
  <arg name="print_status" default="false"/>
  <arg name="auto_levitate" default="true"/>
  <arg name="loop_rate_hz" default="2000"/>
  <arg name="tf_rate_hz" default="100"/>
  <arg name="state_rate_hz" default="50"/>
  <arg name="ns" default="maglev"/>
  <arg name="plant" default="field"/>
  <arg name="sim_rate_hz" default="10000"/>
  <arg name="record" default=""/>
  <arg name="record_dir" default=""/>
  <arg name="frame_prefix" default=""/>
  <arg name="windings" default="derived"/>
  <arg name="coil_temp_file" default="auto"/>
  <arg name="controller_plugin" default=""/>
  <!-- a windings value other than these two is refused here (roslaunch names it), not
       silently taken for the default -->
  <arg name="_windings_checked"
       value="$(eval windings if windings in ('derived', 'paper') else arg('windings must be derived or paper, not ' + windings))"/>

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

    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>

    <node pkg="maglev_bench" type="maglev_node" name="maglev_node" output="screen"
          required="true">
      <param name="backend" value="sim"/>
      <param name="print_status" value="$(arg print_status)"/>
      <param name="auto_levitate" value="$(arg auto_levitate)"/>
      <param name="tf_rate_hz" value="$(arg tf_rate_hz)" type="double"/>
      <param name="state_rate_hz" value="$(arg state_rate_hz)" type="double"/>
      <param name="record_path" value="$(arg record)"/>
      <param name="record_dir" value="$(arg record_dir)" if="$(eval arg('record_dir') != '')"/>
      <param name="coil_temp_file" value="$(arg coil_temp_file)" type="str"/>
      <param name="controller_plugin" value="$(arg controller_plugin)" type="str"/>
      <param name="frame_prefix" value="$(arg frame_prefix)"/>
    </node>

    <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
          args="-d $(find maglev_bench)/rviz/maglev.rviz -f $(arg frame_prefix)maglev_base"/>
  </group>
</launch>
