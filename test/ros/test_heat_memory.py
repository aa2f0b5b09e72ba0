#!/usr/bin/env python3
"""rostest: a restart remembers the coils' heat (coil_temp_file, app/heat_memory.h).

Every coil is written at 118 C, saved a moment ago (an over-temperature landing, then a
restart), and bench.launch is started with coil_temp_file pointing at it: the state shows
the estimate starting there (not at rig/winding/start_c's 25 C), auto_levitate's lift-off
is refused with the hottest coil named (the platform stays landed), and at shutdown the
file is saved again, still hot. Then the file is removed: the next start is from start_c
and lifts off, and the file is written anew while it runs.
"""
import os
import signal
import subprocess
import tempfile
import time
import unittest

import rospy
import rostest
from maglev_bench.msg import MaglevState

NS = "heat"


def coils_of(urdf_path):
    import re
    return sorted(set(re.findall(r'name="(coil_[a-z]+_[A-Za-z]+)"', open(urdf_path).read())))


class HeatMemoryTest(unittest.TestCase):
    def launch(self, path):
        p = subprocess.Popen(["roslaunch", "maglev_bench", "bench.launch", "ns:=" + NS,
                              "rviz:=false", "coil_temp_file:=" + path],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             start_new_session=True)
        msg = rospy.wait_for_message("/%s/state" % NS, MaglevState, timeout=60)
        return p, msg

    def stop(self, p):
        os.killpg(p.pid, signal.SIGINT)
        out, _ = p.communicate(timeout=60)
        return out

    def test_a_restart_starts_from_the_saved_heat(self):
        import rospkg
        pkg = rospkg.RosPack().get_path("maglev_bench")
        names = coils_of(os.path.join(pkg, "urdf/maglev.urdf"))
        path = os.path.join(tempfile.mkdtemp(), "coil-temperatures.txt")
        with open(path, "w") as f:
            f.write("maglev_bench coil temperatures 1\nsaved_unix_s %.3f\n" % time.time())
            for n in names:
                f.write("%s 118.0\n" % n)
        p, msg = self.launch(path)
        time.sleep(2.0)
        msg = rospy.wait_for_message("/%s/state" % NS, MaglevState, timeout=10)
        self.assertGreater(min(msg.coil_temperature_c), 116.0, msg.coil_temperature_c)
        self.assertEqual(msg.mode, MaglevState.MODE_IDLE)
        out = self.stop(p)
        self.assertIn("auto_levitate: not lifting off: coil_", out)
        self.assertIn("a lift-off waits until every coil is below 110 C", out)
        saved = [float(l.split()[1]) for l in open(path).read().splitlines()[2:]]
        self.assertEqual(len(saved), len(names))
        self.assertTrue(all(116.0 < t <= 118.0 for t in saved), saved)
        # no file: from start_c (25 C), a lift-off, and the file written while it runs
        os.remove(path)
        p, msg = self.launch(path)
        self.assertLess(max(msg.coil_temperature_c), 26.0)
        t_end = time.time() + 20.0
        while time.time() < t_end and msg.mode != MaglevState.MODE_HOLD:
            msg = rospy.wait_for_message("/%s/state" % NS, MaglevState, timeout=10)
        self.assertEqual(msg.mode, MaglevState.MODE_HOLD)
        self.assertTrue(os.path.exists(path))
        out = self.stop(p)
        saved = [float(l.split()[1]) for l in open(path).read().splitlines()[2:]]
        self.assertTrue(all(24.0 < t < 30.0 for t in saved), saved)
        os.remove(path)


if __name__ == "__main__":
    rospy.init_node("test_heat_memory", anonymous=True)
    rostest.rosrun("maglev_bench", "bench_heat_memory", HeatMemoryTest)
