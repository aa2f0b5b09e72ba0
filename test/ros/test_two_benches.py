#!/usr/bin/env python3
"""rostest: two simulated benches side by side in one ROS graph (namespaces bench_a and
bench_b, frame prefixes bench_a/ and bench_b/): each levitates; a MoveTo on bench_a moves
bench_a only, and a goal in bench_b's frame is refused by bench_a (two separate tf trees);
tf has both trees and no unprefixed frame; each bench's topics are in its own namespace."""
import os
import sys
import time
import unittest

import actionlib
import rosgraph
import rospy
import rostest
import tf2_ros
from actionlib_msgs.msg import GoalStatus

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState, MoveToAction, MoveToGoal, MoveToResult  # noqa: E402


class TwoBenchesTest(unittest.TestCase):
    def test_side_by_side(self):
        a = u.StateWatch("/bench_a/state")
        b = u.StateWatch("/bench_b/state")
        u.wait_for_hold(a)
        u.wait_for_hold(b)
        buf = tf2_ros.Buffer()
        tf2_ros.TransformListener(buf)
        for p in ("bench_a/", "bench_b/"):
            buf.lookup_transform(p + "maglev_base", p + "maglev_platform", rospy.Time(0),
                                 rospy.Duration(10))
            buf.lookup_transform(p + "maglev_base", p + "coil_levitating_G", rospy.Time(0),
                                 rospy.Duration(10))
        frames = buf.all_frames_as_yaml()
        self.assertNotIn("\nmaglev_base:", "\n" + frames)
        self.assertFalse(buf.can_transform("bench_a/maglev_base", "bench_b/maglev_base",
                                           rospy.Time(0)), "the two trees are separate")
        self.assertEqual(a.get().header.frame_id, "bench_a/maglev_base")
        self.assertEqual(b.get().header.frame_id, "bench_b/maglev_base")

        topics = [t for t, _ in rosgraph.Master("/test").getPublishedTopics("/")]
        self.assertFalse([t for t in topics if t.startswith("/maglev/")], topics)
        for ns in ("/bench_a/", "/bench_b/"):
            for t in ("state", "markers", "move_to/status"):
                self.assertIn(ns + t, topics)

        mv = actionlib.SimpleActionClient("/bench_a/move_to", MoveToAction)
        self.assertTrue(mv.wait_for_server(rospy.Duration(20)))
        g = MoveToGoal()
        g.target = u.make_goal("bench_b/maglev_base", x=3e-4)  # the other bench's frame
        mv.send_goal(g)
        self.assertTrue(mv.wait_for_result(rospy.Duration(10)))
        self.assertEqual(mv.get_result().status, MoveToResult.INVALID_GOAL)
        self.assertIn("unknown frame 'bench_b/maglev_base'", mv.get_result().message)

        g.target = u.make_goal("bench_a/maglev_base", x=3e-4)
        mv.send_goal(g)
        self.assertTrue(mv.wait_for_result(rospy.Duration(10)))
        self.assertEqual(mv.get_state(), GoalStatus.SUCCEEDED, mv.get_result().message)
        time.sleep(0.3)
        self.assertAlmostEqual(a.get().pose.position.x, 3e-4, delta=2e-6)
        self.assertLess(abs(b.get().pose.position.x), 2e-6, "bench_b did not move")
        self.assertEqual(b.get().goal.position.x, 0.0, "bench_b's goal is untouched")
        t = buf.lookup_transform("bench_a/maglev_base", "bench_a/maglev_platform",
                                 rospy.Time(0), rospy.Duration(2))
        self.assertAlmostEqual(t.transform.translation.x, 3e-4, delta=2e-6)
        t = buf.lookup_transform("bench_b/maglev_base", "bench_b/maglev_platform",
                                 rospy.Time(0), rospy.Duration(2))
        self.assertLess(abs(t.transform.translation.x), 2e-6)
        self.assertEqual(a.get().mode, MaglevState.MODE_HOLD)
        self.assertEqual(b.get().mode, MaglevState.MODE_HOLD)


if __name__ == "__main__":
    rospy.init_node("test_two_benches")
    rostest.rosrun("maglev_bench", "test_two_benches", TwoBenchesTest)
