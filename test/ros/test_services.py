#!/usr/bin/env python3
"""rostest: land, levitate, e-stop and reset through the services, without restarting the
node; each answers with success and a message that says what happened or why not. And the
bench's interfaces on the master against the user guide's tables (test_interfaces.py)."""
import os
import sys
import unittest

import rospy
import rostest
from std_srvs.srv import Trigger

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState  # noqa: E402


def call(name):
    rospy.wait_for_service("/maglev/" + name, 20.0)
    return rospy.ServiceProxy("/maglev/" + name, Trigger)()


class ServicesTest(unittest.TestCase):
    def test_every_interface_is_in_the_user_guide(self):
        import test_interfaces
        u.wait_for_hold(u.StateWatch())
        test_interfaces.check(self)

    def test_land_levitate_estop_reset(self):
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        r = call("land")
        self.assertTrue(r.success, r.message)
        watch.wait(lambda m: m.mode == MaglevState.MODE_IDLE, 20.0, "landed")
        self.assertLess(watch.get().pose.position.z, -1.4e-3)
        r = call("land")
        self.assertTrue(r.success)
        self.assertEqual(r.message, "already landed")

        r = call("levitate")
        self.assertTrue(r.success, r.message)
        u.wait_for_hold(watch)
        r = call("levitate")  # (as land answers a landed bench)
        self.assertTrue(r.success)
        self.assertEqual(r.message, "already levitating")

        r = call("estop")
        self.assertTrue(r.success, r.message)
        m = watch.wait(lambda m: m.mode == MaglevState.MODE_IDLE, 20.0, "landed after e-stop")
        self.assertEqual(m.faults, MaglevState.FAULT_ESTOP)
        r = call("levitate")
        self.assertFalse(r.success)
        self.assertIn("reset", r.message)

        r = call("reset")
        self.assertTrue(r.success, r.message)
        self.assertIn("estop", r.message)
        r = call("reset")
        self.assertTrue(r.success)
        self.assertIn("no latched fault", r.message)
        r = call("levitate")
        self.assertTrue(r.success, r.message)
        m = u.wait_for_hold(watch)
        self.assertEqual(m.faults, 0)
        self.assertLess(abs(m.pose.position.z), 5e-6)


if __name__ == "__main__":
    rospy.init_node("test_services")
    rostest.rosrun("maglev_bench", "test_services", ServicesTest, sys.argv)
