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
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState  # noqa: E402
from maglev_bench.srv import RecordStop, Release  # noqa: E402

MODEL = {"paper": (4.111, 0.03), "field": (5.178, 0.03)}  # Hz, relative tolerance


class FreevibTest(unittest.TestCase):
    def test_z_rings_at_the_models_frequency(self):
        plant = rospy.get_param("~plant")
        f_model, f_tol = MODEL[plant]
        zeta_model = 0.66 / (2 * 0.220 * 2 * 3.141592653589793 * f_model)
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        rospy.wait_for_service("/maglev/release", 20)
        r = rospy.ServiceProxy("/maglev/release", Release)(axes=["yaw"], duration_s=5.0)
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

    # ---- an experiment that ends early ends safely (issue 17) ----

    def _start(self, *extra):
        out = tempfile.mkdtemp(prefix="maglev_freevib_")
        p = subprocess.Popen(["rosrun", "maglev_bench", "freevib", "--axis", "z", "--amplitude",
                              "0.2e-3", "--out", out] + list(extra),
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.addCleanup(shutil.rmtree, out, True)
        return p

    def _back_home(self, watch):
        """Every axis held, no fault; back at the origin (MoveTo)."""
        m = watch.wait(lambda m: not m.released_axes, 5.0, "every axis held")
        self.assertEqual((m.mode, m.faults), (MaglevState.MODE_HOLD, 0))
        r = subprocess.run(["rostopic", "pub", "-1", "/maglev/pose_goal", "geometry_msgs/PoseStamped",
                            "{header: {frame_id: maglev_base}, pose: {orientation: {w: 1.0}}}"],
                           capture_output=True, text=True, timeout=30)
        self.assertEqual(r.returncode, 0, r.stderr)
        watch.wait(lambda m: abs(m.pose.position.z) < 2e-6 and not m.released_axes, 20.0,
                   "back at the origin")

    def test_ctrl_c_or_sigterm_while_ringing_holds_every_axis_again(self):
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        expired = watch.get().releases_expired
        for sig in (signal.SIGINT, signal.SIGTERM):
            p = self._start("--duration", "30")
            try:
                watch.wait(lambda m: list(m.released_axes) == ["z"], 40.0, "z released")
                time.sleep(0.3)
                p.send_signal(sig)
                out, _ = p.communicate(timeout=30)
            finally:
                if p.poll() is None:
                    p.kill()
            # held again by the script itself, before it exited: not by the lease
            m = watch.get()
            self.assertEqual(list(m.released_axes), [], "%s: %s" % (sig, out))
            self.assertEqual(p.returncode, 130, out)
            self.assertIn("every axis held again", out)
            self.assertEqual(m.faults, 0)
            self._back_home(watch)
        self.assertEqual(watch.get().releases_expired, expired,
                         "the script held the axes again, not the lease")

    def test_a_killed_script_frees_the_axis_for_at_most_its_lease(self):
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        expired = watch.get().releases_expired
        p = self._start("--duration", "30")
        try:
            watch.wait(lambda m: list(m.released_axes) == ["z"], 40.0, "z released")
            time.sleep(1.0)  # (renewed at least once by then)
            p.kill()  # SIGKILL: no handler runs
            t_kill = time.monotonic()
            p.communicate(timeout=10)
        finally:
            if p.poll() is None:
                p.kill()
        m = watch.wait(lambda m: not m.released_axes, 10.0, "the lease ending")
        held_after_s = time.monotonic() - t_kill
        print("freevib SIGKILLed: held again by the bench after %.2f s" % held_after_s, flush=True)
        # the script's lease is 2 s, renewed every 0.67 s: held within 2 s of the last
        # renewal (plus the state's period)
        self.assertLess(held_after_s, 2.3)
        self.assertEqual(m.releases_expired, expired + 1)
        self.assertEqual((m.mode, m.faults), (MaglevState.MODE_HOLD, 0))
        # its recording has no lease: it goes on until stopped (what a killed script
        # leaves behind, and what record/stop ends)
        st = rospy.ServiceProxy("/maglev/record/stop", RecordStop)()
        self.assertTrue(st.success, st.message)
        self.assertIn("freevib-z-", st.path)
        os.remove(st.path)
        self._back_home(watch)

    def test_a_refused_run_records_nothing(self):
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        rec_dir = os.path.join(os.environ.get("ROS_HOME", os.path.expanduser("~/.ros")),
                               "maglev", "records")
        before = set(os.listdir(rec_dir)) if os.path.isdir(rec_dir) else set()
        out = tempfile.mkdtemp(prefix="maglev_freevib_")
        p = subprocess.run(["rosrun", "maglev_bench", "freevib", "--axis", "yaw", "--out", out],
                           capture_output=True, text=True, timeout=120)
        shutil.rmtree(out)
        self.assertEqual(p.returncode, 1, p.stdout + p.stderr)
        self.assertIn("yaw is not passively stable", p.stderr)
        after = set(os.listdir(rec_dir)) if os.path.isdir(rec_dir) else set()
        self.assertEqual(after - before, set(), "no recording left behind")
        self._back_home(watch)


if __name__ == "__main__":
    rospy.init_node("test_freevib")
    rostest.rosrun("maglev_bench", "test_freevib", FreevibTest)
