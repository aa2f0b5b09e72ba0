#!/usr/bin/env python3
"""rostest: the platform's tf appears within 5 s of launch, at its configured rate, never
with the same stamp twice, and robot_state_publisher provides the fixed frames."""
import sys
import time
import unittest

import rospy
import rostest
import tf2_ros
from tf2_msgs.msg import TFMessage

# rostest starts this node together with the bench's nodes; its import is the closest
# mark of "launch" this process has (it is later than the launch, so the test is strict).
START = time.monotonic()


class TfTest(unittest.TestCase):
    def setUp(self):
        self.buf = tf2_ros.Buffer()
        self.listener = tf2_ros.TransformListener(self.buf)

    def test_1_platform_tf_within_5_s_of_launch(self):
        ok = False
        while time.monotonic() - START < 5.0:
            if self.buf.can_transform("maglev_base", "maglev_platform", rospy.Time(0)):
                ok = True
                break
            time.sleep(0.01)
        self.assertTrue(ok, "no maglev_base -> maglev_platform within 5 s of launch")

    def test_2_fixed_frames_from_robot_state_publisher(self):
        for frame, parent in (("coil_levitating_G", "maglev_base"),
                              ("gap_sensor_5", "maglev_base"),
                              ("magnet_centering_A", "maglev_platform"),
                              ("gap_target_8", "maglev_platform")):
            self.assertTrue(self.buf.can_transform(parent, frame, rospy.Time(0),
                                                   rospy.Duration(10.0)),
                            "no static transform %s -> %s" % (parent, frame))
        t = self.buf.lookup_transform("maglev_base", "coil_levitating_G", rospy.Time(0))
        self.assertAlmostEqual(t.transform.translation.z, 0.015, places=9)

    def test_3_rate_and_unique_stamps(self):
        stamps = []

        def cb(msg):
            for t in msg.transforms:
                if t.header.frame_id == "maglev_base" and t.child_frame_id == "maglev_platform":
                    stamps.append(t.header.stamp.to_sec())

        sub = rospy.Subscriber("/tf", TFMessage, cb, queue_size=1000)
        time.sleep(3.0)
        sub.unregister()
        self.assertGreater(len(stamps), 10)
        rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
        expected = rospy.get_param("~expected_rate_hz", 100.0)
        self.assertLess(abs(rate - expected) / expected, 0.1,
                        "tf rate %.1f Hz, expected %.1f" % (rate, expected))
        for a, b in zip(stamps, stamps[1:]):
            self.assertGreater(b, a, "tf stamps repeat or go backwards")


if __name__ == "__main__":
    rospy.init_node("test_tf")
    rostest.rosrun("maglev_bench", "test_tf", TfTest, sys.argv)
