#!/usr/bin/env python3
"""rostest: the ROS master killed and restarted while the platform levitates. The test runs
its own master (port 11611, not rostest's) and its own bench under it (bench.launch with
print_status), then SIGKILLs that master: the loop goes on holding (the node's status lines
say so every second, with no fault), and when a master is started again on the same port
the node registers everything again by itself: /maglev/state and /tf are published to new
subscribers, and /maglev/land is answered and lands the platform."""
import os
import signal
import subprocess
import sys
import time
import unittest

import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from private_graph import PrivateGraph  # noqa: E402

G = PrivateGraph(11611)
env, start_master, echo = G.env, G.start_master, G.echo


class MasterRestartTest(unittest.TestCase):
    def test_the_loop_holds_without_the_master_and_the_node_registers_again(self):
        master = start_master()
        log = open("/tmp/maglev_master_restart.log", "w+")
        bench = subprocess.Popen(["roslaunch", "maglev_bench", "bench.launch", "print_status:=true"],
                                 env=env(), stdout=log, stderr=subprocess.STDOUT)
        try:
            end = time.monotonic() + 60
            mode = None
            while time.monotonic() < end:
                mode = echo("/maglev/state", "mode_name", timeout=10)
                if mode and "hold" in mode:
                    break
                time.sleep(0.5)
            self.assertIn("hold", mode or "", "the bench did not levitate under the private master")
            master.send_signal(signal.SIGKILL)
            master.wait()
            t_kill = time.monotonic()
            time.sleep(5.0)
            log.seek(0)
            text = log.read()
            # status lines printed by the node while the master was gone
            lines = [l for l in text.splitlines() if l.startswith("maglev t=")]
            self.assertGreaterEqual(len(lines), 5)
            recent = lines[-4:]
            print("without the master:\n  " + "\n  ".join(recent), flush=True)
            for l in recent:
                self.assertIn("mode=hold", l)
                self.assertIn("faults=none", l)
            master = start_master()
            t_back = time.monotonic()
            state = None
            while time.monotonic() - t_back < 30 and not state:
                state = echo("/maglev/state", "mode_name", timeout=5)
            t_state = time.monotonic() - t_back
            self.assertIn("hold", state or "", "no state from the node under the restarted master")
            tf = echo("/tf", timeout=10)
            self.assertIn("maglev_platform", tf or "")
            r = subprocess.run(["rosservice", "call", "/maglev/land"], env=env(),
                               capture_output=True, text=True, timeout=30)
            self.assertIn("success: True", r.stdout, r.stdout + r.stderr)
            end = time.monotonic() + 20
            while time.monotonic() < end:
                mode = echo("/maglev/state", "mode_name", timeout=5)
                if mode and "idle" in mode:
                    break
            self.assertIn("idle", mode or "")
            log.seek(0)
            registered = "registered again" in log.read()
            print("master killed %.1f s, restarted; the node's state again after %.1f s; "
                  "land answered and landed; the node said it registered again: %s" % (
                      t_back - t_kill, t_state, registered), flush=True)
            self.assertTrue(registered)
        finally:
            bench.send_signal(signal.SIGINT)
            try:
                bench.wait(30)
            except subprocess.TimeoutExpired:
                bench.kill()
            master.kill()
            master.wait()


if __name__ == "__main__":
    rostest.rosrun("maglev_bench", "test_master_restart", MasterRestartTest)
