#!/usr/bin/env python3
"""Publishes /clock for test_time_and_shutdown.py (in that test's private ROS graph):
1000 s onwards at 100 Hz for 3 s, then once 2e9 s (a stray message far ahead), then on
from where it was, until killed."""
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
        pub.publish(Clock(clock=rospy.Time.from_sec(2e9)))
        jumped = True
        time.sleep(0.01)
        continue
    pub.publish(Clock(clock=rospy.Time.from_sec(t)))
    t += 0.01
    time.sleep(0.01)
