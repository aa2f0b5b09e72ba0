# The paper's printed windings, kept as a named configuration: load it after rig.yaml and
# limits.yaml (roslaunch maglev_bench bench.launch windings:=paper).
# Start-up refuses it, naming each reason in turn (docs/physics.md, Windings):
#  - 1000 turns of 0.5 mm wire need 196 mm^2 of copper in a 50 mm^2 window: the centering and
#    stabilizing windings cannot be wound;
#  - with a wire that fits (0.211 mm, 28.75 ohm hot) a 24 V supply cannot drive 2 A;
#  - the paper's 1 A centering bias has no steady state: the coils run away thermally.
rig:
  operating_point: configured    # the paper's biases: centering coils at 1 A
  centering:
    wire_d_m: 0.0005             # the paper's 0.5 mm
    current_limit_a: 2.0
  stabilizing:
    wire_d_m: 0.0005
    current_limit_a: 2.0
  levitating:
    wire_d_m: 0.0005
    current_limit_a: 2.0
  amplifier:
    supply_v: 24.0
