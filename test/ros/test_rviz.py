#!/usr/bin/env python3
"""rostest: rviz with the package's config (rviz/maglev.rviz, as scripts/maglev_rviz gives it
to a bench in any namespace with any frame prefix: here ns bench_a, prefix bench_a/),
rendered headless under Xvfb
(Mesa's software renderer) while the simulated bench levitates; the screenshot must show
the rig in rviz's 3D view: the coils' copper, the grey platform, base and brackets, the
sensors' blue, and the coil-current markers (the force arrows are inside the platform). The screenshot is kept as
$ROS_HOME/maglev_rviz_screenshot.png."""
import os
import shutil
import signal
import subprocess
import sys
import time
import unittest

import rospy
import rostest
from PIL import Image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import maglev_test_util as u  # noqa: E402

import rospkg

PKG = rospkg.RosPack().get_path("maglev_bench")
DISPLAY = ":%d" % (90 + os.getpid() % 9)
NS, PREFIX = "bench_a", "bench_a/"  # (bench_rviz.test's)
OUT = os.path.join(os.environ.get("ROS_HOME", "/tmp"), "maglev_rviz_screenshot.png")


def view_box(img):
    """The 3D view: where rviz's background colour (48, 48, 48) is, less outliers."""
    px = img.load()
    xs, ys = [], []
    for y in range(0, img.size[1], 2):
        for x in range(0, img.size[0], 2):
            r, g, b = px[x, y]
            if abs(r - 48) < 6 and abs(g - 48) < 6 and abs(b - 48) < 6:
                xs.append(x)
                ys.append(y)
    if len(xs) < 1000:
        return None
    xs.sort()
    ys.sort()
    k = len(xs) // 200
    return (xs[k], ys[k], xs[-1 - k], ys[-1 - k])


def classify(img):
    """Shares of the 3D view's pixels by what they look like (RGB, 0-255)."""
    img = img.convert("RGB")
    box = view_box(img)
    if box is None:
        return {"view": 0.0}
    px = list(img.crop(box).getdata())
    n = float(len(px))

    def share(f):
        return sum(1 for p in px if f(*p)) / n

    return {
        "view": (box[2] - box[0]) * (box[3] - box[1]) / float(img.size[0] * img.size[1]),
        # the URDF's colours as rviz shades them
        "copper": share(lambda r, g, b: r > 70 and r > g + 25 and g > b + 10 and g > 55),
        "grey_bodies": share(lambda r, g, b: r > 62 and abs(r - g) < 8 and abs(g - b) < 8),
        "sensor_blue": share(lambda r, g, b: b > 90 and b > r + 50 and b > g + 30),
        # the coil-current markers: translucent red over the coils (positive currents)
        "marker_red": share(lambda r, g, b: r > 110 and g < 70 and b < 70),
    }


def screenshot(remaps, out, ns=None, prefix=None, command=None):
    """rviz with the package's config in the bench's namespace ns with its frame prefix
    (topic remaps added; default bench_rviz.test's), or the command given (run with the
    display in its environment), under a fresh Xvfb; the screenshot, once the picture has
    stopped changing, saved as out and classified."""
    ns = NS if ns is None else ns
    prefix = PREFIX if prefix is None else prefix
    xvfb = subprocess.Popen(["Xvfb", DISPLAY, "-screen", "0", "1280x800x24", "-nolisten",
                             "tcp"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    env = dict(os.environ, DISPLAY=DISPLAY, LIBGL_ALWAYS_SOFTWARE="1")
    rviz = None
    c = {}
    try:
        time.sleep(2.0)
        if xvfb.poll() is not None:
            raise AssertionError("Xvfb did not start")
        # in the bench's namespace with its frame prefix, as bench.launch starts it
        cmd = command or (["rosrun", "maglev_bench", "maglev_rviz", prefix, "__ns:=/" + ns] +
                          list(remaps))
        rviz = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, start_new_session=True)
        # rviz loads its plugins and the robot model, then renders: give it time, and take
        # the shot once the picture has stopped changing
        last = None
        end = time.monotonic() + 120
        while time.monotonic() < end:
            time.sleep(5.0)
            if rviz.poll() is not None:
                raise AssertionError("rviz exited")
            raw = subprocess.run(["xwd", "-root", "-silent", "-display", DISPLAY],
                                 capture_output=True, timeout=30).stdout
            png = subprocess.run(["convert", "xwd:-", "png:-"], input=raw,
                                 capture_output=True, timeout=30).stdout
            with open(out, "wb") as f:
                f.write(png)
            c = classify(Image.open(out))
            if last and c.get("copper", 0) > 0.01 and \
                    abs(c["copper"] - last.get("copper", 0)) < 1e-3:
                break
            last = c
    finally:
        if rviz:
            # (the whole session: a launch's nodes with it)
            os.killpg(rviz.pid, signal.SIGINT)
            try:
                rviz.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(rviz.pid, signal.SIGKILL)
                rviz.wait(5)
        xvfb.terminate()
        xvfb.wait(20)
    img = Image.open(out)
    if img.size != (1280, 800):
        raise AssertionError("screenshot of %s" % (img.size,))
    return classify(img)


def check_rig(test, c):
    test.assertGreater(c["view"], 0.1, c)          # rviz's 3D view is there
    test.assertGreater(c["copper"], 0.01, c)       # the coils (RobotModel)
    test.assertGreater(c["grey_bodies"], 0.1, c)   # platform, base, brackets
    test.assertGreater(c["sensor_blue"], 0.001, c)  # the gap sensors
    test.assertGreater(c["marker_red"], 0.003, c)  # the coil-current markers


class RvizTest(unittest.TestCase):
    def test_screenshot_shows_the_rig(self):
        watch = u.StateWatch("/%s/state" % NS)
        u.wait_for_hold(watch)
        c = screenshot([], OUT)
        rospy.loginfo("final screenshot %s: %s", OUT, c)
        check_rig(self, c)


if __name__ == "__main__":
    rospy.init_node("test_rviz")
    rostest.rosrun("maglev_bench", "test_rviz", RvizTest)
