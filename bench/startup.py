#!/usr/bin/env python3
"""How long the bench takes to come up: from `roslaunch maglev_bench bench.launch` to the
first /maglev/state message (issue 15 asks for 5 s), measured on this machine.

  source build/.ws/devel/setup.bash
  python3 bench/startup.py [--runs N] [--drop-caches] [LAUNCH_ARG:=VALUE ...]

Starts a master of its own (a free port; ROS_MASTER_URI is set for the runs), then for
each run: optionally drops the kernel's page cache (--drop-caches: root; the binaries, the
URDF and the config are then read from the disk, as on a freshly booted lab PC), launches
bench.launch with rviz:=false and the given arguments, waits for the first
/maglev/state, and stops the launch. The bench builds its tables and linearisation at every
start (there is no cache on disk), so every run is a cold start of the model.

Prints each run's time and the median and worst, with the machine (CPUs, model), for
docs/benchmarks.md. Exit status 1 when a run saw no state within 60 s.
"""
import argparse
import os
import platform
import signal
import socket
import statistics
import subprocess
import sys
import time


def free_port():
    s = socket.socket()
    s.bind(("localhost", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def drop_caches():
    try:
        subprocess.run(["sync"], check=True)
        with open("/proc/sys/vm/drop_caches", "w") as f:
            f.write("3\n")
        return True
    except OSError:
        return False


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=3, help="launches (default: 3)")
    ap.add_argument("--drop-caches", action="store_true",
                    help="drop the page cache before each launch (root)")
    ap.add_argument("args", nargs="*", help="bench.launch arguments, NAME:=VALUE")
    a = ap.parse_args()
    if a.runs < 1:
        ap.error("--runs: at least 1")
    port = free_port()
    os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % port
    os.environ.setdefault("ROS_HOSTNAME", "localhost")
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        import rospy
        from maglev_bench.msg import MaglevState
        t_wait = time.monotonic() + 20.0
        while True:
            try:
                socket.create_connection(("localhost", port), timeout=1).close()
                break
            except OSError:
                if time.monotonic() > t_wait:
                    sys.exit("startup.py: the master did not come up on port %d" % port)
                time.sleep(0.1)
        rospy.init_node("maglev_startup_bench", anonymous=True, disable_signals=True)
        first = {}

        def on_state(_msg):
            first.setdefault("t", time.time())

        rospy.Subscriber("/maglev/state", MaglevState, on_state)
        times, failed = [], 0
        for k in range(a.runs):
            dropped = drop_caches() if a.drop_caches else None
            first.clear()
            t0 = time.time()
            launch = subprocess.Popen(["roslaunch", "maglev_bench", "bench.launch",
                                       "rviz:=false"] + a.args,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                      start_new_session=True)
            while "t" not in first and time.time() - t0 < 60.0 and launch.poll() is None:
                time.sleep(0.005)
            got = first.get("t")
            os.killpg(launch.pid, signal.SIGINT)
            try:
                launch.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(launch.pid, signal.SIGKILL)
                launch.wait()
            cache = ("" if dropped is None else
                     ", page cache dropped" if dropped else ", page cache NOT dropped (not root)")
            if got is None:
                failed += 1
                print("run %d: no /maglev/state within 60 s%s" % (k + 1, cache), flush=True)
            else:
                times.append(got - t0)
                print("run %d: first /maglev/state %.2f s after the launch%s" % (
                    k + 1, got - t0, cache), flush=True)
            time.sleep(1.0)  # the node's names leave the master
        if times:
            print("launch to first state: median %.2f s, worst %.2f s over %d run(s); %d CPU(s), "
                  "%s; %s" % (statistics.median(times), max(times), len(times),
                             os.cpu_count() or 0, cpu_model(), time.strftime("%Y-%m-%d")))
        sys.exit(1 if failed else 0)
    finally:
        master.terminate()
        master.wait()


if __name__ == "__main__":
    main()
