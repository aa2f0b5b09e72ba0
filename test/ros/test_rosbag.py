#!/usr/bin/env python3
"""rostest: rosbag record of the package's topics during a move, then rosbag play of the
bag under /replay: the recorded tf and state come back, with the move in them; and played
again into rviz (the package's config, its topics remapped to /replay, under Xvfb as in
test_rviz.py), the screenshot shows the rig from the bag alone."""
import os
import subprocess
import threading
import time
import unittest

import actionlib
import rosbag
import rospy
import rostest
from tf2_msgs.msg import TFMessage

import sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState, MoveToAction, MoveToGoal  # noqa: E402

BAG = "/tmp/maglev_rostest_%d.bag" % os.getpid()
TOPICS = ["/tf", "/tf_static", "/maglev/state", "/maglev/markers", "/diagnostics"]
REMAP = ["%s:=/replay%s" % (t, t) for t in TOPICS]


class RosbagTest(unittest.TestCase):
    def test_record_and_play_back(self):
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        mv = actionlib.SimpleActionClient("/maglev/move_to", MoveToAction)
        self.assertTrue(mv.wait_for_server(rospy.Duration(20)))
        rec = subprocess.Popen(["rosbag", "record", "-O", BAG, "--duration=5"] + TOPICS,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        time.sleep(2.0)  # the recorder subscribes
        g = MoveToGoal()
        g.target = u.make_goal("maglev_base", x=3e-4)
        mv.send_goal(g)
        self.assertTrue(mv.wait_for_result(rospy.Duration(10)))
        out, _ = rec.communicate(timeout=60)
        self.assertEqual(rec.returncode, 0, out)

        with rosbag.Bag(BAG) as bag:
            info = bag.get_type_and_topic_info().topics
            counts = {t: info[t].message_count for t in info}
            xs = [m.pose.position.x for _, m, _ in bag.read_messages(["/maglev/state"])]
        rospy.loginfo("bag: %s", counts)
        for t in TOPICS:
            self.assertIn(t, counts, "nothing recorded on %s" % t)
        self.assertGreater(counts["/tf"], 200)           # 100 Hz for 5 s, less start-up
        self.assertGreater(counts["/maglev/state"], 100)  # 50 Hz
        self.assertGreater(max(xs), 2.9e-4, "the move is in the bag")

        # play it back under /replay, as rviz would take it
        got_tf, got_state = [], []
        lock = threading.Lock()

        def on_tf(msg):
            with lock:
                got_tf.extend(t for t in msg.transforms if t.child_frame_id == "maglev_platform"
                              and t.header.frame_id == "maglev_base")

        def on_state(msg):
            with lock:
                got_state.append(msg)

        subs = [rospy.Subscriber("/replay/tf", TFMessage, on_tf, queue_size=1000),
                rospy.Subscriber("/replay/maglev/state", MaglevState, on_state,
                                 queue_size=1000)]
        time.sleep(1.0)
        play = subprocess.run(["rosbag", "play", "-q", BAG] + REMAP,
                              capture_output=True, text=True, timeout=60)
        self.assertEqual(play.returncode, 0, play.stderr)
        time.sleep(0.5)
        for s in subs:
            s.unregister()
        with lock:
            self.assertGreater(len(got_tf), 150)  # of the 200+ platform transforms
            self.assertGreater(max(t.transform.translation.x for t in got_tf), 2.9e-4)
            self.assertGreater(len(got_state), 80)

        # into rviz: the bag looped under /replay, rviz listening there only
        import test_rviz as tr
        play = subprocess.Popen(["rosbag", "play", "-q", "-l", BAG] + REMAP,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            c = tr.screenshot(["/tf:=/replay/tf", "/tf_static:=/replay/tf_static",
                               "/maglev/markers:=/replay/maglev/markers"],
                              tr.OUT.replace(".png", "_from_bag.png"), ns="maglev", prefix="")
        finally:
            play.terminate()
            play.wait(20)
        rospy.loginfo("rviz from the bag: %s", c)
        tr.check_rig(self, c)
        os.remove(BAG)


if __name__ == "__main__":
    rospy.init_node("test_rosbag")
    rostest.rosrun("maglev_bench", "test_rosbag", RosbagTest)
