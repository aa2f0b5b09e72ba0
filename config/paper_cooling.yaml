# The cooling the paper's model needs. It runs at the paper's biases, the centering coils at
# 1 A, which a winding that fits its window (20.07 ohm at 20 C) cannot carry in still air
# (rig.yaml's 12 W/m^2/K): the heating outruns the cooling, and start-up refuses it. With
# liquid cooling of 1000 W/m^2/K on the coils the centering coils settle at 48 C, and the
# paper's fastest moves, which take them to their 2 A limit for a moment, do not heat them
# near the over-temperature landing (at 400 W/m^2/K, where 1 A settles at 91 C, 8 % of
# the goal streams at the tuning's top speed landed for it). Loaded with the paper's model on the simulated rig and the emulated one:
# bench.launch plant:=paper, hil.launch plant:=paper, the tools' --plant paper. Not by
# rig.launch: on a real rig, state the cooling it has (rig/winding/heat_transfer_w_per_m2_k).
rig:
  winding:
    heat_transfer_w_per_m2_k: 1000
