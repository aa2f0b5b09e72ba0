#!/usr/bin/env python3
"""Generate urdf/maglev.urdf, the robot description of the maglev positioning rig.

The rig is the 6-DOF magnetically suspended platform of "Design of Magnetically
Suspended Frictionless Manipulator": a stator (maglev_base) carrying 14 coils,
8 gap sensors and 4 landing pads, and a free-floating platform (maglev_platform)
carrying the 14 permanent magnets, the 8 sensor targets and 4 landing feet.

This script is the only place where the rig's geometry constants live. The URDF
it writes is the single source of positions for everything else (the C core
reads the frames by link name, see include/maglev/rig.h), so the link names and
frame conventions below are an interface:

  coil_<kind>_<id>    child of maglev_base,     origin = coil centre,   +z = coil axis
  magnet_<kind>_<id>  child of maglev_platform, origin = magnet centre, +z = magnetisation
  gap_sensor_<n>      child of maglev_base,     origin = sensor face,   +z = measuring axis
  gap_target_<n>      child of maglev_platform, origin = beam spot on the target,
                                                +z = surface normal (toward the sensor)
  landing_pad_<n>     child of maglev_base,     origin = pad contact surface, +z up
  landing_foot_<n>    child of maglev_platform, origin = platform point above the pad
  every fixed joint is named <child link>_joint; maglev_platform hangs from
  maglev_base by the floating joint platform_joint (identity at the nominal pose).

Usage (stdlib only, python3):
  python3 tools/make_urdf.py            write urdf/maglev.urdf
  python3 tools/make_urdf.py --check    exit 1 (printing a diff) if urdf/maglev.urdf
                                        differs from what would be generated, or if
                                        the generated geometry fails its self-check
"""

import argparse
import difflib
import math
import os
import sys
import xml.etree.ElementTree as ET

PI = math.pi
HALF_PI = math.pi / 2.0

# ---------------------------------------------------------------------------
# Geometry constants (metres, kg). Platform frame = base frame at the nominal pose.
# ---------------------------------------------------------------------------
A = 0.050  # centering magnets' distance from the centre (x or y)
B = 0.041  # stabilizing magnets' x offset
C = 0.028  # levitating magnets' x and y offset
E = 0.025  # centering magnets' height above/below the centre

CEN_MAGNET_R, CEN_MAGNET_L = 0.002, 0.004  # centering and stabilizing magnets
LEV_MAGNET_R, LEV_MAGNET_L = 0.005, 0.010  # levitating magnets
AIR_GAP = 0.002                            # magnet face to coil face (centering, stabilizing)
CEN_COIL_R, CEN_COIL_L = 0.009, 0.010      # centering and stabilizing coils
LEV_COIL_R, LEV_COIL_L = 0.015, 0.040      # levitating coils
CEN_COIL_OFFSET = CEN_MAGNET_L / 2 + AIR_GAP + CEN_COIL_L / 2  # 0.009, magnet to coil centre
LEV_COIL_RISE = 0.015                      # levitating coil centre above its magnet centre

PLATFORM_MASS = 0.22
PLATFORM_INERTIA = (3.25e-4, 3.31e-4, 3.24e-4)  # ixx, iyy, izz; off-diagonals 0

PLATE_SIZE, PLATE_T = 0.100, 0.003   # top and bottom plates
PLATE_Z = 0.0265                     # plate centres at +-PLATE_Z (outer faces at +-0.028)
POST_SIZE, POST_L = 0.010, 0.050     # corner bars
POST_XY = 0.045
SIDE_BAR_L, SIDE_BAR_W, SIDE_BAR_H = 0.070, 0.005, 0.010  # side bars along x
SIDE_BAR_Y = 0.0475  # outer face flush with y = +-0.050, the surface gap sensors 7, 8 see

GAP_NOMINAL = 0.002
SENSOR_BODY_R, SENSOR_BODY_L = 0.004, 0.010
TARGET_SIZE, TARGET_T = 0.008, 0.0005
PLATFORM_HALF = 0.050    # platform's nominal volume: |x|,|y| <= 0.050, |z| <= 0.028
PLATFORM_HALF_Z = 0.028

PAD_XY, PAD_TOP_Z, FOOT_Z = 0.020, -0.0295, -0.028
PAD_R, PAD_L = 0.003, 0.005

BASE_PLATE_SIZE, BASE_PLATE_T, BASE_PLATE_Z = 0.160, 0.005, -0.0425
BASE_TOP = BASE_PLATE_Z + BASE_PLATE_T / 2  # -0.040
BRACKET_T = 0.006         # thickness of the coil and sensor posts
LEV_POST_XY = 0.068       # levitating coil posts stand at the base plate's corners
LEV_POST_SIZE = 0.008
LEV_ARM_T = 0.005         # arms lie on top of the levitating coils

MATERIALS = [
    ("aluminium", (0.77, 0.78, 0.80, 1.0)),
    ("magnet_red", (0.55, 0.05, 0.05, 1.0)),
    ("copper", (0.72, 0.45, 0.20, 1.0)),
    ("base_grey", (0.30, 0.30, 0.32, 1.0)),
    ("bracket_grey", (0.45, 0.45, 0.47, 1.0)),
    ("sensor_blue", (0.10, 0.25, 0.75, 1.0)),
    ("target_grey", (0.85, 0.85, 0.85, 1.0)),
    ("pad_black", (0.05, 0.05, 0.05, 1.0)),
]

# Unit direction -> rpy whose rotation maps the link's +z onto that direction.
AXIS_RPY = {
    (0, 0, 1): (0.0, 0.0, 0.0),
    (0, 0, -1): (PI, 0.0, 0.0),
    (1, 0, 0): (0.0, HALF_PI, 0.0),
    (-1, 0, 0): (0.0, -HALF_PI, 0.0),
    (0, 1, 0): (-HALF_PI, 0.0, 0.0),
    (0, -1, 0): (HALF_PI, 0.0, 0.0),
}
PX, NX, PY, NY, PZ, NZ = (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)


def magnets():
    """(kind, id, centre, magnetisation) in the platform frame."""
    out = []
    for suffix, z in (("", E), ("p", -E)):
        out += [
            ("centering", "A" + suffix, (0.0, A, z), PY),
            ("centering", "B" + suffix, (A, 0.0, z), PX),
            ("centering", "C" + suffix, (0.0, -A, z), NY),
            ("centering", "D" + suffix, (-A, 0.0, z), NX),
        ]
    out += [
        ("stabilizing", "E", (-B, A, 0.0), PY),
        ("stabilizing", "F", (B, -A, 0.0), NY),
    ]
    out += [
        ("levitating", "G", (C, C, 0.0), PZ),
        ("levitating", "H", (C, -C, 0.0), PZ),
        ("levitating", "I", (-C, -C, 0.0), PZ),
        ("levitating", "J", (-C, C, 0.0), PZ),
    ]
    return out


def coils():
    """(kind, id, centre, axis) in the base frame, one per magnet.

    Centering/stabilizing coils sit outward of their magnet along its axis, their
    +z pointing back at the magnet. Levitating coils sit above their magnet (which
    is inside the bore), +z up.
    """
    out = []
    for kind, mid, p, m in magnets():
        if kind == "levitating":
            out.append((kind, mid, (p[0], p[1], p[2] + LEV_COIL_RISE), PZ))
        else:
            centre = tuple(p[i] + CEN_COIL_OFFSET * m[i] for i in range(3))
            out.append((kind, mid, centre, tuple(-v for v in m)))
    return out


def sensors():
    """(n, sensor face, measuring axis, target point) ; target normal = -axis."""
    out = []
    t = 0.040
    for n, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, -1), (-1, 1)), start=1):
        out.append((n, (sx * t, sy * t, -PLATFORM_HALF_Z), PZ))
    out.append((5, (PLATFORM_HALF, 0.020, 0.0), NX))
    out.append((6, (PLATFORM_HALF, -0.020, 0.0), NX))
    out.append((7, (0.020, PLATFORM_HALF, 0.0), NY))
    out.append((8, (-0.020, PLATFORM_HALF, 0.0), NY))
    res = []
    for n, target, axis in out:
        face = tuple(target[i] - GAP_NOMINAL * axis[i] for i in range(3))
        res.append((n, face, axis, target))
    return res


def pads():
    """(n, pad contact point in base, foot point in platform)."""
    return [(n, (sx * PAD_XY, sy * PAD_XY, PAD_TOP_Z), (sx * PAD_XY, sy * PAD_XY, FOOT_Z))
            for n, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, -1), (-1, 1)), start=1)]


# ---------------------------------------------------------------------------
# Formatting
# ---------------------------------------------------------------------------
def fnum(v):
    """Lengths: %.9g (removes float noise such as 0.059000000000000004)."""
    if abs(v) < 1e-15:
        return "0"
    return "%.9g" % v


def fang(v):
    """Angles: repr, so that pi/2 reads 1.5707963267948966 exactly."""
    if abs(v) < 1e-15:
        return "0"
    return repr(float(v))


def origin(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)):
    return '<origin xyz="%s" rpy="%s"/>' % (" ".join(fnum(v) for v in xyz),
                                            " ".join(fang(v) for v in rpy))


def box(size):
    return '<box size="%s"/>' % " ".join(fnum(v) for v in size)


def cylinder(radius, length):
    return '<cylinder radius="%s" length="%s"/>' % (fnum(radius), fnum(length))


def visual(name, geom, material, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)):
    return [
        '    <visual name="%s">' % name,
        "      " + origin(xyz, rpy),
        "      <geometry>" + geom + "</geometry>",
        '      <material name="%s"/>' % material,
        "    </visual>",
    ]


def link(name, body=()):
    if not body:
        return ['  <link name="%s"/>' % name]
    return ['  <link name="%s">' % name] + list(body) + ["  </link>"]


def fixed_joint(child, parent, xyz, axis=PZ):
    return [
        '  <joint name="%s_joint" type="fixed">' % child,
        '    <parent link="%s"/>' % parent,
        '    <child link="%s"/>' % child,
        "    " + origin(xyz, AXIS_RPY[axis]),
        "  </joint>",
    ]


# ---------------------------------------------------------------------------
# Visuals of the two bodies
# ---------------------------------------------------------------------------
def base_visuals():
    """Base plate plus grey posts holding every coil, side sensor and pad."""
    v = visual("base_plate", box((BASE_PLATE_SIZE, BASE_PLATE_SIZE, BASE_PLATE_T)),
               "base_grey", (0.0, 0.0, BASE_PLATE_Z))
    col = {c[1]: c for c in coils()}

    def post(name, cx, cy, sx, sy, ztop):
        h = ztop - BASE_TOP
        return visual(name, box((sx, sy, h)), "bracket_grey", (cx, cy, BASE_TOP + h / 2))

    # Centering coils: one post per side behind the coil pair (X and Xp).
    for cid in ("A", "B", "C", "D"):
        _, _, p, ax = col[cid]
        out = (-ax[0], -ax[1])  # outward direction
        r = CEN_COIL_OFFSET + A + CEN_COIL_L / 2 + BRACKET_T / 2
        ztop = E + CEN_COIL_R
        wide = 2 * CEN_COIL_R - 0.006
        sx, sy = (BRACKET_T, wide) if out[0] else (wide, BRACKET_T)
        v += post("bracket_coil_%s_%sp" % (cid, cid), out[0] * r, out[1] * r, sx, sy, ztop)
    # Stabilizing coils: a post behind each.
    for cid in ("E", "F"):
        _, _, p, ax = col[cid]
        out_y = -ax[1]
        r = abs(p[1]) + CEN_COIL_L / 2 + BRACKET_T / 2
        v += post("bracket_coil_%s" % cid, p[0], out_y * r, 2 * CEN_COIL_R - 0.006, BRACKET_T,
                  CEN_COIL_R)
    # Levitating coils: corner posts with arms lying on top of the coils, above the
    # platform (the coils reach down through holes in the top plate).
    arm_z = LEV_COIL_RISE + LEV_COIL_L / 2 + LEV_ARM_T / 2
    for cid in ("G", "H", "I", "J"):
        _, _, p, _ = col[cid]
        qx = math.copysign(LEV_POST_XY, p[0])
        qy = math.copysign(LEV_POST_XY, p[1])
        v += post("bracket_coil_%s_post" % cid, qx, qy, LEV_POST_SIZE, LEV_POST_SIZE,
                  arm_z + LEV_ARM_T / 2)
        dx, dy = qx - p[0], qy - p[1]
        v += visual("bracket_coil_%s_arm" % cid,
                    box((math.hypot(dx, dy), LEV_POST_SIZE, LEV_ARM_T)), "bracket_grey",
                    ((p[0] + qx) / 2, (p[1] + qy) / 2, arm_z), (0.0, 0.0, math.atan2(dy, dx)))
    # Side gap sensors (5..8) stand on posts; 1..4 sit on the base plate already.
    for n, face, axis, _ in sensors():
        if axis == PZ:
            continue
        back = tuple(face[i] - SENSOR_BODY_L / 2 * axis[i] for i in range(3))
        w = 2 * SENSOR_BODY_R - 0.002
        along = SENSOR_BODY_L - 0.002
        sx, sy = (along, w) if axis[0] else (w, along)
        v += post("bracket_sensor_%d" % n, back[0], back[1], sx, sy, back[2] - SENSOR_BODY_R)
    # Landing pads on short posts.
    for n, pad, _ in pads():
        v += post("bracket_pad_%d" % n, pad[0], pad[1], 0.004, 0.004, pad[2] - PAD_L)
    return v


def platform_body():
    ixx, iyy, izz = PLATFORM_INERTIA
    body = [
        "    <inertial>",
        "      " + origin(),
        '      <mass value="%s"/>' % fnum(PLATFORM_MASS),
        '      <inertia ixx="%s" ixy="0" ixz="0" iyy="%s" iyz="0" izz="%s"/>'
        % (fnum(ixx), fnum(iyy), fnum(izz)),
        "    </inertial>",
    ]
    plate = box((PLATE_SIZE, PLATE_SIZE, PLATE_T))
    body += visual("top_plate", plate, "aluminium", (0.0, 0.0, PLATE_Z))
    body += visual("bottom_plate", plate, "aluminium", (0.0, 0.0, -PLATE_Z))
    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, -1), (-1, 1)), start=1):
        body += visual("corner_bar_%d" % i, box((POST_SIZE, POST_SIZE, POST_L)), "aluminium",
                       (sx * POST_XY, sy * POST_XY, 0.0))
    for name, sy in (("side_bar_pos_y", 1), ("side_bar_neg_y", -1)):
        body += visual(name, box((SIDE_BAR_L, SIDE_BAR_W, SIDE_BAR_H)), "aluminium",
                       (0.0, sy * SIDE_BAR_Y, 0.0))
    return body


# ---------------------------------------------------------------------------
# The document
# ---------------------------------------------------------------------------
def generate():
    L = [
        '<?xml version="1.0"?>',
        "<!-- GENERATED by tools/make_urdf.py - do not edit; change the script and rerun it.",
        "     Maglev positioning rig: maglev_base (stator, fixed; origin = nominal hover centre,",
        "     z up) and maglev_platform (floating). Frame conventions: see the script's docstring.",
        "     Units: metres, kilograms, radians. -->",
        '<robot name="maglev">',
        "",
    ]
    for name, rgba in MATERIALS:
        L.append('  <material name="%s"><color rgba="%s"/></material>'
                 % (name, " ".join("%g" % c for c in rgba)))
    L += ["", "  <!-- Bodies -->"]
    L += link("maglev_base", base_visuals())
    L += link("maglev_platform", platform_body())
    L += [
        '  <joint name="platform_joint" type="floating">',
        '    <parent link="maglev_base"/>',
        '    <child link="maglev_platform"/>',
        "    " + origin(),
        "  </joint>",
    ]

    L += ["", "  <!-- Magnets (on the platform): origin = magnet centre, +z = magnetisation -->"]
    for kind, mid, p, m in magnets():
        r, l = (LEV_MAGNET_R, LEV_MAGNET_L) if kind == "levitating" else (CEN_MAGNET_R, CEN_MAGNET_L)
        name = "magnet_%s_%s" % (kind, mid)
        L += link(name, visual(name, cylinder(r, l), "magnet_red"))
        L += fixed_joint(name, "maglev_platform", p, m)

    L += ["", "  <!-- Coils (on the base): origin = coil centre, +z = coil axis -->"]
    for kind, cid, p, ax in coils():
        r, l = (LEV_COIL_R, LEV_COIL_L) if kind == "levitating" else (CEN_COIL_R, CEN_COIL_L)
        name = "coil_%s_%s" % (kind, cid)
        L += link(name, visual(name, cylinder(r, l), "copper"))
        L += fixed_joint(name, "maglev_base", p, ax)

    L += ["", "  <!-- Gap sensors (on the base): origin = sensor face, +z = measuring axis;",
          "       targets (on the platform): origin = beam spot, +z = normal toward the sensor -->"]
    for n, face, axis, target in sensors():
        s, t = "gap_sensor_%d" % n, "gap_target_%d" % n
        L += link(s, visual(s, cylinder(SENSOR_BODY_R, SENSOR_BODY_L), "sensor_blue",
                            (0.0, 0.0, -SENSOR_BODY_L / 2)))
        L += fixed_joint(s, "maglev_base", face, axis)
        L += link(t, visual(t, box((TARGET_SIZE, TARGET_SIZE, TARGET_T)), "target_grey",
                            (0.0, 0.0, -TARGET_T / 2)))
        L += fixed_joint(t, "maglev_platform", target, tuple(-v for v in axis))

    L += ["", "  <!-- Landing pads (on the base): origin = contact surface, +z up;",
          "       landing feet (on the platform): the bottom-plate point above each pad -->"]
    for n, pad, foot in pads():
        p, f = "landing_pad_%d" % n, "landing_foot_%d" % n
        L += link(p, visual(p, cylinder(PAD_R, PAD_L), "pad_black", (0.0, 0.0, -PAD_L / 2)))
        L += fixed_joint(p, "maglev_base", pad)
        L += link(f)
        L += fixed_joint(f, "maglev_platform", foot)

    L += ["</robot>", ""]
    return "\n".join(L)


# ---------------------------------------------------------------------------
# Self-check of a generated document (parses the XML, not the tables above)
# ---------------------------------------------------------------------------
def _rpy_matrix(r, p, y):
    """URDF convention: R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def _vec(s):
    return [float(x) for x in s.split()]


def _near(u, v, tol=1e-9):
    return all(abs(a - b) <= tol for a, b in zip(u, v))


def _aabb(xyz, R, geom):
    """Axis-aligned bounds of a visual (xyz, R in the parent body) -> (lo, hi)."""
    if geom.tag == "box":
        half = [s / 2 for s in _vec(geom.get("size"))]
    else:  # cylinder along local z
        r, l = float(geom.get("radius")), float(geom.get("length"))
        half = [r, r, l / 2]
    ext = [sum(abs(R[i][j]) * half[j] for j in range(3)) for i in range(3)]
    return [xyz[i] - ext[i] for i in range(3)], [xyz[i] + ext[i] for i in range(3)]


def self_check(text):
    """Return a list of problems found in the generated URDF text (empty = fine)."""
    errs = []
    root = ET.fromstring(text)
    links = [l.get("name") for l in root.findall("link")]
    if len(set(links)) != len(links):
        errs.append("duplicate link names")
    frames = {}   # child -> (parent, xyz, R)
    for j in root.findall("joint"):
        child, parent = j.find("child").get("link"), j.find("parent").get("link")
        o = j.find("origin")
        xyz, rpy = _vec(o.get("xyz")), _vec(o.get("rpy"))
        if child in frames:
            errs.append("%s has two parents" % child)
        frames[child] = (parent, xyz, _rpy_matrix(*rpy))
        want = "platform_joint" if child == "maglev_platform" else child + "_joint"
        if j.get("name") != want:
            errs.append("joint %s should be named %s" % (j.get("name"), want))
        want_type = "floating" if child == "maglev_platform" else "fixed"
        if j.get("type") != want_type:
            errs.append("joint %s should be %s" % (j.get("name"), want_type))
        if any(a not in (0.0, HALF_PI, -HALF_PI, PI) for a in rpy):
            errs.append("joint %s: angles must be exact right angles" % j.get("name"))
    if sorted(frames) != sorted(l for l in links if l != "maglev_base"):
        errs.append("links and joints do not match one parent per link")

    def z_axis(name):
        R = frames[name][2]
        return [R[0][2], R[1][2], R[2][2]]

    def pos(name):
        return frames[name][1]

    def unit(v):
        n = math.sqrt(sum(x * x for x in v))
        return [x / n for x in v]

    def under(name, parent):
        if frames.get(name, (None,))[0] != parent:
            errs.append("%s is not a child of %s" % (name, parent))
            return False
        return True

    kinds = {"centering": ["A", "B", "C", "D", "Ap", "Bp", "Cp", "Dp"],
             "stabilizing": ["E", "F"], "levitating": ["G", "H", "I", "J"]}
    for kind, ids in kinds.items():
        for i in ids:
            m, c = "magnet_%s_%s" % (kind, i), "coil_%s_%s" % (kind, i)
            if not (under(m, "maglev_platform") and under(c, "maglev_base")):
                continue
            d = [pos(m)[k] - pos(c)[k] for k in range(3)]
            dist = math.sqrt(sum(x * x for x in d))
            if kind == "levitating":
                if not (_near(z_axis(c), PZ) and _near(z_axis(m), PZ)):
                    errs.append("%s/%s axes must be +Z" % (c, m))
                if not _near(d, (0.0, 0.0, -LEV_COIL_RISE)):
                    errs.append("%s must be %g above %s" % (c, LEV_COIL_RISE, m))
            else:
                if not _near(z_axis(c), unit(d)):
                    errs.append("%s +z does not point at %s" % (c, m))
                if not _near(z_axis(m), [-x for x in z_axis(c)]):
                    errs.append("%s is not magnetised toward %s" % (m, c))
                if abs(dist - CEN_COIL_OFFSET) > 1e-9:
                    errs.append("%s is %.6f from %s, want %g" % (c, dist, m, CEN_COIL_OFFSET))
    for n in range(1, 9):
        s, t = "gap_sensor_%d" % n, "gap_target_%d" % n
        if not (under(s, "maglev_base") and under(t, "maglev_platform")):
            continue
        want = [pos(s)[k] + GAP_NOMINAL * z_axis(s)[k] for k in range(3)]
        if not _near(pos(t), want):
            errs.append("%s is not %g from %s along its axis" % (t, GAP_NOMINAL, s))
        if not _near(z_axis(t), [-x for x in z_axis(s)]):
            errs.append("%s normal is not opposite %s axis" % (t, s))
    for n in range(1, 5):
        p, f = "landing_pad_%d" % n, "landing_foot_%d" % n
        if not (under(p, "maglev_base") and under(f, "maglev_platform")):
            continue
        d = [pos(f)[k] - pos(p)[k] for k in range(3)]
        if not (abs(d[0]) < 1e-12 and abs(d[1]) < 1e-12 and d[2] > 0):
            errs.append("%s is not right above %s" % (f, p))
        if not (_near(z_axis(p), PZ) and _near(z_axis(f), PZ)):
            errs.append("%s/%s must have identity orientation" % (p, f))
    expected = 2 + 14 * 2 + 8 * 2 + 4 * 2  # bodies, magnets+coils, sensors+targets, pads+feet
    if len(links) != expected:
        errs.append("%d links, want %d" % (len(links), expected))

    # Inertial: only the platform has one, with the specified values.
    for l in root.findall("link"):
        if l.find("inertial") is not None and l.get("name") != "maglev_platform":
            errs.append("%s must not have an inertial" % l.get("name"))
    pl = [l for l in root.findall("link") if l.get("name") == "maglev_platform"]
    if pl:
        inert = pl[0].find("inertial")
        iv = inert.find("inertia")
        if float(inert.find("mass").get("value")) != PLATFORM_MASS or \
                _vec(inert.find("origin").get("xyz")) != [0.0, 0.0, 0.0] or \
                [float(iv.get(k)) for k in ("ixx", "iyy", "izz")] != list(PLATFORM_INERTIA) or \
                any(float(iv.get(k)) != 0.0 for k in ("ixy", "ixz", "iyz")):
            errs.append("maglev_platform inertial differs from the specification")

    # Nothing fixed to the base may intrude into the platform's nominal volume, except
    # the levitating coils, which pass through holes in the top plate.
    vol_lo = (-PLATFORM_HALF, -PLATFORM_HALF, -PLATFORM_HALF_Z)
    vol_hi = (PLATFORM_HALF, PLATFORM_HALF, PLATFORM_HALF_Z)
    for l in root.findall("link"):
        name = l.get("name")
        if name != "maglev_base" and frames.get(name, ("",))[0] != "maglev_base":
            continue
        if name == "maglev_platform" or name.startswith("coil_levitating_"):
            continue
        fx, fR = ([0.0] * 3, _rpy_matrix(0, 0, 0)) if name == "maglev_base" \
            else (frames[name][1], frames[name][2])
        for vis in l.findall("visual"):
            o = vis.find("origin")
            vR = _rpy_matrix(*_vec(o.get("rpy")))
            vx = _vec(o.get("xyz"))
            R = [[sum(fR[i][k] * vR[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
            x = [fx[i] + sum(fR[i][k] * vx[k] for k in range(3)) for i in range(3)]
            lo, hi = _aabb(x, R, list(vis.find("geometry"))[0])
            if all(lo[i] < vol_hi[i] - 1e-9 and hi[i] > vol_lo[i] + 1e-9 for i in range(3)):
                errs.append("visual %s of %s intrudes into the platform volume" %
                            (vis.get("name"), name))
    return errs


def main():
    pkg = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="compare with the file instead of writing it; exit 1 on difference")
    ap.add_argument("--output", default=os.path.join(pkg, "urdf", "maglev.urdf"),
                    help="URDF path (default: urdf/maglev.urdf in the package)")
    args = ap.parse_args()

    text = generate()
    problems = self_check(text)
    for p in problems:
        print("make_urdf: self-check: " + p, file=sys.stderr)

    if args.check:
        try:
            with open(args.output, encoding="utf-8") as f:
                current = f.read()
        except OSError as e:
            print("make_urdf: cannot read %s: %s" % (args.output, e), file=sys.stderr)
            return 1
        if current != text:
            rel = os.path.relpath(args.output, pkg)
            sys.stdout.writelines(difflib.unified_diff(
                current.splitlines(True), text.splitlines(True),
                fromfile=rel + " (committed)", tofile=rel + " (generated)"))
            print("make_urdf: %s is out of date; run python3 tools/make_urdf.py" % rel,
                  file=sys.stderr)
            return 1
        return 1 if problems else 0

    if problems:
        return 1
    os.makedirs(os.path.dirname(args.output), exist_ok=True)
    with open(args.output, "w", encoding="utf-8") as f:
        f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
