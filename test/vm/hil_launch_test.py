#!/usr/bin/env python3
"""The ROS side of the CAN path on a real kernel CAN stack (vcan0): launch/hil.launch (the
node on the socketcan backend and maglev_rig_emulator) levitates, lands and levitates on
service calls; a bus-off error frame latches a backend fault and lands the platform; the
/maglev/reset service re-opens the CAN socket without restarting the node, and it
levitates again; launch/rig.launch on a missing or a down interface stops at start-up with
the reason, having sent nothing.

  hil_launch_test.py CASE WORKSPACE      (CASE: hil_launch | rig_launch_bad_interface)

Runs as root where vcan0 is up (./maglev test: in the qemu guest), with the catkin
workspace built (build/.ws). Settings for the emulated guest as in hil_test.py.
"""
import os
import re
import socket
import subprocess
import sys
import time

failures = []
PORT = 11411


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        failures.append(what)


def ros_env(ws):
    out = subprocess.run(["bash", "-c", "source %s/devel/setup.bash >/dev/null && env -0" % ws],
                         capture_output=True, check=True).stdout
    env = dict(kv.split("=", 1) for kv in out.decode().split("\0") if "=" in kv)
    env.update(ROS_MASTER_URI="http://localhost:%d" % PORT, ROS_HOSTNAME="localhost",
               ROS_HOME="/tmp/ros_home", ROS_LOG_DIR="/tmp/ros_log")
    os.environ.update(env)
    sys.path[:0] = [p for p in env.get("PYTHONPATH", "").split(":") if p]
    return env


def master(env):
    p = subprocess.Popen(["rosmaster", "--core", "-p", str(PORT)], env=env,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(600):  # the guest needs 10-20 s
        try:
            socket.create_connection(("localhost", PORT), 0.5).close()
            return p
        except OSError:
            time.sleep(0.2)
    raise SystemExit("rosmaster did not come up")


GUEST = ["plant:=paper", "loop_rate_hz:=500", "rt_priority:=60", "sensor_timeout_exchanges:=50",
         "amp_timeout_s:=0.2",
         "auto_levitate:=false",
         # the emulator above the loop, as in hil_test.py
         "emulator_prefix:=chrt -f " + os.environ.get("HIL_EMU_PRIORITY", "70"),
         "emulator_args:=--tick-hz 1000 --sim-rate-hz 2000 --watchdog-s 0.1 --max-catchup-s 0.004"
         + ("" if os.environ.get("HIL_REALTIME") == "1" else " --lockstep-s 0.002")]


T0 = time.monotonic()


def case_hil_launch(env):
    import rospy
    from std_srvs.srv import Trigger
    from maglev_bench.msg import MaglevState

    launch = subprocess.Popen(["roslaunch", "maglev_bench", "hil.launch"] + GUEST, env=env,
                              stdout=open("/tmp/hil_launch.log", "w"), stderr=subprocess.STDOUT)
    try:
        rospy.init_node("hil_launch_test", anonymous=True)
        last = {"burst": 0, "per_s": 0, "hist": []}

        def on_state(m):
            # missed deadlines between two state messages (a stall) and over the last
            # second (a starvation): hil_test.py, STALL_OVERRUNS and STARVED_PER_S
            now = time.monotonic()
            if "m" in last:
                last["burst"] = max(last["burst"], m.loop_overruns - last["m"].loop_overruns)
            h = last["hist"]
            h.append((now, m.loop_overruns))
            while h and now - h[0][0] > 1.0:
                h.pop(0)
            last["per_s"] = max(last["per_s"], m.loop_overruns - h[0][1])
            last["m"] = m
        rospy.Subscriber("/maglev/state", MaglevState, on_state)

        def state():
            m = last.get("m")
            return "no state" if m is None else (
                "mode %d, faults 0x%x, backend faults 0x%x, overruns %d, wake latency max %.1f ms"
                % (m.mode, m.faults, m.backend_faults, m.loop_overruns,
                   1e3 * m.loop_wake_latency_max_s))

        def wait_for(pred, timeout, what, quiet=False):
            t0 = time.monotonic()
            while time.monotonic() - t0 < timeout:
                m = last.get("m")
                if m is not None and pred(m):
                    check(True, what + " (%.1f s)" % (time.monotonic() - t0))
                    return m
                time.sleep(0.1)
            if not quiet:
                check(False, what + " (timed out after %.0f s; %s)" % (timeout, state()))
            return None

        def call(name):
            rospy.wait_for_service(name, 120)
            r = rospy.ServiceProxy(name, Trigger)()
            print("  +%.0f s %s: %s (%s)" % (time.monotonic() - T0, name, r.success, r.message),
                  flush=True)
            return r

        # roslaunch, the master's parameters and the node's start-up are Python and XML-RPC:
        # minutes in the emulated guest, seconds on a real machine
        m = wait_for(lambda m: m.mode == MaglevState.MODE_IDLE, 900, "the node is up")
        print("  node up after %.0f s" % (time.monotonic() - T0), flush=True)
        check(m is not None and m.backend_faults == 0, "up on the socketcan backend, no fault")
        time.sleep(10.0)  # let the guest settle: roslaunch, the master, code translation
        def levitate_and_hold(what):
            """Lift off and hold; a lift-off that fails after a stall of the guest (see
            hil_test.py) is cleared with /maglev/reset and tried again, and says so."""
            for attempt in range(1, 4):
                last.update(burst=0, per_s=0)
                ok = call("/maglev/levitate").success
                if ok and wait_for(lambda m: m.mode == MaglevState.MODE_HOLD, 60, what, quiet=True):
                    return True
                if (last["burst"] < 10 and last["per_s"] < 50) or attempt == 3:
                    break
                print("INCONCLUSIVE %s (attempt %d): the loop missed %d deadlines at once, %d "
                      "in one second; %s; reset and again" % (
                          what, attempt, last["burst"], last["per_s"], state()), flush=True)
                wait_for(lambda m: m.mode == MaglevState.MODE_IDLE, 60, "back on its pads")
                call("/maglev/reset")
            check(False, "%s (levitate %s; %s; burst %d, %d in one second)" % (
                what, ok, state(), last["burst"], last["per_s"]))
            return False

        levitate_and_hold("it holds")
        m = wait_for(lambda m: m.mode == MaglevState.MODE_HOLD, 1, "holding")
        time.sleep(3.0)
        m = last["m"]
        err = max(abs(e) for e in m.pose_error[:3])
        check(m.mode == MaglevState.MODE_HOLD and m.faults == 0 and err < 30e-6,
              "holding on CAN, error %.2f um" % (1e6 * err))
        check(call("/maglev/land").success, "land")
        wait_for(lambda m: m.mode == MaglevState.MODE_IDLE, 60, "landed")
        levitate_and_hold("holds again")
        # bus-off: a fatal error frame; the backend latches a fault, the platform lands
        subprocess.run(["cansend", "vcan0", "20000040#0000000000000000"], check=True)
        m = wait_for(lambda m: m.backend_faults & MaglevState.BACKEND_BUS, 20,
                     "bus-off latches a backend fault")
        wait_for(lambda m: m.mode == MaglevState.MODE_IDLE, 60, "the platform landed")
        r = call("/maglev/levitate")
        check(not r.success, "no lift-off with a latched fault")
        r = call("/maglev/reset")
        check(r.success and "CAN socket re-opened" in r.message,
              "reset re-opens the CAN socket and clears the fault")
        m = wait_for(lambda m: m.faults == 0 and m.backend_faults == 0, 10, "no fault after reset")
        levitate_and_hold("levitates and holds after the reset, same node")
    finally:
        launch.send_signal(2)
        try:
            launch.wait(60)
        except subprocess.TimeoutExpired:
            launch.kill()
        if failures or sys.exc_info()[0]:
            print(open("/tmp/hil_launch.log").read()[-6000:])
        log = open("/tmp/hil_launch.log").read()
        check("socketcan backend on vcan0" in log, "the node said which backend it runs")


def case_rig_launch_bad_interface(env):
    subprocess.run("ip link add dev vcan9 type vcan", shell=True, check=True)  # left down
    mon = subprocess.Popen(["candump", "-L", "vcan0"], stdout=subprocess.PIPE, text=True)
    for iface, says in (("nosuch0", "no such interface"), ("vcan9", "is down")):
        r = subprocess.run(["roslaunch", "maglev_bench", "rig.launch", "interface:=" + iface],
                           env=env, capture_output=True, text=True, timeout=300)
        out = r.stdout + r.stderr
        m = re.search(r"maglev bench not started, nothing energised: (.*)", out)
        print("  %s: %s" % (iface, m.group(1) if m else out[-800:]))
        check(m is not None and says in m.group(1), "rig.launch on %s stops: %s" % (iface, says))
    time.sleep(0.5)
    mon.terminate()
    frames = mon.communicate(timeout=10)[0]
    check(frames.strip() == "", "nothing was sent on the bus")
    subprocess.run("ip link del vcan9", shell=True)


def main():
    cases = {"hil_launch": case_hil_launch, "rig_launch_bad_interface": case_rig_launch_bad_interface}
    if len(sys.argv) != 3 or sys.argv[1] not in cases:
        sys.exit(__doc__)
    if not os.path.exists(os.path.join(sys.argv[2], "devel", "setup.bash")):
        sys.exit("the catkin workspace %s is not built" % sys.argv[2])
    env = ros_env(sys.argv[2])
    m = master(env)
    try:
        cases[sys.argv[1]](env)
    finally:
        m.terminate()
        m.wait(30)
    print("%d check(s) failed" % len(failures) if failures else "all checks passed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
