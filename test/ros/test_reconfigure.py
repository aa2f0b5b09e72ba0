#!/usr/bin/env python3
"""rostest: dynamic_reconfigure of the controller (/maglev/controller) against the simulated
rig: it starts from config/controller.yaml; the bandwidths at both ends of their safe range
hold the platform; a value beyond the range is clamped to it; a slower speed limit makes
the next move slower; the reply is the loop's own values."""
import os
import sys
import time
import unittest

import actionlib
import dynamic_reconfigure.client
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState, MoveToAction, MoveToGoal  # noqa: E402


def hold_error(watch, seconds):
    """Largest |estimated pose| on X, Y, Z over the seconds (the goal is the origin)."""
    samples = watch.record(seconds)
    return max(max(abs(m.pose.position.x), abs(m.pose.position.y), abs(m.pose.position.z))
               for _, m in samples)


class ReconfigureTest(unittest.TestCase):
    def test_bandwidths_limits_and_clamping(self):
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        dr = dynamic_reconfigure.client.Client("/maglev/controller", timeout=30)
        cfg = dr.get_configuration(timeout=10)
        self.assertEqual(cfg["bandwidth_trans_hz"], 15.0)  # config/controller.yaml
        self.assertEqual(cfg["speed_trans_m_s"], 0.025)

        for bw in (40.0, 5.0, 25.0):  # both ends of the safe range, then a middle value
            r = dr.update_configuration({"bandwidth_trans_hz": bw, "bandwidth_rot_hz": bw})
            self.assertEqual(r["bandwidth_trans_hz"], bw)
            self.assertEqual(r["bandwidth_rot_hz"], bw)
            time.sleep(1.0)  # the change's own transient
            err = hold_error(watch, 2.0)
            rospy.loginfo("bandwidth %.0f Hz: largest |x|, |y|, |z| over 2 s %.3f um",
                          bw, 1e6 * err)
            # (at 5 Hz the sensor noise and the plant's unstable modes are held more
            # loosely: a few um; at 15 Hz and above, tenths of a um)
            self.assertLess(err, 1e-5 if bw < 10 else 2e-6, "bandwidth %g Hz" % bw)
            m = watch.get()
            self.assertEqual(m.mode, MaglevState.MODE_HOLD)
            self.assertEqual(m.faults, 0)

        r = dr.update_configuration({"bandwidth_trans_hz": 1000.0})
        self.assertEqual(r["bandwidth_trans_hz"], 40.0)  # the top of the range
        r = dr.update_configuration({"max_error_trans_m": 1.0})
        self.assertEqual(r["max_error_trans_m"], 1e-3)

        # the speed limit applies to the next move: 0.5 mm at 1 mm/s takes > 0.9 s
        mv = actionlib.SimpleActionClient("/maglev/move_to", MoveToAction)
        self.assertTrue(mv.wait_for_server(rospy.Duration(20)))

        def move(x):
            g = MoveToGoal()
            g.target = u.make_goal("maglev_base", x=x)
            mv.send_goal(g)
            self.assertTrue(mv.wait_for_result(rospy.Duration(20)))
            self.assertEqual(mv.get_state(), GoalStatus.SUCCEEDED, mv.get_result().message)
            return mv.get_result().elapsed_s

        fast = move(5e-4)
        move(0.0)
        r = dr.update_configuration({"speed_trans_m_s": 0.001})
        self.assertEqual(r["speed_trans_m_s"], 0.001)
        slow = move(5e-4)
        rospy.loginfo("0.5 mm move: %.3f s at 25 mm/s, %.3f s at 1 mm/s", fast, slow)
        self.assertLess(fast, 0.5)
        self.assertGreater(slow, 0.9)
        dr.update_configuration({"speed_trans_m_s": 0.025, "bandwidth_trans_hz": 15.0,
                                 "bandwidth_rot_hz": 15.0, "max_error_trans_m": 5e-4})
        move(0.0)
        self.assertEqual(watch.get().faults, 0)


if __name__ == "__main__":
    rospy.init_node("test_reconfigure")
    rostest.rosrun("maglev_bench", "test_reconfigure", ReconfigureTest)
