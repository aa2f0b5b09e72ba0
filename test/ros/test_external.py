#!/usr/bin/env python3
"""rostest: an external controller in Python on the topic interface holds the platform for
10 s. It reads the standard topics /maglev/pose and /maglev/twist (the angular velocity),
computes a PD wrench of its own (the masses from the URDF; nothing of the bench's model),
and publishes it on /maglev/controller/external/wrench at the state's rate (500 Hz here).
Then it stops: the bench takes over after the deadline, says why, and holds."""
import math
import os
import sys
import threading
import time
import unittest
import xml.etree.ElementTree as ET

import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TwistStamped, WrenchStamped

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.srv import LoadController, SwitchController  # noqa: E402


def platform_inertia():
    """The platform link's mass and principal inertia, from robot_description."""
    root = ET.fromstring(rospy.get_param("/maglev/robot_description"))
    for link in root.iter("link"):
        if link.get("name", "").endswith("maglev_platform"):
            i = link.find("inertial")
            m = float(i.find("mass").get("value"))
            t = i.find("inertia")
            return m, [float(t.get(k)) for k in ("ixx", "iyy", "izz")]
    raise AssertionError("no maglev_platform link in robot_description")


class Pd:
    """wrench = M (-2 zeta w v - w^2 e) on every axis, at bandwidth bw_hz."""

    def __init__(self, bw_hz=8.0):
        self.mass, self.inertia = platform_inertia()
        self.w = 2.0 * math.pi * bw_hz
        self.pose = None
        self.lock = threading.Lock()
        self.sent = 0
        self.on = True
        self.last_s = None  # the longest time between two of its commands (this process
        self.longest_gap_s = 0.0  # starved by the machine, not the bench)
        self.last_wall_s = None  # when its last command went out (the stamps' clock)
        self.pub = rospy.Publisher("/maglev/controller/external/wrench", WrenchStamped,
                                   queue_size=1, tcp_nodelay=True)
        rospy.Subscriber("/maglev/pose", PoseStamped, self.on_pose, queue_size=1,
                         tcp_nodelay=True)
        rospy.Subscriber("/maglev/twist", TwistStamped, self.on_twist, queue_size=1,
                         tcp_nodelay=True)

    def on_pose(self, m):
        with self.lock:
            self.pose = m.pose

    def on_twist(self, t):
        with self.lock:
            p = self.pose
        if p is None or not self.on:
            return
        # the errors from the goal (the nominal pose): the small-angle rotation vector
        q = p.orientation
        e = [p.position.x, p.position.y, p.position.z, 2.0 * q.x, 2.0 * q.y, 2.0 * q.z]
        v = [t.twist.linear.x, t.twist.linear.y, t.twist.linear.z,
             t.twist.angular.x, t.twist.angular.y, t.twist.angular.z]
        k = [self.mass] * 3 + self.inertia
        f = [k[a] * (-2.0 * self.w * v[a] - self.w * self.w * e[a]) for a in range(6)]
        w = WrenchStamped()
        w.header.stamp = t.header.stamp
        w.header.frame_id = "maglev_base"
        w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = f[0:3]
        w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z = f[3:6]
        self.pub.publish(w)
        self.sent += 1
        self.last_wall_s = time.time()
        now = time.monotonic()
        if self.last_s is not None:
            self.longest_gap_s = max(self.longest_gap_s, now - self.last_s)
        self.last_s = now


class ExternalTest(unittest.TestCase):
    def test_a_python_controller_holds_for_10_s(self):
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        rospy.wait_for_service("/maglev/controller/load", 30.0)
        load = rospy.ServiceProxy("/maglev/controller/load", LoadController)
        switch = rospy.ServiceProxy("/maglev/controller/switch", SwitchController)
        pd = Pd()
        time.sleep(1.0)  # (its topics connected)
        res = load("external")
        self.assertTrue(res.success, res.message)
        res = switch("external")
        self.assertTrue(res.success, res.message)
        m = watch.wait(lambda s: s.controller_plugin == "external" and s.controller_plugin_running,
                       5.0, "the external controller holding")
        c0, s0 = m.controller_plugin_cycles, pd.sent
        pd.longest_gap_s = 0.0
        t0 = time.monotonic()
        states = watch.record(10.0)
        dt = time.monotonic() - t0
        m = watch.get()
        rate = (pd.sent - s0) / dt
        size = sorted(max(abs(s.pose.position.x), abs(s.pose.position.y),
                          abs(s.pose.position.z)) for _, s in states)
        worst, p95 = size[-1], size[int(0.95 * (len(size) - 1))]
        print("external: %.0f commands/s for %.1f s (longest gap %.0f ms), %d cycles, "
              "%d limited; |pose| p95 %.2f um, worst %.2f um" % (
                  rate, dt, 1e3 * pd.longest_gap_s, m.controller_plugin_cycles - c0,
                  m.controller_plugin_limited, 1e6 * p95, 1e6 * worst))
        self.assertTrue(m.controller_plugin_running, u.summary(m))
        self.assertEqual(m.controller_plugin_takeovers, 0, m.controller_plugin_stopped)
        self.assertEqual(m.mode_name, "hold")
        self.assertGreater(rate, 100.0)
        self.assertTrue(all(s.controller_plugin_running for _, s in states))
        # An 8 Hz PD on noise of a few tenths of a um holds to about a um: p95 1.4-1.7 um
        # measured, idle, with both cores busy, and with a 0.12 s stall put in its callback.
        # The worst is not the bench's: while this Python process is late (starved on a
        # loaded 2-core box; its pose and its command both cross ROS) its last wrench stays
        # on an unstable rig, and the platform drifts some um to some tens of um (5-27 um
        # seen: 27 once in CI). So the typical hold is bounded tightly, and the worst only
        # against leaving the hold: a platform not held is at its stops, 1 mm and more away
        # (a 0.2 s stall put in took it to 92 um, and the bench took over).
        self.assertLess(p95, 5e-6)
        self.assertLess(worst, 100e-6)
        # it stops: the bench takes over and holds. Its last wrench stays on for the
        # deadline (0.25 s here) while the unstable rig drifts away from the pose it was
        # computed at, so the bench's own law and it part: when the drift at the stop was
        # already some um (a starved process: seen with all cores busy, once in three
        # runs), the bench takes over for the authority (0.05 s beyond it) before the
        # deadline. Both are the take-over this asks for. Timed from its last command to
        # the stamp of the first state seen without it (published at or after the
        # take-over): stale, it is the deadline given here, not the default 50 ms, that was
        # kept; the stale path's timing to the cycle is asserted in test_plugin.c.
        pd.on = False
        m = watch.wait(lambda s: not s.controller_plugin_running, 2.0, "the take-over")
        took_s = m.header.stamp.to_sec() - pd.last_wall_s
        print("external: taken over %.0f ms after its last command: %s" % (
            1e3 * took_s, m.controller_plugin_stopped))
        self.assertIn(m.controller_plugin_stopped, ("its commands stopped coming in time",
                                                    "held to its authority"))
        if m.controller_plugin_stopped == "its commands stopped coming in time":
            self.assertGreater(took_s, 0.24)
        self.assertLess(took_s, 0.25 + 0.5)  # (its deadline, and the state's way here)
        self.assertEqual(m.controller_plugin_takeovers, 1)
        time.sleep(0.5)
        m = watch.get()
        self.assertEqual(m.mode_name, "hold")
        self.assertEqual(m.faults, 0)


if __name__ == "__main__":
    rospy.init_node("test_external", anonymous=True)
    rostest.rosrun("maglev_bench", "bench_external", ExternalTest)
