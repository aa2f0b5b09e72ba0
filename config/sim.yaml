# The simulated rig.
sim:
  plant: field                   # first principles (all 14 x 14 pairs, rigid body); or
                                 # paper: the paper's linear model (48)-(53), Table 3
  rate_hz: 10000                 # RK4 substeps of each loop period
  seed: 1                        # sensor-noise generator (a whole number, 0 to 2147483647)
  noise_scale: 1.0               # x rig/sensor/noise_m
  stiffness_scale: 1.0           # plant vs. the model the controller knows (ctl_model/)
  force_scale: 1.0
  field_degree: 4                # field plant: forces as degree-4 pose polynomials, fitted
                                 # at start-up to the tables (0: tables at every step, slow)
  field_magnet: solid            # field plant: each magnet a uniformly magnetised solid
                                 # cylinder, charges on its faces (exact; docs/physics.md);
                                 # or dipole_line: a line of thin dipole layers (the paper's
                                 # method, which ignores the magnet's radius)
  field_magnet_layers: 8         # dipole_line: 8 layers (1: one dipole per magnet)
  field_magnet_face_nodes: 5     # solid: 5 radial x 15 angular nodes per face (within 1e-4)
  field_box_trans_m: 0.0012      # the polynomial's box: +-1.2 mm (Z: from below the pads)
  field_box_rot_rad: 0.022       # +-1.26 degrees; outside it, the tables
  # The rig's hidden truth: how the simulated rig differs from its description (the URDF
  # and config/rig.yaml). The controller, the estimator and the calibration never read
  # these. A list has one value per coil, magnet or sensor (or is left out: no deviation).
  # Every magnetic force of the pair (coil c, magnet j) is force_scale x
  # coil_force_scale[c] x magnet_br_scale[j] times the description's; stiffness_scale
  # adds on top (docs/calibration.md).
  deviation:
    coil_force_scale: []         # 14 factors: each coil's field on every magnet
    magnet_br_scale: []          # 14 factors: each magnet's remanence
    mass_scale: 1.0              # the platform's mass; its inertia scales with it
    com_offset_m: []             # [x, y, z] of the centre of mass in maglev_platform
    sensor_offset_m: []          # 8: each gap sensor's error at the nominal gap, m
    sensor_gain: []              # 8: each one's slope (reads nominal + gain (gap - nominal))
