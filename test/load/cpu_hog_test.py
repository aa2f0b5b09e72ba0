#!/usr/bin/env python3
"""A CPU hog on every core during a hold: maglev_headless on the simulated rig (the loop
at SCHED_FIFO, as the node runs it) holds 12 s while, from 3 s to 11 s, one busy process
per CPU (normal priority, as any other work on the lab PC) takes every core.

  cpu_hog_test.py HEADLESS SOURCE_DIR

The loop must keep holding: no fault, never out of hold, the estimated pose within 1 um
and 20 urad (RMS under 0.3 um) over the hold, and its deadlines missed no more than 10 %
of a second's cycles (what /diagnostics calls an ERROR; a shared VM misses some even
when quiet). Needs the real-time priority (root or an rtprio limit): without it
the loop would share the CPUs with the hogs, which is what the real-time set-up is there
to prevent, and the test says so and fails.

The machine itself can stop every thread, real-time or not: a VM's virtual CPU descheduled
by its host (one CI run saw a single 100 ms stall of the loop, 201 cycles, with every
core hogged). So a probe, a second SCHED_FIFO thread at the loop's priority that wakes
every millisecond, measures the machine's own worst stall over the same window. The
loop's missed cycles are allowed that stall on top of the 10 %: what the machine took
from every real-time thread is not the loop's failure, and anything beyond it is.

Prints the figures (overruns, the largest burst, the error, the probe's stall) for
docs/reliability.md.
"""
import json
import multiprocessing
import os
import re
import subprocess
import sys
import time


def hog(stop_at):
    while time.monotonic() < stop_at:
        pass


def probe(stop_at, out):
    """Wake every 1 ms at SCHED_FIFO 80 (the loop's priority) until stop_at; put the
    largest lateness seen, in seconds, in out (a shared value)."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(80))
    except OSError:
        out.value = -1.0
        return
    worst = 0.0
    t = time.monotonic()
    while t < stop_at:
        time.sleep(0.001)
        now = time.monotonic()
        worst = max(worst, now - t - 0.001)
        t = now
    out.value = worst


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    hl, src = sys.argv[1:]
    p = subprocess.Popen([hl, "--dir", src, "--backend", "sim", "--duration", "12",
                          "--hold-from", "3"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True)
    time.sleep(3.0)
    n = os.cpu_count() or 1
    stop_at = time.monotonic() + 8.0
    hogs = [multiprocessing.Process(target=hog, args=(stop_at,)) for _ in range(n)]
    stall = multiprocessing.Value("d", 0.0)
    prb = multiprocessing.Process(target=probe, args=(stop_at, stall))
    prb.start()
    for h in hogs:
        h.start()
    out, _ = p.communicate(timeout=120)
    for h in hogs:
        h.join()
    prb.join()
    print(out, end="")
    m = re.search(r"^headless-json: (.*)$", out, re.M)
    s = json.loads(m.group(1)) if m else None
    fails = []

    def check(ok, what):
        print(("ok   " if ok else "FAIL ") + what, flush=True)
        if not ok:
            fails.append(what)
    check(p.returncode == 0 and s is not None, "the server's core ran (rc %d)" % p.returncode)
    if s:
        check("headless: the loop at SCHED_FIFO" in out,
              "the loop ran at SCHED_FIFO (root or an rtprio limit)")
        check(s["faults"] == 0 and s["outside_hold"] == 0 and s["hold_s"] >= 8.0,
              "%d CPU hogs for 8 s: held %.1f s, no fault (0x%x), never out of hold" % (
                  n, s["hold_s"], s["faults"]))
        mx, rms = s["max"], s["rms"]
        check(max(mx[:3]) < 1e-6 and max(mx[3:]) < 20e-6 and max(rms[:3]) < 0.3e-6,
              "estimated error max %.3f um / %.1f urad, RMS %.3f um" % (
                  1e6 * max(mx[:3]), 1e6 * max(mx[3:]), 1e6 * max(rms[:3])))
        rate = 2000.0
        check(stall.value >= 0.0, "the probe ran at SCHED_FIFO")
        # /diagnostics calls more than 10 % of a period's cycles missed an ERROR: the loop
        # must stay out of it (on a shared VM it misses some even when quiet), less what
        # the machine took from every real-time thread (the probe's worst stall)
        machine = int(max(stall.value, 0.0) * rate)
        check(s["overruns_period_max"] <= 0.1 * rate + machine,
              "deadlines missed: %d in all, at most %d in one second, %d at once "
              "(allowed %d + the machine's own stall, %.1f ms: %d)" % (
                  s["overruns"], s["overruns_period_max"], s["overrun_burst"],
                  int(0.1 * rate), 1e3 * max(stall.value, 0.0), machine))
    print("%d check(s) failed" % len(fails) if fails else "all checks passed")
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
