#!/usr/bin/env python3
"""rostest: the Python client (`from maglev_bench import Bench`) against the running bench,
and the user guide's example script, run as the guide shows it (its code block is the file
docs/examples/step_response.py, compared here). What each call did is checked on the bench's
own state topic, read here without the client."""
import csv
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

import rospy
import rostest
from actionlib_msgs.msg import GoalStatus

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench import Bench, BenchError, MoveToError  # noqa: E402
from maglev_bench.msg import MaglevState, MoveToResult  # noqa: E402

TOP = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
EXAMPLE = os.path.join(TOP, "docs", "examples", "step_response.py")


class PythonClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.watch = u.StateWatch()
        u.wait_for_hold(cls.watch)
        cls.bench = Bench()

    def test_1_calls_do_what_they_say_or_raise_why(self):
        b = self.bench
        self.assertEqual(b.levitate(), "already levitating")
        r = b.move_to([0, 0, 2e-4, 0, 0, 0], tolerance=(1e-6, 1e-5))
        self.assertEqual(r.status, MoveToResult.SUCCEEDED)
        m = self.watch.wait(lambda m: abs(m.pose.position.z - 2e-4) < 2e-6, 2.0, "z at 0.2 mm")
        # rejected with its reason, and nothing moved
        with self.assertRaises(MoveToError) as e:
            b.move_to([float("nan"), 0, 0, 0, 0, 0])
        self.assertEqual(e.exception.status, MoveToResult.INVALID_GOAL)
        self.assertEqual(e.exception.status_name, "INVALID_GOAL")
        self.assertIn("NaN", str(e.exception))
        self.assertEqual(b._move.get_state(), GoalStatus.REJECTED)
        with self.assertRaises(MoveToError) as e:
            b.move_to([0, 0, 0, 0, 0, 0], frame="no_such_frame")
        self.assertIn("unknown frame 'no_such_frame'", str(e.exception))
        with self.assertRaises(BenchError):
            b.move_to([0, 0, 0])  # three numbers are not a pose
        self.assertEqual(self.watch.get().goal, m.goal)
        # the state and its generator: each message once, in order
        s0 = b.state()
        self.assertEqual(s0.mode, MaglevState.MODE_HOLD)
        cycles = []
        for s in b.states():
            cycles.append(s.cycle)
            if len(cycles) == 5:
                break
        self.assertEqual(cycles, sorted(set(cycles)))
        self.assertGreater(cycles[0], s0.cycle - 1)
        with self.assertRaises(BenchError):
            b.inject_fault(no_such_field=1)
        b.move_to([0, 0, 0, 0, 0, 0])

    def test_2_release_always_holds_again(self):
        b = self.bench
        for exc in (RuntimeError("the script failed"), KeyboardInterrupt()):
            with self.assertRaises(type(exc)):
                with b.release("z", lease_s=3.0) as said:
                    self.assertIn("released: z for 3 s", said)
                    self.watch.wait(lambda m: list(m.released_axes) == ["z"], 2.0, "z released")
                    time.sleep(1.5)  # (past half the lease: renewed meanwhile)
                    raise exc
            m = self.watch.wait(lambda m: not m.released_axes, 1.0, "every axis held")
            self.assertEqual((m.mode, m.faults), (MaglevState.MODE_HOLD, 0))
        # renewed beyond its first lease: released 4 s on a 1.5 s lease
        with b.release(["z"], lease_s=1.5):
            # (the state topic shows it a state period after the loop took it)
            self.watch.wait(lambda m: list(m.released_axes) == ["z"], 1.0, "z released")
            t0 = time.monotonic()
            while time.monotonic() - t0 < 4.0:
                self.assertEqual(list(self.watch.get().released_axes), ["z"])
                time.sleep(0.05)
        self.assertEqual(self.watch.wait(lambda m: not m.released_axes, 1.0, "held").releases_expired, 0)
        with self.assertRaises(BenchError) as e:
            with b.release("yaw"):
                pass
        self.assertIn("yaw is not passively stable", str(e.exception))
        with self.assertRaises(BenchError):
            with b.release("twist"):
                pass
        b.move_to([0, 0, 0, 0, 0, 0])

    def test_2b_a_ctrl_c_at_any_moment_of_a_release_holds_again(self):
        # a script in a release block of a 30 s lease, interrupted at delays that sweep
        # through the release's call, its start and its block (and twice, 3 ms apart):
        # every axis held again by the script itself, well before the lease could
        script = (
            "import signal, sys, threading, time\n"
            "from maglev_bench import Bench\n"
            "b = Bench(); b.state()\n"
            "d, twice = float(sys.argv[1]), sys.argv[2] == '2'\n"
            "def poke():\n"
            "    time.sleep(d); signal.pthread_kill(threading.main_thread().ident, 2)\n"
            "    if twice:\n"
            "        time.sleep(0.003); signal.pthread_kill(threading.main_thread().ident, 2)\n"
            "threading.Thread(target=poke, daemon=True).start()\n"
            "try:\n"
            "    with b.release('z', lease_s=30.0):\n"
            "        time.sleep(2.0)\n"
            "except KeyboardInterrupt:\n"
            "    print('interrupted')\n")
        for d, twice in ((0.0, 1), (0.002, 1), (0.005, 1), (0.008, 1), (0.012, 1), (0.02, 1),
                         (0.05, 1), (0.3, 1), (0.005, 2), (0.3, 2)):
            p = subprocess.run([sys.executable, "-c", script, str(d), str(twice)],
                               capture_output=True, text=True, timeout=60)
            m = self.watch.wait(lambda m: True, 1.0, "a state")
            time.sleep(0.1)  # (a state period)
            m = self.watch.get()
            self.assertEqual(list(m.released_axes), [],
                             "interrupted after %g s (%d): %s" % (d, twice, p.stdout + p.stderr))
            self.assertEqual((m.mode, m.faults), (MaglevState.MODE_HOLD, 0))
        self.assertEqual(self.watch.get().releases_expired, 0)
        self.bench.move_to([0, 0, 0, 0, 0, 0])

    def test_3_recording_always_stops(self):
        b = self.bench
        with self.assertRaises(ZeroDivisionError):
            with b.recording("client-test-%d.rec" % os.getpid()) as path:
                time.sleep(0.5)
                1 / 0
        st = b.last_recording
        self.assertTrue(st.success, st.message)
        self.assertEqual(st.path, path)
        self.assertGreater(st.samples, 500)  # 0.5 s at 2 kHz, and more
        # stopped: another starts
        with b.recording() as p2:
            pass
        for p in (path, p2):
            os.remove(p)

    def test_4_the_user_guides_example_runs_as_shown(self):
        with open(os.path.join(TOP, "docs", "user-guide.md")) as f:
            guide = f.read()
        m = re.search(r"<!-- example: docs/examples/step_response.py -->\n```python\n(.*?)```",
                      guide, re.S)
        self.assertIsNotNone(m, "the guide shows the example")
        with open(EXAMPLE) as f:
            self.assertEqual(m.group(1), f.read(), "the guide's code is the file's")
        out = tempfile.mkdtemp(prefix="maglev_example_")
        self.addCleanup(shutil.rmtree, out, True)
        p = subprocess.run([sys.executable, EXAMPLE, out], capture_output=True, text=True,
                           timeout=120)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        self.assertIn("z: 0.3 mm step, within 1 um after", p.stdout)
        self.assertGreater(os.path.getsize(os.path.join(out, "step-z.png")), 5000)
        # the CSV against what was asked: the reference from 0 to 0.3 mm, the estimate
        # following it there
        with open(os.path.join(out, "step-z.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertGreater(len(rows), 400)
        ref = [float(r["ref_z_m"]) for r in rows]
        z = [float(r["pose_z_m"]) for r in rows]
        self.assertLess(abs(ref[0]), 1e-7)
        self.assertLess(abs(ref[-1] - 3e-4), 1e-9)
        self.assertLess(abs(z[-1] - 3e-4), 2e-6)
        self.assertLess(max(z), 3e-4 * 1.05, "an overshoot of under 5 %")
        self.watch.wait(lambda m: abs(m.pose.position.z) < 2e-6, 5.0, "back at the origin")


if __name__ == "__main__":
    rospy.init_node("test_python_client", anonymous=True)
    rostest.rosrun("maglev_bench", "bench_python_client", PythonClientTest)
