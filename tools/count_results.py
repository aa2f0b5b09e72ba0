#!/usr/bin/env python3
"""Count test results honestly from the runners' own XML and print one summary line.

  count_results.py --suites "unit-gcc ... rostest run-smoke" --rostest-dir test/ros RESULTS_DIR

RESULTS_DIR/<suite>.xml are JUnit files (CTest's --output-junit, or one written by the
`maglev` script for a stage that could not build or run); RESULTS_DIR/rostest/ holds
catkin's rostest-*.xml (one wrapper case per .test file) and rosunit-<test-name>.xml (the
cases the test node ran). Every case counts once. These count as failures, never as
skips: a case CTest did not run ("Not Run", e.g. a missing executable), an expected suite
without a results file, a .test file without results, a rostest whose wrapper failed
without a failing case (launch error, crash, time limit), a test node that ran no case.
Under each failed case's name: up to six lines of its own output that say why (CTest's
"CHECK failed" lines, hil_test.py's "FAIL" lines with their figures, tracebacks' last line),
so that the tail of a CI log is enough to see what went wrong.
The last line printed is "N passed, N failed" (", N skipped" when a test skipped itself).
Exit status 1 when anything failed or nothing passed.
"""
import argparse
import glob
import os
import re
import sys
import xml.etree.ElementTree as ET


WHY = re.compile(r"(CHECK(_NEAR)? failed|^FAIL |^FAIL:|Error:|error:|AssertionError|"
                 r"did not|Timeout|timed out|ERROR)")


def why(tc):
    """Up to six lines of a failed case's output that say why it failed."""
    text = []
    out = []
    for tag in ("failure", "error"):  # the runner's own first line (an assertion's message)
        for el in tc.iter(tag):
            first = [ln.strip() for ln in (el.get("message") or el.text or "").replace(
                "\\n", "\n").splitlines() if ln.strip()]
            if first and first[0] not in out and first[0] != "Failed":  # CTest says only that
                out.append(first[0][:300])
    for tag in ("failure", "error", "system-out", "system-err"):
        for el in tc.iter(tag):
            text += [el.get("message", "")] + (el.text or "").splitlines()
    for line in text:
        line = line.strip()
        if line and WHY.search(line) and line not in out:
            out.append(line[:300])
    return out[:6]


def cases(path):
    """(passed, failed, skipped, failed_names) of one JUnit file."""
    p = f = s = 0
    names = []
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        return 0, 1, 0, ["%s: unreadable (%s)" % (os.path.basename(path), e)]
    for tc in root.iter("testcase"):
        name = tc.get("name", "")
        if tc.get("classname") and tc.get("classname") != name:
            name = "%s.%s" % (tc.get("classname"), name)
        status = tc.get("status", "run")
        skipped = tc.find("skipped")
        if tc.find("failure") is not None or tc.find("error") is not None or status == "fail":
            f += 1
            names.append(name + "".join("\n    why: " + w for w in why(tc)))
        elif skipped is not None and status == "notrun" and \
                "skip" not in (skipped.get("message", "") + (skipped.text or "")).lower():
            f += 1  # CTest "Not Run": could not be executed
            names.append(name + " (not run)")
        elif skipped is not None or status in ("notrun", "disabled"):
            s += 1
        else:
            p += 1
    return p, f, s, names


def test_names(rostest_dir):
    """{file stem: test-name} of every .test file."""
    out = {}
    for path in sorted(glob.glob(os.path.join(rostest_dir, "*.test"))):
        with open(path) as fh:
            m = re.search(r'<test\b[^>]*\btest-name="([^"]+)"', fh.read())
        out[os.path.splitext(os.path.basename(path))[0]] = m.group(1) if m else None
    return out


def rostests(rdir, rostest_dir):
    p = f = s = 0
    failed = []
    for stem, name in test_names(rostest_dir).items():
        wrapper = glob.glob(os.path.join(rdir, "rostest-*%s.xml" % stem))
        unit = os.path.join(rdir, "rosunit-%s.xml" % name) if name else None
        if not name:
            f, failed = f + 1, failed + ["%s.test has no <test test-name=...>" % stem]
            continue
        if not wrapper:
            f, failed = f + 1, failed + ["%s: no result (rostest did not run it)" % stem]
            continue
        up = uf = us = 0
        names = []
        if os.path.exists(unit):
            up, uf, us, names = cases(unit)
            if up + uf + us == 0:
                uf, names = 1, ["%s: the test node ran no test case" % name]
        _, wf, _, _ = cases(wrapper[0])
        if wf and not uf:
            uf, names = uf + 1, names + ["%s: did not run to completion (launch error, crash "
                                         "or time limit)" % name]
        if not os.path.exists(unit) and not wf:
            uf, names = 1, ["%s: wrote no test results" % name]
        p, f, s = p + up, f + uf, s + us
        failed += names
    return p, f, s, failed


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("results")
    ap.add_argument("--suites", default="", help="suites that must have results")
    ap.add_argument("--rostest-dir", default="", help="the package's .test files")
    a = ap.parse_args()
    tp = tf = ts = 0
    failed = []
    suites = a.suites.split()
    for path in sorted(glob.glob(os.path.join(a.results, "*.xml"))):
        name = os.path.splitext(os.path.basename(path))[0]
        if name not in suites:
            suites.append(name)
    for suite in suites:
        if suite == "rostest":
            p, f, s, names = rostests(os.path.join(a.results, "rostest"), a.rostest_dir)
        else:
            path = os.path.join(a.results, suite + ".xml")
            if os.path.exists(path):
                p, f, s, names = cases(path)
            else:
                p, f, s, names = 0, 1, 0, ["no results"]
        print("%-18s %4d passed, %d failed%s" % (suite, p, f, ", %d skipped" % s if s else ""))
        tp, tf, ts = tp + p, tf + f, ts + s
        failed += ["%s: %s" % (suite, n) for n in names]
    for n in failed:
        print("FAILED: %s" % n)
    print("%d passed, %d failed%s" % (tp, tf, ", %d skipped" % ts if ts else ""))
    return 1 if tf or tp == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
