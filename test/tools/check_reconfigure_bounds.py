#!/usr/bin/env python3
"""The dynamic_reconfigure ranges (cfg/Controller.cfg) are the core's safe bounds
(ctl_tuning_bounds in src/core/controller.c), and its defaults are the parameter table's
(the controller/ table in src/core/controller.c), parameter by parameter.

  check_reconfigure_bounds.py SOURCE_DIR
"""
import os
import re
import sys

src = sys.argv[1]
cfg = open(os.path.join(src, "cfg/Controller.cfg")).read()
ctl = open(os.path.join(src, "src/core/controller.c")).read()
par = open(os.path.join(src, "src/core/controller.c")).read()

num = r"([-+0-9.eE]+)"
added = {m.group(1): tuple(float(m.group(k)) for k in (2, 3, 4)) for m in re.finditer(
    r'\.add\("(\w+)", double_t, 0, "[^"]*", ' + num + ", " + num + ", " + num + r"\)", cfg)}
table = re.search(r"ctl_tuning_bounds\[CTL_TUNING_COUNT\] = \{(.*?)\n\};", ctl, re.S).group(1)
bounds = {m.group(1): (float(m.group(2)), float(m.group(3))) for m in re.finditer(
    r'\{"(\w+)", ' + num + ", " + num + r', "[^"]*"\}', table)}
defaults = {m.group(1): float(m.group(2)) for m in re.finditer(
    r'CTL\("(\w+)", \w+(?:\[\d\])?, ' + num + ",", par)}

fail = 0
if not bounds or set(added) != set(bounds):
    print("FAIL the parameters differ: cfg %s, core %s" % (sorted(added), sorted(bounds)))
    fail = 1
for name, (default, lo, hi) in sorted(added.items()):
    b = bounds.get(name)
    if b and (lo, hi) != b:
        print("FAIL %s: cfg range %g .. %g, core %g .. %g" % (name, lo, hi, b[0], b[1]))
        fail = 1
    if defaults.get(name) != default:
        print("FAIL %s: cfg default %g, controller.c %s" % (name, default, defaults.get(name)))
        fail = 1
print("%d tunable parameters checked" % len(added))
sys.exit(fail)
