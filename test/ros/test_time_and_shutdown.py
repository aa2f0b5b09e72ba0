#!/usr/bin/env python3
"""rostest: time and shutdown, in a private ROS graph (master on port 11612, its own bench
under bench.launch, since the bench must be shut down and its clock played with):
- with use_sim_time and no /clock, the node warns within a few seconds;
- a /clock far ahead (2e9 s, for 0.5 s) does not leave tf stamped there for good: the
  next one, back at ~1003 s, resets the node's stamp guard with a warning, and tf follows;
- a shutdown through the master's XML-RPC API (rosnode kill) lands the platform, and the
  node says so on its console before it exits."""
import os
import re
import signal
import subprocess
import sys
import time
import unittest

import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from private_graph import PrivateGraph  # noqa: E402

G = PrivateGraph(11612)
env, start_master, echo = G.env, G.start_master, G.echo
HERE = os.path.dirname(os.path.abspath(__file__))


def wait_log(log, pattern, timeout_s):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        log.seek(0)
        text = log.read()
        if re.search(pattern, text):
            return text
        time.sleep(0.2)
    log.seek(0)
    raise AssertionError("no '%s' in the node's output within %.0f s:\n%s" % (
        pattern, timeout_s, log.read()[-3000:]))


class TimeAndShutdownTest(unittest.TestCase):
    def test_sim_time_clock_jumps_and_a_shutdown_through_the_master(self):
        master = start_master()
        procs = []
        log = open("/tmp/maglev_time_and_shutdown.log", "w+")
        try:
            subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=env(), check=True,
                           timeout=20)
            bench = subprocess.Popen(["roslaunch", "maglev_bench", "bench.launch",
                                      "print_status:=true", "rviz:=false"],
                                     env=env(), stdout=log, stderr=subprocess.STDOUT)
            procs.append(bench)
            wait_log(log, r"use_sim_time is set, but no /clock has arrived", 40)
            clock = subprocess.Popen([sys.executable, os.path.join(HERE, "clock_script.py")],
                                     env=env(), stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL)
            procs.append(clock)
            # the jump far ahead comes 3 s after the clock starts, for 0.5 s; then back to ~1003 s
            text = wait_log(log, r"the clock jumped back", 30)
            print([l for l in text.splitlines() if "jumped back" in l][0], flush=True)
            time.sleep(1.0)
            tf = echo("/tf", timeout=20) or ""
            secs = [int(x) for x in re.findall(r"secs: (\d+)", tf) if int(x) > 0]
            print("a tf stamp after the jump: %s s" % secs[:1], flush=True)
            self.assertTrue(secs, tf)
            self.assertLess(secs[0], 1e6, "tf still stamped far ahead: " + tf[:300])
            self.assertGreater(secs[0], 1000)
            mode = None
            end = time.monotonic() + 60
            while time.monotonic() < end and not (mode and "hold" in mode):
                mode = echo("/maglev/state", "mode_name", timeout=10)
            self.assertIn("hold", mode or "")
            # a shutdown through the master's API: rosnode kill calls the node's shutdown()
            subprocess.run(["rosnode", "kill", "/maglev/maglev_node"], env=env(), timeout=30,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            text = wait_log(log, r"maglev bench: landed, coils off", 30)
            self.assertIn("ROS shutdown requested (rosnode kill or the master): landing "
                          "before shutdown", text)
            lines = [l for l in text.splitlines() if l.startswith("maglev bench:")]
            print("\n".join(lines[-2:]), flush=True)
            bench.wait(timeout=30)
        finally:
            for p in procs:
                if p.poll() is None:
                    p.send_signal(signal.SIGINT)
                    try:
                        p.wait(timeout=20)
                    except subprocess.TimeoutExpired:
                        p.kill()
            master.kill()
            master.wait()


if __name__ == "__main__":
    rostest.rosrun("maglev_bench", "test_time_and_shutdown", TimeAndShutdownTest)
