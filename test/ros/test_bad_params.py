#!/usr/bin/env python3
"""rostest: start-up with a bad parameter or a bad URDF. For each, maglev_node is started
in a namespace of its own with the package's configuration and one thing wrong: it exits
with status 1 and a message that names the bad parameter, says nothing was energised, and
never publishes a state (the loop never ran)."""
import os
import subprocess
import unittest

import rosgraph
import rospkg
import rosparam
import rospy
import rostest

PKG = rospkg.RosPack().get_path("maglev_bench")
FILES = ["rig.yaml", "sensors.yaml", "limits.yaml", "controller.yaml", "sim.yaml"]
URDF = open(os.path.join(PKG, "urdf/maglev.urdf")).read()


def configure(ns, overrides, urdf=URDF, extra=()):
    for f in FILES + list(extra):
        for params, sub in rosparam.load_file(os.path.join(PKG, "config", f),
                                              default_namespace=ns):
            rosparam.upload_params(sub, params)
    if urdf is not None:
        rospy.set_param(ns + "/robot_description", urdf)
    for k, v in overrides.items():
        rospy.set_param(ns + "/" + k, v)


def start(ns, private=()):
    args = ["rosrun", "maglev_bench", "maglev_node", "__ns:=" + ns] + list(private)
    r = subprocess.run(args, capture_output=True, text=True, timeout=120)
    return r.returncode, r.stdout + r.stderr


class BadParamsTest(unittest.TestCase):
    n = 0

    def case(self, overrides, want, urdf=URDF, private=(), extra=()):
        BadParamsTest.n += 1
        ns = "/bad%d" % BadParamsTest.n
        configure(ns, overrides, urdf, extra)
        rc, out = start(ns, private)
        self.assertEqual(rc, 1, out)
        self.assertIn("not started, nothing energised", out)
        self.assertIn(want, out)
        if want.startswith("/maglev_node/"):  # (the full resolved name, as the bench's)
            self.assertIn("parameter %s%s" % (ns, want), out)
        # the loop never ran: nothing was ever published under the namespace
        topics = [t for t, _ in rosgraph.Master("/test").getPublishedTopics(ns)]
        self.assertNotIn(ns + "/state", topics)
        return out

    def test_a_long_namespace_keeps_the_reason(self):
        # the reason comes after the namespace: a long one must not cut it off
        ns = "/" + "n" * 390
        configure(ns, {"loop/rate_hz": 1.0})
        rc, out = start(ns)
        self.assertEqual(rc, 1, out)
        self.assertIn("parameter %s/loop/rate_hz: 1" % ns, out)
        self.assertIn("is outside", out)

    def test_a_limit_out_of_range(self):
        self.case({"rig/levitating/current_limit_a": -1.0}, "rig/levitating/current_limit_a")

    def test_a_gain_that_is_not_a_number(self):
        self.case({"controller/bandwidth_trans_hz": "fast"}, "controller/bandwidth_trans_hz")

    def test_a_bandwidth_beyond_the_loop_rate(self):
        self.case({"controller/bandwidth_trans_hz": 400.0, "loop/rate_hz": 2000.0},
                  "1/20 of the loop rate")

    def test_an_unknown_plant(self):
        self.case({"sim/plant": "wooden"}, "'wooden' is not a plant")

    def test_lists_of_the_hidden_truth(self):
        # ROS arrays reach the list parameters: an element out of range is named by its
        # index, a list of the wrong length by its count, a scalar for a list refused
        self.case({"sim/deviation/sensor_gain": [1.0, 1.0, 1.5, 1.0, 1.0, 1.0, 1.0, 1.0]},
                  "sim/deviation/sensor_gain[2]: 1.5 is outside 0.8 .. 1.2")
        self.case({"sim/deviation/coil_force_scale": [1.0] * 13},
                  "sim/deviation/coil_force_scale: 13 values for the rig's 14 coils")
        self.case({"sim/deviation/com_offset_m": 1e-4},
                  "sim/deviation/com_offset_m: must be a list")
        self.case({"sim/deviation/sensor_offset_m": [0.0, "x"] + [0.0] * 6},
                  "sim/deviation/sensor_offset_m[1]: not a number")

    def test_an_unknown_backend(self):
        self.case({}, "/maglev_node/backend: 'ethercat'", private=["_backend:=ethercat"])

    def test_a_node_setting_out_of_range_or_of_the_wrong_kind(self):
        # the node's own settings come through its parameter table (node_params.c)
        self.case({}, "/maglev_node/frame_prefix: 'bench_b' is not letters", private=["_frame_prefix:=bench_b"])
        self.case({}, "/maglev_node/tf_rate_hz: 0 is outside 0.01 .. 1000 Hz", private=["_tf_rate_hz:=0"])
        self.case({}, "/maglev_node/print_status: must be true or false", private=["_print_status:=2"])
        self.case({}, "/maglev_node/move_settle_s: 6 s must be below move_time_limit_s (5 s)",
                  private=["_move_settle_s:=6.0"])

    def test_the_papers_printed_windings(self):
        # config/paper_windings.yaml (bench.launch windings:=paper), and each of its three
        # reasons alone: a wire that cannot be wound, a supply that cannot drive the limit
        # through the hot winding, a bias that runs the winding away thermally
        self.case({}, "rig/centering/wire_d_m: 1000 turns of 0.500 mm wire need 196.3 mm^2 "
                  "of copper, 3.93 of the 50.0 mm^2 window (at most 0.9): the winding "
                  "cannot be wound", extra=["paper_windings.yaml"])
        wires = {"rig/%s/wire_d_m" % k: 0.0 for k in ("centering", "stabilizing", "levitating")}
        self.case(dict(wires), "rig/amplifier/supply_v: 24 V cannot drive the centering "
                  "coils to their 2 A limit: 57.5 V through the winding hot (28.75 ohm at "
                  "130 C)", extra=["paper_windings.yaml"])
        self.case({"rig/operating_point": "configured"}, "coil_centering_A: its 1.000 A bias "
                  "has no steady state (a thermal runaway), above the insulation's 130 C")

    def test_a_windings_launch_argument_that_is_neither_choice(self):
        # bench.launch windings:=Paper (a typo) is refused by roslaunch itself, naming the
        # value, rather than silently taken for the derived windings; nothing is started
        r = subprocess.run(["roslaunch", "maglev_bench", "bench.launch", "windings:=Paper",
                            "ns:=bad_windings"], capture_output=True, text=True, timeout=120)
        self.assertNotEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("windings must be derived or paper, not Paper", r.stdout + r.stderr)
        topics = [t for t, _ in rosgraph.Master("/test").getPublishedTopics("/bad_windings")]
        self.assertNotIn("/bad_windings/state", topics)

    def test_no_urdf(self):
        self.case({}, "robot_description: missing", urdf=None)

    def test_a_urdf_with_nan_inertia(self):
        bad = URDF.replace('ixx="0.000325"', 'ixx="nan"', 1)
        self.assertNotEqual(bad, URDF)
        self.case({}, "rig: maglev_platform: inertia is not positive definite", urdf=bad)

    def test_a_urdf_without_a_coil(self):
        bad = URDF
        for tag, end in (('<link name="coil_levitating_G"', "</link>"),
                         ('<joint name="coil_levitating_G_joint"', "</joint>")):
            i = bad.index(tag)
            bad = bad[:i] + bad[bad.index(end, i) + len(end):]
        self.case({}, "rig: magnet_levitating_G: no paired coil", urdf=bad)

    def test_a_urdf_with_a_sensor_without_an_axis(self):
        # a sensor's measuring axis is its joint's +z: NaN in its orientation (urdfdom
        # refuses the number), and a sensor with no joint at all (no pose, no axis)
        bad = URDF.replace('<child link="gap_sensor_1"/>\n    <origin xyz="0.04 0.04 -0.03" '
                           'rpy="0 0 0"/>', '<child link="gap_sensor_1"/>\n    <origin '
                           'xyz="0.04 0.04 -0.03" rpy="nan 0 0"/>', 1)
        self.assertNotEqual(bad, URDF)
        self.case({}, "not a valid URDF (urdfdom could not parse it)", urdf=bad)
        i = URDF.index('<joint name="gap_sensor_3_joint"')
        bad = URDF[:i] + URDF[URDF.index("</joint>", i) + len("</joint>"):]
        self.case({}, "not a valid URDF (urdfdom could not parse it)", urdf=bad)

    def test_a_urdf_with_a_printf_format_in_a_name(self):
        # urdfdom 3.0 logs names it cannot use through printf (ros/urdfdom#243): a %n there
        # crashed the fuzzer; the node refuses the description before urdfdom sees it
        bad = URDF.replace('<material name="aluminium">', '<material name="alum%nium">', 1)
        self.assertNotEqual(bad, URDF)
        self.case({}, "robot_description: URDF: the description has a '%' (line 8)", urdf=bad)


if __name__ == "__main__":
    rospy.init_node("test_bad_params")
    rostest.rosrun("maglev_bench", "test_bad_params", BadParamsTest)
