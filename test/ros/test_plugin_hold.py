#!/usr/bin/env python3
"""rostest: the example controller plug-in (launch argument controller_plugin) holds the
simulated rig and moves it 0.5 mm through MoveTo; the state and /diagnostics say who holds
and that the bench never had to take over, nor hold it to its authority."""
import os
import sys
import time
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MoveToAction, MoveToGoal  # noqa: E402


class PluginHoldTest(unittest.TestCase):
    def test_the_example_holds_and_moves(self):
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        m = watch.get()
        self.assertEqual(m.controller_plugin, "example_pid")
        watch.wait(lambda s: s.controller_plugin_running and s.controller_plugin_cycles > 0,
                   10.0, "the plug-in holding")
        c = actionlib.SimpleActionClient("/maglev/move_to", MoveToAction)
        self.assertTrue(c.wait_for_server(rospy.Duration(30.0)))
        g = MoveToGoal()
        g.target = u.make_goal("maglev_base", x=5e-4)
        c.send_goal(g)
        self.assertTrue(c.wait_for_result(rospy.Duration(20.0)))
        self.assertEqual(c.get_state(), GoalStatus.SUCCEEDED, c.get_result().message)
        r = c.get_result()
        self.assertLess(abs(r.final_error[0]), 2e-6, "x within 2 um of the goal")
        time.sleep(0.5)
        m = watch.get()
        self.assertTrue(m.controller_plugin_running)
        self.assertEqual(m.controller_plugin_stopped, "")
        self.assertEqual(m.controller_plugin_takeovers, 0)
        self.assertEqual(m.controller_plugin_limited, 0)
        # (in its own thread: a few cycles may be late on a loaded machine, each one the
        # bench's own; never 10 ms of them in a row, which would have taken it over)
        print("plug-in: %d cycles, %d late" % (m.controller_plugin_cycles, m.controller_plugin_late))
        self.assertEqual(m.mode_name, "hold")
        # /diagnostics' controller part names it
        got = {}

        def on_diag(msg):
            for st in msg.status:
                if st.name.endswith("controller"):
                    got.update({kv.key: kv.value for kv in st.values})
        sub = rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag)
        end = time.monotonic() + 10.0
        while time.monotonic() < end and "controller plug-in" not in got:
            time.sleep(0.1)
        sub.unregister()
        self.assertEqual(got.get("controller plug-in"), "example_pid")
        self.assertEqual(got.get("plug-in state"), "holding")
        self.assertEqual(got.get("plug-in take-overs"), "0")


if __name__ == "__main__":
    rospy.init_node("test_plugin_hold", anonymous=True)
    rostest.rosrun("maglev_bench", "bench_plugin", PluginHoldTest)
