# Controller, trajectory and workspace limits (SI units).
controller:
  bandwidth_trans_hz: 15         # closed-loop triple pole of X, Y, Z
  bandwidth_rot_hz: 15           # and of psi, phi, theta
  observer_bandwidth_hz: 120
  workspace_trans_m: 0.001       # goals beyond +-1 mm are rejected
  workspace_rot_rad: 0.017453292519943295   # +-1 degree
  speed_trans_m_s: 0.01
  speed_rot_rad_s: 0.2
  accel_trans_m_s2: 0.5
  accel_rot_rad_s2: 10.0
  liftoff_ramp_s: 0.3            # coil currents ramp in (and out after landing)
  landing_speed_m_s: 0.002       # peak descent speed; touchdown is slower
  landing_press_m: 5.0e-5        # landing reference ends this far into the pads
  landed_dwell_s: 0.1
  max_error_trans_m: 5.0e-4      # tracking error beyond this latches a fault
  max_error_rot_rad: 0.01
  integral_limit_trans_m_s2: 3.0
  integral_limit_rot_rad_s2: 100.0
loop:
  rate_hz: 1000
  rt_priority: 80                # SCHED_FIFO when permitted; 0 for normal scheduling
  lock_memory: true
