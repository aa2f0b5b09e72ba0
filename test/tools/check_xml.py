#!/usr/bin/env python3
"""Every XML file of the package parses: the launch files, the rostests' .test files,
package.xml, the URDF (roslaunch refuses a launch file that is not well-formed only when
it is launched, e.g. a "--" inside a comment: this finds it at build time).

  check_xml.py SOURCE_DIR
"""
import glob
import os
import sys
import xml.etree.ElementTree as ET


def main():
    top = sys.argv[1]
    files = sorted(glob.glob(os.path.join(top, "launch", "*.launch")) +
                   glob.glob(os.path.join(top, "test", "ros", "*.test")) +
                   [os.path.join(top, "package.xml"), os.path.join(top, "urdf", "maglev.urdf")])
    bad = 0
    for f in files:
        try:
            ET.parse(f)
        except ET.ParseError as e:
            print("FAIL %s: %s" % (os.path.relpath(f, top), e))
            bad += 1
    print("%d XML files, %d not well-formed" % (len(files), bad))
    return 1 if bad or len(files) < 10 else 0


if __name__ == "__main__":
    sys.exit(main())
