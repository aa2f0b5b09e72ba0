#!/usr/bin/env python3
"""The calibration tool from outside (docs/calibration.md): on a simulated rig with a
hidden truth given by --set sim/deviation/..., the file it writes holds that truth within
the issue's bounds (what it cannot identify would be null), and carries a hash of the
description that the hidden truth does not change and the controller's configuration
does. Bad usage exits 2 and writes nothing; a Ctrl-C in a real-time run lands and keeps no
file.

    check_calibrate.py MAGLEV_CALIBRATE SOURCE_DIR
"""
import os
import signal
import subprocess
import sys
import tempfile
import time

import yaml

TOOL, SRC = sys.argv[1], sys.argv[2]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def calibrate(args, timeout=120):
    return subprocess.run([TOOL, "--dir", SRC, "--quiet"] + args, capture_output=True,
                          text=True, timeout=timeout)


tmp = tempfile.mkdtemp(prefix="maglev_calibrate_")
coil = [1.0] * 14
coil[0], coil[13] = 1.10, 0.90
offsets = [0, 2e-5, 0, 0, 0, 0, 1e-5, -8e-6]
gains = [1, 1, 1, 1, 1.02, 1, 1, 0.985]
mass = 1.05
dev = ["--set", "sim/deviation/coil_force_scale=[%s]" % ",".join(map(str, coil)),
       "--set", "sim/deviation/sensor_offset_m=[%s]" % ",".join(map(str, offsets)),
       "--set", "sim/deviation/sensor_gain=[%s]" % ",".join(map(str, gains)),
       "--set", "sim/deviation/mass_scale=%g" % mass,
       "--set", "sim/deviation/com_offset_m=[2e-4,-1e-4,3e-4]"]
out = os.path.join(tmp, "cal.yaml")
r = calibrate(["--out", out] + dev)
print(r.stdout.strip())
check(r.returncode == 0, "a deviated simulated rig is calibrated (%s)" % r.stderr.strip())
cal = yaml.safe_load(open(out))["calibration"] if r.returncode == 0 else {}
if cal:
    a = cal["coil_accel_scale"]
    # (with the magnets as described, the truth is coil_force_scale / mass_scale)
    worst = max(abs(a[j] / (coil[j] / mass) - 1) for j in range(14))
    check(worst < 0.02, "every coil's scale within 2 %% of force / mass (worst %.2f %%)"
          % (100 * worst))
    com = cal["com_offset_m"]
    check(all(c is not None for c in com) and
          max(abs(c - t) for c, t in zip(com, [2e-4, -1e-4, 3e-4])) < 50e-6,
          "the centre of mass within 50 um: %s" % com)
    o = cal["sensor_offset_m"]
    check(all(x is not None and abs(x - t) < 2e-6 for x, t in zip(o, offsets)),
          "every sensor's offset within 2 um, the vertical ones' too: %s" % o)
    g = cal["sensor_gain"]
    check(all(x is not None and abs(x / t - 1) < 0.006 for x, t in zip(g, gains)),
          "every sensor's gain within 0.6 %%: %s" % g)
    check(all(s is not None and s > 0 for s in cal["coil_accel_scale_sigma"]),
          "every scale has its sigma")
    check(cal["rig_time_s"] < 60, "within 60 s of rig time (%.1f s)" % cal["rig_time_s"])
    check(len(cal["description_hash"]) == 16 and cal["date"].endswith("Z"),
          "the file carries the description's hash and the date")
    # the hidden truth is not the description: the same hash without it
    out2 = os.path.join(tmp, "cal2.yaml")
    r2 = calibrate(["--out", out2])
    check(r2.returncode == 0 and
          yaml.safe_load(open(out2))["calibration"]["description_hash"] == cal["description_hash"],
          "the hash ignores sim/ (the hidden truth)")
    out3 = os.path.join(tmp, "cal3.yaml")
    r3 = calibrate(["--out", out3, "--set", "controller/bandwidth_trans_hz=25"])
    check(r3.returncode == 0 and
          yaml.safe_load(open(out3))["calibration"]["description_hash"] != cal["description_hash"],
          "the hash follows the controller's configuration")

# usage errors: exit 2, no file
r = calibrate([])
check(r.returncode == 2 and "--out" in r.stderr, "--out is required (exit 2)")
r = calibrate(["--out", "/nonexistent/dir/cal.yaml"])
check(r.returncode == 2 and "--out" in r.stderr, "an unwritable --out is refused before the run")
bad = os.path.join(tmp, "bad.yaml")
r = calibrate(["--out", bad, "--amplitude", "0.5"])
check(r.returncode == 2 and not os.path.exists(bad), "--amplitude past a quarter of the limit")
r = calibrate(["--out", bad, "--f0", "40.3"])
check(r.returncode == 2 and not os.path.exists(bad) and "whole number" in r.stderr,
      "a frequency that is not whole periods in the window: refused before the run, no file")
r = calibrate(["--out", bad, "--f0", "1e-300"])
check(r.returncode == 2 and "at least 1" in r.stderr, "a frequency of no whole period: refused")
r = calibrate(["--out", bad, "--pose-step", "1e-9,1e-8"])
check(r.returncode == 2 and not os.path.exists(bad) and "20 um" in r.stderr,
      "pose steps too small to carry the stiffness: refused before the run (exit 2)")
r = calibrate(["--out", bad, "--set", "controller/workspace_trans_m=0.2e-3"])
check(r.returncode == 1 and not os.path.exists(bad) and "beyond the workspace" in r.stderr,
      "pose steps beyond the workspace: refused before the lift-off (%s)" % r.stderr.strip())
# a stiffness 3 times the model's: found, written, and flagged beyond the validated range
out3 = os.path.join(tmp, "stiff3.yaml")
r = calibrate(["--out", out3, "--set", "sim/stiffness_scale=3"])
cal3 = yaml.safe_load(open(out3))["calibration"] if r.returncode == 0 else {}
check(r.returncode == 0 and cal3.get("within_validated_range") is False and
      "the stiffness beyond" in r.stderr and abs(cal3["stiffness_scale"] / 3 - 1) < 0.02,
      "a stiffness 3 times the model's: found (%s) and flagged beyond the validated range"
      % cal3.get("stiffness_scale"))
# a stiffness 4.5 times the model's: the fit finds it, but a bench would refuse the file
r = calibrate(["--out", bad, "--set", "sim/stiffness_scale=4.5"])
check(r.returncode == 1 and not os.path.exists(bad) and "beyond what a bench loads" in r.stderr
      and "stiffness_scale" in r.stderr,
      "a rig beyond what a bench loads: no file, and why (%s)" % r.stderr.strip()[-160:])
r = calibrate(["--out", "/dev/null"])
check(r.returncode == 2 and "not a regular file" in r.stderr, "a device as --out is refused")
# a run that fails keeps the calibration that was there
keep = os.path.join(tmp, "keep.yaml")
with open(keep, "w") as f:
    f.write("calibration: {format: 1}\n")
r = calibrate(["--out", keep, "--set", "sim/deviation/coil_force_scale=[1,1]"])
check(r.returncode == 1 and open(keep).read() == "calibration: {format: 1}\n" and
      not [n for n in os.listdir(tmp) if ".tmp-" in n],
      "a failed run leaves the existing file and no temporary one")

def exciting_in_real_time(out):
    """The tool started in real time, once its progress says the excitation is under way
    (the start-up may take long on a busy box)."""
    p = subprocess.Popen([TOOL, "--dir", SRC, "--out", out, "--realtime"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    for line in p.stdout:
        if "excitation" in line or time.monotonic() - t0 > 120:
            break
    return p


# Ctrl-C while levitating in real time: a landing, exit 1, no file
out4 = os.path.join(tmp, "cal4.yaml")
p = exciting_in_real_time(out4)
time.sleep(0.5)
p.send_signal(signal.SIGINT)
so, se = p.communicate(timeout=60)
check(p.returncode == 1 and "aborted" in se and "landed" in se and not os.path.exists(out4),
      "Ctrl-C lands and keeps no file (%s)" % se.strip().splitlines()[-1:])
# a closed terminal (SIGHUP) lands too, and a closed pipe on the progress is no harm
p = exciting_in_real_time(out4)
p.stdout.close()  # (the next progress line meets a closed pipe)
time.sleep(1.5)
p.send_signal(signal.SIGHUP)
p.wait(timeout=60)
se = p.stderr.read()
check(p.returncode == 1 and "aborted" in se and "landed" in se and not os.path.exists(out4),
      "a closed pipe does not kill it; SIGHUP lands (%s)" % se.strip().splitlines()[-1:])

print("%d checks failed" % len(failures))
sys.exit(1 if failures else 0)
