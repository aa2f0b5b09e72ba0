"""A private ROS graph for the rostests that must take a master or a bench down (rostest's
own master and launch must survive them): its environment, its master, and one message
of a topic in it. No ROS imports: the tests reach the graph through subprocesses."""
import os
import socket
import subprocess
import time


class PrivateGraph:
    def __init__(self, port):
        self.port = port
        self.uri = "http://localhost:%d" % port

    def env(self):
        return dict(os.environ, ROS_MASTER_URI=self.uri, ROS_HOSTNAME="localhost")

    def start_master(self):
        p = subprocess.Popen(["rosmaster", "--core", "-p", str(self.port)], env=self.env(),
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(100):
            try:
                socket.create_connection(("localhost", self.port), 0.5).close()
                return p
            except OSError:
                time.sleep(0.1)
        raise AssertionError("the private master did not come up")

    def echo(self, topic, field=None, timeout=20):
        """One message of topic from the private graph (rostopic echo -n 1); None when none
        came in time."""
        cmd = ["rostopic", "echo", "-n", "1", topic + ("/" + field if field else "")]
        try:
            r = subprocess.run(cmd, env=self.env(), capture_output=True, text=True,
                               timeout=timeout)
        except subprocess.TimeoutExpired:
            return None  # not (yet) published to us
        return r.stdout if r.returncode == 0 else None
