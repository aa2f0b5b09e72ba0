#!/usr/bin/env python3
"""rostest: a goal of +0.5 mm in X is reached to within 5 um within 1 s of the loop's
(simulated) time, and a goal in another tf frame is transformed into maglev_base."""
import os
import sys
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402


class GoalTest(unittest.TestCase):
    def test_1_half_millimetre_in_x_within_one_second(self):
        watch = u.StateWatch()
        pub = u.goal_publisher()
        u.wait_for_hold(watch)
        t0 = watch.get().loop_time_s
        pub.publish(u.make_goal("maglev_base", x=0.5e-3))
        m = watch.wait(lambda m: m.loop_time_s >= t0 + 1.0, 30.0, "1 s of loop time")
        self.assertGreaterEqual(m.goals_accepted, 1, u.summary(m))
        self.assertLess(abs(m.pose.position.x - 0.5e-3), 5e-6, u.summary(m))
        self.assertLess(abs(m.pose.position.y), 5e-6, u.summary(m))
        self.assertLess(abs(m.pose.position.z), 5e-6, u.summary(m))
        self.assertEqual(m.faults, 0)

    def test_2_goal_in_another_frame(self):
        # launch file: static transform maglev_base -> goal_frame at y = +0.3 mm
        watch = u.StateWatch()
        pub = u.goal_publisher()
        u.wait_for_hold(watch)
        t0 = watch.get().loop_time_s
        pub.publish(u.make_goal("goal_frame", x=0.0))
        m = watch.wait(lambda m: m.loop_time_s >= t0 + 1.0, 30.0, "1 s of loop time")
        self.assertLess(abs(m.pose.position.x), 5e-6, u.summary(m))
        self.assertLess(abs(m.pose.position.y - 0.3e-3), 5e-6, u.summary(m))


if __name__ == "__main__":
    rospy.init_node("test_goal")
    rostest.rosrun("maglev_bench", "test_goal", GoalTest, sys.argv)
