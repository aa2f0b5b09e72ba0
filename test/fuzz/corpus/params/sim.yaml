# The simulated rig.
sim:
  plant: field                   # first principles (all 14 x 14 pairs, rigid body); or
                                 # paper: the paper's linear model (48)-(53), Table 3
  rate_hz: 10000                 # RK4 substeps of each loop period
  seed: 1                        # sensor-noise generator
  noise_scale: 1.0               # x rig/sensor/noise_m
  stiffness_scale: 1.0           # plant vs. the model the controller knows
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
