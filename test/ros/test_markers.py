#!/usr/bin/env python3
"""rostest: the MarkerArray on /maglev/markers against the simulated rig: a cylinder per
coil (its current) and an arrow per magnet (its coil's force on the platform); while
holding, the arrows' vertical forces add up to the platform's weight, and when landed the
coils are grey slivers without force."""
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState  # noqa: E402

SCALE = 0.01      # ~marker_force_scale_m_per_n, the default
WEIGHT_N = 0.220 * 9.81


class Latest:
    def __init__(self):
        self.lock = threading.Lock()
        self.msg = None
        self.t = 0.0
        self.sub = rospy.Subscriber("/maglev/markers", MarkerArray, self._cb, queue_size=2)

    def _cb(self, m):
        with self.lock:
            self.msg, self.t = m, time.monotonic()

    def fresh(self, timeout_s=10.0):
        t0 = time.monotonic()
        while time.monotonic() < t0 + timeout_s:
            with self.lock:
                if self.msg is not None and self.t > t0:
                    return self.msg
            time.sleep(0.02)
        raise AssertionError("no MarkerArray on /maglev/markers")


def split(msg):
    coils = {m.id: m for m in msg.markers if m.ns == "coil_current"}
    forces = {m.id: m for m in msg.markers if m.ns == "coil_force"}
    return coils, forces


class MarkersTest(unittest.TestCase):
    def test_currents_and_forces(self):
        watch = u.StateWatch()
        markers = Latest()
        st = u.wait_for_hold(watch, settle_s=1.0)
        coils, forces = split(markers.fresh())
        self.assertEqual(sorted(coils), list(range(14)))
        self.assertEqual(sorted(forces), list(range(14)))
        for j, m in coils.items():
            self.assertEqual(m.type, Marker.CYLINDER)
            self.assertEqual(m.header.frame_id, "maglev_base")
            cur = st.coil_current_a[j]
            if abs(cur) > 0.05:  # red for positive, blue for negative
                self.assertEqual(m.color.r > m.color.b, cur > 0, (j, cur, m.color))
        self.assertTrue(all(f.type == Marker.ARROW and len(f.points) == 2
                            for f in forces.values()))
        fz = sum((f.points[1].z - f.points[0].z) / SCALE for f in forces.values())
        rospy.loginfo("coil forces' vertical sum %.4f N, weight %.4f N", fz, WEIGHT_N)
        self.assertAlmostEqual(fz, WEIGHT_N, delta=0.1 * WEIGHT_N)
        # the arrows start at the magnets: 14 distinct points
        starts = {(round(f.points[0].x, 6), round(f.points[0].y, 6), round(f.points[0].z, 6))
                  for f in forces.values()}
        self.assertEqual(len(starts), 14)

        rospy.wait_for_service("/maglev/land", 20.0)
        self.assertTrue(rospy.ServiceProxy("/maglev/land", Trigger)().success)
        watch.wait(lambda m: m.mode == MaglevState.MODE_IDLE, 20.0, "landed")
        time.sleep(0.3)
        coils, forces = split(markers.fresh())
        for m in coils.values():
            self.assertAlmostEqual(m.color.r, m.color.b)  # grey: off
        for f in forces.values():
            self.assertAlmostEqual(f.points[1].z, f.points[0].z, delta=1e-9)


if __name__ == "__main__":
    rospy.init_node("test_markers")
    rostest.rosrun("maglev_bench", "test_markers", MarkersTest)
