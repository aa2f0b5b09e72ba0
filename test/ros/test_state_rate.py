#!/usr/bin/env python3
"""rostest: /maglev/state arrives at its configured rate (~expected_rate_hz) and carries
the 14 coil currents within their limits, and the loop's latency histogram."""
import os
import sys
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402


class StateRateTest(unittest.TestCase):
    def test_rate(self):
        expected = rospy.get_param("~expected_rate_hz")
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        samples = watch.record(4.0)
        self.assertGreater(len(samples), 5)
        rate = (len(samples) - 1) / (samples[-1][0] - samples[0][0])
        self.assertLess(abs(rate - expected) / expected, 0.1,
                        "state at %.2f Hz, expected %.2f" % (rate, expected))
        m = samples[-1][1]
        self.assertEqual(len(m.coil_current_a), 14)
        self.assertEqual(len(m.coil_names), 14)
        limit = rospy.get_param("/maglev/rig/levitating/current_limit_a")
        for _, s in samples:
            self.assertLessEqual(s.coil_current_max_abs_a, limit)
        stamps = [s.header.stamp.to_sec() for _, s in samples]
        for a, b in zip(stamps, stamps[1:]):
            self.assertGreater(b, a)
        # the loop thread's wake-up latency histogram counts every wake-up: the cycle
        # after k + 1 of them is cycle k
        hist = m.loop_wake_latency_histogram
        self.assertEqual(len(hist), 17)
        self.assertEqual(sum(hist), m.cycle + 1)


if __name__ == "__main__":
    rospy.init_node("test_state_rate")
    rostest.rosrun("maglev_bench", "test_state_rate", StateRateTest, sys.argv)
