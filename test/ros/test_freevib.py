#!/usr/bin/env python3
"""rostest: the free-vibration command (rosrun maglev_bench freevib) on the running server.
z released at 0.3 mm rings at its model's natural frequency, with the damping ratio of
config/rig.yaml's 0.66 N s/m, zeta = 0.66 / (2 x 0.22 kg x 2 pi f); a CSV and a PNG are
written; an axis the model says is unstable (yaw) is refused with the reason and nothing
moves; afterwards the platform is back at its goal.

~plant (the launch's plant):
- paper: 4.111 Hz (maglev_model: the paper model's z mode, sqrt(667.3 /s^2) / 2 pi), within
  3 %;
- field (the default, solid magnets): 5.178 Hz (maglev_model: the z mode of the field
  model at the bench's operating point, the least dissipation, where the four levitating
  pairs alone carry the stiffness: sqrt(232.9 N/m / 0.22 kg) / 2 pi), within 3 % (the
  0.5 mm swing of maglev_model's Fig. 10 rings -0.01 % off it). At the paper's operating
  point (centering coils at 1 A) it was 1.539 Hz, a near-cancellation of +-200 N/m."""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState  # noqa: E402
from maglev_bench.srv import Release  # noqa: E402

MODEL = {"paper": (4.111, 0.03), "field": (5.178, 0.03)}  # Hz, relative tolerance


class FreevibTest(unittest.TestCase):
    def test_z_rings_at_the_models_frequency(self):
        plant = rospy.get_param("~plant")
        f_model, f_tol = MODEL[plant]
        zeta_model = 0.66 / (2 * 0.220 * 2 * 3.141592653589793 * f_model)
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        rospy.wait_for_service("/maglev/release", 20)
        r = rospy.ServiceProxy("/maglev/release", Release)(["yaw"], 5.0)
        self.assertFalse(r.success)
        self.assertIn("yaw is not passively stable on the %s model" % plant, r.message)
        self.assertEqual(watch.get().mode, MaglevState.MODE_HOLD)

        out = tempfile.mkdtemp(prefix="maglev_freevib_")
        p = subprocess.run(["rosrun", "maglev_bench", "freevib", "--axis", "z",
                            "--amplitude", "0.3e-3", "--duration", "3", "--out", out],
                           capture_output=True, text=True, timeout=150)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        m = re.search(r"^freevib-json: (.*)$", p.stdout, re.M)
        self.assertIsNotNone(m, p.stdout)
        res = json.loads(m.group(1))
        rospy.loginfo("freevib: %s", res)
        self.assertGreaterEqual(res["n_extrema"], 8, res)
        self.assertAlmostEqual(res["f_natural_hz"], f_model, delta=f_tol * f_model)
        self.assertAlmostEqual(res["zeta"], zeta_model, delta=0.25 * zeta_model)
        self.assertTrue(os.path.getsize(os.path.join(out, "freevib-z.csv")) > 1000)
        self.assertTrue(res["png"] and os.path.getsize(os.path.join(out, "freevib-z.png")) > 1000)
        m = u.wait_for_hold(watch, settle_s=0.5)
        self.assertEqual(m.faults, 0)
        self.assertLess(abs(m.pose.position.z), 2e-6, "back at the goal")
        shutil.rmtree(out)


if __name__ == "__main__":
    rospy.init_node("test_freevib")
    rostest.rosrun("maglev_bench", "test_freevib", FreevibTest)
