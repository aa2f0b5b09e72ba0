#!/usr/bin/env python3
"""The command-line conventions of one of the package's programs (src/tools/cli.h):

- --help and -h exit 0 with the usage on standard output, which names every long option of
  the program's option table (read from its source file, not from the help text) and every
  positional argument, says each option's default, and never says "see the source";
- every long option the program took before it moved to getopt_long is still in its table;
- --version exits 0 and prints "PROGRAM (maglev_bench) VERSION", VERSION from package.xml;
- an unknown option, an option without its value and a bad value exit 2, the usage (or the
  reason) on standard error;
- maglev_headless and maglev_rig_emulator skip roslaunch's NAME:=VALUE arguments;
- maglev_model --out makes a missing nested directory and writes the figures into it, and
  says which path it cannot make.

    check_cli.py SOURCE_DIR PROGRAM PATH
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

# program: (source file, the long options it took before getopt_long, positional arguments
# its usage names, one bad invocation that must exit 2 before any work)
PROGRAMS = {
    "maglev_model": ("src/tools/maglev_model.c", ["out"], ["SOURCE_DIR"],
                     [".", "."]),
    "maglev_can_dbc": ("src/tools/maglev_can_dbc.c", ["check"], ["dbc", "markdown"],
                       ["nosuchformat"]),
    "maglev_headless": ("src/tools/maglev_headless.c",
                        ["dir", "backend", "interface", "layout", "rate-hz", "duration",
                         "hold-from", "levitate-after", "status-period", "rt-priority",
                         "plant", "set", "no-levitate", "no-land"], [],
                        ["--plant", "nosuchplant"]),
    "maglev_rec2csv": ("src/tools/maglev_rec2csv.c", ["force", "help"],
                       ["FILE.rec", "OUT.csv"], []),
    "maglev_freevib": ("src/tools/maglev_freevib.c", ["truth", "min-swing"],
                       ["FILE.rec", "AXIS", "OUT_DIR", "NAME"],
                       ["a.rec", "nosuchaxis", "out", "name"]),
    "maglev_faults": ("src/tools/maglev_faults.c",
                      ["dir", "case", "rate-hz", "sensor-latency-s", "set", "late",
                       "late-burst", "plant", "check"], [], ["--late-burst", "1.5"]),
    "maglev_goal_streams": ("src/tools/maglev_goal_streams.c",
                            ["dir", "plant", "sequences", "seed", "tuning", "set", "check"],
                            [], ["--tuning", "nosuchtuning"]),
    "maglev_rig_emulator": ("src/tools/maglev_rig_emulator.c",
                            ["dir", "interface", "layout", "duration", "tick-hz",
                             "sim-rate-hz", "watchdog-s", "max-catchup-s", "lockstep-s",
                             "plant", "seed", "log", "drop", "duplicate", "corrupt", "delay",
                             "delay-s", "fault-at", "stuck-sensor", "noisy-sensor",
                             "noise-factor", "silent-sensor", "amp-fault", "error-frame"], [],
                            ["--layout", "nosuchlayout"]),
    "maglev_bench_cycle": ("bench/bench_cycle.c", [], ["SOURCE_DIR", "CYCLES", "field|paper"],
                           [".", "many"]),
    "maglev_bench_plant": ("bench/bench_plant.c", [],
                           ["SOURCE_DIR", "CYCLES", "DEGREE", "tables"], [".", "100", "2.5"]),
    # a negative number is a positional argument, not an option: the FORCE is missing
    "maglev_bench_control": ("bench/bench_control.c", [],
                             ["SOURCE_DIR", "all", "hold", "steps", "robust", "plant",
                              "STIFFNESS", "FORCE"], [".", "plant", "-20"]),
    "maglev_bench_soak": ("bench/bench_soak.c",
                          ["dir", "duration", "rate-hz", "goal-period", "report-period",
                           "plant"], [], ["--goal-period", "0.1"]),
    "maglev_bench_field": ("bench/bench_field.c", [], ["N"], ["many"]),
}

failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        failures.append(what)


def run(cmd, cwd, timeout=30):
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)


def option_table(path):
    """The long options of the source file's getopt_long table (`options[] = {...};`)."""
    with open(path) as f:
        text = f.read()
    m = re.search(r"struct option options\[\] = \{(.*?)\};", text, re.S)
    if not m:
        return None
    names = re.findall(r'\{"([a-z0-9-]+)",\s*(?:no|required|optional)_argument', m.group(1))
    if "CLI_STD_OPTIONS" in m.group(1):
        names += ["help", "version"]
    return names


def entries(usage):
    """The usage's option and argument entries: a line indented by two spaces, with the
    lines indented further that continue it."""
    out, cur = [], None
    for line in usage.splitlines():
        if re.match(r"^  \S", line):
            cur = [line]
            out.append(cur)
        elif cur is not None and re.match(r"^   +\S", line):
            cur.append(line)
        else:
            cur = None
    return ["\n".join(e) for e in out]


def main():
    src, prog, exe = sys.argv[1], sys.argv[2], sys.argv[3]
    with open(os.path.join(src, "package.xml")) as f:
        version = re.search(r"<version>([^<]+)</version>", f.read()).group(1)
    tmp = tempfile.mkdtemp(prefix="check_cli_")
    try:
        return checks(src, prog, exe, version, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def checks(src, prog, exe, version, tmp):
    source, before, positionals, bad = PROGRAMS[prog]

    table = option_table(os.path.join(src, source))
    check(table is not None, "%s: an option table in %s" % (prog, source))
    table = table or []
    for name in before:
        check(name in table, "%s: --%s is still an option" % (prog, name))

    for flag in ("--help", "-h"):
        r = run([exe, flag], tmp)
        check(r.returncode == 0 and r.stderr == "", "%s %s exits 0, nothing on stderr (%d)"
              % (prog, flag, r.returncode))
        check(r.stdout.startswith("usage: %s" % prog), "%s %s: the usage on stdout" % (prog, flag))
    usage = run([exe, "--help"], tmp).stdout
    check("see the source" not in usage.lower(), "%s --help never says 'see the source'" % prog)
    listed = entries(usage)
    for name in table:
        opt = "--" + name
        mine = [e for e in listed if re.match(r"^  (-h, )?%s(?![\w-])" % re.escape(opt), e)]
        check(len(mine) == 1, "%s --help lists %s" % (prog, opt))
        if mine and name not in ("help", "version"):
            check("default" in mine[0], "%s --help gives %s's default" % (prog, opt))
    for p in positionals:
        check(re.search(r"(?<![\w.|-])%s(?![\w.|-])" % re.escape(p), usage) is not None,
              "%s --help names %s" % (prog, p))

    r = run([exe, "--version"], tmp)
    check(r.returncode == 0 and r.stdout == "%s (maglev_bench) %s\n" % (prog, version),
          "%s --version: %r (exit %d)" % (prog, r.stdout, r.returncode))

    r = run([exe, "--no-such-option"], tmp)
    check(r.returncode == 2 and r.stdout == "" and "usage: %s" % prog in r.stderr,
          "%s --no-such-option exits 2 with the usage on stderr (%d)" % (prog, r.returncode))
    needs_value = [n for n in ("dir", "out", "check", "set") if n in table]
    if needs_value:
        r = run([exe, "--" + needs_value[0]], tmp)
        check(r.returncode == 2 and "requires an argument" in r.stderr,
              "%s --%s without its value exits 2 (%d)" % (prog, needs_value[0], r.returncode))
    r = run([exe] + bad, src)
    check(r.returncode == 2 and r.stdout == "" and r.stderr.strip() != "",
          "%s %s exits 2 with the reason on stderr (%d: %s)"
          % (prog, " ".join(bad) or "(no argument)", r.returncode,
             r.stderr.strip().splitlines()[:1]))

    if prog in ("maglev_headless", "maglev_rig_emulator"):
        # roslaunch appends these; the option values around them stay options' values
        r = run([exe, "__name:=bench", "__log:=%s/x.log" % tmp, "/a:=/b", "--version"], tmp)
        check(r.returncode == 0 and r.stdout.startswith(prog),
              "%s skips NAME:=VALUE arguments (%d)" % (prog, r.returncode))
        r = run([exe, "stray", "__name:=bench"], tmp)
        check(r.returncode == 2, "%s refuses another positional argument (%d)"
              % (prog, r.returncode))
        r = run([exe, "--duration", "nan", "__name:=bench"], tmp)
        check(r.returncode == 2 and "not a finite decimal" in r.stderr,
              "%s still checks its values among them (%d)" % (prog, r.returncode))

    if prog == "maglev_model":
        out = os.path.join(tmp, "figs", "a", "b")
        r = run([exe, src, "--out", out], tmp, timeout=300)
        made = sorted(os.listdir(out)) if os.path.isdir(out) else []
        check(r.returncode == 0 and "fig5_axial_force_vs_solenoid.csv" in made and
              "fig10_paper_z.csv" in made,
              "maglev_model --out makes a missing nested directory and writes into it "
              "(%d, %d files)" % (r.returncode, len(made)))
        blocker = os.path.join(tmp, "a_file")
        open(blocker, "w").close()
        r = run([exe, src, "--out", os.path.join(blocker, "figs")], tmp)
        check(r.returncode == 1 and "cannot create the directory %s" % blocker in r.stderr
              and r.stdout == "",
              "maglev_model --out under a file: exit 1 at once, naming it (%d: %s)"
              % (r.returncode, r.stderr.strip()))

    print("%d failed" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
