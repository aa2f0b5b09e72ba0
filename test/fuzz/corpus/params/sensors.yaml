# The gap sensors (SI units). Their number, positions and axes: urdf/maglev.urdf only.
rig:
  sensor:                        # gap sensors (their number and geometry: the URDF)
    range_min_m: 0.0002
    range_max_m: 0.004
    noise_m: 2.0e-7              # standard deviation of one reading
    resolution_m: 2.0e-8         # quantisation step (20 nm)
    rate_hz: 10000               # sampling rate
    latency_s: 1.0e-4            # from sampling to the loop
    silent_after_s: 1.0e-3       # a reading not renewed for this long is left out
