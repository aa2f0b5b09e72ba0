#!/usr/bin/env python3
"""Print a URDF with every link name prefixed, for several benches in one ROS graph:

  prefix_urdf.py PREFIX [URDF]      (URDF: the package's urdf/maglev.urdf)

PREFIX such as "bench_a/" goes before every link's name and every joint's parent and child
link (so robot_state_publisher's frames are bench_a/maglev_base, bench_a/coil_...); the
node is told the same prefix (~frame_prefix) and reads the rig without it. The launch
files run this with their frame_prefix argument."""
import os
import re
import sys


def prefixed(text, prefix):
    if not re.fullmatch(r"[A-Za-z0-9_/]*", prefix) or prefix.startswith("/"):
        raise SystemExit("prefix_urdf: a prefix is letters, digits, _ and / (not leading): %r"
                         % prefix)
    text = re.sub(r'(<link\s+name=")', r"\g<1>" + prefix, text)
    return re.sub(r'(<(?:parent|child)\s+link=")', r"\g<1>" + prefix, text)


def main():
    if len(sys.argv) not in (2, 3):
        print(__doc__, file=sys.stderr)
        return 2
    path = sys.argv[2] if len(sys.argv) == 3 else os.path.join(
        os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "urdf", "maglev.urdf")
    with open(path, encoding="utf-8") as f:
        sys.stdout.write(prefixed(f.read(), sys.argv[1]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
