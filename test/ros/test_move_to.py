#!/usr/bin/env python3
"""rostest: the MoveTo action on /maglev/move_to against the simulated rig: success (also
from another frame), an invalid or unreachable goal aborts and nothing moves, preemption
by a second goal, a cancel, a time limit, a landed platform, and a goal on the
pose_goal topic superseding the action's."""
import math
import os
import sys
import time
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from std_srvs.srv import Trigger

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState, MoveToAction, MoveToGoal, MoveToResult  # noqa: E402

ACTION = "/maglev/move_to"


def client():
    c = actionlib.SimpleActionClient(ACTION, MoveToAction)
    if not c.wait_for_server(rospy.Duration(30.0)):
        raise AssertionError("no action server on " + ACTION)
    return c


def goal(frame="maglev_base", x=0.0, y=0.0, z=0.0, q=(0.0, 0.0, 0.0, 1.0), **kw):
    g = MoveToGoal()
    g.target = u.make_goal(frame, x, y, z, q)
    for k, v in kw.items():
        setattr(g, k, v)
    return g


def call(name):
    rospy.wait_for_service("/maglev/" + name, 20.0)
    return rospy.ServiceProxy("/maglev/" + name, Trigger)()


class MoveToTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.watch = u.StateWatch()
        u.wait_for_hold(cls.watch)
        cls.c = client()

    def run_goal(self, g, timeout_s=20.0, c=None):
        c = c or self.c
        feedback = []
        c.send_goal(g, feedback_cb=feedback.append)
        self.assertTrue(c.wait_for_result(rospy.Duration(timeout_s)), "no result")
        return c.get_state(), c.get_result(), feedback

    def back_home(self):
        state, r, _ = self.run_goal(goal())
        self.assertEqual(state, GoalStatus.SUCCEEDED, r.message)

    def test_1_succeeds_within_the_tolerance_with_feedback(self):
        state, r, fb = self.run_goal(goal(x=3e-4, y=-2e-4))
        self.assertEqual(state, GoalStatus.SUCCEEDED, r.message)
        self.assertEqual(r.status, MoveToResult.SUCCEEDED)
        self.assertIn("within the tolerance", r.message)
        for a in range(3):
            self.assertLess(abs(r.final_error[a]), 2e-6, r.final_error)
        for a in range(3, 6):
            self.assertLess(abs(r.final_error[a]), 2e-5, r.final_error)
        self.assertAlmostEqual(r.final_pose.position.x, 3e-4, delta=2e-6)
        self.assertAlmostEqual(r.final_pose.position.y, -2e-4, delta=2e-6)
        self.assertGreater(len(fb), 0, "no feedback")
        # the first feedback is still on the way: it shows a pose error near the full move
        self.assertGreater(abs(fb[0].pose_error[0]), 1e-5, fb[0].pose_error)
        m = self.watch.get()
        self.assertEqual(m.mode, MaglevState.MODE_HOLD)
        self.assertAlmostEqual(m.goal.position.x, 3e-4, delta=1e-12)
        self.back_home()

    def test_2_goal_in_another_frame(self):
        # 0.3 mm below raised_frame, which is 0.5 mm above the base: z = +0.2 mm
        state, r, _ = self.run_goal(goal("raised_frame", z=-3e-4,
                                         tolerance=[1e-6, 1e-6, 1e-6, 1e-5, 1e-5, 1e-5]))
        self.assertEqual(state, GoalStatus.SUCCEEDED, r.message)
        self.assertAlmostEqual(r.final_pose.position.z, 2e-4, delta=1e-6)
        self.back_home()

    def test_3_invalid_and_unreachable_goals_are_rejected_and_nothing_moves(self):
        before = self.watch.get().goal
        cases = [
            (goal(x=float("nan")), "NaN"),
            (goal(q=(0.0, 0.0, 0.0, 2.0)), "quaternion"),
            (goal("no_such_frame"), "unknown frame 'no_such_frame'"),
            (goal(x=5e-3), "outside the workspace: x = 5 mm"),
            (goal(x=1e-4, tolerance=[-1.0, 0, 0, 0, 0, 0]), "tolerance of x"),
            (goal(x=1e-4, time_limit_s=float("inf")), "time_limit_s"),
        ]
        for g, why in cases:
            state, r, _ = self.run_goal(g)
            self.assertEqual(state, GoalStatus.REJECTED, why)  # (actionlib's convention)
            self.assertEqual(r.status, MoveToResult.INVALID_GOAL, r.message)
            self.assertIn(why, r.message)
            self.assertTrue(all(math.isnan(e) for e in r.final_error))
        time.sleep(0.1)
        m = self.watch.get()
        self.assertEqual(m.goal, before, "an invalid goal changed the loop's goal")
        self.assertEqual(m.mode, MaglevState.MODE_HOLD)
        self.assertEqual(m.faults, 0)

    def test_4_a_second_goal_preempts_the_first(self):
        other = client()  # a second client: each keeps its own goal's result
        self.c.send_goal(goal(x=8e-4, settle_s=1.0))
        time.sleep(0.03)  # the first move is under way
        state2, r2, _ = self.run_goal(goal(y=5e-4), c=other)
        self.assertTrue(self.c.wait_for_result(rospy.Duration(5.0)))
        self.assertEqual(self.c.get_state(), GoalStatus.PREEMPTED)
        r1 = self.c.get_result()
        self.assertEqual(r1.status, MoveToResult.PREEMPTED)
        self.assertIn("preempted by a new goal", r1.message)
        self.assertEqual(state2, GoalStatus.SUCCEEDED, r2.message)
        # the preempted move braked short of its goal and the second one ended at its own
        self.assertAlmostEqual(r2.final_pose.position.x, 0.0, delta=2e-6)
        self.assertAlmostEqual(r2.final_pose.position.y, 5e-4, delta=2e-6)
        self.back_home()

    def test_4b_an_invalid_goal_leaves_the_move_under_way_alone(self):
        other = client()
        self.c.send_goal(goal(x=4e-4, settle_s=0.3))
        time.sleep(0.03)  # the move is under way
        state2, r2, _ = self.run_goal(goal(x=float("nan")), c=other)
        self.assertEqual(state2, GoalStatus.REJECTED, r2.message)
        self.assertIn("NaN", r2.message)
        self.assertTrue(self.c.wait_for_result(rospy.Duration(10.0)))
        self.assertEqual(self.c.get_state(), GoalStatus.SUCCEEDED, self.c.get_result().message)
        self.assertAlmostEqual(self.c.get_result().final_pose.position.x, 4e-4, delta=2e-6)
        self.back_home()

    def test_5_cancel_stops_the_move(self):
        self.c.send_goal(goal(x=8e-4, settle_s=1.0))
        time.sleep(0.03)
        self.c.cancel_goal()
        self.assertTrue(self.c.wait_for_result(rospy.Duration(5.0)))
        self.assertEqual(self.c.get_state(), GoalStatus.PREEMPTED)
        r = self.c.get_result()
        self.assertIn("cancelled", r.message)
        time.sleep(0.5)
        m = self.watch.get()
        self.assertEqual(m.mode, MaglevState.MODE_HOLD)
        # stopped on the way: neither at the start nor at the cancelled goal
        self.assertGreater(m.goal.position.x, 1e-6)
        self.assertLess(m.goal.position.x, 8e-4 - 1e-6)
        self.assertAlmostEqual(m.pose.position.x, m.goal.position.x, delta=2e-6)
        self.back_home()

    def test_6_time_limit(self):
        state, r, _ = self.run_goal(goal(x=1e-4, tolerance=[1e-12] * 6, time_limit_s=0.5))
        self.assertEqual(state, GoalStatus.ABORTED)
        self.assertEqual(r.status, MoveToResult.TIMED_OUT, r.message)
        self.assertIn("not within the tolerance after", r.message)
        self.assertGreaterEqual(r.elapsed_s, 0.5)
        self.assertLess(r.elapsed_s, 1.5)
        self.back_home()

    def test_7_superseded_by_a_topic_goal(self):
        pub = u.goal_publisher()
        self.c.send_goal(goal(x=2e-4, settle_s=3.0))
        time.sleep(0.3)
        pub.publish(u.make_goal("maglev_base", y=1e-4))
        self.assertTrue(self.c.wait_for_result(rospy.Duration(5.0)))
        r = self.c.get_result()
        self.assertEqual(self.c.get_state(), GoalStatus.ABORTED)
        self.assertEqual(r.status, MoveToResult.SUPERSEDED, r.message)
        self.back_home()

    def test_8_refused_when_landed_then_works_after_levitate(self):
        self.assertTrue(call("land").success)
        self.watch.wait(lambda m: m.mode == MaglevState.MODE_IDLE, 20.0, "landed")
        state, r, _ = self.run_goal(goal(x=1e-4))
        self.assertEqual(state, GoalStatus.REJECTED)
        self.assertEqual(r.status, MoveToResult.NOT_LEVITATING, r.message)
        self.assertIn("/maglev/levitate", r.message)
        self.assertTrue(call("levitate").success)
        u.wait_for_hold(self.watch)
        state, r, _ = self.run_goal(goal(x=1e-4))
        self.assertEqual(state, GoalStatus.SUCCEEDED, r.message)
        self.back_home()

    def test_9_a_landing_ends_the_move(self):
        self.c.send_goal(goal(x=5e-4, settle_s=3.0))
        time.sleep(0.3)
        self.assertTrue(call("land").success)
        self.assertTrue(self.c.wait_for_result(rospy.Duration(5.0)))
        r = self.c.get_result()
        self.assertEqual(r.status, MoveToResult.LANDED, r.message)
        self.watch.wait(lambda m: m.mode == MaglevState.MODE_IDLE, 20.0, "landed")
        self.assertTrue(call("levitate").success)
        u.wait_for_hold(self.watch)


if __name__ == "__main__":
    rospy.init_node("test_move_to")
    rostest.rosrun("maglev_bench", "test_move_to", MoveToTest)
