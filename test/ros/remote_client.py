#!/usr/bin/env python3
"""The remote client of test_remote_client.py, run on "another host" (a network namespace
with its own address, ROS_MASTER_URI and ROS_HOSTNAME): it sees the bench's state and tf
and drives it with MoveTo and pose_goal. Prints one line "remote-json: {...}"; exit 0 when
every step worked."""
import json
import sys
import time

import actionlib
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped

from maglev_bench.msg import MaglevState, MoveToAction, MoveToGoal

out = {"ok": False}
rospy.init_node("maglev_remote_client")
try:
    latest = {}
    rospy.Subscriber("/maglev/state", MaglevState, lambda m: latest.update(m=m))
    end = time.monotonic() + 90
    while time.monotonic() < end and not ("m" in latest and latest["m"].mode == 2):
        time.sleep(0.1)
    out["hold_seen"] = "m" in latest and latest["m"].mode == 2
    buf = tf2_ros.Buffer()
    tf2_ros.TransformListener(buf)
    t = buf.lookup_transform("maglev_base", "maglev_platform", rospy.Time(0),
                             rospy.Duration(20))
    out["tf_z_m"] = t.transform.translation.z
    c = actionlib.SimpleActionClient("/maglev/move_to", MoveToAction)
    out["action_server"] = c.wait_for_server(rospy.Duration(20))
    g = MoveToGoal()
    g.target.header.frame_id = "maglev_base"
    g.target.pose.position.x = 2e-4
    g.target.pose.orientation.w = 1.0
    c.send_goal(g)
    c.wait_for_result(rospy.Duration(20))
    r = c.get_result()
    out["move_status"] = r.status if r else None
    out["move_message"] = r.message if r else None
    time.sleep(0.3)
    t = buf.lookup_transform("maglev_base", "maglev_platform", rospy.Time(0),
                             rospy.Duration(5))
    out["tf_x_after_move_m"] = t.transform.translation.x
    pub = rospy.Publisher("/maglev/pose_goal", PoseStamped, queue_size=1)
    end = time.monotonic() + 20
    while pub.get_num_connections() == 0 and time.monotonic() < end:
        time.sleep(0.05)
    p = PoseStamped()
    p.header.frame_id = "maglev_base"
    p.pose.position.y = 1e-4
    p.pose.orientation.w = 1.0
    pub.publish(p)
    time.sleep(1.0)
    out["state_y_after_goal_m"] = latest["m"].pose.position.y
    out["ok"] = (out["hold_seen"] and out["action_server"] and out["move_status"] == 0 and
                 abs(out["tf_x_after_move_m"] - 2e-4) < 2e-6 and
                 abs(out["state_y_after_goal_m"] - 1e-4) < 2e-6)
except Exception as e:  # the test prints what happened
    out["error"] = repr(e)
print("remote-json: " + json.dumps(out), flush=True)
sys.exit(0 if out["ok"] else 1)
