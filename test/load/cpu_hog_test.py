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

Prints the figures (overruns, the largest burst, the error) for docs/reliability.md.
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
    for h in hogs:
        h.start()
    out, _ = p.communicate(timeout=120)
    for h in hogs:
        h.join()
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
        # /diagnostics calls more than 10 % of a period's cycles missed an ERROR: the loop
        # must stay out of it (on a shared VM it misses some even when quiet)
        check(s["overruns_period_max"] <= 0.1 * rate,
              "deadlines missed: %d in all, at most %d in one second, %d at once" % (
                  s["overruns"], s["overruns_period_max"], s["overrun_burst"]))
    print("%d check(s) failed" % len(fails) if fails else "all checks passed")
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
