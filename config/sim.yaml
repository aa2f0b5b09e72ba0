# The simulated rig.
sim:
  plant: paper                   # the paper's linear model (48)-(53) with Table 3
  rate_hz: 10000                 # RK4 substeps of each loop period
  seed: 1                        # sensor-noise generator
  noise_scale: 1.0               # x rig/sensor/noise_m
  stiffness_scale: 1.0           # plant vs. the model the controller knows
  force_scale: 1.0
