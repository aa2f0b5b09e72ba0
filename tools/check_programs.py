#!/usr/bin/env python3
"""Every program the tests and tools call is installed by ./maglev's package lists.

Finds the programs the Python tests and tools start (the first word of a subprocess
call's argument list) and those the shell scripts run (PROGRAMS_IN_SHELL below), resolves
each on PATH and asks dpkg which package holds it. That package must be in ./maglev's
RUN_PKGS or TEST_PKGS, be a dependency of one of them (or of theirs), or have priority
"required" (in every Debian install, minbase included). Programs run only inside the
qemu guest (test/vm/) come from tools/can-vm.sh's guest image, and qemu itself from
can-vm.sh's own list: both are left out. Programs are looked up on Debian's PATH, as
./maglev runs them.
Exit 1 naming each program that a fresh machine would miss.

    tools/check_programs.py [REPO]
"""
import os
import re
import shutil
import subprocess
import sys

# run by tools/*.sh and the maglev script itself (their first words, not parsed)
PROGRAMS_IN_SHELL = ["cmake", "ctest", "catkin_make", "make", "gcc", "g++", "clang", "clang++",
                     "python3", "xvfb-run", "Xvfb", "timeout", "ip",
                     "pgrep", "convert", "gnuplot", "rosrun", "roslaunch", "roscore", "rostest",
                     "catkin_lint", "check_urdf"]
GUEST_ONLY = {"cansend", "candump", "cangen", "ip_in_guest"}
CALL = re.compile(r"(?:subprocess\.(?:run|Popen|check_call|check_output|call)|_run|run)\(\s*"
                  r"\[\s*['\"]([A-Za-z0-9_.+-]+)['\"]")


def package_lists(repo):
    text = open(os.path.join(repo, "maglev")).read()
    pkgs = set()
    for name in ("RUN_PKGS", "TEST_PKGS"):
        m = re.search(name + r"=\((.*?)\)", text, re.S)
        pkgs.update(m.group(1).split())
    return pkgs


def programs(repo):
    found = {p: "shell scripts" for p in PROGRAMS_IN_SHELL}
    for top in ("test", "tools", "scripts"):
        for d, _, files in os.walk(os.path.join(repo, top)):
            if os.sep + "vm" in d:
                continue
            for f in files:
                path = os.path.join(d, f)
                try:
                    text = open(path, errors="replace").read()
                except OSError:
                    continue
                if not (f.endswith(".py") or text.startswith("#!/usr/bin/env python3")):
                    continue
                for m in CALL.finditer(text):
                    prog = m.group(1)
                    if prog not in GUEST_ONLY and "/" not in prog and not prog.endswith(".py"):
                        found.setdefault(prog, os.path.relpath(path, repo))
    return found


def owner(path):
    real = os.path.realpath(path)
    for p in (path, real, "/usr" + real if not real.startswith("/usr") else real[4:]):
        r = subprocess.run(["dpkg", "-S", p], capture_output=True, text=True)
        if r.returncode == 0:
            return r.stdout.split(":")[0].split(",")[0].strip()
    return None


def main():
    repo = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.dirname(
        os.path.abspath(__file__)))
    listed = package_lists(repo)
    deps, ask = set(), sorted(listed)
    for level in range(2):  # the listed packages' dependencies, and theirs (one call each)
        r = subprocess.run(["apt-cache", "depends", "--no-recommends", "--no-suggests"] + ask,
                           capture_output=True, text=True)
        new = {m.group(1) for m in re.finditer(r"Depends: <?([^\s>:]+)", r.stdout)} - deps
        deps |= new
        ask = sorted(new)
    bad = []
    for prog, where in sorted(programs(repo).items()):
        path = shutil.which(prog, path="/usr/sbin:/usr/bin:/sbin:/bin")
        if not path:
            bad.append(f"{prog} (called in {where}): not installed here at all")
            continue
        pkg = owner(path)
        if pkg is None:
            bad.append(f"{prog} (called in {where}): {path} belongs to no Debian package")
            continue
        prio = subprocess.run(["dpkg-query", "-W", "-f=${Priority}", pkg], capture_output=True,
                              text=True).stdout.strip()
        ok = pkg in listed or pkg in deps or prio == "required"
        print(f"{'ok ' if ok else 'MISSING'} {prog:24s} {pkg:28s} {prio:10s} ({where})")
        if not ok:
            bad.append(f"{prog} (called in {where}): package {pkg} is in no install list")
    for b in bad:
        print("error:", b, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
