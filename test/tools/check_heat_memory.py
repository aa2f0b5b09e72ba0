#!/usr/bin/env python3
"""maglev_headless --coil-temp-file: a restart remembers the coils' heat.

  check_heat_memory.py HEADLESS SOURCE_DIR

1. Every coil saved at 118 C a moment ago (an over-temperature landing, then a restart):
   the lift-off is refused, naming a coil above 110 C, exit status 4, and the file is
   saved again, still hot (the coils cooled by about 0.1 K over the run, not to 25 C).
2. The same saved a minute ago, and ten: Newton's cooling with each winding's C R_th
   (worked out here from config/rig.yaml's geometry, independently of the code: copper's
   density and heat capacity, the winding's surface and the heat transfer coefficient)
   has taken the hottest (a levitating coil, the largest C R_th, 883 s) to 111.9 C, a
   lift-off still refused, and to 72.1 C, when the bench lifts off.
3. A file that is not one: refused at start-up, nothing energised, exit status 1.
"""
import math
import os
import re
import subprocess
import sys
import tempfile
import time

fails = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        fails.append(what)


def coils(src):
    urdf = open(os.path.join(src, "urdf/maglev.urdf")).read()
    return sorted(set(re.findall(r'name="(coil_[a-z]+_[A-Za-z]+)"', urdf)))


def write(path, saved, temps):
    with open(path, "w") as f:
        f.write("maglev_bench coil temperatures 1\nsaved_unix_s %.3f\n" % saved)
        for name, t in temps.items():
            f.write("%s %.4f\n" % (name, t))


def tau_levitating_s(src):
    """C R_th of a levitating winding from the geometry: copper fills fill_factor of the
    window, C = rho_cu c_cu V_cu, R_th = 1 / (h A) over the coil's outer mantle and its two
    end faces (the bore holds the magnet: not cooled)."""
    # the two sections of config/rig.yaml ("  levitating:", "  winding:"), their scalars
    rig, section = {}, None
    for line in open(os.path.join(src, "config/rig.yaml")):
        m = re.match(r"^  ([a-z_]+):\s*(#.*)?$", line)
        if m:
            section = rig.setdefault(m.group(1), {})
            continue
        m = re.match(r"^    ([a-z_0-9]+):\s*([-+0-9.eE]+)\s*(#.*)?$", line)
        if m and section is not None:
            section[m.group(1)] = float(m.group(2))
    k, w = rig["levitating"], rig["winding"]
    ri, ro, ln = k["coil_inner_d_m"] / 2, k["coil_outer_d_m"] / 2, k["coil_length_m"]
    v_cu = w["fill_factor"] * math.pi * (ro * ro - ri * ri) * ln
    c = 8960.0 * 385.0 * v_cu
    area = 2 * math.pi * ro * ln + 2 * math.pi * (ro * ro - ri * ri)
    return c / (w["heat_transfer_w_per_m2_k"] * area), w["ambient_c"]


def run(hl, src, path):
    r = subprocess.run([hl, "--dir", src, "--duration", "0.6", "--rt-priority", "0",
                        "--coil-temp-file", path], capture_output=True, text=True, timeout=120)
    return r.returncode, r.stdout + r.stderr


def main():
    hl, src = sys.argv[1:3]
    names = coils(src)
    d = tempfile.mkdtemp()
    path = os.path.join(d, "coil-temperatures.txt")
    tau, ambient = tau_levitating_s(src)
    t0 = time.time()
    write(path, t0, {n: 118.0 for n in names})
    rc, out = run(hl, src, path)
    run_s = time.time() - t0
    check(rc == 4 and re.search(r"not lifting off: coil_\w+ is at 11[0-8]\.\d C", out),
          "118 C a moment ago: the lift-off is refused (rc %d)" % rc)
    # saved again at the end, still hot: the hottest cooled only for the run's length
    saved = dict(l.split() for l in open(path).read().splitlines()[2:])
    hottest = max(float(v) for v in saved.values())
    lo = ambient + (118.0 - ambient) * math.exp(-run_s / tau)
    check(lo - 0.05 <= hottest <= 118.0, "and saved again still hot (%.2f C; by hand at least "
          "%.2f C after the %.1f s run)" % (hottest, lo, run_s))
    for ago, lifts in ((60.0, False), (600.0, True)):
        write(path, time.time() - ago, {n: 118.0 for n in names})
        t0 = time.time()
        rc, out = run(hl, src, path)
        late = time.time() - t0  # the load happens within the run's start-up
        hi = ambient + (118.0 - ambient) * math.exp(-ago / tau)
        lo = ambient + (118.0 - ambient) * math.exp(-(ago + late) / tau)
        m = re.search(r"(coil_levitating_\w+) was at 118\.0 C, cooled since to ([0-9.]+) C",
                      out)
        check(m is not None and lo - 0.05 <= float(m.group(2)) <= hi + 0.05,
              "saved %.0f s ago: the hottest cooled to %s C (Newton, tau %.0f s by hand: "
              "%.2f-%.2f C)" % (ago, m.group(2) if m else "?", tau, lo, hi))
        check(rc == (0 if lifts else 4) and
              ("levitate: lifting off" in out) == lifts,
              "and the bench %s (rc %d)" % ("lifts off" if lifts else
                                           "waits: above 110 C", rc))
    with open(path, "w") as f:
        f.write("not a temperature file\n")
    rc, out = run(hl, src, path)
    check(rc == 1 and "not started, nothing energised" in out and "line 1" in out,
          "a file that is not one: refused at start-up (rc %d)" % rc)
    print("%d check(s) failed" % len(fails) if fails else "all checks passed")
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
