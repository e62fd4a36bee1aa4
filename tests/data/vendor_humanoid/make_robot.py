#!/usr/bin/env python3
"""Writes the vendor_humanoid test robot: vendor_humanoid.urdf and meshes/*.stl.

A humanoid as vendors ship them (issue 13): STL meshes only (binary and one ASCII),
mesh-only <collision>, a floating base joint, no link named Torso, hands with only a
<visual>, <limit effort velocity> but no acceleration limits, and a concave chest (a
column with two shoulder yokes on top) whose convex hull swallows the shoulder-roll links
and overlaps the upper arms by about 2.5 mm at the zero pose, where the real meshes are
clear of each other by centimetres. Deterministic: run it again
and the files are byte for byte the same.

    python3 tests/data/vendor_humanoid/make_robot.py
"""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
MESHES = os.path.join(HERE, "meshes")


def box(c, h):
    """12 outward-wound triangles of the box centred at c with half extents h."""
    x0, x1 = c[0] - h[0], c[0] + h[0]
    y0, y1 = c[1] - h[1], c[1] + h[1]
    z0, z1 = c[2] - h[2], c[2] + h[2]
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
    tris = []
    for a, b, cc, d in quads:
        tris.append((v[a], v[b], v[cc]))
        tris.append((v[a], v[cc], v[d]))
    return tris


def cylinder(z_top, z_bottom, r, n=16, c=(0.0, 0.0)):
    """A closed cylinder along z from z_bottom to z_top (4 n triangles)."""
    tris = []
    ring = [(c[0] + r * math.cos(2 * math.pi * k / n), c[1] + r * math.sin(2 * math.pi * k / n)) for k in range(n)]
    for k in range(n):
        a, b = ring[k], ring[(k + 1) % n]
        tris.append(((a[0], a[1], z_bottom), (b[0], b[1], z_bottom), (b[0], b[1], z_top)))
        tris.append(((a[0], a[1], z_bottom), (b[0], b[1], z_top), (a[0], a[1], z_top)))
        tris.append(((c[0], c[1], z_top), (a[0], a[1], z_top), (b[0], b[1], z_top)))
        tris.append(((c[0], c[1], z_bottom), (b[0], b[1], z_bottom), (a[0], a[1], z_bottom)))
    return tris


def sphere(c, r, rings=6, segments=12):
    """A UV sphere (2 segments (rings - 1) triangles)."""
    def p(i, j):
        th = math.pi * i / rings
        ph = 2 * math.pi * j / segments
        return (c[0] + r * math.sin(th) * math.cos(ph), c[1] + r * math.sin(th) * math.sin(ph), c[2] + r * math.cos(th))
    tris = []
    for i in range(rings):
        for j in range(segments):
            a, b, cc, d = p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)
            if i > 0:
                tris.append((a, b, d))
            if i < rings - 1:
                tris.append((b, cc, d))
    return tris


def normal(t):
    u = [t[1][k] - t[0][k] for k in range(3)]
    w = [t[2][k] - t[0][k] for k in range(3)]
    n = (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])
    L = math.sqrt(sum(x * x for x in n)) or 1.0
    return tuple(x / L for x in n)


def write_binary_stl(name, tris):
    with open(os.path.join(MESHES, name), "wb") as f:
        f.write(b"vendor_humanoid test mesh".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<3f", *normal(t)))
            for v in t:
                f.write(struct.pack("<3f", *v))
            f.write(struct.pack("<H", 0))


def write_ascii_stl(name, tris):
    with open(os.path.join(MESHES, name), "w") as f:
        f.write("solid %s\n" % name)
        for t in tris:
            f.write("  facet normal %.6e %.6e %.6e\n    outer loop\n" % normal(t))
            for v in t:
                f.write("      vertex %.6e %.6e %.6e\n" % v)
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid %s\n" % name)


# ---- meshes (metres, each in its link frame) ----
MESH = {
    # the concave chest: a column and two yokes over the shoulders
    "chest.stl": box((0, 0, 0.17), (0.07, 0.11, 0.16)) + box((0, 0.18, 0.355), (0.05, 0.07, 0.025)) +
                 box((0, -0.18, 0.355), (0.05, 0.07, 0.025)),
    "pelvis.stl": box((0, 0, 0), (0.08, 0.12, 0.05)),  # ASCII (below)
    "head.stl": sphere((0, 0, 0.09), 0.08),
    "shoulder.stl": sphere((0, 0, 0), 0.035),
    "shoulder_roll.stl": box((0, 0, 0), (0.02, 0.025, 0.02)),  # always inside the chest hull
    "upper_arm.stl": cylinder(0.0, -0.18, 0.03),
    "forearm.stl": cylinder(0.0, -0.17, 0.025),
    "hand.stl": box((0, 0, -0.045), (0.03, 0.02, 0.045)),
    "hip.stl": box((0, 0, -0.02), (0.03, 0.03, 0.02)),
    "thigh.stl": cylinder(-0.02, -0.30, 0.045),
    "shin.stl": cylinder(-0.02, -0.30, 0.04),
    "foot.stl": box((0.02, 0, -0.03), (0.11, 0.06, 0.02)),
}

# ---- kinematics ----
# (name, type, parent, child, xyz, axis, lower, upper, effort, velocity)
JOINTS = [("floating_base_joint", "floating", "world", "pelvis", (0, 0, 0), None, 0, 0, 0, 0),
          ("waist_yaw_joint", "revolute", "pelvis", "chest", (0, 0, 0.06), (0, 0, 1), -1.0, 1.0, 80, 4),
          ("head_yaw_joint", "revolute", "chest", "head", (0, 0, 0.40), (0, 0, 1), -1.2, 1.2, 10, 5)]
for side, s in (("r", -1), ("l", 1)):
    JOINTS += [
        ("%s_shoulder_pitch_joint" % side, "revolute", "chest", "%s_shoulder_pitch_link" % side, (0, 0.225 * s, 0.27),
         (0, 1, 0), -3.0, 1.5, 120, 20),
        ("%s_shoulder_roll_joint" % side, "revolute", "%s_shoulder_pitch_link" % side, "%s_shoulder_roll_link" % side,
         (0, 0, 0), (1, 0, 0), -1.6 if s < 0 else -0.3, 0.3 if s < 0 else 1.6, 120, 20),
        ("%s_shoulder_yaw_joint" % side, "revolute", "%s_shoulder_roll_link" % side, "%s_upper_arm_link" % side,
         (0, 0, -0.06), (0, 0, 1), -1.6, 1.6, 60, 20),
        ("%s_elbow_joint" % side, "revolute", "%s_upper_arm_link" % side, "%s_forearm_link" % side, (0, 0, -0.20),
         (0, 1, 0), -2.4, 0.0, 80, 20),
        ("%s_wrist_yaw_joint" % side, "revolute", "%s_forearm_link" % side, "%s_hand" % side, (0, 0, -0.18),
         (0, 0, 1), -1.6, 1.6, 15, 20),
        ("%s_hip_yaw_joint" % side, "revolute", "pelvis", "%s_hip_yaw_link" % side, (0, 0.09 * s, -0.06), (0, 0, 1),
         -0.8, 0.8, 100, 6),
        ("%s_hip_roll_joint" % side, "revolute", "%s_hip_yaw_link" % side, "%s_hip_roll_link" % side, (0, 0, -0.05),
         (1, 0, 0), -0.5, 0.5, 100, 6),
        ("%s_hip_pitch_joint" % side, "revolute", "%s_hip_roll_link" % side, "%s_thigh_link" % side, (0, 0, 0),
         (0, 1, 0), -1.6, 0.6, 100, 6),
        ("%s_knee_joint" % side, "revolute", "%s_thigh_link" % side, "%s_shin_link" % side, (0, 0, -0.32), (0, 1, 0),
         0.0, 2.2, 100, 6),
        ("%s_ankle_pitch_joint" % side, "revolute", "%s_shin_link" % side, "%s_ankle_pitch_link" % side,
         (0, 0, -0.32), (0, 1, 0), -0.8, 0.8, 100, 6),
        ("%s_ankle_roll_joint" % side, "revolute", "%s_ankle_pitch_link" % side, "%s_foot" % side, (0, 0, 0),
         (1, 0, 0), -0.4, 0.4, 100, 6),
    ]

# (link, mass, inertial centre, solid box half extents for the inertia, mesh, collision?)
LINKS = [("world", 0, None, None, None, False),
         ("pelvis", 4.0, (0, 0, 0), (0.08, 0.12, 0.05), "pelvis.stl", True),
         ("chest", 8.0, (0, 0, 0.18), (0.07, 0.11, 0.17), "chest.stl", True),
         ("head", 1.5, (0, 0, 0.09), (0.06, 0.06, 0.06), "head.stl", True)]
for side in ("r", "l"):
    LINKS += [("%s_shoulder_pitch_link" % side, 0.4, (0, 0, 0), (0.03, 0.03, 0.03), "shoulder.stl", True),
              ("%s_shoulder_roll_link" % side, 0.3, (0, 0, 0), (0.02, 0.025, 0.02), "shoulder_roll.stl", True),
              ("%s_upper_arm_link" % side, 1.2, (0, 0, -0.09), (0.03, 0.03, 0.09), "upper_arm.stl", True),
              ("%s_forearm_link" % side, 0.8, (0, 0, -0.085), (0.025, 0.025, 0.085), "forearm.stl", True),
              ("%s_hand" % side, 0.4, (0, 0, -0.045), (0.03, 0.02, 0.045), "hand.stl", False),  # visual only
              ("%s_hip_yaw_link" % side, 0.5, (0, 0, -0.02), (0.03, 0.03, 0.02), "hip.stl", True),
              ("%s_hip_roll_link" % side, 0.3, (0, 0, 0), (0.02, 0.02, 0.02), None, False),
              ("%s_thigh_link" % side, 2.5, (0, 0, -0.16), (0.045, 0.045, 0.14), "thigh.stl", True),
              ("%s_shin_link" % side, 1.8, (0, 0, -0.16), (0.04, 0.04, 0.14), "shin.stl", True),
              ("%s_ankle_pitch_link" % side, 0.3, (0, 0, 0), (0.02, 0.02, 0.02), None, False),
              ("%s_foot" % side, 0.8, (0.02, 0, -0.03), (0.11, 0.06, 0.02), "foot.stl", True)]


def f(x):
    return ("%.6g" % x) if x != 0 else "0"


def urdf():
    out = ['<?xml version="1.0"?>',
           "<!-- vendor_humanoid: a third-party-style humanoid for issue 13, written by make_robot.py (do not edit).",
           "     No link named Torso, a floating base, mesh-only collision, hands with only a visual, no",
           "     acceleration limits, and a concave chest whose convex hull swallows the shoulder links. -->",
           '<robot name="vendor_humanoid">']
    for name, mass, com, half, mesh, collide in LINKS:
        out.append('  <link name="%s">' % name)
        if mass > 0:
            hx, hy, hz = (2 * h for h in half)
            ixx, iyy, izz = (mass * (hy * hy + hz * hz) / 12, mass * (hx * hx + hz * hz) / 12, mass * (hx * hx + hy * hy) / 12)
            out += ["    <inertial>", '      <origin xyz="%s %s %s" rpy="0 0 0"/>' % tuple(f(c) for c in com),
                    '      <mass value="%s"/>' % f(mass),
                    '      <inertia ixx="%s" ixy="0" ixz="0" iyy="%s" iyz="0" izz="%s"/>' % (f(ixx), f(iyy), f(izz)),
                    "    </inertial>"]
        if mesh:
            for kind in ("visual", "collision") if collide else ("visual",):
                out += ["    <%s>" % kind, '      <origin xyz="0 0 0" rpy="0 0 0"/>',
                        '      <geometry><mesh filename="package://vendor_humanoid/meshes/%s"/></geometry>' % mesh,
                        "    </%s>" % kind]
        out.append("  </link>")
    for name, jtype, parent, child, xyz, axis, lo, hi, effort, vel in JOINTS:
        out += ['  <joint name="%s" type="%s">' % (name, jtype), '    <parent link="%s"/>' % parent,
                '    <child link="%s"/>' % child, '    <origin xyz="%s %s %s" rpy="0 0 0"/>' % tuple(f(c) for c in xyz)]
        if axis:
            out.append('    <axis xyz="%s %s %s"/>' % tuple(f(c) for c in axis))
            out.append('    <limit lower="%s" upper="%s" effort="%s" velocity="%s"/>' % (f(lo), f(hi), f(effort), f(vel)))
        out.append("  </joint>")
    out.append("</robot>")
    return "\n".join(out) + "\n"


def main():
    os.makedirs(MESHES, exist_ok=True)
    for name, tris in sorted(MESH.items()):
        (write_ascii_stl if name == "pelvis.stl" else write_binary_stl)(name, tris)
    with open(os.path.join(HERE, "vendor_humanoid.urdf"), "w") as out:
        out.write(urdf())
    with open(os.path.join(HERE, "package.xml"), "w") as out:
        out.write('<?xml version="1.0"?>\n<package format="2">\n  <name>vendor_humanoid</name>\n  <version>1.0.0</version>\n'
                  '  <description>Test humanoid for throwmap (issue 13)</description>\n'
                  '  <maintainer email="none@example.com">throwmap</maintainer>\n  <license>MIT</license>\n</package>\n')


if __name__ == "__main__":
    main()
