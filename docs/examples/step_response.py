#!/usr/bin/env python3
"""A step response of z on the running bench: record a 0.3 mm step with the full-rate
recorder, convert the recording to CSV and plot the estimate against the reference.

  python3 step_response.py [OUT_DIR]      (a bench running: ./maglev run, or roslaunch)
"""
import csv
import os
import subprocess
import sys
import time

import matplotlib
matplotlib.use("Agg")  # a file, no window
import matplotlib.pyplot as plt  # noqa: E402

from maglev_bench import Bench, BenchError  # noqa: E402

out_dir = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
bench = Bench()  # the bench in /maglev; Ctrl-C still ends every block below cleanly
try:
    bench.levitate()  # returns once it holds ("already levitating": at once)
    bench.move_to([0, 0, 0, 0, 0, 0])  # x y z (m), roll pitch yaw (rad), base frame
    name = "step-z-%d.rec" % int(time.time())
    with bench.recording(name) as rec:  # stopped however the block ends
        time.sleep(0.2)
        r = bench.move_to([0, 0, 3e-4, 0, 0, 0], tolerance=(1e-6, 1e-5))
        time.sleep(0.3)
    print("z: 0.3 mm step, within 1 um after %.3f s; %d samples recorded" % (
        r.elapsed_s, bench.last_recording.samples))
    bench.move_to([0, 0, 0, 0, 0, 0])
except BenchError as e:  # refused or failed: the bench's reason (MoveToError: .status)
    sys.exit("step_response: %s" % e)

csv_path = os.path.join(out_dir, "step-z.csv")
subprocess.run(["rosrun", "maglev_bench", "maglev_rec2csv", "--force", rec, csv_path],
               check=True)
os.remove(rec)
t, z, ref = [], [], []
with open(csv_path) as f:
    for row in csv.DictReader(f):
        t.append(float(row["t_s"]))
        z.append(1e3 * float(row["pose_z_m"]))
        ref.append(1e3 * float(row["ref_z_m"]))
plt.plot([x - t[0] for x in t], ref, label="reference")
plt.plot([x - t[0] for x in t], z, label="estimate")
plt.xlabel("t (s)")
plt.ylabel("z (mm)")
plt.legend()
plt.title("z step response")
plt.savefig(os.path.join(out_dir, "step-z.png"), dpi=100)
print("wrote %s and step-z.png" % csv_path)
