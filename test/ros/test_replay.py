#!/usr/bin/env python3
"""rostest: replay.launch bag:=FILE shows a recorded session as the live bench did. The bag
is written here: the platform's transform moving 0.3 mm in x over 2 s, stamped 1000 s into
an old clock (as any bag's stamps are, next to today's wall clock). Played with
replay.launch, the transform is there on the bag's clock (this node runs on it:
use_sim_time), the rig's fixed frames and description are in the bench's namespace, and
rviz (started by replay.launch, under Xvfb) shows the rig."""
import os
import subprocess
import sys
import time
import unittest

import rosbag
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from tf2_msgs.msg import TFMessage

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import test_rviz as tr  # noqa: E402

BAG = "/tmp/maglev_replay_%d.bag" % os.getpid()
T0 = 1000.0


def write_bag():
    with rosbag.Bag(BAG, "w") as bag:
        for k in range(400):  # 4 s at 100 Hz
            t = rospy.Time.from_sec(T0 + 0.01 * k)
            tf = TransformStamped()
            tf.header.stamp = t
            tf.header.frame_id = "maglev_base"
            tf.child_frame_id = "maglev_platform"
            tf.transform.translation.x = 3e-4 * min(1.0, 0.005 * k)
            tf.transform.rotation.w = 1.0
            bag.write("/tf", TFMessage([tf]), t)


class ReplayTest(unittest.TestCase):
    def test_replay_launch_plays_a_bag_on_its_clock(self):
        write_bag()
        self.addCleanup(os.remove, BAG)
        launch = subprocess.Popen(["roslaunch", "maglev_bench", "replay.launch", "bag:=" + BAG,
                                   "rviz:=false", "loop:=true"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                  start_new_session=True)
        try:
            buf = tf2_ros.Buffer()
            tf2_ros.TransformListener(buf)
            end = time.monotonic() + 60
            got = static = None
            while time.monotonic() < end and (got is None or static is None):
                time.sleep(0.2)
                try:
                    got = buf.lookup_transform("maglev_base", "maglev_platform", rospy.Time(0))
                    static = buf.lookup_transform("maglev_base", "gap_sensor_1", rospy.Time(0))
                except tf2_ros.TransformException:
                    pass
            self.assertIsNotNone(got, "the bag's platform transform")
            self.assertIsNotNone(static, "the rig's fixed frames (robot_state_publisher)")
            # on the bag's clock: the transform's stamp is the bag's, and now is too
            now = rospy.Time.now().to_sec()
            self.assertGreaterEqual(got.header.stamp.to_sec(), T0)
            self.assertLess(got.header.stamp.to_sec(), T0 + 4.01)
            self.assertGreaterEqual(now, T0)
            self.assertLess(now, T0 + 60, "the nodes run on the bag's clock, not the wall's")
            self.assertLessEqual(got.transform.translation.x, 3e-4 + 1e-12)
            self.assertTrue(rospy.has_param("/maglev/robot_description"))
        finally:
            os.killpg(launch.pid, 2)
            launch.wait(30)
        # rviz as replay.launch starts it
        c = tr.screenshot([], tr.OUT.replace(".png", "_replay.png"),
                          command=["roslaunch", "maglev_bench", "replay.launch", "bag:=" + BAG,
                                   "loop:=true"])
        rospy.loginfo("rviz from replay.launch: %s", c)
        self.assertGreater(c["view"], 0.1, c)
        self.assertGreater(c["copper"], 0.01, c)       # the coils
        self.assertGreater(c["grey_bodies"], 0.1, c)   # platform, base, brackets
        self.assertGreater(c["sensor_blue"], 0.001, c)


if __name__ == "__main__":
    rospy.init_node("test_replay")
    rostest.rosrun("maglev_bench", "test_replay", ReplayTest)
