#!/usr/bin/env python3
"""The loop thread's wake-up latency side by side with cyclictest's, in the same run: the
same SCHED_FIFO priority, the same interval, both at once, at 2, 5 and 10 kHz (issue 16;
docs/benchmarks.md). Each run: maglev_headless on the simulated rig (paper plant: the
plant's cost stays out of the wake-up) holding for --seconds, its wake-up latencies in
1 us bins from 2 s after its start (--latency-file); cyclictest -h 1000 over the same
seconds. Prints p50, p99, max of both and the loop's over cyclictest's, as a markdown
table. Root (or CAP_SYS_NICE) is needed for SCHED_FIFO; without, both run at normal
priority and the table says so.

  tools/latency_vs_cyclictest.py [--seconds 30] [--priority 80] [--headless PATH]
"""
import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile


def percentile(counts, frac):
    """Upper edge (us) of the 1 us bin where the cumulative count reaches ceil(frac n)."""
    n = sum(counts)
    if n == 0:
        return float("nan")
    need = max(1, math.ceil(frac * n))
    s = 0
    for k, c in enumerate(counts):
        s += c
        if s >= need:
            return k + 1
    return len(counts)


def read_loop(path):
    counts = []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                continue
            k, c = line.split()
            while len(counts) < int(k):
                counts.append(0)
            counts.append(int(c))
    return counts


def parse_cyclictest(text):
    counts, mx = [], None
    for line in text.splitlines():
        m = re.match(r"^(\d{6})\s+(\d+)", line)
        if m:
            k, c = int(m.group(1)), int(m.group(2))
            while len(counts) < k:
                counts.append(0)
            counts.append(c)
        m = re.match(r"^# Max Latencies:\s+(\d+)", line)
        if m:
            mx = int(m.group(1))
    return counts, mx


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--priority", type=int, default=80)
    ap.add_argument("--rates", default="2000,5000,10000")
    ap.add_argument("--headless", default=shutil.which("maglev_headless") or
                    os.path.join(here, "..", "build", "core", "maglev_headless"))
    a = ap.parse_args()
    if not shutil.which("cyclictest"):
        sys.exit("cyclictest is missing: apt-get install rt-tests")
    if not os.path.exists(a.headless):
        sys.exit("no maglev_headless at %s (--headless PATH)" % a.headless)
    rt = os.geteuid() == 0
    print("machine: %s, %d CPUs, kernel %s; SCHED_FIFO %s" % (
        os.uname().nodename, os.cpu_count(), os.uname().release,
        a.priority if rt else "not available (not root): normal scheduling"))
    print()
    print("| rate | loop p50 | loop p99 | loop max | cyclictest p50 | p99 | max | p99 ratio |")
    print("|---|---|---|---|---|---|---|---|")
    for rate in [int(r) for r in a.rates.split(",")]:
        interval_us = int(round(1e6 / rate))
        with tempfile.TemporaryDirectory() as d:
            lat = os.path.join(d, "lat.txt")
            loop = subprocess.Popen(
                [a.headless, "--plant", "paper", "--rate-hz", str(rate), "--duration",
                 str(a.seconds + 2.0), "--hold-from", "2", "--status-period", "1000",
                 "--rt-priority", str(a.priority if rt else 0), "--latency-file", lat],
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            ct = subprocess.run(
                ["cyclictest", "-m", "-q", "-t", "1", "-p", str(a.priority if rt else 0),
                 "-i", str(interval_us), "-D", "%ds" % int(a.seconds + 2.0), "-h", "1000"],
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            out, _ = loop.communicate()
            if loop.returncode != 0 or not os.path.exists(lat):
                sys.exit("maglev_headless failed:\n" + out)
            lc = read_loop(lat)
            cc, cmax = parse_cyclictest(ct.stdout)
            m = re.search(r"wake-up latency over \d+ cycles p50 \d+ us p99 \d+ us max ([\d.]+) us",
                          out)
            lmax = float(m.group(1)) if m else float("nan")
            l50, l99 = percentile(lc, 0.5), percentile(lc, 0.99)
            c50, c99 = percentile(cc, 0.5), percentile(cc, 0.99)
            print("| %d Hz | %s us | %s us | %.0f us | %s us | %s us | %s us | %.2f |" % (
                rate, l50, l99, lmax, c50, c99, cmax, l99 / c99 if c99 else float("nan")))
            sys.stdout.flush()


if __name__ == "__main__":
    main()
