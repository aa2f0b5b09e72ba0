#!/usr/bin/env python3
"""rostest: a goal flood. PoseStamped goals on /maglev/pose_goal as fast as this process can
publish them (the issue asks for 10 kHz) for FLOOD_S (60 s): a slow sweep of x, 0.2 mm at
0.5 Hz, as a streaming client would send it. The bench keeps holding without a fault, its
state keeps coming at its rate, the loop stays out of its own diagnostics' warning band
(at most 1 % of the cycles overrun over the flood, at most 10 % in any one second), the
node's memory stays flat, and afterwards it holds the last goal sent.

The deadlines are judged against the bench's diagnostic bands, not against a quiet window
measured just before: on a shared VM the misses come in bursts (steal time), and a 5 s
sample of them is too small to compare a 60 s one with (it failed once in CI at 2.85/s
flooded against 0.8/s quiet, both about 0.1 % of the cycles). A flood that reached the loop
(a lock shared with the goal callback, the loop waiting on the node) costs far more than 1 %.

Prints the rates reached (sent, taken by the node) and the node's memory before and after;
the figures go to docs/reliability.md."""
import math
import os
import subprocess
import sys
import time
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState  # noqa: E402

FLOOD_S = float(os.environ.get("MAGLEV_FLOOD_S", "60"))


def node_rss_kb():
    pid = subprocess.run(["pgrep", "-f", "maglev_bench/maglev_node"], capture_output=True,
                         text=True).stdout.split()
    if not pid:
        pid = subprocess.run(["pgrep", "-x", "maglev_node"], capture_output=True,
                             text=True).stdout.split()
    for line in open("/proc/%s/status" % pid[0]):
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return -1


class GoalFloodTest(unittest.TestCase):
    def test_a_flood_of_goals_changes_nothing_but_the_goal(self):
        watch = u.StateWatch()
        pub = u.goal_publisher()
        u.wait_for_hold(watch, settle_s=1.0)
        # the loop's deadlines missed in a quiet 5 s, for comparison
        m0 = watch.get()
        time.sleep(5.0)
        m1 = watch.get()
        quiet_overruns = m1.loop_overruns - m0.loop_overruns
        rss0 = node_rss_kb()
        acc0 = m1.goals_accepted
        count = {"n": 0}

        def on_state(_):
            count["n"] += 1
        sub = rospy.Subscriber(u.STATE, MaglevState, on_state, queue_size=1000)
        time.sleep(0.5)
        n_state0 = count["n"]
        g = u.make_goal("maglev_base")
        with watch.lock:
            watch.recording = []
        t0 = time.monotonic()
        sent, x = 0, 0.0
        while time.monotonic() - t0 < FLOOD_S:
            t = time.monotonic() - t0
            x = 2e-4 * math.sin(2 * math.pi * 0.5 * t)
            g.pose.position.x = x
            g.header.seq = sent
            pub.publish(g)
            sent += 1
        t_flood = time.monotonic() - t0
        m2 = watch.get()
        with watch.lock:
            trace, watch.recording = watch.recording, None
        n_state = count["n"] - n_state0
        sub.unregister()
        rss1 = node_rss_kb()
        flood_overruns = m2.loop_overruns - m1.loop_overruns
        taken = m2.goals_accepted - acc0
        flood_frac = flood_overruns / max(1, m2.cycle - m1.cycle)
        # the worst second of the flood: overruns over cycles between states 1 s apart
        worst_frac, j = 0.0, 0
        for i in range(len(trace)):
            while j < len(trace) and trace[j][0] - trace[i][0] < 1.0:
                j += 1
            if j == len(trace):
                break
            a, b = trace[i][1], trace[j][1]
            if b.cycle > a.cycle:
                worst_frac = max(worst_frac, (b.loop_overruns - a.loop_overruns) /
                                 (b.cycle - a.cycle))
        print("flood: %d goals in %.1f s (%.0f /s sent), %d taken by the node (%.0f /s); "
              "state messages %.1f /s; loop overruns %d during the flood (%.3f %% of the cycles, "
              "%.2f %% in the worst second), %d in a quiet 5 s; "
              "node memory %d kB before, %d kB after" % (
                  sent, t_flood, sent / t_flood, taken, taken / t_flood, n_state / t_flood,
                  flood_overruns, 100 * flood_frac, 100 * worst_frac, quiet_overruns, rss0,
                  rss1), flush=True)
        self.assertEqual(m2.mode, MaglevState.MODE_HOLD, u.summary(m2))
        self.assertEqual(m2.faults, 0, u.summary(m2))
        # the loop takes the newest goal at most once a cycle; the node must keep feeding it
        self.assertGreater(taken / t_flood, 100.0, "goals taken by the loop per second")
        # the state kept coming (the default 50 Hz; at least 80 % of it)
        self.assertGreater(n_state / t_flood, 40.0)
        # the loop stays out of its diagnostics' WARN band (1 %) over the flood and out of
        # the ERROR band (10 %) in every second of it (src/app/health.c, health_loop)
        self.assertGreater(len(trace), 40 * t_flood, "states recorded during the flood")
        self.assertLessEqual(flood_frac, 0.01, "fraction of the cycles overrun in the flood")
        self.assertLessEqual(worst_frac, 0.10, "fraction overrun in the worst second")
        # memory flat: at most 2 MB more (queues are bounded)
        self.assertLess(rss1 - rss0, 2048)
        # the last goal is the one held
        time.sleep(1.0)
        m3 = watch.get()
        self.assertAlmostEqual(m3.goal.position.x, x, delta=1e-9)
        self.assertLess(abs(m3.pose.position.x - x), 1e-6, u.summary(m3))


if __name__ == "__main__":
    rospy.init_node("test_goal_flood")
    rostest.rosrun("maglev_bench", "test_goal_flood", GoalFloodTest)
