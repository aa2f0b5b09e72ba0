#!/usr/bin/env python3
"""rostest: bench.launch's calibration:=FILE, as the node takes it (~calibration). A file
maglev_calibrate made of this description starts the bench: /diagnostics' calibration part
names the file, its date and its largest corrections, and the bench holds. A file made for
another description (another controller parameter), one cut short and one with a NaN are
refused at start-up with the reason (and an empty one): exit status 1, nothing energised, no state ever
published."""
import os
import subprocess
import tempfile
import threading
import time
import unittest

import rosgraph
import rospkg
import rosparam
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray

PKG = rospkg.RosPack().get_path("maglev_bench")
FILES = ["rig.yaml", "sensors.yaml", "limits.yaml", "controller.yaml", "sim.yaml"]
URDF = open(os.path.join(PKG, "urdf/maglev.urdf")).read()
OFFSETS = [0, 0, 0, 0, 1.5e-5, -1e-5, 8e-6, 3e-6]


def configure(ns, overrides):
    for f in FILES:
        for params, sub in rosparam.load_file(os.path.join(PKG, "config", f),
                                              default_namespace=ns):
            rosparam.upload_params(sub, params)
    rospy.set_param(ns + "/robot_description", URDF)
    rospy.set_param(ns + "/sim/deviation/sensor_offset_m", OFFSETS)
    for k, v in overrides.items():
        rospy.set_param(ns + "/" + k, v)


class CalibrationTest(unittest.TestCase):
    n = 0
    tmp = tempfile.mkdtemp(prefix="maglev_calibration_")
    good = os.path.join(tmp, "rig.yaml")

    @classmethod
    def setUpClass(cls):
        r = subprocess.run(["rosrun", "maglev_bench", "maglev_calibrate", "--quiet", "--out",
                            cls.good, "--set", "sim/deviation/sensor_offset_m=[%s]" %
                            ",".join(map(str, OFFSETS))],
                           capture_output=True, text=True, timeout=240)
        assert r.returncode == 0, r.stdout + r.stderr
        cls.text = open(cls.good).read()

    def ns(self):
        CalibrationTest.n += 1
        return "/cal%d" % CalibrationTest.n

    def refused(self, text, want, overrides=None):
        path = os.path.join(self.tmp, "bad%d.yaml" % (CalibrationTest.n + 1))
        with open(path, "w") as f:
            f.write(text)
        ns = self.ns()
        configure(ns, overrides or {})
        r = subprocess.run(["rosrun", "maglev_bench", "maglev_node", "__ns:=" + ns,
                            "_calibration:=" + path], capture_output=True, text=True,
                           timeout=120)
        out = r.stdout + r.stderr
        self.assertEqual(r.returncode, 1, out)
        self.assertIn("not started, nothing energised", out)
        self.assertIn("maglev_node/calibration", out)
        self.assertIn(want, out)
        topics = [t for t, _ in rosgraph.Master("/test").getPublishedTopics(ns)]
        self.assertNotIn(ns + "/state", topics)

    def test_a_calibration_of_this_rig_is_used_and_reported(self):
        ns = self.ns()
        configure(ns, {})
        got = {}
        lock = threading.Lock()

        def on_diag(msg):
            for st in msg.status:
                if st.name.endswith(": calibration"):
                    with lock:
                        got["status"] = st

        sub = rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag, queue_size=20)
        p = subprocess.Popen(["rosrun", "maglev_bench", "maglev_node", "__ns:=" + ns,
                              "_calibration:=" + self.good, "_auto_levitate:=true"],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            t0 = time.monotonic()
            while time.monotonic() - t0 < 60:
                with lock:
                    st = got.get("status")
                if st is not None and self.good in st.message:
                    break
                time.sleep(0.2)
            self.assertIsNotNone(st, "no calibration status on /diagnostics")
            self.assertIn(self.good, st.message)
            values = {kv.key: kv.value for kv in st.values}
            self.assertEqual(values["file"], self.good)
            self.assertTrue(values["date"].endswith("Z"))
            self.assertEqual(len(values["description hash"]), 16)
            # the sensors across the platform carried the offsets the file corrects
            self.assertAlmostEqual(float(values["gap_sensor_5 offset (um)"]), 15.0, delta=2.0)
            self.assertGreater(float(values["largest sensor offset (um)"]), 13.0)
            # the stiffness, identified from the pose holds: the simulated rig's own (sim/
            # stiffness_scale 1 here), and the centre of mass, both in the model now
            self.assertAlmostEqual(float(values["stiffness scale"]), 1.0, delta=0.03)
            self.assertIn("in the controller's model", values["centre of mass (um)"])
            # and the bench holds with it
            from maglev_bench.msg import MaglevState
            m = rospy.wait_for_message(ns + "/state", MaglevState, 30.0)
            t0 = time.monotonic()
            while m.mode != MaglevState.MODE_HOLD and time.monotonic() - t0 < 30:
                m = rospy.wait_for_message(ns + "/state", MaglevState, 5.0)
            self.assertEqual(m.mode, MaglevState.MODE_HOLD)
            self.assertEqual(m.faults, 0)
        finally:
            sub.unregister()
            p.terminate()
            p.wait(timeout=30)

    def test_a_file_for_another_description_is_refused(self):
        self.refused(self.text, "made for another rig description",
                     {"controller/bandwidth_trans_hz": 25.0})

    def test_a_file_cut_short_is_refused(self):
        self.refused(self.text[:self.text.index("  sensor_gain:")], "sensor_gain: missing")

    def test_a_nan_is_refused(self):
        i = self.text.index("  coil_accel_scale: [") + len("  coil_accel_scale: [")
        j = self.text.index(",", i)
        self.refused(self.text[:i] + ".nan" + self.text[j:], "must be finite")

    def test_an_empty_file_is_refused(self):
        self.refused("", "not a calibration")


if __name__ == "__main__":
    rospy.init_node("test_calibration")
    rostest.rosrun("maglev_bench", "test_calibration", CalibrationTest)
