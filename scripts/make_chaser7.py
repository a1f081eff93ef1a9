#!/usr/bin/env python3
"""Writes models/chaser7.urdf: the shipped 7-DOF anthropomorphic chaser (issue 11).

A 400 kg box bus (1.2 x 1.1 x 1.0 m) with a shoulder-offset S-R-S arm on its +x face:
shoulder yaw (z), shoulder pitch (y), upper-arm roll (x), elbow pitch (y), forearm roll (x),
wrist pitch (y), wrist roll (x); upper arm 0.75 m and forearm 0.75 m joint to joint, the three
wrist axes meet at the wrist-pitch joint (spherical wrist). Every link frame is parallel to the
base frame at q = 0 (all joint rpy are zero, the stretched arm points along +x), so each axis
reads off the table below. The tip frame sits at the centre of the tool's push ball with its
x axis along the approach (the tip pushes along its +x, as in models/planar_chaser.urdf).

Mass properties are computed here from the parts (aluminium tubes, actuators as solid
cylinders lumped at the joints they drive, drive electronics boxes, F/T sensor and tool),
combined with the parallel-axis theorem; each body's inertia is checked to be positive
definite and to satisfy the triangle inequality before anything is written.
Actuator placement: the actuator of joint k+1 is carried by link k (its housing sits at the
distal end of link k); the shoulder-yaw actuator belongs to the bus.

Collision shapes: the bus is a <box>; the links are capsules (the segment between the link's
joints swept by a radius that covers the actuator housings). They are written as <cylinder>
(axis = the segment, length = the segment) with the capsule stated in a comment, because
<capsule> is URDF 1.1+ and Pinocchio's urdfdom (used by scripts/make_pinocchio_fixtures.py)
rejects it; add hemispherical caps of the same radius when reading them as capsules.

Default pose (printed, and written into the URDF header; inside every limit): upper-arm roll
15 deg and wrist roll 20 deg held, the other five joints solved by Newton's method so that the
tip sits at TIP_GOAL, 1.40 m in front of the shoulder-yaw joint along +x (5 cm aside), with the
approach axis exactly +x. Result: elbow 96 deg, wrist pitch -49 deg, shoulder pitch -47 deg.
With 0.75 m links an elbow near 90 deg cannot bring a +x-pointing tip closer than ~1.35 m.
sigma_min(J*) there is SIGMA_MIN_DEFAULT (6 rows [v; w], base free-floating, from
`detumble inspect` and --sigma below; re-measure after changing the model).

Run:
  python3 scripts/make_chaser7.py                      writes the URDF, prints the summary
  python3 scripts/make_chaser7.py --state S.json       also writes a `detumble inspect` state
  python3 scripts/make_chaser7.py --sigma REPORT.json  singular values of J_star in an
                                                       inspect report (pure Python, Jacobi)
Pure Python, no dependencies.
"""
import json
import math
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
OUT = ROOT / "models" / "chaser7.urdf"
RHO_AL = 2700.0  # kg/m^3
DEG = math.pi / 180.0
HALF_PI = f"{math.pi / 2:.17g}"

# ---------------------------------------------------------------- parts and their inertias
AXES = {"x": 0, "y": 1, "z": 2}


def cyl_inertia(m, r_out, r_in, length, axis):
    """Hollow (r_in > 0) or solid cylinder about its centre, axis along 'x'/'y'/'z'."""
    a = 0.5 * m * (r_out ** 2 + r_in ** 2)
    t = m * (3.0 * (r_out ** 2 + r_in ** 2) + length ** 2) / 12.0
    d = [t, t, t]
    d[AXES[axis]] = a
    return d


def box_inertia(m, size):
    a, b, c = size
    return [m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0]


def cylinder(kind, m, r_out, r_in, length, axis, centre):
    """A cylindrical part; its envelope (r_out, length, axis) is kept for the collision check."""
    return (kind, m, centre, cyl_inertia(m, r_out, r_in, length, axis), (r_out, length, axis))


def tube(r_out, wall, length, x0):
    """Aluminium tube along x from x0 to x0 + length (mass from the density)."""
    r_in = r_out - wall
    m = RHO_AL * math.pi * (r_out ** 2 - r_in ** 2) * length
    return cylinder("tube", m, r_out, r_in, length, "x", (x0 + 0.5 * length, 0.0, 0.0))


def rod(r, length, x0):
    """Solid aluminium rod along x from x0."""
    m = RHO_AL * math.pi * r * r * length
    return cylinder("rod", m, r, 0.0, length, "x", (x0 + 0.5 * length, 0.0, 0.0))


def actuator(m, r, h, axis, x):
    """Actuator (motor + gear + brake) as a solid cylinder centred on its joint at (x, 0, 0)."""
    return cylinder("actuator", m, r, 0.0, h, axis, (x, 0.0, 0.0))


def block(m, size, centre):
    return ("box", m, centre, box_inertia(m, size), size)


def ball(m, r, x):
    return ("ball", m, (x, 0.0, 0.0), [0.4 * m * r * r] * 3, r)


def envelope(part):
    """Points on a part's outer surface that a capsule must contain (rims, corners)."""
    kind, _, c, _, g = part
    if kind == "box":
        return [[c[i] + 0.5 * g[i] * s[i] for i in range(3)]
                for s in [(a, b, d) for a in (-1, 1) for b in (-1, 1) for d in (-1, 1)]]
    if kind == "ball":
        return [[c[0] + g * s, c[1], c[2]] for s in (-1, 1)]
    r, h, axis = g
    k = AXES[axis]
    u, v = [i for i in range(3) if i != k]
    pts = []
    for end in (-0.5 * h, 0.5 * h):
        for t in range(24):
            p = list(c)
            p[k] += end
            p[u] += r * math.cos(2 * math.pi * t / 24)
            p[v] += r * math.sin(2 * math.pi * t / 24)
            pts.append(p)
    return pts


def capsule_radius(x0, x1, parts):
    """Smallest radius (rounded up to 5 mm) of the capsule on x in [x0, x1] enclosing `parts`."""
    worst = 0.0
    for part in parts:
        for p in envelope(part):
            xc = min(max(p[0], x0), x1)
            worst = max(worst, math.sqrt((p[0] - xc) ** 2 + p[1] ** 2 + p[2] ** 2))
    return math.ceil(worst / 0.005 - 1e-9) * 0.005


def combine(parts):
    """Mass, CoM and inertia about the CoM (link axes) of rigid parts (parallel-axis theorem)."""
    mass = sum(p[1] for p in parts)
    com = [sum(p[1] * p[2][i] for p in parts) / mass for i in range(3)]
    inertia = [[0.0] * 3 for _ in range(3)]
    for _, m, c, d, _g in parts:
        r = [c[i] - com[i] for i in range(3)]
        rr = sum(x * x for x in r)
        for i in range(3):
            inertia[i][i] += d[i]
            for j in range(3):
                inertia[i][j] += m * ((rr if i == j else 0.0) - r[i] * r[j])
    return mass, com, inertia


def eig_sym(a, sweeps=60):
    """Eigenvalues and eigenvectors (columns) of a small symmetric matrix, cyclic Jacobi."""
    n = len(a)
    a = [row[:] for row in a]
    v = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    for _ in range(sweeps):
        off = sum(a[i][j] ** 2 for i in range(n) for j in range(n) if i != j)
        if off < 1e-30:
            break
        for p in range(n - 1):
            for q in range(p + 1, n):
                if abs(a[p][q]) < 1e-300:
                    continue
                theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q])
                t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(theta * theta + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(n):
                    akp, akq = a[k][p], a[k][q]
                    a[k][p], a[k][q] = c * akp - s * akq, s * akp + c * akq
                for k in range(n):
                    apk, aqk = a[p][k], a[q][k]
                    a[p][k], a[q][k] = c * apk - s * aqk, s * apk + c * aqk
                for k in range(n):
                    vkp, vkq = v[k][p], v[k][q]
                    v[k][p], v[k][q] = c * vkp - s * vkq, s * vkp + c * vkq
    return [a[i][i] for i in range(n)], v


def check_inertia(name, inertia):
    """Physically valid: symmetric, positive definite, principal moments obey the triangle rule."""
    assert all(abs(inertia[i][j] - inertia[j][i]) < 1e-12 for i in range(3) for j in range(3)), name
    p = sorted(eig_sym(inertia)[0])
    assert p[0] > 0.0, f"{name}: inertia not positive definite {p}"
    assert p[0] + p[1] >= p[2] * (1.0 - 1e-12), f"{name}: triangle inequality fails {p}"
    return p


# ---------------------------------------------------------------- the robot
BUS_SIZE = (1.2, 1.1, 1.0)  # m
BUS_MASS = 400.0  # kg
# 0.9 of a solid box: propellant tanks and avionics sit near the centre, panels are light.
BUS_INERTIA_SCALE = 0.9
MOUNT = (0.70, 0.0, 0.30)  # shoulder-yaw joint in the bus frame (bus CoM at its origin), m

# (name, axis, offset of the joint in the parent link frame, lower, upper deg, velocity rad/s,
#  effort N m, parts of the child link, capsules). Capsules: None = one capsule from the link's
#  joint to the next joint around all parts; else (x0, x1, indices of the parts it encloses).
JOINTS = [
    ("shoulder_yaw", "z", MOUNT, -150, 150, 1.0, 120.0,
     [tube(0.07, 0.006, 0.15, 0.0), actuator(7.0, 0.08, 0.14, "y", 0.15)], None),
    ("shoulder_pitch", "y", (0.15, 0.0, 0.0), -120, 120, 1.0, 120.0,
     [tube(0.06, 0.005, 0.20, 0.0), actuator(4.5, 0.07, 0.12, "x", 0.20)], None),
    ("upper_arm_roll", "x", (0.20, 0.0, 0.0), -170, 170, 1.2, 80.0,
     [tube(0.06, 0.005, 0.55, 0.0), actuator(5.0, 0.075, 0.13, "y", 0.55),
      block(0.6, (0.12, 0.06, 0.04), (0.30, 0.0, 0.08))], None),
    ("elbow", "y", (0.55, 0.0, 0.0), 0, 150, 1.0, 100.0,
     [tube(0.055, 0.005, 0.25, 0.0), actuator(3.0, 0.06, 0.10, "x", 0.25)], None),
    ("forearm_roll", "x", (0.25, 0.0, 0.0), -170, 170, 1.5, 40.0,
     [tube(0.055, 0.005, 0.50, 0.0), actuator(2.5, 0.055, 0.10, "y", 0.50),
      block(0.5, (0.10, 0.06, 0.04), (0.25, 0.0, 0.075))], None),
    ("wrist_pitch", "y", (0.50, 0.0, 0.0), -120, 120, 2.0, 30.0,
     [tube(0.045, 0.004, 0.10, 0.0), actuator(2.0, 0.05, 0.08, "x", 0.10)], None),
    # Wrist roll carries the 6-axis force/torque sensor and the push tool (rod + ball). Its
    # capsules stop short of the ball so that only the ball can touch the target.
    ("wrist_roll", "x", (0.10, 0.0, 0.0), -170, 170, 2.0, 20.0,
     [cylinder("sensor", 0.6, 0.05, 0.0, 0.04, "x", (0.02, 0.0, 0.0)), rod(0.015, 0.09, 0.04),
      ball(0.15, 0.025, 0.15)], [(0.0, 0.04, [0]), (0.04, 0.13, [1])]),
]
TIP_OFFSET = (0.15, 0.0, 0.0)  # push-ball centre in the wrist-roll link frame
TIP_BALL_RADIUS = 0.025
# Redundancy of the default pose: upper-arm roll and wrist roll are held at these values.
Q_HELD = {2: 15.0 * DEG, 6: 20.0 * DEG}
Q_GUESS = [5 * DEG, -60 * DEG, 15 * DEG, 95 * DEG, -10 * DEG, -35 * DEG, 20 * DEG]
TIP_GOAL = (MOUNT[0] + 1.40, MOUNT[1] + 0.05, MOUNT[2])  # bus frame, m; approach axis +x
SIGMA_MIN_DEFAULT = 0.3338  # measured at the default pose (see the module doc)


# ---------------------------------------------------------------- kinematics (for the pose)
def rot(axis, angle):
    c, s = math.cos(angle), math.sin(angle)
    return {"x": [[1, 0, 0], [0, c, -s], [0, s, c]],
            "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],
            "z": [[c, -s, 0], [s, c, 0], [0, 0, 1]]}[axis]


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mat_vec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def fk(q):
    """Joint positions and the tip pose (position, rotation) in the bus frame at the base pose."""
    r = [[1.0 if i == j else 0.0 for j in range(3)] for i in range(3)]
    p = [0.0, 0.0, 0.0]
    joints = []
    for (_, axis, off, *_rest), qi in zip(JOINTS, q):
        p = [p[i] + x for i, x in enumerate(mat_vec(r, off))]
        joints.append(p)
        r = mat_mul(r, rot(axis, qi))
    tip = [p[i] + x for i, x in enumerate(mat_vec(r, TIP_OFFSET))]
    return joints, tip, r


def solve(a, b):
    """Gaussian elimination with partial pivoting."""
    n = len(b)
    m = [a[i][:] + [b[i]] for i in range(n)]
    for c in range(n):
        piv = max(range(c, n), key=lambda i: abs(m[i][c]))
        m[c], m[piv] = m[piv], m[c]
        for i in range(c + 1, n):
            f = m[i][c] / m[c][c]
            for j in range(c, n + 1):
                m[i][j] -= f * m[c][j]
    x = [0.0] * n
    for i in reversed(range(n)):
        x[i] = (m[i][n] - sum(m[i][j] * x[j] for j in range(i + 1, n))) / m[i][i]
    return x


def default_pose():
    """Newton on the 5 push constraints (tip position, approach axis y/z components = 0)."""
    q = Q_GUESS[:]
    for k, v in Q_HELD.items():
        q[k] = v
    free = [i for i in range(7) if i not in Q_HELD]

    def residual(qq):
        _, tip, r = fk(qq)
        return [tip[i] - TIP_GOAL[i] for i in range(3)] + [r[1][0], r[2][0]]

    for _ in range(50):
        e = residual(q)
        if max(abs(x) for x in e) < 1e-13:
            break
        jac = [[0.0] * 5 for _ in range(5)]
        for c, i in enumerate(free):
            h = 1e-7
            qp, qm = q[:], q[:]
            qp[i] += h
            qm[i] -= h
            ep, em = residual(qp), residual(qm)
            for rrow in range(5):
                jac[rrow][c] = (ep[rrow] - em[rrow]) / (2 * h)
        dq = solve(jac, [-x for x in e])
        for c, i in enumerate(free):
            q[i] += dq[c]
    assert max(abs(x) for x in residual(q)) < 1e-10, "default pose did not converge"
    return q


# ---------------------------------------------------------------- URDF text
def f(v):
    return " ".join(f"{x:.12g}" for x in v)


def inertial_xml(mass, com, inertia):
    i = inertia
    return (f'    <inertial>\n      <origin xyz="{f(com)}" rpy="0 0 0"/>\n'
            f'      <mass value="{mass:.12g}"/>\n'
            f'      <inertia ixx="{i[0][0]:.12g}" ixy="{i[0][1]:.12g}" ixz="{i[0][2]:.12g}" '
            f'iyy="{i[1][1]:.12g}" iyz="{i[1][2]:.12g}" izz="{i[2][2]:.12g}"/>\n    </inertial>\n')


def capsule_xml(x0, x1, radius):
    """Capsule on link x in [x0, x1], written as a cylinder (see the module doc)."""
    return (f'    <!-- capsule: segment ({x0:.12g} 0 0)-({x1:.12g} 0 0), radius {radius:.12g} -->\n'
            f'    <collision>\n      <origin xyz="{(x0 + x1) / 2:.12g} 0 0" rpy="0 {HALF_PI} 0"/>\n'
            f'      <geometry>\n        <cylinder radius="{radius:.12g}" length="{x1 - x0:.12g}"/>\n'
            f'      </geometry>\n    </collision>\n')


def build():
    """The URDF text and a summary table (one row per joint)."""
    q0 = default_pose()
    bus_d = [BUS_INERTIA_SCALE * x for x in box_inertia(BUS_MASS, BUS_SIZE)]
    bus_i = [[bus_d[i] if i == j else 0.0 for j in range(3)] for i in range(3)]
    check_inertia("base", bus_i)
    rows = []
    links = []
    for k, (name, axis, off, lo, hi, vel, eff, parts, caps) in enumerate(JOINTS):
        mass, com, inertia = combine(parts)
        check_inertia(f"link{k + 1}", inertia)
        seg = JOINTS[k + 1][2][0] if k + 1 < len(JOINTS) else TIP_OFFSET[0]
        if caps is None:
            caps = [(0.0, seg, range(len(parts)))]
        caps = [(x0, x1, capsule_radius(x0, x1, [parts[i] for i in idx])) for x0, x1, idx in caps]
        rows.append((name, axis, off, lo, hi, vel, eff, mass))
        links.append((mass, com, inertia, caps))
    arm_mass = sum(r[7] for r in rows)
    joints_p, tip, r_tip = fk(q0)
    reach = sum(math.dist(joints_p[k], joints_p[k + 1]) for k in range(6))
    reach += math.dist(joints_p[6], tip)
    summary = {
        "total_mass": BUS_MASS + arm_mass, "arm_mass": arm_mass, "reach": reach,
        "default_q": q0, "tip": tip, "approach": [r_tip[i][0] for i in range(3)], "rows": rows,
    }
    qdeg = ", ".join(f"{x / DEG:.3f}" for x in q0)
    s = '<?xml version="1.0"?>\n<!-- generated by scripts/make_chaser7.py: edit the script, not this file.\n'
    s += (f'     7-DOF anthropomorphic chaser: {BUS_MASS:g} kg box bus {f(BUS_SIZE)} m (CoM at the base\n'
          f'     frame origin), arm on the +x face, shoulder-yaw joint at ({f(MOUNT)}) m.\n'
          '     Joints: shoulder yaw (z), shoulder pitch (y), upper-arm roll (x), elbow (y),\n'
          '     forearm roll (x), wrist pitch (y), wrist roll (x); upper arm and forearm 0.75 m;\n'
          '     all link frames parallel to the base frame at q = 0 (arm stretched along +x).\n'
          f'     Arm {arm_mass:.3f} kg, total {BUS_MASS + arm_mass:.3f} kg, reach {reach:.3f} m\n'
          '     (sum of joint-to-joint distances to the tip). Tip = push-ball centre\n'
          f'     (radius {TIP_BALL_RADIUS} m), pushing along its +x axis.\n'
          f'     Default pose q (deg) = [{qdeg}],\n'
          f'     q (rad) = [{", ".join(f"{x:.10f}" for x in q0)}]:\n'
          f'     tip at ({f(round(x, 6) for x in tip)}) m in the base frame, approach +x;\n'
          f'     sigma_min(J*) = {SIGMA_MIN_DEFAULT} there (free-floating base, 6 task rows).\n'
          '     Link collisions are capsules written as cylinders (see the comment on each). -->\n')
    s += '<robot name="chaser7">\n  <link name="base">\n'
    s += inertial_xml(BUS_MASS, (0.0, 0.0, 0.0), bus_i)
    s += (f'    <collision>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n      <geometry>\n'
          f'        <box size="{f(BUS_SIZE)}"/>\n      </geometry>\n    </collision>\n')
    ped = MOUNT[0] - BUS_SIZE[0] / 2
    s += (f'    <!-- shoulder pedestal (carries the shoulder-yaw actuator, counted in the bus) -->\n'
          f'    <collision>\n      <origin xyz="{BUS_SIZE[0] / 2 + ped / 2:.12g} {MOUNT[1]:.12g} {MOUNT[2]:.12g}" '
          f'rpy="0 {HALF_PI} 0"/>\n      <geometry>\n'
          f'        <cylinder radius="0.1" length="{ped:.12g}"/>\n      </geometry>\n    </collision>\n')
    s += '  </link>\n'
    parent = "base"
    for k, ((name, axis, off, lo, hi, vel, eff, *_), (mass, com, inertia, caps)) in enumerate(
            zip(JOINTS, links)):
        child = f"link{k + 1}"
        s += f'  <link name="{child}">\n' + inertial_xml(mass, com, inertia)
        s += "".join(capsule_xml(*c) for c in caps)
        if k == 6:
            s += (f'    <collision>\n      <origin xyz="{f(TIP_OFFSET)}" rpy="0 0 0"/>\n'
                  f'      <geometry>\n        <sphere radius="{TIP_BALL_RADIUS}"/>\n'
                  f'      </geometry>\n    </collision>\n')
        s += '  </link>\n'
        ax = {"x": "1 0 0", "y": "0 1 0", "z": "0 0 1"}[axis]
        s += (f'  <!-- {name.replace("_", " ")} about {axis}: {lo:g}..{hi:g} deg, {vel:g} rad/s, '
              f'{eff:g} N m -->\n'
              f'  <joint name="{name}" type="revolute">\n    <origin xyz="{f(off)}" rpy="0 0 0"/>\n'
              f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n    <axis xyz="{ax}"/>\n'
              f'    <limit lower="{lo * DEG:.17g}" upper="{hi * DEG:.17g}" '
              f'effort="{eff:.12g}" velocity="{vel:.12g}"/>\n  </joint>\n')
        parent = child
    s += ('  <link name="tip"/>\n  <joint name="tip_joint" type="fixed">\n'
          f'    <origin xyz="{f(TIP_OFFSET)}" rpy="0 0 0"/>\n'
          f'    <parent link="{parent}"/>\n    <child link="tip"/>\n  </joint>\n</robot>\n')
    for k, (name, _axis, _o, lo, hi, *_r) in enumerate(JOINTS):
        assert lo * DEG <= q0[k] <= hi * DEG, f"default pose outside the {name} limits"
    return s, summary


def sigma_report(path):
    """Singular values of J_star (rows of an inspect report) from the eigenvalues of J Jᵀ."""
    j = json.loads(pathlib.Path(path).read_text())["J_star"]
    jjt = [[sum(a * b for a, b in zip(ri, rj)) for rj in j] for ri in j]
    sv = sorted(math.sqrt(max(x, 0.0)) for x in eig_sym(jjt)[0])
    print("singular values of J*:", ", ".join(f"{x:.6g}" for x in sv))
    print(f"sigma_min(J*) = {sv[0]:.6g}, condition number = {sv[-1] / sv[0]:.4g}")


def main(argv):
    if len(argv) == 2 and argv[0] == "--sigma":
        sigma_report(argv[1])
        return
    text, sm = build()
    OUT.write_text(text)
    print(f"wrote {OUT.relative_to(ROOT)}")
    print(f"{'joint':15s} axis  offset (m)          limits (deg)  vel   effort  link mass (kg)")
    for name, axis, off, lo, hi, vel, eff, mass in sm["rows"]:
        print(f"{name:15s} {axis:4s}  ({f(off):17s})  {lo:5g}..{hi:<5g}  {vel:4g}  {eff:6g}  {mass:.3f}")
    print(f"arm mass {sm['arm_mass']:.3f} kg, total {sm['total_mass']:.3f} kg, reach {sm['reach']:.4f} m")
    print("default q (rad):", json.dumps([round(x, 10) for x in sm["default_q"]]))
    print("default q (deg):", ", ".join(f"{x / DEG:.3f}" for x in sm["default_q"]))
    print("tip (base frame):", f(sm["tip"]), " approach axis:", f(sm["approach"]))
    if len(argv) == 2 and argv[0] == "--state":
        state = {"R0": [0, 0, 0], "quat_wxyz": [1, 0, 0, 0], "q": [round(x, 10) for x in sm["default_q"]],
                 "v0": [0, 0, 0], "w0": [0, 0, 0], "qd": [0] * 7}
        pathlib.Path(argv[1]).write_text(json.dumps(state) + "\n")
        print(f"wrote {argv[1]}")
    elif argv:
        sys.exit(__doc__)


if __name__ == "__main__":
    main(sys.argv[1:])
