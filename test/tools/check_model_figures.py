#!/usr/bin/env python3
"""maglev_model --out: every figure of the paper is written as CSV and PNG, the paper
plant's free vibration gives Table 3's frequencies and the configured damping by
logarithmic decrement, and the field plant at the bench's operating point (the least
dissipation: the levitating pairs alone) rings in Z, roll (psi) and pitch (phi) at their modes'
frequencies while X and Y are reported unstable.

    check_model_figures.py MAGLEV_MODEL SOURCE_DIR
"""
import csv
import os
import re
import subprocess
import sys
import tempfile

failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def main():
    tool, src = sys.argv[1], sys.argv[2]
    out = tempfile.mkdtemp(prefix="maglev_model_")
    run = subprocess.run([tool, src, "--out", out], capture_output=True, text=True, timeout=600)
    print(run.stdout)
    print(run.stderr, file=sys.stderr)
    check(run.returncode == 0, "maglev_model --out exits 0")

    names = ["fig5_axial_force_vs_solenoid", "fig6_centering_force_a_lengths",
             "fig6_centering_force_b_currents", "fig7_levitating_force_a_lengths",
             "fig7_levitating_force_b_currents", "fig8_radial_force_a_z",
             "fig8_radial_force_b_currents", "fig10_paper_z", "fig10_paper_roll",
             "fig10_field_z", "fig10_field_roll", "fig10_field_pitch"]
    for n in names:
        png = os.path.join(out, n + ".png")
        ok = os.path.exists(png) and os.path.getsize(png) > 10000
        if ok:
            with open(png, "rb") as f:
                ok = f.read(8) == b"\x89PNG\r\n\x1a\n"
        check(ok, n + ".png is a PNG of some substance")
        check(os.path.exists(os.path.join(out, n + ".csv")), n + ".csv written")

    def table(n):
        with open(os.path.join(out, n + ".csv")) as f:
            rows = list(csv.reader(f))
        return rows[0], [[float(v) for v in r] for r in rows[1:]]

    head, rows = table("fig10_paper_z")
    check(head == ["t_s", "x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad"],
          "Fig. 10 CSV has the issue's columns")
    check(abs(rows[0][3] - 0.5e-3) < 1e-9 and len(rows) >= 4000, "Z released from 0.5 mm, 4 s")

    # Fig. 7: the levitating force peaks at the coil's end face (l/2 = 20 mm below centre)
    head, rows = table("fig7_levitating_force_a_lengths")
    col = head.index("F_z_N l_m=10mm")
    z_peak = max(rows, key=lambda r: abs(r[col]))[0]
    check(abs(z_peak + 0.020) < 1e-3, "Fig. 7 peak at z = %.4f m (coil end -0.020 m)" % z_peak)
    # Fig. 6: longer magnets push harder, by less and less (the paper's reading of 6(a)),
    # and they push: the magnet faces its coil as in the rig (F_z away from the coil)
    head, rows = table("fig6_centering_force_a_lengths")
    check(all(r[i] > 0 for r in rows if r[0] > 1e-4 for i in range(1, len(head))),
          "Fig. 6: the centering magnet is pushed away from its coil, as in the rig")
    peaks = [max(abs(r[i]) for r in rows) for i in range(1, len(head))]
    gains = [b - a for a, b in zip(peaks, peaks[1:])]
    check(all(g > 0 for g in gains) and gains[-1] < gains[0],
          "Fig. 6(a): force grows with magnet length, at a falling rate")
    # Fig. 8: inside the coil, between its end (-20 mm) and its centre, where the axial
    # force restores, the radial force pushes outward (destabilising); beyond the end,
    # where the axial force destabilises, it restores: Earnshaw, pair by pair
    head, rows = table("fig8_radial_force_a_z")
    for name, sign in (("F_r_N z=-10mm", 1), ("F_r_N z=-15mm", 1), ("F_r_N z=-25mm", -1)):
        i = head.index(name)
        check(all(sign * r[i] > 0 for r in rows[1:]),
              "Fig. 8: %s is %s" % (name, "outward" if sign > 0 else "inward"))
    # Fig. 5: a bigger outer diameter (shorter coil of the same volume) pulls harder
    head, rows = table("fig5_axial_force_vs_solenoid")
    col = head.index("F_z_N d=8mm z=0.7l")
    check(abs(rows[-1][col]) > abs(rows[0][col]), "Fig. 5: F_z grows with D at constant volume")
    # at the end face (z = 0.5 l, d = 8 mm) it rises by half to a peak near D = 20 mm and
    # falls back below its start (docs/physics.md)
    col = head.index("F_z_N d=8mm z=0.5l")
    f = [abs(r[col]) for r in rows]
    k = f.index(max(f))
    check(max(f) / f[0] > 1.4 and 0.018 < rows[k][0] < 0.022 and f[-1] < f[0],
          "Fig. 5: at the end face F_z peaks (%.3f N at D = %.1f mm, %.0f %% above its start) "
          "and falls back (%.3f N)" % (max(f), 1e3 * rows[k][0], 100 * (max(f) / f[0] - 1), f[-1]))

    # the paper plant's free vibration: Table 3's frequencies and the configured damping
    for axis in ("z", "roll"):
        m = re.search(r"^  %s +from .*? by log decrement .*?: f ([0-9.]+) Hz.*damping "
                      r"([0-9.e+-]+) " % axis, run.stdout, re.M)
        check(m is not None, "paper %s: an estimate is printed" % axis)
        if not m:
            continue
        f_est, c_est = float(m.group(1)), float(m.group(2))
        f_model = {"z": 4.1112, "roll": 3.2295}[axis]   # sqrt(K/I) from Table 3
        c_cfg = {"z": 0.66, "roll": 0.00065}[axis]
        check(abs(f_est / f_model - 1) < 0.01, "paper %s: %.4f Hz vs Table 3's %.4f Hz"
              % (axis, f_est, f_model))
        check(abs(c_est / c_cfg - 1) < 0.02, "paper %s: damping %.4g vs configured %.4g"
              % (axis, c_est, c_cfg))
    # the field plant (solid magnets, the bench's operating point: least dissipation, the
    # centering coils at about 0 A): Z, roll and pitch ring on the levitating pairs' axial
    # springs, each at its linear mode's frequency within 5 % (measured -0.01 %), with the
    # configured damping within 2 % (measured +0.0 and +0.6 %); Z near the paper's measured
    # "about 5 Hz" (5.18 Hz); X and Y are unstable there (Earnshaw: the pairs' radial push)
    field = run.stdout[run.stdout.find("field plant: the unstable modes"):]
    for axis, c_cfg in (("z", 0.66), ("roll", 0.00065), ("pitch", 0.00065)):
        m = re.search(r"^  %s +from .*? by log decrement .*?: f ([0-9.]+) Hz.*damping "
                      r"([0-9.e+-]+) .*\n +model: mode ([0-9.]+) Hz" % axis, field, re.M)
        check(m is not None, "field plant: %s vibrates freely, an estimate is printed" % axis)
        if m:
            f_est, c_est, f_mode = float(m.group(1)), float(m.group(2)), float(m.group(3))
            check(abs(f_est / f_mode - 1) < 0.05, "field %s: %.4f Hz vs its mode's %.4f Hz"
                  % (axis, f_est, f_mode))
            check(abs(c_est / c_cfg - 1) < 0.02, "field %s: damping %.4g vs configured %.4g"
                  % (axis, c_est, c_cfg))
            if axis == "z":
                check(4.5 < f_mode < 6.0, "field z: the mode near the paper's measured 5 Hz "
                      "(%.3f Hz)" % f_mode)
    for axis in ("x", "y"):
        check(re.search(r"^  %s +cannot vibrate freely: its mode is unstable" % axis, field,
                        re.M) is not None, "field plant: %s is reported unstable" % axis)
    # the windings and their heat (docs/physics.md, "Windings and their heat"; the figures
    # themselves are test_winding's): the paper's 0.5 mm centering wire cannot be wound, the
    # paper's 1 A centering bias runs away, the least-dissipation point carries the weight
    # with a few W per levitating coil, and Z rings near the paper's measured 5 Hz there
    check(re.search(r"^  the paper's 0\.5 mm wire .* fills 3\.93 of the centering window "
                    r"\(cannot be wound\)", run.stdout, re.M) is not None,
          "report: the paper's centering wire cannot be wound")
    paper_pt = run.stdout[run.stdout.find("The paper's operating point"):]
    check(re.search(r"^  coil_centering_A +\+1\.0000 A +20\.070 W at 20 C, rising without "
                    r"bound: a thermal runaway", paper_pt, re.M)
          is not None, "report: the paper's 1 A centering bias runs away (20.07 W at 20 C)")
    # by hand: 8 x (1 A)^2 x 20.07 ohm + 4 x (0.7677 A)^2 x 5.336 ohm = 173.1 W at 20 C
    m = re.search(r"^  total ([0-9.]+) W at 20 C, rising without bound", paper_pt, re.M)
    check(m is not None and abs(float(m.group(1)) - 173.1) < 0.1,
          "report: the paper's point dissipates %s W at 20 C (by hand 173.1)" % (
              m.group(1) if m else "?"))
    least = run.stdout[run.stdout.find("The least dissipation"):]
    m = re.search(r"^  total ([0-9.]+) W at 20 C, ([0-9.]+) W in the steady state", least, re.M)
    check(m is not None and 10.0 < float(m.group(1)) < 20.0 and
          float(m.group(1)) < float(m.group(2)),
          "report: the least-dissipation total (%s W at 20 C, more hot)" % (
              m.group(1) if m else "?"))
    m = re.search(r"least-dissipation operating point.*?^  z +vibrates at +([0-9.]+) Hz", least,
                  re.M | re.S)
    check(m is not None and 4.5 < float(m.group(1)) < 6.0,
          "report: Z at the least-dissipation point (%s Hz)" % (m.group(1) if m else "?"))
    print("%d failed" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
