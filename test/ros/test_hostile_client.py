#!/usr/bin/env python3
"""rostest: what a hostile or careless client can send does not stall, hijack or fool the
bench. tf and the state go on at their rates (no gap between tf stamps beyond five periods)
during a flood of goals with 4 MB frame ids and during a service call that waits half a
second; those goals are refused by their length, not looked up. Another node registering
the bench's own services (/maglev/estop, /maglev/reset) is reported as an ERROR on
/diagnostics naming the service, and the bench registers them again: when that node leaves,
the services are still the bench's. A goal stamped at a time tf has no transform for is
transformed with the latest one, and the MoveTo result says so. estop answers at once
through a flood of MoveTo goals that each wait for their transform on the main queue."""
import os
import sys
import threading
import time
import unittest

import actionlib
import rosgraph
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from std_srvs.srv import Trigger, TriggerResponse
from tf2_msgs.msg import TFMessage

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402
from maglev_bench.msg import MaglevState, MoveToAction, MoveToActionGoal, MoveToGoal  # noqa: E402
from maglev_bench.srv import InjectFault, InjectFaultRequest  # noqa: E402

TF_PERIOD_S = 0.01    # bench.launch: tf_rate_hz 100
STATE_PERIOD_S = 0.02  # state_rate_hz 50


class StampWatch:
    """Stamps of the platform's transform on /tf and receipt times of the state."""

    def __init__(self):
        self.lock = threading.Lock()
        self.tf, self.state = [], []
        rospy.Subscriber("/tf", TFMessage, self._tf, queue_size=200)
        rospy.Subscriber("/maglev/state", MaglevState, self._state, queue_size=200)

    def _tf(self, msg):
        for t in msg.transforms:
            if t.child_frame_id == "maglev_platform":
                with self.lock:
                    self.tf.append(t.header.stamp.to_sec())

    def _state(self, msg):
        with self.lock:
            self.state.append(time.monotonic())

    def gaps_during(self, fn):
        """The largest gap between tf stamps and between state messages while fn runs
        (from just before to just after), and fn's result and duration."""
        with self.lock:
            n_tf, n_st = len(self.tf), len(self.state)
        t0 = time.monotonic()
        r = fn()
        dur = time.monotonic() - t0
        time.sleep(0.2)  # the messages in flight
        with self.lock:
            tf, st = self.tf[max(n_tf - 1, 0):], self.state[max(n_st - 1, 0):]
        gap = lambda xs: max((b - a for a, b in zip(xs, xs[1:])), default=float("inf"))
        return gap(tf), gap(st), r, dur


def call(name, typ=Trigger, *a):
    rospy.wait_for_service(name, 20)
    return rospy.ServiceProxy(name, typ)(*a)


class HostileClientTest(unittest.TestCase):
    def test_1_tf_and_state_go_on_through_floods_and_waiting_services(self):
        watch = u.StateWatch()
        stamps = StampWatch()
        u.wait_for_hold(watch, settle_s=0.5)
        pub = u.goal_publisher()
        rejected0 = watch.get().goals_rejected

        def flood():
            for _ in range(10):
                g = u.make_goal("f" * (4 << 20), x=1e-4)
                pub.publish(g)
            watch.wait(lambda m: m.goals_rejected >= rejected0 + 10, 60.0, "10 rejections")

        tf_gap, st_gap, _, dur = stamps.gaps_during(flood)
        print("10 goals with 4 MB frame ids: %.2f s; largest gaps: tf %.1f ms, state %.1f ms"
              % (dur, tf_gap * 1e3, st_gap * 1e3), flush=True)
        self.assertLessEqual(tf_gap, 5 * TF_PERIOD_S)
        self.assertLessEqual(st_gap, 5 * STATE_PERIOD_S)
        self.assertEqual(watch.get().mode, MaglevState.MODE_HOLD)

        # a service call that waits its full half second: a lift-off the loop refuses (the
        # sensors silenced while landed: no pose)
        self.assertTrue(call("/maglev/land").success)
        watch.wait(lambda m: m.mode == MaglevState.MODE_IDLE, 30.0, "landed")
        self.assertTrue(call("/maglev/sim/inject_fault", InjectFault,
                             InjectFaultRequest(silent_sensor_mask=0xff)).success)
        time.sleep(0.3)
        tf_gap, st_gap, r, dur = stamps.gaps_during(lambda: call("/maglev/levitate"))
        print("levitate refused after %.2f s (%s); largest gaps: tf %.1f ms, state %.1f ms"
              % (dur, r.message, tf_gap * 1e3, st_gap * 1e3), flush=True)
        self.assertFalse(r.success)
        self.assertGreaterEqual(dur, 0.45)
        self.assertLessEqual(tf_gap, 5 * TF_PERIOD_S)
        self.assertLessEqual(st_gap, 5 * STATE_PERIOD_S)
        self.assertTrue(call("/maglev/sim/inject_fault", InjectFault,
                             InjectFaultRequest()).success)
        time.sleep(0.3)
        self.assertTrue(call("/maglev/levitate").success)
        u.wait_for_hold(watch, settle_s=0.3)

    def test_2_the_bench_takes_its_service_names_back(self):
        diag = {}
        lock = threading.Lock()

        def on_diag(msg):
            for st in msg.status:
                if st.name.endswith(": ros names"):
                    with lock:
                        diag["names"] = (time.monotonic(), st)
        rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag, queue_size=20)
        master = rosgraph.Master("/test_hostile_client")
        bench = master.lookupService("/maglev/reset")
        # another node's services under the bench's names
        fake = [rospy.Service(n, Trigger, lambda req: TriggerResponse(True, "impostor"))
                for n in ("/maglev/estop", "/maglev/reset")]
        t0 = time.monotonic()
        st = None
        while time.monotonic() < t0 + 10.0:
            with lock:
                got = diag.get("names")
            if got and got[0] > t0 and got[1].level == DiagnosticStatus.ERROR:
                st = got[1]
                break
            time.sleep(0.05)
        self.assertIsNotNone(st, "no ERROR on /diagnostics for the taken services")
        print("diagnostics: %s" % st.message, flush=True)
        self.assertIn("/maglev/estop", st.message)
        self.assertIn("/maglev/reset", st.message)
        # registered again: the master maps them to the bench
        end = time.monotonic() + 5.0
        while time.monotonic() < end and master.lookupService("/maglev/reset") != bench:
            time.sleep(0.05)
        self.assertEqual(master.lookupService("/maglev/reset"), bench)
        self.assertEqual(master.lookupService("/maglev/estop"), bench)
        # the other node leaves: the names stay the bench's, and the bench answers
        for s in fake:
            s.shutdown("the test is done impersonating")
        time.sleep(1.5)
        self.assertEqual(master.lookupService("/maglev/estop"), bench)
        r = call("/maglev/reset")
        self.assertNotEqual(r.message, "impostor")
        self.assertIn("no latched fault", r.message)

    def test_3_a_goal_at_a_stamp_tf_cannot_give_uses_the_latest(self):
        watch = u.StateWatch()
        u.wait_for_hold(watch, settle_s=0.3)
        mv = actionlib.SimpleActionClient("/maglev/move_to", MoveToAction)
        self.assertTrue(mv.wait_for_server(rospy.Duration(30)))
        g = MoveToGoal()
        # a frame of the URDF (static, from robot_state_publisher) at a stamp an hour ago
        g.target = u.make_goal("maglev_platform", x=0.0)
        g.target.header.stamp = rospy.Time.now() - rospy.Duration(3600.0)
        mv.send_goal(g)
        self.assertTrue(mv.wait_for_result(rospy.Duration(20)))
        r = mv.get_result()
        print("MoveTo at an old stamp: %s" % r.message, flush=True)
        self.assertIn("the latest one was used", r.message)

    def test_4_estop_answers_at_once_through_a_flood_of_move_goals(self):
        """Each MoveTo goal stamped an hour ahead waits goal_tf_timeout_s (0.05 s) for its
        transform on the main queue; 200 of them a second keep that queue full. estop has
        a queue of its own: it answers within 0.3 s (the loop takes it in a cycle), and the
        e-stop is latched."""
        watch = u.StateWatch()
        u.wait_for_hold(watch, settle_s=0.3)
        mv = actionlib.SimpleActionClient("/maglev/move_to", MoveToAction)
        self.assertTrue(mv.wait_for_server(rospy.Duration(30)))
        rospy.wait_for_service("/maglev/estop", 20)
        estop = rospy.ServiceProxy("/maglev/estop", Trigger)
        pub = rospy.Publisher("/maglev/move_to/goal", MoveToActionGoal, queue_size=1000)
        end = time.monotonic() + 10.0
        while pub.get_num_connections() == 0 and time.monotonic() < end:
            time.sleep(0.02)
        stop = threading.Event()
        sent = [0]

        def flood():
            while not stop.is_set():
                g = MoveToActionGoal()
                g.header.stamp = rospy.Time.now()
                g.goal_id.stamp = g.header.stamp
                g.goal_id.id = "flood-%d" % sent[0]
                g.goal.target = u.make_goal("maglev_platform", x=1e-5)
                g.goal.target.header.stamp = rospy.Time.now() + rospy.Duration(3600.0)
                pub.publish(g)
                sent[0] += 1
                time.sleep(0.005)
        th = threading.Thread(target=flood)
        th.start()
        try:
            time.sleep(1.5)  # the main queue is full by now
            t0 = time.monotonic()
            r = estop()
            dur = time.monotonic() - t0
        finally:
            stop.set()
            th.join()
        print("estop during a flood of %d MoveTo goals: answered in %.1f ms (%s)"
              % (sent[0], dur * 1e3, r.message), flush=True)
        self.assertTrue(r.success, r.message)
        self.assertLess(dur, 0.3)
        m = watch.wait(lambda m: m.faults & MaglevState.FAULT_ESTOP, 5.0, "the e-stop latched")
        self.assertTrue(m.faults & MaglevState.FAULT_ESTOP)


if __name__ == "__main__":
    rospy.init_node("test_hostile_client")
    rostest.rosrun("maglev_bench", "test_hostile_client", HostileClientTest)
