#!/usr/bin/env python3
"""rostest: switching the controller while levitating (/maglev/controller/*): load the
example plug-in, switch to it in hold, move the platform 0.5 mm through MoveTo, switch back
to the bench's own; the platform holds throughout and the state says who holds. What a
client may not do is refused with a reason and changes nothing: a path, a name that is
none, a switch to a controller not loaded, unloading the one that holds. The latency
histograms (the loop's wake-up, the plug-in's call) come once a second with 1 us bins."""
import math
import os
import sys
import time
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import LatencyHistogram, MoveToAction, MoveToGoal  # noqa: E402
from maglev_bench.srv import (ListControllers, LoadController, SwitchController,  # noqa: E402
                              UnloadController)


def service(name, kind):
    rospy.wait_for_service(name, 30.0)
    return rospy.ServiceProxy(name, kind)


class SwitchTest(unittest.TestCase):
    def test_switch_move_and_switch_back(self):
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        lst = service("/maglev/controller/list", ListControllers)
        load = service("/maglev/controller/load", LoadController)
        switch = service("/maglev/controller/switch", SwitchController)
        unload = service("/maglev/controller/unload", UnloadController)
        r = lst()
        self.assertEqual(list(r.names), ["builtin"])
        self.assertEqual(r.active, "builtin")
        self.assertEqual(list(r.states), ["holding"])

        # refused, each with its reason, and nothing changes
        for name, words in (("/tmp/evil.so", "by its name only"),
                            ("../../lib/x", "by its name only"),
                            ("Example PID", "[a-z0-9_]"),
                            ("no_such_plugin", "no_such_plugin"),
                            ("", "characters")):
            res = load(name)
            self.assertFalse(res.success, name)
            self.assertIn(words, res.message, name)
        res = switch("example_pid")
        self.assertFalse(res.success)
        self.assertIn("load it first", res.message)
        self.assertEqual(list(lst().names), ["builtin"])

        res = load("example_pid")
        self.assertTrue(res.success, res.message)
        again = load("example_pid")
        self.assertFalse(again.success)
        self.assertIn("loaded already", again.message)
        r = lst()
        self.assertEqual(list(r.names), ["builtin", "example_pid"])
        self.assertEqual(list(r.states), ["holding", "loaded"])

        # the switch, in hold: bumpless (the estimate moves no more than its noise band)
        before = watch.get()
        res = switch("example_pid")
        self.assertTrue(res.success, res.message)
        self.assertIn("from now on", res.message)
        m = watch.wait(lambda s: s.controller_plugin_running and s.controller_plugin_cycles > 200,
                       10.0, "the example holding")
        self.assertEqual(m.controller_plugin, "example_pid")
        after = watch.record(0.5)
        z0 = before.pose.position.z
        dz = max(abs(s.pose.position.z - z0) for _, s in after)
        print("after the switch: z within %.2f um of before" % (1e6 * dz))
        self.assertLess(dz, 5e-6)
        self.assertEqual(lst().active, "example_pid")
        res = unload("example_pid")
        self.assertFalse(res.success)
        self.assertIn("switch to another first", res.message)

        # 0.5 mm in x under the example
        c = actionlib.SimpleActionClient("/maglev/move_to", MoveToAction)
        self.assertTrue(c.wait_for_server(rospy.Duration(30.0)))
        g = MoveToGoal()
        g.target = u.make_goal("maglev_base", x=5e-4)
        c.send_goal(g)
        self.assertTrue(c.wait_for_result(rospy.Duration(20.0)))
        self.assertEqual(c.get_state(), GoalStatus.SUCCEEDED, c.get_result().message)
        self.assertLess(abs(c.get_result().final_error[0]), 2e-6)
        m = watch.get()
        self.assertTrue(m.controller_plugin_running)
        self.assertEqual(m.controller_plugin_takeovers, 0)

        # its cost, measured: on the state and on its histogram topic
        h = rospy.wait_for_message("/maglev/controller/latency", LatencyHistogram, 5.0)
        h = rospy.wait_for_message("/maglev/controller/latency", LatencyHistogram, 5.0)
        self.assertEqual(h.name, "example_pid")
        self.assertGreater(h.samples, 100)
        self.assertEqual(sum(h.counts), h.samples)
        self.assertEqual(h.bin_width_s, 1e-6)
        self.assertTrue(0.0 < h.p50_s <= h.p99_s <= h.max_s + 1e-6)
        m = watch.wait(lambda s: not math.isnan(s.controller_plugin_time_p99_s), 5.0,
                       "the plug-in's p99 on the state")
        self.assertGreater(m.controller_plugin_time_max_s, 0.0)
        w = rospy.wait_for_message("/maglev/latency", LatencyHistogram, 5.0)
        self.assertEqual(w.name, "wake_up")
        self.assertGreater(w.samples, 500)  # a second of a 2 kHz loop, less what a VM loses
        self.assertEqual(sum(w.counts), w.samples)
        print("plug-in call p50 %.1f us p99 %.1f us max %.1f us; wake-up p99 %.1f us" % (
            1e6 * h.p50_s, 1e6 * h.p99_s, 1e6 * h.max_s, 1e6 * w.p99_s))

        # back to the bench's own: where the example left it
        res = switch("builtin")
        self.assertTrue(res.success, res.message)
        time.sleep(0.5)
        m = watch.get()
        self.assertFalse(m.controller_plugin_running)
        self.assertEqual(m.mode_name, "hold")
        self.assertLess(abs(m.pose.position.x - 5e-4), 3e-6)
        self.assertEqual(m.controller_plugin_takeovers, 0)
        self.assertEqual(lst().active, "builtin")
        res = unload("example_pid")
        self.assertTrue(res.success, res.message)
        self.assertEqual(list(lst().names), ["builtin"])


if __name__ == "__main__":
    rospy.init_node("test_switch", anonymous=True)
    rostest.rosrun("maglev_bench", "bench_switch", SwitchTest)
