# Controller and trajectory (SI units); the workspace, tracking and touchdown limits are
# in limits.yaml.
controller:
  bandwidth_trans_hz: 15         # closed-loop triple pole of X, Y, Z
  bandwidth_rot_hz: 15           # and of roll, pitch, yaw
  observer_bandwidth_hz: 120
  speed_trans_m_s: 0.025         # trajectory limits: a 1 mm move takes 84 ms (jerk-
  speed_rot_rad_s: 0.5           # limited), 1 degree 81 ms
  accel_trans_m_s2: 1.0
  accel_rot_rad_s2: 20.0
  jerk_trans_m_s3: 100.0
  jerk_rot_rad_s3: 2000.0
  liftoff_ramp_s: 0.3            # coil currents ramp in (and out after landing)
  landing_speed_m_s: 0.002       # peak descent speed; touchdown is slower
  landing_lost_speed_m_s: 0.006  # the same on a degraded pose: quick, before the unseen
                                 # unstable modes grow (touchdown is slower: 4.2 mm/s
                                 # with three vertical sensors lost; 8 mm/s touched at
                                 # 5.6, since at the least-dissipation point Z rings on
                                 # the levitating pairs at 5.2 Hz)
  lost_ramp_s: 0.5               # no reading left at all: currents ramp out open loop
  sensor_grace_s: 0.002          # a dropout shorter than this coasts on the model's
                                 # prediction; longer latches a sensor fault (0..0.02)
                                 # (longer lets the unstable tilt throw the paper plant off)
  landing_press_m: 5.0e-5        # landing reference ends this far into the pads
  landed_dwell_s: 0.1
  integral_limit_trans_m_s2: 3.0
  integral_limit_rot_rad_s2: 100.0
# The model the controller is designed on, from the rig description alone (no simulator:
# on the real rig this is the only model). The launch files' plant argument sets model
# together with sim/plant, so that the simulated rig and the controller agree.
ctl_model:
  model: field                   # the field model's linearisation at the nominal pose and
                                 # its W(q) across the workspace; or paper: Table 3's model
  field_degree: 4                # W(q) as degree-4 pose polynomials (0: the linearisation)
  field_magnet: solid            # each magnet a solid cylinder; or dipole_line (sim.yaml)
  field_magnet_layers: 8         # dipole_line: 8 thin dipole layers
  field_magnet_face_nodes: 5     # solid: 5 radial x 15 angular nodes per face
  field_box_trans_m: 0.0012      # W(q)'s box: +-1.2 mm (Z: from below the pads)
  field_box_rot_rad: 0.022       # +-1.26 degrees; outside it, the linear model
loop:
  rate_hz: 2000                  # 500 Hz to 10 kHz (a classic CAN bus: 500 Hz)
  rt_priority: 80                # SCHED_FIFO when permitted; 0 for normal scheduling
  lock_memory: true
  cpu: -1                        # pin the loop thread to this CPU (an isolcpus one); -1: not pinned
