#!/usr/bin/env python3
"""rostest: each service (levitate, land, estop, reset) in each mode (idle, lift-off, hold,
landing): what it does there and what it answers. The bench starts landed (auto_levitate
false). A lift-off takes at least its 0.3 s current ramp and a landing its dwell and ramp
out, so the calls made right after a mode begins find it in that mode."""
import os
import sys
import unittest

import rospy
import rostest
from std_srvs.srv import Trigger

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState as S  # noqa: E402


class Calls:
    def __init__(self):
        self.p = {}
        for n in ("levitate", "land", "estop", "reset"):
            rospy.wait_for_service("/maglev/" + n, 30.0)
            self.p[n] = rospy.ServiceProxy("/maglev/" + n, Trigger, persistent=True)

    def __call__(self, n):
        return self.p[n]()


class ServiceModesTest(unittest.TestCase):
    def expect(self, r, success, text):
        self.assertEqual(r.success, success, r.message)
        self.assertIn(text, r.message)

    def test_every_service_in_every_mode(self):
        watch = u.StateWatch()
        call = Calls()
        watch.wait(lambda m: m.mode == S.MODE_IDLE, 30.0, "landed at start")

        # idle
        self.expect(call("land"), True, "already landed")
        self.expect(call("reset"), True, "no latched fault")
        self.expect(call("estop"), True, "e-stop latched; coils are off")
        self.expect(call("levitate"), False, "latched fault (estop); call reset first")
        self.expect(call("reset"), True, "cleared: estop")
        self.assertEqual(watch.wait(lambda m: m.faults == 0, 5.0, "no fault").mode, S.MODE_IDLE)

        # lift-off
        self.expect(call("levitate"), True, "lifting off")
        self.expect(call("levitate"), True, "already lifting off")
        self.expect(call("reset"), True, "no latched fault")
        self.expect(call("land"), True, "landing")  # a lift-off can be called off

        # landing
        self.assertEqual(watch.wait(lambda m: m.mode == S.MODE_LANDING, 5.0, "landing").mode,
                         S.MODE_LANDING)
        self.expect(call("levitate"), False, "the platform is landing")
        self.expect(call("land"), True, "already landing")
        self.expect(call("estop"), True, "e-stop latched; landing")
        self.expect(call("reset"), True, "cleared: estop")  # the landing goes on
        m = watch.wait(lambda m: m.mode != S.MODE_LANDING, 20.0, "the landing's end")
        self.assertEqual(m.mode, S.MODE_IDLE, "a reset during a landing does not lift off")
        self.assertEqual(m.faults, 0)

        # hold
        self.expect(call("levitate"), True, "lifting off")
        u.wait_for_hold(watch)
        self.expect(call("levitate"), True, "already levitating")
        self.expect(call("reset"), True, "no latched fault")
        self.expect(call("estop"), True, "e-stop latched; landing")
        m = watch.wait(lambda m: m.mode == S.MODE_IDLE, 20.0, "landed after the e-stop")
        self.assertEqual(m.faults, S.FAULT_ESTOP)
        self.expect(call("reset"), True, "cleared: estop")
        self.expect(call("levitate"), True, "lifting off")
        u.wait_for_hold(watch)
        self.expect(call("land"), True, "landing")
        watch.wait(lambda m: m.mode == S.MODE_IDLE, 20.0, "landed")
        self.assertLess(watch.get().pose.position.z, -1.4e-3)


if __name__ == "__main__":
    rospy.init_node("test_service_modes")
    rostest.rosrun("maglev_bench", "test_service_modes", ServiceModesTest)
