#!/usr/bin/env python3
"""maglev_model --out: every figure of the paper is written as CSV and PNG, the paper
plant's free vibration gives Table 3's frequencies and the configured damping by
logarithmic decrement, and the field plant says which axes cannot vibrate freely.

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
             "fig8_radial_force_b_currents", "fig10_paper_z", "fig10_paper_psi",
             "fig10_field_x", "fig10_field_y"]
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
    check(head == ["t_s", "x_m", "y_m", "z_m", "psi_rad", "phi_rad", "theta_rad"],
          "Fig. 10 CSV has the issue's columns")
    check(abs(rows[0][3] - 0.5e-3) < 1e-9 and len(rows) >= 4000, "Z released from 0.5 mm, 4 s")

    # Fig. 7: the levitating force peaks at the coil's end face (l/2 = 20 mm below centre)
    head, rows = table("fig7_levitating_force_a_lengths")
    col = head.index("F_z_N l_m=10mm")
    z_peak = max(rows, key=lambda r: abs(r[col]))[0]
    check(abs(z_peak + 0.020) < 1e-3, "Fig. 7 peak at z = %.4f m (coil end -0.020 m)" % z_peak)
    # Fig. 6: longer magnets pull harder, by less and less (the paper's reading of 6(a))
    head, rows = table("fig6_centering_force_a_lengths")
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

    # the paper plant's free vibration: Table 3's frequencies and the configured damping
    for axis in ("z", "psi"):
        m = re.search(r"^  %s +from .*? by log decrement .*?: f ([0-9.]+) Hz.*damping "
                      r"([0-9.e+-]+) " % axis, run.stdout, re.M)
        check(m is not None, "paper %s: an estimate is printed" % axis)
        if not m:
            continue
        f_est, c_est = float(m.group(1)), float(m.group(2))
        f_model = {"z": 4.1112, "psi": 3.2295}[axis]   # sqrt(K/I) from Table 3
        c_cfg = {"z": 0.66, "psi": 0.00065}[axis]
        check(abs(f_est / f_model - 1) < 0.01, "paper %s: %.4f Hz vs Table 3's %.4f Hz"
              % (axis, f_est, f_model))
        check(abs(c_est / c_cfg - 1) < 0.02, "paper %s: damping %.4g vs configured %.4g"
              % (axis, c_est, c_cfg))
    check(re.search(r"^  z +cannot vibrate freely: its mode is unstable", run.stdout, re.M)
          is not None, "field plant: Z is reported unstable, not released")
    print("%d failed" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
