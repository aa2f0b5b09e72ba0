#!/usr/bin/env python3
"""rostest: NaN, infinite and malformed values on every input of the node besides
/maglev/pose_goal (test_bad_goals.py) are refused with a reason and change nothing: MoveTo
(tolerances, times), /maglev/sim/inject_fault, dynamic_reconfigure, /maglev/release and
/maglev/record/start. Throughout, the platform holds within 1 um of where it was, no fault
latches and every coil current stays within its limit (MaglevState.coil_current_a)."""
import math
import os
import sys
import time
import unittest

import actionlib
import dynamic_reconfigure.client
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus

from maglev_bench.msg import MoveToAction, MoveToGoal, MaglevState
from maglev_bench.srv import InjectFault, InjectFaultRequest, Release, RecordStart

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402

NAN, INF = float("nan"), float("inf")
# the package's limits (config/limits.yaml): 2 A for every kind of coil
LIMIT_A = 2.0


class BadInputTest(unittest.TestCase):
    def setUp(self):
        self.watch = u.StateWatch()
        u.wait_for_hold(self.watch, settle_s=0.5)
        self.before, self.band = u.noise_band(self.watch, 1.0)

    def assert_nothing_changed(self, what):
        m = self.watch.get()
        self.assertEqual(m.mode, MaglevState.MODE_HOLD, what)
        self.assertEqual(m.faults, 0, what)
        now = u.mean_pose(self.watch.record(0.3))
        # within the hold's own noise band (1.5 x its largest deviation over 1 s before)
        for a, (b, n, band) in enumerate(zip(self.before, now, self.band)):
            self.assertLess(abs(n - b), band, "%s: axis %d moved %.3g (band %.3g)" % (
                what, a, n - b, band))
        for i in m.coil_current_a:
            self.assertTrue(math.isfinite(i) and abs(i) <= LIMIT_A, what)

    def test_move_to_with_nan_and_infinite_fields(self):
        mv = actionlib.SimpleActionClient("/maglev/move_to", MoveToAction)
        self.assertTrue(mv.wait_for_server(rospy.Duration(30)))
        for field, value, why in (("tolerance", [NAN, 0, 0, 0, 0, 0], "tolerance of x"),
                                  ("tolerance", [0, 0, 0, 0, 0, -INF], "tolerance of yaw"),
                                  ("settle_s", NAN, "settle_s"),
                                  ("time_limit_s", -1.0, "time_limit_s"),
                                  ("target_w", NAN, "NaN")):
            g = MoveToGoal()
            g.target = u.make_goal("maglev_base", x=1e-4)
            if field == "target_w":
                g.target.pose.orientation.w = value
            else:
                setattr(g, field, value)
            mv.send_goal(g)
            self.assertTrue(mv.wait_for_result(rospy.Duration(10)), field)
            r = mv.get_result()
            self.assertEqual(mv.get_state(), GoalStatus.REJECTED, field)
            self.assertIn(why, r.message)
            print("MoveTo %s = %s: %s" % (field, value, r.message), flush=True)
        self.assert_nothing_changed("MoveTo")

    def test_inject_fault_with_bad_values(self):
        rospy.wait_for_service("/maglev/sim/inject_fault", 30)
        inject = rospy.ServiceProxy("/maglev/sim/inject_fault", InjectFault)
        for kw, why in ((dict(noisy_sensor_mask=1, noise_factor=NAN), "noise_factor"),
                        (dict(noisy_sensor_mask=1, noise_factor=INF), "noise_factor"),
                        (dict(sample_loss=NAN), "sample_loss"),
                        (dict(sample_loss=1.5), "sample_loss"),
                        (dict(offset_sensor_mask=1, offset_m=NAN), "offset_m"),
                        (dict(stuck_sensor_mask=1 << 8), "sensor the rig does not have"),
                        (dict(amp_overtemp_mask=1 << 14), "coil the rig does not have")):
            r = inject(InjectFaultRequest(**kw))
            print("inject_fault %s: %s" % (kw, r.message), flush=True)
            self.assertFalse(r.success, kw)
            self.assertIn(why, r.message)
        self.assert_nothing_changed("inject_fault")

    def test_reconfigure_with_nan_and_infinity(self):
        dr = dynamic_reconfigure.client.Client("/maglev/controller", timeout=30)
        before = dr.get_configuration(5)
        for key in ("bandwidth_trans_hz", "speed_trans_m_s", "max_error_trans_m"):
            for v in (NAN, INF, -INF):
                r = dr.update_configuration({key: v})
                print("reconfigure %s = %s: answered %s" % (key, v, r[key]), flush=True)
                # NaN and infinities are no one's intent: the value stays what it was
                self.assertEqual(r[key], before[key], (key, v))
        self.assert_nothing_changed("reconfigure")
        dr.update_configuration({k: before[k] for k in
                                 ("bandwidth_trans_hz", "speed_trans_m_s", "max_error_trans_m")})

    def test_release_and_record_with_bad_arguments(self):
        rospy.wait_for_service("/maglev/release", 30)
        release = rospy.ServiceProxy("/maglev/release", Release)
        for axes, name in ((["nan"], "nan"), (["x", ""], ""), (["z" * 300], "z" * 300)):
            r = release(axes=axes, duration_s=5.0)
            print("release %r: %s" % ([a[:12] for a in axes], r.message[:120]), flush=True)
            self.assertFalse(r.success)
            # a client's string comes back bounded (64 characters and its length)
            self.assertIn("'%s" % name[:64], r.message)
            self.assertIn("is not an axis", r.message)
            self.assertLess(len(r.message), 200)
        # the lease: required, within [0.05, 60] s; a renewal of what is not released
        for d in (0.0, float("nan"), float("inf"), -1.0, 0.01, 60.0000001, 1e308):
            r = release(axes=["z"], duration_s=d)
            print("release z for %r s: %s" % (d, r.message[:120]), flush=True)
            self.assertFalse(r.success, d)
            self.assertIn("a release needs its lease: duration_s within [0.05, 60] s", r.message)
        r = release(axes=["z"], duration_s=5.0, renew=True)
        self.assertFalse(r.success)
        self.assertIn("not renewed: every axis is held again", r.message)
        start = rospy.ServiceProxy("/maglev/record/start", RecordStart)
        for path in ("/no/such/dir/x.rec", "/proc/version"):
            r = start(path)
            print("record/start %s: %s" % (path, r.message), flush=True)
            self.assertFalse(r.success, path)
            self.assertIn(path, r.message)
        self.assert_nothing_changed("release and record")


if __name__ == "__main__":
    rospy.init_node("test_bad_input")
    rostest.rosrun("maglev_bench", "test_bad_input", BadInputTest)
