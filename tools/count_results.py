#!/usr/bin/env python3
"""Count test results honestly from the runners' own XML and print one summary line.

  count_results.py [--expect-rostests N] RESULTS_DIR

RESULTS_DIR/*.xml are CTest JUnit files (one per suite: unit-gcc, unit-asan-ubsan, ...);
RESULTS_DIR/rostest/ holds catkin's rostest-*.xml (one wrapper case per .test file) and
rosunit-*.xml (the test cases the test nodes ran). Each test case counts once; a .test
whose wrapper failed without a failing case (a launch error, a crash, a timeout) counts as
one failure, and so does an expected .test without a result file. The last line printed
is "N passed, N failed" (", N skipped" when any were skipped). Exit status 1 on failure.
"""
import argparse
import glob
import os
import sys
import xml.etree.ElementTree as ET


def cases(path):
    """(passed, failed, skipped, failed_names) of one JUnit file."""
    p = f = s = 0
    names = []
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        return 0, 1, 0, ["%s: unreadable (%s)" % (os.path.basename(path), e)]
    for tc in root.iter("testcase"):
        name = "%s.%s" % (tc.get("classname", ""), tc.get("name", ""))
        status = tc.get("status", "run")
        if tc.find("failure") is not None or tc.find("error") is not None or status == "fail":
            f += 1
            names.append(name)
        elif tc.find("skipped") is not None or status in ("notrun", "disabled"):
            s += 1
        else:
            p += 1
    return p, f, s, names


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("results")
    ap.add_argument("--expect-rostests", type=int, default=0)
    a = ap.parse_args()
    total_p = total_f = total_s = 0
    failed = []
    for path in sorted(glob.glob(os.path.join(a.results, "*.xml"))):
        p, f, s, names = cases(path)
        suite = os.path.splitext(os.path.basename(path))[0]
        print("%-18s %4d passed, %d failed%s" % (suite, p, f, ", %d skipped" % s if s else ""))
        total_p, total_f, total_s = total_p + p, total_f + f, total_s + s
        failed += ["%s: %s" % (suite, n) for n in names]
    rdir = os.path.join(a.results, "rostest")
    wrappers = sorted(glob.glob(os.path.join(rdir, "rostest-*.xml")))
    rp = rf = rs = 0
    for w in wrappers:
        test = os.path.basename(w)[len("rostest-"):-4]
        unit = glob.glob(os.path.join(rdir, "rosunit-%s.xml" % test.split("_ros_")[-1]))
        up = uf = us = 0
        names = []
        for u in unit:
            up, uf, us, names = cases(u)
        wp, wf, _, _ = cases(w)
        if wf and not uf:
            uf, names = 1, ["%s did not run to completion (launch error or crash)" % test]
        if not unit and not wf:
            uf, names = 1, ["%s wrote no test results" % test]
        rp, rf, rs = rp + up, rf + uf, rs + us
        failed += ["rostest: %s" % n for n in names]
    missing = a.expect_rostests - len(wrappers)
    if missing > 0:
        rf += missing
        failed.append("rostest: %d .test files produced no result" % missing)
    if a.expect_rostests or wrappers:
        print("%-18s %4d passed, %d failed%s" % ("rostest", rp, rf, ", %d skipped" % rs if rs else ""))
    total_p, total_f, total_s = total_p + rp, total_f + rf, total_s + rs
    for n in failed:
        print("FAILED: %s" % n)
    print("%d passed, %d failed%s" % (total_p, total_f, ", %d skipped" % total_s if total_s else ""))
    return 1 if total_f or total_p == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
