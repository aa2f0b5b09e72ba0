#!/usr/bin/env python3
"""rostest: every kind of bad goal is rejected with a ROS warning that names the reason,
and the platform stays within its own noise band (1.5 x its largest deviation over the
second before)."""
import math
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Log

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402

BAD = [
    # (description, goal kwargs, words the warning must contain)
    ("NaN position", dict(frame="maglev_base", x=float("nan")), "NaN or infinite"),
    ("infinite position", dict(frame="maglev_base", z=float("inf")), "NaN or infinite"),
    ("NaN orientation", dict(frame="maglev_base", q=(0.0, float("nan"), 0.0, 1.0)),
     "NaN or infinite"),
    ("quaternion far from unit length", dict(frame="maglev_base", q=(0.0, 0.0, 0.0, 2.0)),
     "length 2"),
    ("zero quaternion", dict(frame="maglev_base", q=(0.0, 0.0, 0.0, 0.0)), "length 0"),
    ("unknown frame", dict(frame="no_such_frame"), "unknown frame 'no_such_frame'"),
    ("empty frame", dict(frame=""), "no frame_id"),
    ("outside the workspace in x", dict(frame="maglev_base", x=1.5e-3),
     "outside the workspace: x"),
    ("outside the workspace in z", dict(frame="maglev_base", z=-2e-3),
     "outside the workspace: z"),
    ("outside the workspace in yaw",
     dict(frame="maglev_base", q=u.quat_about_z(math.radians(1.5))),
     "outside the workspace: yaw"),
    # inside the workspace box, but low and tilted about x and y a corner reaches its pad
    ("a corner on the pads",
     dict(frame="maglev_base", z=-1e-3, q=(
         math.sin(math.radians(0.475)) * math.cos(math.radians(0.475)),
         math.cos(math.radians(0.475)) * math.sin(math.radians(0.475)),
         -math.sin(math.radians(0.475)) ** 2, math.cos(math.radians(0.475)) ** 2)),
     "closer than pad_clearance_m"),
    ("a 300-character frame", dict(frame="f" * 300), "longer than 256"),
    # C would read it as the base frame, where the goal is valid
    ("the base frame with a NUL and more after it", dict(frame="maglev_base\0/world"),
     "frame_id holds a NUL character"),
]


class BadGoalTest(unittest.TestCase):
    def test_bad_goals_are_rejected_and_nothing_moves(self):
        warnings = []
        lock = threading.Lock()

        def on_log(msg):
            if msg.level == Log.WARN and "pose goal rejected" in msg.msg:
                with lock:
                    warnings.append(msg.msg)

        rospy.Subscriber("/rosout", Log, on_log, queue_size=100)
        watch = u.StateWatch()
        pub = u.goal_publisher()
        u.wait_for_hold(watch, settle_s=0.5)
        before, band = u.noise_band(watch, 1.0)
        rejected0 = watch.get().goals_rejected
        accepted0 = watch.get().goals_accepted
        for i, (what, kw, words) in enumerate(BAD):
            frame = kw.pop("frame")
            pub.publish(u.make_goal(frame, **kw))
            watch.wait(lambda m, n=rejected0 + i + 1: m.goals_rejected >= n, 10.0,
                       "rejection of %s" % what)
            end = time.monotonic() + 5.0
            while time.monotonic() < end:
                with lock:
                    if len(warnings) > i:
                        break
                time.sleep(0.01)
            with lock:
                self.assertGreater(len(warnings), i, "no warning for %s" % what)
                self.assertIn(words, warnings[i], "warning for %s" % what)
        time.sleep(0.3)
        m = watch.get()
        self.assertEqual(m.goals_rejected, rejected0 + len(BAD), u.summary(m))
        self.assertEqual(m.goals_accepted, accepted0, u.summary(m))
        after = u.mean_pose(watch.record(0.5))
        # within the hold's own noise band (1.5 x its largest deviation over 1 s before)
        for k in range(6):
            self.assertLess(abs(after[k] - before[k]), band[k],
                            "the platform moved by %.3g on axis %d (band %.3g)" % (
                                after[k] - before[k], k, band[k]))
        self.assertEqual(watch.get().mode_name, "hold")


if __name__ == "__main__":
    rospy.init_node("test_bad_goals")
    rostest.rosrun("maglev_bench", "test_bad_goals", BadGoalTest, sys.argv)
