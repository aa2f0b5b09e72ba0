"""A rospy client of one running maglev bench (its namespace, /maglev by default): the
services, the MoveTo action, the state, the recorder and the free-vibration release, as
calls that either do what they say or raise BenchError with the bench's reason.

Ctrl-C and SIGTERM: a Bench made in the main thread handles both itself. Each raises an
exception in the main thread (KeyboardInterrupt; Terminated, a KeyboardInterrupt, for
SIGTERM) while rospy is still up, so the context managers' exits (release: every axis held
again; recording: the file closed) can still call the bench. rospy's own handlers shut
rospy down first, after which no service can be called (the reason a script killed in a
release used to leave its axis free).
"""
import contextlib
import math
import queue
import signal
import threading
import time

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import Pose, PoseStamped
from std_srvs.srv import Trigger

from maglev_bench.msg import MaglevState, MoveToAction, MoveToGoal, MoveToResult
from maglev_bench.srv import (InjectFault, InjectFaultRequest, RecordStart, RecordStop,
                              Release)

AXES = ("x", "y", "z", "roll", "pitch", "yaw")  # REP 103; m, then rad

# MoveToResult's status codes by name (MoveTo.action)
_MOVE_STATUS = {getattr(MoveToResult, n): n for n in dir(MoveToResult)
                if n.isupper() and isinstance(getattr(MoveToResult, n), int)}


class BenchError(RuntimeError):
    """The bench refused a request or could not do it; the text says why."""


class MoveToError(BenchError):
    """A MoveTo that did not succeed. status: MoveToResult's code (INVALID_GOAL, TIMED_OUT,
    ...), status_name its name, result the MoveToResult (None if none came)."""

    def __init__(self, status, message, result=None):
        self.status = status
        self.status_name = _MOVE_STATUS.get(status, "UNKNOWN")
        self.result = result
        BenchError.__init__(self, "move_to %s: %s" % (self.status_name.lower(), message))


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP (a closed terminal), raised in the main thread like Ctrl-C's
    KeyboardInterrupt."""


def quaternion_from_rpy(roll, pitch, yaw):
    """(x, y, z, w) of the rotation Rz(yaw) Ry(pitch) Rx(roll) (REP 103's fixed-axis roll,
    pitch, yaw)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def rpy_from_quaternion(q):
    """(roll, pitch, yaw) of a quaternion (x, y, z, w), inverse of quaternion_from_rpy."""
    x, y, z, w = q
    return (math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
            math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x)))),
            math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def pose6(p):
    """x, y, z, roll, pitch, yaw of a geometry_msgs Pose."""
    o = p.orientation
    return [p.position.x, p.position.y, p.position.z] + list(
        rpy_from_quaternion((o.x, o.y, o.z, o.w)))


class Bench(object):
    """One bench, by its namespace. timeout_s: how long calls wait for the bench's services
    and state (wall time)."""

    def __init__(self, ns="/maglev", timeout_s=30.0, node_name="maglev_client"):
        if not rospy.core.is_initialized():
            rospy.init_node(node_name, anonymous=True, disable_signals=True)
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
                signal.signal(sig, _on_signal)
        ns = rospy.resolve_name(ns)
        self.ns = ns.rstrip("/") or ""
        self.timeout_s = float(timeout_s)
        self.last_recording = None  # the RecordStop answer of the last recording()
        self._cond = threading.Condition()
        self._state = None
        self._queues = []
        self._sub = rospy.Subscriber(self.ns + "/state", MaglevState, self._on_state,
                                     queue_size=100)
        self._move = None
        self._releasing = False

    # ---- the state ------------------------------------------------------------------

    def _on_state(self, m):
        with self._cond:
            self._state = m
            for q in self._queues:
                try:
                    q.put_nowait(m)
                except queue.Full:  # a reader that stopped reading: it misses some
                    pass
            self._cond.notify_all()

    def state(self, timeout_s=None):
        """The latest MaglevState (waits for the first, at most timeout_s)."""
        return self.wait_for(lambda m: True, timeout_s, "the bench's state")

    def states(self, timeout_s=None):
        """A generator of every state message from now on, in order (at the bench's
        state_rate_hz); raises BenchError when none comes for timeout_s."""
        q = queue.Queue(maxsize=10000)
        with self._cond:
            self._queues.append(q)
        try:
            while True:
                try:
                    yield q.get(timeout=self.timeout_s if timeout_s is None else timeout_s)
                except queue.Empty:
                    raise BenchError("no state from %s/state" % self.ns)
        finally:
            with self._cond:
                self._queues.remove(q)

    def wait_for(self, predicate, timeout_s=None, what="a state"):
        """The first state (the latest now, then each new one) for which predicate(state)
        holds; BenchError after timeout_s."""
        end = time.monotonic() + (self.timeout_s if timeout_s is None else timeout_s)
        with self._cond:
            while True:
                m = self._state
                if m is not None and predicate(m):
                    return m
                left = end - time.monotonic()
                if left <= 0:
                    raise BenchError("timed out waiting for %s (%s)" % (what, _summary(m)))
                self._cond.wait(min(left, 0.1))

    # ---- the services ---------------------------------------------------------------

    def _call(self, name, typ, *args):
        full = self.ns + "/" + name
        try:
            rospy.wait_for_service(full, self.timeout_s)
            return rospy.ServiceProxy(full, typ)(*args)
        except (rospy.ROSException, rospy.ServiceException) as e:
            raise BenchError("%s: %s" % (full, e))

    def _trigger(self, name):
        r = self._call(name, Trigger)
        if not r.success:
            raise BenchError("%s: %s" % (name, r.message))
        return r.message

    def levitate(self, wait=True, timeout_s=None):
        """Lift off; with wait, return the state once holding (BenchError if a fault
        latches or it lands instead)."""
        msg = self._trigger("levitate")
        if wait:
            m = self.wait_for(lambda m: m.mode == MaglevState.MODE_HOLD or m.faults != 0,
                              timeout_s, "the hold")
            if m.mode != MaglevState.MODE_HOLD:
                raise BenchError("levitate: %s" % _summary(m))
        return msg

    def land(self, wait=True, timeout_s=None):
        """Land; with wait, return once landed (coils off)."""
        msg = self._trigger("land")
        if wait:
            self.wait_for(lambda m: m.mode == MaglevState.MODE_IDLE, timeout_s, "the landing")
        return msg

    def estop(self):
        """Latch an e-stop: the bench lands (or switches off, landed) until reset()."""
        return self._trigger("estop")

    def reset(self):
        """Clear the latched faults (BenchError with what latched again, if anything)."""
        return self._trigger("reset")

    def inject_fault(self, **fields):
        """Inject faults into the simulated rig (InjectFault.srv's fields, e.g.
        silent_sensor_mask=1, sample_loss=0.1); with no fields, clear them all."""
        req = InjectFaultRequest()
        for k, v in fields.items():
            if k not in req.__slots__:
                raise BenchError("inject_fault: no field %r (of %s)" % (k, ", ".join(req.__slots__)))
            setattr(req, k, v)
        r = self._call("sim/inject_fault", InjectFault, req)
        if not r.success:
            raise BenchError("inject_fault: %s" % r.message)
        return r.message

    # ---- MoveTo ---------------------------------------------------------------------

    def move_to(self, pose, frame=None, tolerance=None, timeout_s=None, settle_s=0.0):
        """Move to pose and return the MoveToResult once there; MoveToError (status, the
        bench's reason) if not. pose: x, y, z (m), roll, pitch, yaw (rad) in frame (default:
        the bench's base frame), or a geometry_msgs Pose (in frame) or PoseStamped.
        tolerance: None for the bench's default, or (trans_m, rot_rad), or six numbers.
        timeout_s: the move's time limit (0/None: the bench's). Ctrl-C cancels the move
        (the reference stops where it is) and raises KeyboardInterrupt."""
        g = MoveToGoal()
        if isinstance(pose, PoseStamped):
            g.target = pose
        else:
            g.target.header.frame_id = frame or self.state().header.frame_id
            if isinstance(pose, Pose):
                g.target.pose = pose
            else:
                v = [float(x) for x in pose]
                if len(v) != 6:
                    raise BenchError("move_to: a pose is x y z roll pitch yaw, got %d numbers"
                                     % len(v))
                p = g.target.pose
                p.position.x, p.position.y, p.position.z = v[:3]
                (p.orientation.x, p.orientation.y, p.orientation.z,
                 p.orientation.w) = quaternion_from_rpy(*v[3:])
        if tolerance is not None:
            t = [float(x) for x in tolerance]
            if len(t) == 2:
                t = t[:1] * 3 + t[1:] * 3
            if len(t) != 6:
                raise BenchError("move_to: tolerance is (trans_m, rot_rad) or six numbers")
            g.tolerance = t
        g.time_limit_s = float(timeout_s or 0.0)
        g.settle_s = float(settle_s)
        if self._move is None:
            self._move = actionlib.SimpleActionClient(self.ns + "/move_to", MoveToAction)
        if not self._move.wait_for_server(rospy.Duration(self.timeout_s)):
            raise BenchError("no action server %s/move_to" % self.ns)
        self._move.send_goal(g)
        # (the bench ends the move by its time limit; this bound is for a bench gone away)
        wait_s = (g.time_limit_s or 60.0) + self.timeout_s
        try:
            end = time.monotonic() + wait_s
            while not self._move.wait_for_result(rospy.Duration(0.05)):
                if time.monotonic() > end:
                    self._move.cancel_goal()
                    raise MoveToError(MoveToResult.TIMED_OUT,
                                      "no result from the bench in %.0f s" % wait_s)
        except KeyboardInterrupt:
            self._move.cancel_goal()
            self._move.wait_for_result(rospy.Duration(2.0))
            raise
        r = self._move.get_result()
        if r is None:
            raise MoveToError(-1, "no result (%s)" % self._move.get_goal_status_text())
        if r.status != MoveToResult.SUCCEEDED:
            raise MoveToError(r.status, r.message, r)
        return r

    # ---- the recorder ---------------------------------------------------------------

    @contextlib.contextmanager
    def recording(self, name=""):
        """Record every cycle while the block runs; yields the file's absolute path (in
        the bench's record directory: name is a new file's name there, "" for a dated
        one). The recording is stopped however the block ends; its figures (samples,
        dropped) are then in last_recording."""
        d = _Deferral()
        d.begin()  # (a Ctrl-C now comes after the answer: a started recording is stopped)
        started = False
        try:
            r = self._call("record/start", RecordStart, name)
            if not r.success:
                raise BenchError("record/start: %s" % r.message)
            started = True
            d.end()
            yield r.path
        finally:
            d.begin()
            try:
                if started:
                    self.last_recording = self._call("record/stop", RecordStop)
            finally:
                d.end()

    # ---- the free-vibration release -------------------------------------------------

    @contextlib.contextmanager
    def release(self, axes, lease_s=5.0):
        """Leave axes (names of AXES) to the magnets alone while the block runs, then hold
        every axis again, however the block ends (an exception, Ctrl-C, SIGTERM). The
        release is a lease of lease_s (at most 60 s) that a thread renews every third of
        it: a script killed outright frees nothing for longer than lease_s."""
        axes = [axes] if isinstance(axes, str) else list(axes)
        for a in axes:
            if a not in AXES:
                raise BenchError("release: %r is not an axis (%s)" % (a, " ".join(AXES)))
        if self._releasing:
            raise BenchError("release: a release block of this Bench is running; one block "
                             "releases all the axes it needs (release(['z', 'roll']))")
        stop = threading.Event()
        renewal = {"error": None}

        def renew():
            proxy = rospy.ServiceProxy(self.ns + "/release", Release)
            while not stop.wait(lease_s / 3.0):
                try:  # (renew only: after a lease that ran out, nothing is freed again)
                    rr = proxy(axes, float(lease_s), True)
                    if not rr.success:
                        renewal["error"] = rr.message
                        return
                except (rospy.ROSException, rospy.ServiceException) as e:
                    renewal["error"] = str(e)  # (tried again: the lease outlasts a miss)

        d = _Deferral()
        d.begin()  # (a Ctrl-C now comes after the answer: what was released is held again)
        started = False
        t = None
        try:
            r = self._call("release", Release, axes, float(lease_s), False)
            if not r.success:
                raise BenchError("release: %s" % r.message)
            started = self._releasing = True
            t = threading.Thread(target=renew, name="maglev-release-lease", daemon=True)
            t.start()
            d.end()
            yield r.message
        finally:
            d.begin()
            try:
                if started:
                    self._hold_again(stop, t, lease_s)
            finally:
                self._releasing = False
                d.end()
        if renewal["error"]:
            raise BenchError("release: the lease was not renewed (%s): the axes were held "
                             "again before the block ended" % renewal["error"])

    def _hold_again(self, stop, t, lease_s):
        stop.set()
        if t is not None:
            t.join()
        last = None
        for _ in range(3):
            try:
                rr = self._call("release", Release, [], 0.0, False)
                if rr.success:
                    return
                last = rr.message
            except BenchError as e:
                last = str(e)
        raise BenchError("release: could not hold every axis again (%s); the lease ends in "
                         "at most %.0f s" % (last, lease_s))


def _summary(m):
    if m is None:
        return "no state yet"
    return "mode %s, faults %d, pose %s" % (
        m.mode_name, m.faults, " ".join("%.3g" % v for v in pose6(m.pose)))


class _Deferral(object):
    """Ctrl-C, SIGTERM and SIGHUP held back while a call that must finish runs (the release
    asked and its cleanup, a recording's start and stop): the handlers below note the
    signal, and end() raises it once the section is over. Our handlers run in the main
    thread, whatever thread the kernel delivered the signal to, so a flag is enough.
    begin() and end() of one Deferral pair up however often each is called."""
    depth = 0
    pending = None

    def __init__(self):
        self.held = False

    def begin(self):
        if not self.held:
            self.held = True
            _Deferral.depth += 1

    def end(self):
        if not self.held:
            return
        self.held = False
        _Deferral.depth -= 1
        if _Deferral.depth == 0 and _Deferral.pending is not None:
            exc, _Deferral.pending = _Deferral.pending, None
            raise exc()


def _on_signal(sig, frame):
    exc = KeyboardInterrupt if sig == signal.SIGINT else Terminated
    if _Deferral.depth:
        _Deferral.pending = _Deferral.pending or exc
        return
    raise exc()
