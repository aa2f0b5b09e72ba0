"""Helpers shared by the package's rostests: wait for the bench to levitate, collect
state messages, publish goals."""
import math
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped

from maglev_bench.msg import MaglevState

STATE = "/maglev/state"
GOAL = "/maglev/pose_goal"


class StateWatch:
    """Keeps the latest MaglevState and, on request, a list of them."""

    def __init__(self, topic=STATE):
        self.lock = threading.Lock()
        self.latest = None
        self.recording = None
        self.sub = rospy.Subscriber(topic, MaglevState, self._cb, queue_size=100)

    def _cb(self, msg):
        with self.lock:
            self.latest = msg
            if self.recording is not None:
                self.recording.append((time.monotonic(), msg))

    def get(self):
        with self.lock:
            return self.latest

    def wait(self, pred, timeout_s, what):
        end = time.monotonic() + timeout_s
        while time.monotonic() < end and not rospy.is_shutdown():
            m = self.get()
            if m is not None and pred(m):
                return m
            time.sleep(0.005)
        raise AssertionError("timed out after %.1f s waiting for %s (last state: %s)" % (
            timeout_s, what, summary(self.get())))

    def record(self, seconds):
        with self.lock:
            self.recording = []
        time.sleep(seconds)
        with self.lock:
            out, self.recording = self.recording, None
        return out


def summary(m):
    if m is None:
        return "none"
    out = "mode=%s faults=%d t=%.3f x=%.3g y=%.3g z=%.3g rejected=%d accepted=%d" % (
        m.mode_name, m.faults, m.loop_time_s, m.pose.position.x, m.pose.position.y,
        m.pose.position.z, m.goals_rejected, m.goals_accepted)
    if m.controller_plugin:
        out += " plugin=%s running=%d stopped=%r cycles=%d late=%d takeovers=%d" % (
            m.controller_plugin, m.controller_plugin_running, m.controller_plugin_stopped,
            m.controller_plugin_cycles, m.controller_plugin_late,
            m.controller_plugin_takeovers)
    return out


def wait_for_hold(watch, settle_s=0.3, timeout_s=30.0):
    watch.wait(lambda m: m.mode == MaglevState.MODE_HOLD, timeout_s, "mode hold")
    time.sleep(settle_s)
    return watch.get()


def goal_publisher():
    pub = rospy.Publisher(GOAL, PoseStamped, queue_size=10)
    end = time.monotonic() + 10.0
    while pub.get_num_connections() == 0 and time.monotonic() < end:
        time.sleep(0.02)
    if pub.get_num_connections() == 0:
        raise AssertionError("the bench does not subscribe to %s" % GOAL)
    return pub


def make_goal(frame, x=0.0, y=0.0, z=0.0, q=(0.0, 0.0, 0.0, 1.0)):
    g = PoseStamped()
    g.header.frame_id = frame
    g.header.stamp = rospy.Time.now()
    g.pose.position.x, g.pose.position.y, g.pose.position.z = x, y, z
    (g.pose.orientation.x, g.pose.orientation.y, g.pose.orientation.z,
     g.pose.orientation.w) = q
    return g


def quat_about_z(angle_rad):
    return (0.0, 0.0, math.sin(angle_rad / 2), math.cos(angle_rad / 2))


def noise_band(watch, seconds=1.0):
    """The hold's own noise band per axis (x y z, then the quaternion's x y z): 1.5 times
    the largest deviation from the mean over `seconds` of state messages. A "did not move"
    assertion compares with this, not with a fixed figure."""
    samples = watch.record(seconds)
    mean = mean_pose(samples)
    dev = [0.0] * 6
    for _, m in samples:
        v = [m.pose.position.x, m.pose.position.y, m.pose.position.z,
             m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z]
        dev = [max(d, abs(x - c)) for d, x, c in zip(dev, v, mean)]
    return mean, [1.5 * d for d in dev]


def mean_pose(samples):
    n = float(len(samples))
    keys = ("x", "y", "z")
    return [sum(getattr(m.pose.position, k) for _, m in samples) / n for k in keys] + \
        [sum(getattr(m.pose.orientation, k) for _, m in samples) / n for k in ("x", "y", "z")]
