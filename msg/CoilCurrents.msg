# Every coil's current, A, in the URDF's coil order (/maglev/state coil_names), for the
# external controller (controller/external/currents). The bench clamps each to its limit.
Header header
float64[] current_a
