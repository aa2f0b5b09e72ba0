# Every limit of the bench in one place (SI units): what the coils may carry, where goals
# may go, how far the platform may stray before the bench lands, how fast it may touch down.
# Coil currents never exceed these, whatever arrives (the allocator and the backends clamp).
rig:                             # (the supply, rig.yaml, must drive each through its winding)
  centering:
    current_limit_a: 2.0         # 20 ohm windings: 2 A takes 65 V of the 72 V supply
  stabilizing:
    current_limit_a: 2.0
  levitating:
    current_limit_a: 2.0
controller:
  workspace_trans_m: 0.001       # goals beyond +-1 mm are rejected
  workspace_rot_rad: 0.017453292519943295   # +-1 degree
  touchdown_speed_max_m_s: 0.005 # landings must reach the pads slower (checked at start)
  max_error_trans_m: 5.0e-4      # tracking error beyond this latches a fault
  max_error_rot_rad: 0.01
  # the envelope, kept every cycle on the estimated state in hold (moving, holding or with
  # axes released) and while rising: a pose beyond the workspace by more than the margin,
  # or a speed beyond these, latches an envelope fault and lands
  # (the margins take in the tracking lag of the fastest tunable moves, about 4 ms of their
  # speed, and the overshoot of coils saturated at the workspace's corners: 95 um and
  # 2.9 mrad measured by maglev_goal_streams; the pads are 0.5 mm below the workspace)
  envelope_margin_trans_m: 2.0e-4
  envelope_margin_rot_rad: 3.5e-3
  envelope_speed_trans_m_s: 0.1  # twice the largest tunable move speed
  envelope_speed_rot_rad_s: 2.0
  envelope_persist_s: 0.004      # outside for longer than this (a late reading's jump is not)
  # a goal is also rejected when a landing foot would come this close to its pad: low in
  # Z and tilted, a corner of the platform reaches the pads inside the workspace box
  pad_clearance_m: 1.0e-4
  # the coils' heat (the core's estimate, thermal.h): a coil predicted within this of its
  # insulation class (rig/winding/insulation_max_c) lands the bench; the prediction is its
  # present heating over the horizon, which must cover the longest landing; a lift-off
  # waits until every coil is twice the margin below the class
  coil_temp_margin_k: 10
  coil_temp_horizon_s: 3         # at least the longest landing (2.79 s; start-up checks)
