#!/usr/bin/env python3
"""rostest: /diagnostics from the bench (diagnostic_updater) against the simulated rig: the
five statuses with their values, and their levels as faults are injected through
/maglev/sim/inject_fault: one sensor silent (WARN, the hold goes on), three silent (ERROR,
sensor fault, landing), cleared and reset (OK again)."""
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from std_srvs.srv import Trigger

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState  # noqa: E402
from maglev_bench.srv import InjectFault  # noqa: E402

TASKS = ("loop", "backend", "coils", "sensors", "controller")
LEVEL = {DiagnosticStatus.OK: "OK", DiagnosticStatus.WARN: "WARN",
         DiagnosticStatus.ERROR: "ERROR", DiagnosticStatus.STALE: "STALE"}


class DiagWatch:
    """The latest status of each of the bench's tasks, by task name."""

    def __init__(self):
        self.lock = threading.Lock()
        self.latest = {}
        self.sub = rospy.Subscriber("/diagnostics", DiagnosticArray, self._cb, queue_size=20)

    def _cb(self, msg):
        with self.lock:
            for st in msg.status:
                for t in TASKS:
                    if st.name.endswith(": " + t):
                        self.latest[t] = (time.monotonic(), st)

    def after(self, t0):
        with self.lock:
            return {k: st for k, (t, st) in self.latest.items() if t > t0}

    def wait(self, pred, timeout_s, what):
        """Wait for a published set of statuses (all newer than the call) that satisfies pred."""
        t0 = time.monotonic()
        end = t0 + timeout_s
        while time.monotonic() < end:
            got = self.after(t0)
            if len(got) == len(TASKS) and pred(got):
                return got
            time.sleep(0.05)
        raise AssertionError("timed out waiting for %s; last: %s" % (what, describe(
            self.after(0))))


def describe(sts):
    return "; ".join("%s %s '%s'" % (k, LEVEL.get(st.level, st.level), st.message)
                     for k, st in sorted(sts.items()))


def values(st):
    return {kv.key: kv.value for kv in st.values}


def inject(mask):
    rospy.wait_for_service("/maglev/sim/inject_fault", 20.0)
    return rospy.ServiceProxy("/maglev/sim/inject_fault", InjectFault)(silent_sensor_mask=mask)


def call(name):
    rospy.wait_for_service("/maglev/" + name, 20.0)
    return rospy.ServiceProxy("/maglev/" + name, Trigger)()


class DiagnosticsTest(unittest.TestCase):
    def test_statuses_and_levels_through_injected_faults(self):
        watch = u.StateWatch()
        diag = DiagWatch()
        state = u.wait_for_hold(watch, settle_s=1.0)
        names = list(state.sensor_names)

        ok = lambda s: all(s[t].level == DiagnosticStatus.OK for t in TASKS if t != "loop")
        # the loop's level depends on this machine's scheduling: a shared VM can take the
        # CPU away for a tenth of a second (CI once saw one period at 1785 Hz, ERROR below
        # 1800), so a period without ERROR is waited for, not demanded of the first one;
        # a loop that stays below 90 % of its rate still fails here
        got = diag.wait(lambda s: ok(s) and s["loop"].level != DiagnosticStatus.ERROR, 15.0,
                        "OK while holding, the loop not ERROR")
        self.assertNotEqual(got["loop"].level, DiagnosticStatus.ERROR, describe(got))
        lv = values(got["loop"])
        self.assertEqual(float(lv["configured rate (Hz)"]), 2000.0)
        self.assertGreater(float(lv["rate (Hz)"]), 0.0)  # measured: this machine's
        self.assertIn("overruns in the last period", lv)
        self.assertEqual(got["controller"].message, "hold")
        self.assertEqual(got["sensors"].message, "all 8 sensors used")
        self.assertIn("simulated rig", got["backend"].message)
        self.assertEqual(got["backend"].hardware_id, "maglev_bench/sim")
        cv = values(got["coils"])
        self.assertEqual(len([k for k in cv if k.endswith(" setpoint (A)")]), 14)
        # the windings' heat: the core's estimate and the simulated truth for each coil,
        # the hottest named; the state carries the estimate. Started at rig/winding/start_c
        # (25 C), a few seconds of hold warm the levitating coils by a fraction of a kelvin
        # (51 J/K at 4 W) and the centering ones (about 0 A) not at all
        est = [k for k in cv if k.endswith(" winding temperature (C, estimated)")]
        self.assertEqual(len(est), 14)
        for k in est:
            t_est = float(cv[k])
            t_truth = float(cv[k.replace("estimated", "simulated truth")])
            self.assertTrue(24.99 <= t_est < 30.0, "%s: %s" % (k, t_est))
            self.assertAlmostEqual(t_est, t_truth, delta=0.05)
        self.assertIn("coil_levitating_", cv["hottest winding"])
        s = watch.get()
        self.assertEqual(len(s.coil_temperature_c), 14)
        self.assertEqual(s.coil_temperature_land_c, 120.0)
        lev = [t for n, t in zip(s.coil_names, s.coil_temperature_c) if "levitating" in n]
        self.assertTrue(all(25.0 < t < 30.0 for t in lev), lev)
        sv = values(got["sensors"])
        for n in names:
            self.assertEqual(sv[n + " state"], "used")
            self.assertAlmostEqual(float(sv[n + " gap (mm)"]), 1.5, delta=1.0)

        r = inject(1 << 20)
        self.assertFalse(r.success)
        self.assertIn("the rig does not have (it has 8)", r.message)

        # one sensor silent: left out with a warning, the hold goes on
        r = inject(0x1)
        self.assertTrue(r.success, r.message)
        self.assertIn(names[0], r.message)
        got = diag.wait(lambda s: s["sensors"].level == DiagnosticStatus.WARN, 10.0,
                        "sensors WARN")
        self.assertIn(names[0], got["sensors"].message)
        self.assertIn("7 of 8 used", got["sensors"].message)
        self.assertEqual(values(got["sensors"])[names[0] + " state"], "no reading")
        self.assertEqual(got["controller"].level, DiagnosticStatus.OK, describe(got))
        self.assertEqual(watch.get().mode, MaglevState.MODE_HOLD)

        # three: the pose is lost, the sensor fault latches, the bench lands
        self.assertTrue(inject(0x7).success)
        got = diag.wait(lambda s: s["controller"].level == DiagnosticStatus.ERROR, 10.0,
                        "controller ERROR")
        self.assertIn("sensor", got["controller"].message)
        self.assertIn("reset", got["controller"].message)
        watch.wait(lambda m: m.mode == MaglevState.MODE_IDLE, 20.0, "landed")
        got = diag.wait(lambda s: s["sensors"].level == DiagnosticStatus.ERROR, 10.0,
                        "sensors ERROR")
        self.assertIn("sensor fault latched", got["sensors"].message)

        # cleared and reset: OK again, and it lifts off
        self.assertTrue(inject(0).success)
        time.sleep(0.2)
        r = call("reset")
        self.assertTrue(r.success, r.message)
        self.assertTrue(call("levitate").success)
        u.wait_for_hold(watch)
        got = diag.wait(ok, 15.0, "OK after the reset")
        self.assertEqual(got["controller"].message, "hold")


if __name__ == "__main__":
    rospy.init_node("test_diagnostics")
    rostest.rosrun("maglev_bench", "test_diagnostics", DiagnosticsTest)
