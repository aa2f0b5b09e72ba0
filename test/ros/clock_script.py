#!/usr/bin/env python3
"""Publishes /clock for test_time_and_shutdown.py (in that test's private ROS graph):
1000 s onwards at 100 Hz for 3 s, then 2e9 s onwards for 0.5 s (a clock far ahead: a bag
played from the wrong place), then on from where it was, until killed. The jump lasts 0.5 s,
not one message: the node reads the time in its 100 Hz tf timer, and a single message 10 ms
before the next one was missed in about half of the runs under load (CI saw it)."""
import time

import rospy
from rosgraph_msgs.msg import Clock

rospy.init_node("clock_script", disable_signals=True)
pub = rospy.Publisher("/clock", Clock, queue_size=10)
time.sleep(1.0)  # subscribers connect
t = 1000.0
start = time.monotonic()
jumped = False
while True:
    if not jumped and time.monotonic() - start > 3.0:
        ahead = 2e9
        for _ in range(50):
            pub.publish(Clock(clock=rospy.Time.from_sec(ahead)))
            ahead += 0.01
            time.sleep(0.01)
        jumped = True
        continue
    pub.publish(Clock(clock=rospy.Time.from_sec(t)))
    t += 0.01
    time.sleep(0.01)
