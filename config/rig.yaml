# Rig electrics, magnets and mechanics (SI units; the unit is in each key's name). The
# gap sensors are in sensors.yaml, every limit in limits.yaml.
# Positions and axes of coils, magnets, sensors and pads come from urdf/maglev.urdf only.
# Values from the paper (seed/000_5b4a10daba48ecb3.txt) as corrected in PAPER_NOTES.md.
rig:
  magnet_br_t: 1.15              # NdFeB remanence, 11 500 G
  gravity_m_s2: 9.80665
  damping:                       # from the paper's free-vibration test (Fig. 10)
    trans_n_s_per_m: 0.66
    rot_n_m_s: 0.00065
  centering:                     # coils A..D, A'..D' (Table 1)
    turns: 1000                  # 40 x 25
    coil_outer_d_m: 0.018
    coil_inner_d_m: 0.008
    coil_length_m: 0.010
    wire_d_m: 0                  # the wire that fills the window: 0.211 mm, 20.1 ohm
                                 # (the paper's 0.5 mm, 0.45 here before, cannot be
                                 # wound: config/paper_windings.yaml)
    magnet_d_m: 0.004
    magnet_length_m: 0.004
    bias_current_a: 1.0          # the paper's (Table 3's constants hold at it): the
                                 # paper model's, and rig/operating_point: configured
    paper_k_axial_n_per_m: 32.9  # Table 3 K_ca
    paper_k_radial_n_per_m: 10.2 # Table 3 K_cr
    paper_k_force_n_per_a: 0.14  # Table 3 K_cai
  stabilizing:                   # coils E, F: same dimensions as centering
    turns: 1000
    coil_outer_d_m: 0.018
    coil_inner_d_m: 0.008
    coil_length_m: 0.010
    wire_d_m: 0                  # as the centering coils'
    magnet_d_m: 0.004
    magnet_length_m: 0.004
    bias_current_a: 0.0
    paper_k_axial_n_per_m: 0.0   # eqs. (41)-(42): no spring constants
    paper_k_radial_n_per_m: 0.0
    paper_k_force_n_per_a: 0.14  # Table 3 K_sai
  levitating:                    # coils G..J (Table 2)
    turns: 960                   # 12 x 80 (the text says 1000)
    coil_outer_d_m: 0.030
    coil_inner_d_m: 0.015
    coil_length_m: 0.040
    wire_d_m: 0                  # the wire that fills the window: 0.528 mm, 5.34 ohm
    magnet_d_m: 0.010
    magnet_length_m: 0.010       # the text's choice; Table 2 prints 8 mm
    bias_current_a: -1.0         # solved so that the four carry the weight (paper: 0.9 A)
    paper_k_axial_n_per_m: 57.1  # Table 3 K_la
    paper_k_radial_n_per_m: 16.5 # Table 3 K_lr
    paper_k_force_n_per_a: 0.79  # Table 3 K_lai
  winding:                       # what every winding shares (src/core/winding.c): each
                                 # coil's wire, R and L follow from its turns and window
    fill_factor: 0.7             # copper over window: a layer winding of round wire
                                 # (0.9, orthocyclic, is the ceiling)
    insulation_max_c: 130        # class B
    ambient_c: 25
    heat_transfer_w_per_m2_k: 12 # mantle and end faces to still air: natural convection
                                 # (about 7) and radiation (about 5, emissivity 0.9)
    start_c: 25                  # the windings when the bench starts (the simulated rig's,
                                 # and the first value of the core's estimate: after a run,
                                 # give the coils time to cool or say how warm they are)
  operating_point: least_dissipation # the field model's bias currents: the least I^2 R
                                 # that carries the weight (0 A in the centering coils,
                                 # 12.4 W in all); or configured: bias_current_a above
  amplifier:                     # coil amplifiers: current sources
    bandwidth_hz: 2000           # current-loop bandwidth
    supply_v: 72.0               # bounds L di/dt + R i: drives each kind's current limit
                                 # through its winding hot (at insulation_max_c), with
    rise_time_s: 0.002           # L di/dt for 0 to the limit in this time (four 2 kHz
                                 # periods): centering 65.0 V at 2 A, levitating 22.6 V
  pads:                          # landing pads: stiff spring-damper contact
    stiffness_n_per_m: 1.0e+5    # per pad (write exponents with a sign: YAML 1.1)
    damping_n_s_per_m: 150.0
    friction: 0.3
