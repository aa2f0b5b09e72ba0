#!/usr/bin/env python3
"""rostest: a client on another host, as ROS does it. The test makes "another host" out of a
network namespace joined to this one by a veth pair (10.213.K.1 here, 10.213.K.2 there),
starts a ROS master and the simulated bench here with ROS_HOSTNAME=10.213.K.1, and runs
remote_client.py in the namespace with ROS_MASTER_URI=http://10.213.K.1:PORT and its own
ROS_HOSTNAME: it must see the state and tf and drive the bench with MoveTo and pose_goal.
Needs root (ip netns), as ./maglev test runs."""
import json
import os
import re
import signal
import subprocess
import sys
import time
import unittest

import rospy
import rostest

HERE = os.path.dirname(os.path.abspath(__file__))
K = 1 + os.getpid() % 200
NS = "maglev_remote_%d" % os.getpid()
VA, VB = "mglr%da" % (os.getpid() % 10000), "mglr%db" % (os.getpid() % 10000)
HOST, REMOTE = "10.213.%d.1" % K, "10.213.%d.2" % K
PORT = 11500 + K


def sh(*cmd):
    subprocess.run(cmd, check=True, capture_output=True, text=True)


class RemoteClientTest(unittest.TestCase):
    def setUp(self):
        self.assertEqual(os.geteuid(), 0, "needs root for ip netns (./maglev test runs as root)")
        sh("ip", "netns", "add", NS)
        sh("ip", "link", "add", VA, "type", "veth", "peer", "name", VB)
        sh("ip", "link", "set", VB, "netns", NS)
        sh("ip", "addr", "add", HOST + "/24", "dev", VA)
        sh("ip", "link", "set", VA, "up")
        sh("ip", "netns", "exec", NS, "ip", "addr", "add", REMOTE + "/24", "dev", VB)
        sh("ip", "netns", "exec", NS, "ip", "link", "set", VB, "up")
        sh("ip", "netns", "exec", NS, "ip", "link", "set", "lo", "up")
        self.bench = None

    def tearDown(self):
        if self.bench and self.bench.poll() is None:
            os.killpg(self.bench.pid, signal.SIGINT)  # lands, then exits
            try:
                self.bench.wait(60)
            except subprocess.TimeoutExpired:
                os.killpg(self.bench.pid, signal.SIGKILL)
        subprocess.run(["ip", "link", "del", VA], capture_output=True)
        subprocess.run(["ip", "netns", "del", NS], capture_output=True)

    def test_a_client_on_another_host_sees_tf_and_drives_goals(self):
        env = {k: v for k, v in os.environ.items() if k not in ("ROS_IP", "ROS_HOSTNAME")}
        host_env = dict(env, ROS_MASTER_URI="http://%s:%d" % (HOST, PORT), ROS_HOSTNAME=HOST)
        self.bench = subprocess.Popen(
            ["roslaunch", "-p", str(PORT), "maglev_bench", "bench.launch"], env=host_env,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        # the client, on the other side of the veth: this host's name is not even resolvable
        # there, only the addresses
        remote_env = dict(env, ROS_MASTER_URI="http://%s:%d" % (HOST, PORT),
                          ROS_HOSTNAME=REMOTE, ROS_HOME="/tmp/maglev_remote_home")
        r = subprocess.run(["ip", "netns", "exec", NS, sys.executable,
                            os.path.join(HERE, "remote_client.py")],
                           env=remote_env, capture_output=True, text=True, timeout=240)
        m = re.search(r"^remote-json: (.*)$", r.stdout, re.M)
        self.assertIsNotNone(m, "the client printed nothing: %s %s" % (r.stdout, r.stderr))
        res = json.loads(m.group(1))
        rospy.loginfo("remote client: %s", res)
        self.assertTrue(res.get("hold_seen"), res)
        self.assertLess(abs(res["tf_z_m"]), 5e-6, res)
        self.assertEqual(res.get("move_status"), 0, res)
        self.assertAlmostEqual(res["tf_x_after_move_m"], 2e-4, delta=2e-6)
        self.assertAlmostEqual(res["state_y_after_goal_m"], 1e-4, delta=2e-6)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)


if __name__ == "__main__":
    rospy.init_node("test_remote_client")
    rostest.rosrun("maglev_bench", "test_remote_client", RemoteClientTest)
