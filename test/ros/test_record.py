#!/usr/bin/env python3
"""rostest: the full-rate recorder. A recording started by the launch argument runs from the
start; one started by the service over a 10 s hold has one sample per loop cycle (the
sample count equals the cycles it covers, none dropped: the loop's cycle counter, not
wall time, is the reference), and maglev_rec2csv turns it into
a CSV with one row per cycle and named columns."""
import csv
import os
import subprocess
import sys
import time
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState  # noqa: E402
from maglev_bench.srv import RecordStart, RecordStop  # noqa: E402

SERVICE = "maglev_rostest_record_service_%d.rec" % os.getpid()


def srv(name, typ):
    rospy.wait_for_service("/maglev/record/" + name, 20.0)
    return rospy.ServiceProxy("/maglev/record/" + name, typ)


def to_csv(rec, out):
    r = subprocess.run(["rosrun", "maglev_bench", "maglev_rec2csv", rec, out],
                       capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        raise AssertionError("maglev_rec2csv failed: " + r.stderr)
    return r.stderr


class RecordTest(unittest.TestCase):
    def test_launch_argument_then_a_10_s_recording_by_service(self):
        watch = u.StateWatch()
        start, stop = srv("start", RecordStart), srv("stop", RecordStop)
        DIR = rospy.get_param("/maglev/maglev_node/record_dir")
        LAUNCHED = os.path.join(DIR, rospy.get_param("/maglev/maglev_node/record_path"))
        u.wait_for_hold(watch)

        # the launch argument's recording runs: a second one is refused with its path
        r = start("")
        self.assertFalse(r.success)
        self.assertIn("already recording to " + LAUNCHED, r.message)
        r = stop()
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.path, LAUNCHED)
        self.assertLess(r.first_cycle, 2000 * 5, "recorded from the start")
        self.assertEqual(r.samples, r.last_cycle - r.first_cycle + 1, r.message)
        self.assertEqual(r.dropped, 0)
        self.assertEqual(os.path.getsize(LAUNCHED) % 8, 0)
        r = stop()
        self.assertFalse(r.success)
        self.assertIn("not recording", r.message)

        # files only inside the record directory: never outside it, through "..", over a
        # file or through a symlink; a refused start names no path
        os.symlink("/etc", os.path.join(DIR, "to_etc"))
        for name, why in (("/nonexistent-dir/x.rec", "outside the record directory"),
                          ("/etc/maglev_rostest_never", "outside the record directory"),
                          ("../maglev_rostest_never.rec", "'..' are not file names"),
                          ("to_etc/maglev_rostest_never", "symlinks are not followed")):
            bad = start(name)
            self.assertFalse(bad.success, name)
            self.assertIn(why, bad.message)
            self.assertEqual(bad.path, "")
        for p in ("/etc/maglev_rostest_never", os.path.join(os.path.dirname(DIR),
                  "maglev_rostest_never.rec")):
            self.assertFalse(os.path.exists(p), p)
        os.remove(os.path.join(DIR, "to_etc"))

        c0 = watch.get().cycle
        r = start(SERVICE)
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.path, os.path.join(DIR, SERVICE))
        SERVICE_PATH = r.path
        time.sleep(10.0)
        r = stop()
        c1 = watch.get().cycle
        self.assertTrue(r.success, r.message)
        rospy.loginfo("recorded: %s", r.message)
        # one sample per cycle: the count equals the cycles covered, nothing dropped
        self.assertEqual(r.dropped, 0, r.message)
        self.assertEqual(r.write_errors, 0, r.message)
        self.assertEqual(r.samples, r.last_cycle - r.first_cycle + 1, r.message)
        # within the cycles the state showed before the start and after the stop, short
        # of them by no more than the two service calls took (cycles, not wall time: an
        # overrun skips cycles, it does not lose samples)
        self.assertGreaterEqual(r.first_cycle, c0)
        self.assertLessEqual(r.last_cycle, c1 + 2000)
        self.assertGreater(r.samples, c1 - c0 - 2000, "c0 %d c1 %d: %s" % (c0, c1, r.message))
        self.assertGreater(r.samples, 5.0 * 2000, r.message)

        out = SERVICE_PATH + ".csv"
        summary = to_csv(SERVICE_PATH, out)
        self.assertIn("%d samples" % r.samples, summary)
        self.assertIn("0 cycles without a sample", summary)
        names = watch.get().sensor_names
        coils = watch.get().coil_names
        with open(out) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), r.samples)
        cols = rows[0].keys()
        for want in ["cycle", "t_s", "mode", "pose_z_m", "ref_yaw_rad", "truth_x_m",
                     "vel_z_m_s", "wake_latency_s", "%s_m" % names[0],
                     "current_%s_a" % coils[0], "measured_%s_a" % coils[-1],
                     "temperature_%s_c" % coils[0], "truth_temperature_%s_c" % coils[-1]]:
            self.assertIn(want, cols)
        # each winding's estimate beside the simulated rig's own (its thermal truth)
        for c in coils:
            est = [float(x["temperature_%s_c" % c]) for x in rows]
            tru = [float(x["truth_temperature_%s_c" % c]) for x in rows]
            self.assertLess(max(abs(a - b) for a, b in zip(est, tru)), 0.05, c)
            self.assertTrue(20.0 < min(tru) and max(tru) < 130.0, c)
        cycles = [int(x["cycle"]) for x in rows]
        self.assertEqual(cycles, list(range(r.first_cycle, r.last_cycle + 1)))
        self.assertTrue(all(x["mode"] == "hold" for x in rows))
        self.assertLess(max(abs(float(x["pose_z_m"])) for x in rows), 5e-6)
        dt = float(rows[1]["t_s"]) - float(rows[0]["t_s"])
        self.assertAlmostEqual(dt, 1.0 / 2000, delta=1e-9)
        self.assertEqual(watch.get().mode, MaglevState.MODE_HOLD)
        r = start(SERVICE)  # never over an existing file
        self.assertFalse(r.success)
        self.assertIn("File exists", r.message)
        for p in (LAUNCHED, SERVICE_PATH, out):
            os.remove(p)

    def test_z_a_full_disk_is_told_truthfully(self):
        """A 2 MB tmpfs as a subdirectory of the record directory (root only: mount):
        record/stop's samples are the whole samples the file holds, the rest are write
        errors, and the file ends on a whole sample."""
        if os.geteuid() != 0:
            self.skipTest("mounting a tmpfs needs root")
        watch = u.StateWatch()
        u.wait_for_hold(watch)
        start, stop = srv("start", RecordStart), srv("stop", RecordStop)
        stop()  # the launch argument's recording, if it still runs
        DIR = rospy.get_param("/maglev/maglev_node/record_dir")
        small = os.path.join(DIR, "small_%d" % os.getpid())
        os.makedirs(small)
        subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", small], check=True)
        try:
            r = start(os.path.join(os.path.basename(small), "full.rec"))
            self.assertTrue(r.success, r.message)
            time.sleep(3.0)  # 1.4 MB/s: full after about 1.4 s
            r = stop()
            rospy.loginfo("on a 2 MB tmpfs: %s", r.message)
            print("on a 2 MB tmpfs: %s" % r.message, flush=True)
            self.assertGreater(r.write_errors, 0, r.message)
            self.assertGreater(r.samples, 1000, r.message)
            # the file is the header and exactly `samples` whole samples
            summary = subprocess.run(["rosrun", "maglev_bench", "maglev_rec2csv", r.path, "-"],
                                     capture_output=True, text=True, timeout=120).stderr
            self.assertIn("%d samples" % r.samples, summary)
            self.assertNotIn("truncated", summary)
        finally:
            subprocess.run(["umount", small])
            os.rmdir(small)


if __name__ == "__main__":
    rospy.init_node("test_record")
    rostest.rosrun("maglev_bench", "test_record", RecordTest)
