#!/usr/bin/env python3
"""Generates models/hand3.xml, the default three-finger biomorphic hand of biomorph.

    /usr/bin/python3 scripts/make_hand.py > models/hand3.xml
    /usr/bin/python3 scripts/make_hand.py --out models/hand3.xml
    /usr/bin/python3 scripts/make_hand.py --check models/hand3.xml   # exit 1 if out of date
    /usr/bin/python3 scripts/make_hand.py --table                    # the parameter table (markdown)
    /usr/bin/python3 scripts/make_hand.py --check-readme models/README.md

Python 3 standard library only. This script is the source of truth; the XML is its output.

The hand (thesis chapter 4): three 4-DoF fingers 120 degrees apart around a vertical axis, hanging
from a palm (the world) and curled around a free sphere. Per finger a metacarpal fixed to the palm
and three FREE bones (proximal, middle, distal; no MuJoCo joints between bones) held together only
by biomorph's rolling virtual-spring contacts (plugin/README.md):
  mcp  metacarpal-proximal saddle joint: two saddles (r(v) = r_c + a v^2) crossed at 90 degrees,
       2-DoF rolling (flexion/extension, abduction/adduction);
  pip  proximal-middle rolling hinge: cylinder on cylinder, parallel axes, 1-DoF;
  dip  middle-distal rolling hinge, 1-DoF;
  tip  soft-finger contact (2-DoF rolling) between the fingertip pad sphere and the object.
Two tendons per DoF (thesis 2.5.2, agonist-antagonist), each a MuJoCo spatial tendon from its
motor site on the palm through sheath sites on the bones in between to its insertion, each with
its own force-free motor actuator (ctrl = motor displacement q, m).

The initial pose is built by chaining contact frames (plugin/kinematics/contact_kinematics.h):
the body carrying surface o is placed so that its contact frame C_o at alpha_o equals
C_f(alpha_f) * R_psi, R_psi = [[c,-s,0],[-s,-c,0],[0,0,-1]]. So every contact's two surfaces
touch at one point with opposite normals by construction; the coordinates are also written into
the configuration (alpha1, alpha2, psi) and checked by tests/models.
"""

import argparse
import json
import math
import os
import sys

# --------------------------------------------------------------------------------------------
# Parameters (SI units). Each entry: key -> (value, unit, reason). They form the header table of
# the XML and the table of models/README.md (--table).
# --------------------------------------------------------------------------------------------

MM = 1e-3
DEG = math.pi / 180.0

PARAMS = {}
TABLE = []  # (section, symbol, value text, unit, reason)


def _overrides(argv):
    """--set NAME=VALUE (repeatable), read before the parameters below are defined so that every
    quantity derived from them follows. VALUE is in the table's unit (degrees for angles)."""
    out = {}
    for i, a in enumerate(argv):
        text = argv[i + 1] if a == "--set" and i + 1 < len(argv) else (a[6:] if a.startswith("--set=") else None)
        if text is None:
            continue
        if "=" not in text:
            sys.exit("make_hand.py: --set %s: expected NAME=VALUE" % text)
        name, value = text.split("=", 1)
        try:
            out[name] = float(value)
        except ValueError:
            sys.exit("make_hand.py: --set %s: %r is not a number" % (name, value))
    return out


OVERRIDES = _overrides(sys.argv[1:])


def param(section, key, value, unit, reason, shown=None):
    if key in OVERRIDES:
        given = OVERRIDES.pop(key)
        value = given * DEG if unit == "deg" else given
        shown = "%g" % given
    PARAMS[key] = value
    TABLE.append((section, key, shown if shown is not None else fmt_table(value), unit, reason))
    return value


def fmt_table(x):
    if isinstance(x, str):
        return x
    if isinstance(x, int):
        return str(x)
    return "%.4g" % x


# Simulation.
param("simulation", "dt", 2e-4, "s", "the plugin's springs are explicit: omega_max dt ~ 0.7, damping budget (below)")
param("simulation", "gravity", 9.81, "m/s^2", "along -z")

# Finger geometry (thesis chapter 4 is cut off before its numbers: human-scale choices).
param("geometry", "L_metacarpal", 40 * MM, "m", "palm to the mcp contact point (static bone)")
param("geometry", "L_proximal", 45 * MM, "m", "base contact to head contact, human index ~45 mm")
param("geometry", "L_middle", 25 * MM, "m", "human index middle phalanx ~25 mm")
param("geometry", "L_distal", 20 * MM, "m", "base contact to fingertip, human ~20 mm")
param("geometry", "r_segment", 9 * MM, "m", "radius of the lumped segment (mass model)")
param("geometry", "r_shaft", 4.5 * MM, "m", "visual bone shaft (capsule) radius")
param("geometry", "saddle_rc", 7 * MM, "m", "saddle waist radius r_c (both saddles)")
param("geometry", "saddle_a", 30.0, "1/m", "saddle parabola coefficient a: 2a = 60 < 1/r_c = 143")
param("geometry", "saddle_l", 16 * MM, "m", "saddle length l: radius 7 -> 8.9 mm at the ends")
param("geometry", "R_proximal_head", 8 * MM, "m", "pip cylinder on the proximal bone")
param("geometry", "R_middle_base", 7.5 * MM, "m", "pip cylinder on the middle bone")
param("geometry", "R_middle_head", 7 * MM, "m", "dip cylinder on the middle bone")
param("geometry", "R_distal_base", 6.5 * MM, "m", "dip cylinder on the distal bone")
param("geometry", "hinge_half_width", 8 * MM, "m", "half length of the hinge cylinders")
param("geometry", "R_tip", 8 * MM, "m", "fingertip pad sphere, human pad ~8 mm")
param("geometry", "R_object", 28 * MM, "m", "object sphere radius")
param("geometry", "finger_azimuth", "90, 210, 330", "deg", "120 degrees apart; a gap faces -y (camera front)")

# Initial grasp (a slightly curled claw grasp under the equator of the object).
param("pose", "tilt_metacarpal", -10 * DEG, "deg", "metacarpals hang 10 deg outward from vertical",
      shown="-10")
param("pose", "theta_mcp", 15 * DEG, "deg", "mcp flexion, rolled from the straight finger (no abduction)",
      shown="15")
param("pose", "theta_pip", 30 * DEG, "deg", "pip flexion, rolled from the straight finger", shown="30")
param("pose", "theta_dip", 20 * DEG, "deg", "dip flexion, rolled from the straight finger", shown="20")
param("pose", "delta_tip", 35 * DEG, "deg", "pad contact point: from the palmar direction toward the tip",
      shown="35")
param("pose", "lateral_tip", 25 * DEG, "deg", "pad contact point: toward the pad's lateral (-y) side, so the contact "
      "normal leaves the finger's flexion plane (at 0 the soft-finger hand Jacobian is singular)", shown="25")
param("pose", "z_object", 0.10, "m", "object centre height above the floor")

# Mass model.
param("mass", "rho_segment", 1900.0, "kg/m^3", "bone density (segment lumped as a solid cylinder)")
param("mass", "rho_pad", 1100.0, "kg/m^3", "soft tissue of the fingertip pad")
param("mass", "m_object", 0.080, "kg", "a wooden ball of radius 28 mm (density ~870 kg/m^3)")

# Contacts.
param("contacts", "joint_mu_t", 2.0e4, "N/m", "joints: 1 mm per 20 N of tendon load; sets omega_max (below)")
param("contacts", "joint_mu_r", 1.0, "N m/rad", "joint spin / blocked rotation: 0.05 rad at 0.05 N m")
param("contacts", "tip_mu_t", 5.0e3, "N/m", "soft pad: 1 mm at 5 N (human pads 1-5 N/mm)")
param("contacts", "tip_mu_r", 0.02, "N m/rad", "torsion of the pad: 0.1 rad at 2 N mm")
param("contacts", "tip_friction", 0.9, "-", "skin on wood/plastic 0.8-1.0")
param("contacts", "tip_fmin", 0.3, "N", "keeps the grasp from going slack")
param("contacts", "tip_fmax", 10.0, "N", "comfortable pinch force limit")
param("contacts", "joint_friction", 1.0, "-", "controller cone for joints (ligaments carry shear)")
param("contacts", "joint_fmin", 0.5, "N", "joints stay compressed")
param("contacts", "zeta_joint", 0.5, "-", "joint damping ratio at the spring network's stiffest mode")
param("contacts", "zeta_tip", 0.5, "-", "pad damping ratio for the distal bone on its pad")
param("contacts", "joint_fmax", 40.0, "N", "about the sum of the crossing tendons' tensions at t_max")

# Tendons.
param("tendons", "k_tendon", 3.0e3, "N/m", "elastic tendon: 20 mm stretch at t_max = 60 N")
param("tendons", "d_tendon", 8.0, "N s/m", "plugin key damping: zeta ~0.12 for a finger swinging about the mcp (explicit damping budget at dt)")
param("tendons", "t_min", 1.0, "N", "never slack (thesis 2.5.2)")
param("tendons", "t_max", 20.0, "N", "motor/cable limit; the barrier centres tensions between the bounds, so it sets the co-contraction level")
param("tendons", "h_moment", 10 * MM, "m", "palmar/dorsal offset of sheaths and insertions (moment arm)")
param("tendons", "h_lateral", 11 * MM, "m", "lateral offset of the two abduction tendons")
param("tendons", "w_lane", 3.5 * MM, "m", "lateral spacing of the pip and dip tendons from the mcp lane")
param("tendons", "motor_range", 0.05, "m", "ctrl range of every motor (+-): pays out or pulls in 50 mm")
param("controller", "control_rate", 1000.0, "Hz", "thesis Fig. 3.2 loop at 1 kHz (5 physics steps)")
param("controller", "command_delay", 1, "periods",
      "1: the command of the state at t applies at t + 1/rate, the update running on a second core while the physics steps (delay=period); 0: at t (delay=none)")
param("controller", "kp", 1600.0, "1/s^2", "object pose gain: natural frequency 40 rad/s (the tracking lag scales ~1/kp)")
param("controller", "kv", 80.0, "1/s", "object velocity gain: critically damped with kp")
param("controller", "traj_start", 0.5, "s", "hold the grasp for 0.5 s, then move")
param("controller", "traj_duration", 2.5, "s", "minimum-jerk rest-to-rest motion")
param("controller", "lift", 5 * MM, "m", "lift the ball 5 mm (+z)")
param("controller", "turn", 10.0, "deg", "and turn it 10 deg about the vertical axis")
param("controller", "kappa", 0.5, "N", "barrier margin kappa: bounds are kept with ~0.5 N to spare")

P = PARAMS

# --------------------------------------------------------------------------------------------
# Small linear algebra (3-vectors as tuples, 3x3 matrices as tuples of rows).
# --------------------------------------------------------------------------------------------


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(s, a):
    return (s * a[0], s * a[1], s * a[2])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(dot(a, a))


def unit(a):
    n = norm(a)
    return scale(1.0 / n, a)


def columns(x, y, z):
    return ((x[0], y[0], z[0]), (x[1], y[1], z[1]), (x[2], y[2], z[2]))


def col(R, j):
    return (R[0][j], R[1][j], R[2][j])


def transpose(R):
    return tuple(tuple(R[j][i] for j in range(3)) for i in range(3))


def matmul(A, B):
    return tuple(tuple(sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def matvec(A, v):
    return tuple(sum(A[i][k] * v[k] for k in range(3)) for i in range(3))


IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def rotation(axis, angle):
    """Rodrigues: rotation by angle about the unit axis."""
    x, y, z = unit(axis)
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    return ((c + x * x * C, x * y * C - z * s, x * z * C + y * s),
            (y * x * C + z * s, c + y * y * C, y * z * C - x * s),
            (z * x * C - y * s, z * y * C + x * s, c + z * z * C))


def quat_from_matrix(R):
    """Unit quaternion (w, x, y, z), w >= 0, of a rotation matrix."""
    t = R[0][0] + R[1][1] + R[2][2]
    if t > 0.0:
        s = math.sqrt(t + 1.0) * 2.0
        q = (0.25 * s, (R[2][1] - R[1][2]) / s, (R[0][2] - R[2][0]) / s, (R[1][0] - R[0][1]) / s)
    elif R[0][0] > R[1][1] and R[0][0] > R[2][2]:
        s = math.sqrt(1.0 + R[0][0] - R[1][1] - R[2][2]) * 2.0
        q = ((R[2][1] - R[1][2]) / s, 0.25 * s, (R[0][1] + R[1][0]) / s, (R[0][2] + R[2][0]) / s)
    elif R[1][1] > R[2][2]:
        s = math.sqrt(1.0 + R[1][1] - R[0][0] - R[2][2]) * 2.0
        q = ((R[0][2] - R[2][0]) / s, (R[0][1] + R[1][0]) / s, 0.25 * s, (R[1][2] + R[2][1]) / s)
    else:
        s = math.sqrt(1.0 + R[2][2] - R[0][0] - R[1][1]) * 2.0
        q = ((R[1][0] - R[0][1]) / s, (R[0][2] + R[2][0]) / s, (R[1][2] + R[2][1]) / s, 0.25 * s)
    n = math.sqrt(sum(c * c for c in q))
    q = tuple(c / n for c in q)
    if q[0] < 0.0:
        q = tuple(-c for c in q)
    return q


class Pose:
    """A rigid transform X_AB: rotation R (B axes in A) and translation p (B origin in A)."""

    def __init__(self, R=IDENTITY, p=(0.0, 0.0, 0.0)):
        self.R = R
        self.p = p

    def __mul__(self, other):
        return Pose(matmul(self.R, other.R), add(matvec(self.R, other.p), self.p))

    def inverse(self):
        Rt = transpose(self.R)
        return Pose(Rt, scale(-1.0, matvec(Rt, self.p)))

    def point(self, v):
        return add(matvec(self.R, v), self.p)


def psi_rotation(psi):
    """R_psi of contact_kinematics.h: orientation of C_o in C_f."""
    c, s = math.cos(psi), math.sin(psi)
    return ((c, -s, 0.0), (-s, -c, 0.0), (0.0, 0.0, -1.0))


# --------------------------------------------------------------------------------------------
# Surfaces: the charts of plugin/surfaces/surfaces.h, in their surface frames.
# --------------------------------------------------------------------------------------------


def chart(kind, params, alpha):
    """(c, c_u, c_v, c_uu, c_uv, c_vv) of the chart at alpha = (u, v)."""
    u, v = alpha
    cu, su = math.cos(u), math.sin(u)
    if kind in ("saddle", "cylinder"):
        if kind == "saddle":
            r_c, a = params[0], params[1]
        else:
            r_c, a = params[0], 0.0
        r, r1, r2 = r_c + a * v * v, 2.0 * a * v, 2.0 * a
        return ((r * cu, r * su, v), (-r * su, r * cu, 0.0), (r1 * cu, r1 * su, 1.0),
                (-r * cu, -r * su, 0.0), (-r1 * su, r1 * cu, 0.0), (r2 * cu, r2 * su, 0.0))
    if kind == "sphere":
        R = params[0]
        cv, sv = math.cos(v), math.sin(v)
        return ((R * cv * cu, R * cv * su, R * sv), (-R * cv * su, R * cv * cu, 0.0),
                (-R * sv * cu, -R * sv * su, R * cv), (-R * cv * cu, -R * cv * su, 0.0),
                (R * sv * su, -R * sv * cu, 0.0), (-R * cv * cu, -R * cv * su, -R * sv))
    raise ValueError("unknown surface kind " + kind)


def gauss_frame(kind, params, alpha):
    """X_S_C: the Gauss frame [c_u/|c_u|, c_v/|c_v|, n] at alpha, in the surface frame."""
    c, c_u, c_v = chart(kind, params, alpha)[:3]
    x, y = unit(c_u), unit(c_v)
    return Pose(columns(x, y, unit(cross(c_u, c_v))), c)


def curvature(kind, params, alpha):
    """K (2x2) of eq. 1.41 at alpha: convex positive."""
    c, c_u, c_v, c_uu, c_uv, c_vv = chart(kind, params, alpha)
    n = unit(cross(c_u, c_v))
    nu, nv = norm(c_u), norm(c_v)
    k_uv = -dot(c_uv, n) / (nu * nv)
    return ((-dot(c_uu, n) / (nu * nu), k_uv), (k_uv, -dot(c_vv, n) / (nv * nv)))


def relative_curvature(side_f, alpha_f, side_o, alpha_o, psi):
    """K_f + R_psi K_o R_psi (2x2, eq. 1.44), and its eigenvalues."""
    Kf = curvature(side_f[0], side_f[1], alpha_f)
    Ko = curvature(side_o[0], side_o[1], alpha_o)
    c, s = math.cos(psi), math.sin(psi)
    Rp = ((c, -s), (-s, -c))
    RK = [[sum(Rp[i][k] * Ko[k][j] for k in range(2)) for j in range(2)] for i in range(2)]
    Kt = [[sum(RK[i][k] * Rp[k][j] for k in range(2)) for j in range(2)] for i in range(2)]
    K = [[Kf[i][j] + Kt[i][j] for j in range(2)] for i in range(2)]
    tr, det = K[0][0] + K[1][1], K[0][0] * K[1][1] - K[0][1] * K[1][0]
    disc = math.sqrt(max(0.0, tr * tr / 4.0 - det))
    return K, (tr / 2.0 - disc, tr / 2.0 + disc)


def place_on_contact(X_W_F, X_F_Sf, side_f, alpha_f, psi, side_o, alpha_o, X_O_So):
    """X_W_O such that C_o(alpha_o) = C_f(alpha_f) R_psi: the two surfaces touch at one point with
    opposite normals (the ideal contact of contact_kinematics.h)."""
    C_f = gauss_frame(side_f[0], side_f[1], alpha_f)
    C_o = gauss_frame(side_o[0], side_o[1], alpha_o)
    return X_W_F * X_F_Sf * C_f * Pose(psi_rotation(psi)) * C_o.inverse() * X_O_So.inverse()


# --------------------------------------------------------------------------------------------
# The finger: bone frames, surfaces and the chain of contacts.
#
# Bone frame B (every bone, the metacarpal included): origin at the base contact point of the
# straight finger, z along the bone toward the tip, x palmar (toward the inside of the curl), y
# lateral (= the finger plane's normal, counter-clockwise about the hand's vertical axis).
# Flexion is a positive rotation about y.
# --------------------------------------------------------------------------------------------

SADDLE = ("saddle", (P["saddle_rc"], P["saddle_a"], P["saddle_l"]))


def cylinder(R):
    return ("cylinder", (R, P["hinge_half_width"]))


def sphere(R):
    return ("sphere", (R,))


# Surface frames in the bone frame (columns x_S, y_S, z_S in bone coordinates). A head surface
# has its chart origin at the bone's tip, u growing toward palmar; a base surface has its chart
# origin at the base, u (cylinders) or v (the saddle) growing toward palmar.
HEAD_AXES = columns((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))      # axis along +y
HINGE_BASE_AXES = columns((0.0, 0.0, -1.0), (1.0, 0.0, 0.0), (0.0, -1.0, 0.0))  # axis along -y
SADDLE_BASE_AXES = columns((0.0, 0.0, -1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0))  # axis along +x (palmar)
PAD_AXES = columns((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0))      # poles along -+y


def head_frame(L, R):
    return Pose(HEAD_AXES, (0.0, 0.0, L - R))


def saddle_arc(s):
    """Arc length of the saddle profile from the waist to v = s."""
    k = 2.0 * P["saddle_a"]
    return 0.5 * s * math.sqrt(1.0 + (k * s) ** 2) + math.asinh(k * s) / (2.0 * k)


def saddle_flexion_coordinates(theta):
    """Contact coordinates of the mcp after rolling from the straight pose by a flexion theta:
    the contact moves by the same arc on both saddles, phi on the metacarpal's waist circle and
    v along the proximal saddle's axis; the proximal's rotation is phi - atan(2 a v) (the tilt of
    the profile's normal), which increases with v because 1/r_c > 2a."""
    r_c, a = P["saddle_rc"], P["saddle_a"]

    def rotation_of(s):
        return saddle_arc(s) / r_c - math.atan(2.0 * a * s)

    lo, hi = 0.0, 0.5 * P["saddle_l"]
    if not rotation_of(hi) > theta:
        raise ValueError("mcp flexion %g beyond the saddle's length" % theta)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if rotation_of(mid) < theta:
            lo = mid
        else:
            hi = mid
    s = 0.5 * (lo + hi)
    return (saddle_arc(s) / r_c, 0.0), (0.0, s), -0.5 * math.pi


def hinge_flexion_coordinates(theta, R1, R2):
    """Two cylinders rolled from the straight pose by theta: arcs R1 u1 = R2 u2, u1 + u2 = theta."""
    return (theta * R2 / (R1 + R2), 0.0), (theta * R1 / (R1 + R2), 0.0), 0.0


class Finger:
    def __init__(self, index, azimuth):
        self.index = index
        self.name = "f%d" % index
        self.azimuth = azimuth
        phi = azimuth
        self.e_r = (math.cos(phi), math.sin(phi), 0.0)
        self.e_t = (-math.sin(phi), math.cos(phi), 0.0)
        self.e_z = (0.0, 0.0, 1.0)
        self.bones = {}      # name -> Pose X_W_B
        self.contacts = []   # dicts

    def build(self, base_radius, z_palm, base_tangential=0.0):
        g = P["tilt_metacarpal"]
        z_b = add(scale(-math.sin(g), self.e_r), scale(-math.cos(g), self.e_z))
        x_b = add(scale(-math.cos(g), self.e_r), scale(math.sin(g), self.e_z))
        y_b = self.e_t
        # With a lateral pad contact the object centre lies off the finger's plane: the base moves
        # along e_t too, so that the three fingers (120 degrees apart) share the object centre.
        base = add(add(scale(base_radius, self.e_r), scale(base_tangential, self.e_t)), (0.0, 0.0, z_palm))
        X_W_M = Pose(columns(x_b, y_b, z_b), base)
        self.bones = {"metacarpal": X_W_M}

        # mcp: saddle on the metacarpal head (axis lateral) and on the proximal base (axis palmar).
        Lm, rc = P["L_metacarpal"], P["saddle_rc"]
        X_M_S1 = head_frame(Lm, rc)
        X_P_S2 = Pose(SADDLE_BASE_AXES, (0.0, 0.0, rc))
        a1, a2, psi = saddle_flexion_coordinates(P["theta_mcp"])
        X_W_P = place_on_contact(X_W_M, X_M_S1, SADDLE, a1, psi, SADDLE, a2, X_P_S2)
        self.bones["proximal"] = X_W_P
        self.add_contact("mcp", "metacarpal", "metacarpal_head", X_M_S1, SADDLE,
                         "proximal", "proximal_base", X_P_S2, SADDLE, a1, a2, psi, "rolling")

        # pip: cylinder on the proximal head, cylinder on the middle base.
        Lp, R1, R2 = P["L_proximal"], P["R_proximal_head"], P["R_middle_base"]
        X_P_H = head_frame(Lp, R1)
        X_Mi_B = Pose(HINGE_BASE_AXES, (0.0, 0.0, R2))
        a1, a2, psi = hinge_flexion_coordinates(P["theta_pip"], R1, R2)
        X_W_Mi = place_on_contact(X_W_P, X_P_H, cylinder(R1), a1, psi, cylinder(R2), a2, X_Mi_B)
        self.bones["middle"] = X_W_Mi
        self.add_contact("pip", "proximal", "proximal_head", X_P_H, cylinder(R1),
                         "middle", "middle_base", X_Mi_B, cylinder(R2), a1, a2, psi, "hinge")

        # dip: cylinder on the middle head, cylinder on the distal base.
        Lmi, R1, R2 = P["L_middle"], P["R_middle_head"], P["R_distal_base"]
        X_Mi_H = head_frame(Lmi, R1)
        X_D_B = Pose(HINGE_BASE_AXES, (0.0, 0.0, R2))
        a1, a2, psi = hinge_flexion_coordinates(P["theta_dip"], R1, R2)
        X_W_D = place_on_contact(X_W_Mi, X_Mi_H, cylinder(R1), a1, psi, cylinder(R2), a2, X_D_B)
        self.bones["distal"] = X_W_D
        self.add_contact("dip", "middle", "middle_head", X_Mi_H, cylinder(R1),
                         "distal", "distal_base", X_D_B, cylinder(R2), a1, a2, psi, "hinge")

        # Fingertip pad: a sphere at the tip of the distal bone; the contact point is delta_tip
        # from the palmar direction toward the tip and lateral_tip toward the -y pole (poles lateral).
        Rt = P["R_tip"]
        self.X_D_pad = Pose(PAD_AXES, (0.0, 0.0, P["L_distal"] - Rt))
        self.alpha_pad = (P["delta_tip"], P["lateral_tip"])
        C = X_W_D * self.X_D_pad * gauss_frame("sphere", (Rt,), self.alpha_pad)
        self.tip_point = C.p
        self.tip_normal = col(C.R, 2)   # pad's outward normal = into the object
        self.object_centre = add(C.p, scale(P["R_object"], self.tip_normal))

    def add_contact(self, name, body1, geom1, X_1_S1, side1, body2, geom2, X_2_S2, side2,
                    a1, a2, psi, kind):
        self.contacts.append(dict(name=name, body1=body1, geom1=geom1, X1=X_1_S1, side1=side1,
                                  body2=body2, geom2=geom2, X2=X_2_S2, side2=side2,
                                  alpha1=a1, alpha2=a2, psi=psi, type=kind))


def relative_flexion(X_W_A, X_W_B):
    """Angle of B's z axis from A's z axis about A's y axis (planar fingers)."""
    zA, xA = col(X_W_A.R, 2), col(X_W_A.R, 0)
    zB = col(X_W_B.R, 2)
    return math.atan2(dot(zB, xA), dot(zB, zA))


# --------------------------------------------------------------------------------------------
# Mass properties.
# --------------------------------------------------------------------------------------------


def segment_mass(L, with_pad=False):
    """Lumped segment: solid cylinder of radius r_segment from z = 0 to L (bone density); the distal
    also carries the pad sphere. Returns mass, COM (bone frame), principal inertia (diagonal, the
    bone axes are principal: everything lies on the z axis)."""
    r, rho = P["r_segment"], P["rho_segment"]
    m_c = rho * math.pi * r * r * L
    parts = [(m_c, L / 2.0, m_c * (3 * r * r + L * L) / 12.0, m_c * r * r / 2.0)]
    if with_pad:
        Rt = P["R_tip"]
        m_p = P["rho_pad"] * 4.0 / 3.0 * math.pi * Rt ** 3
        I_p = 0.4 * m_p * Rt * Rt
        parts.append((m_p, P["L_distal"] - Rt, I_p, I_p))
    m = sum(p[0] for p in parts)
    zc = sum(p[0] * p[1] for p in parts) / m
    I_t = sum(p[2] + p[0] * (p[1] - zc) ** 2 for p in parts)
    I_a = sum(p[3] for p in parts)
    return m, (0.0, 0.0, zc), (I_t, I_t, I_a)


# --------------------------------------------------------------------------------------------
# Tendons: lanes (x, y offsets in the bone frame) and the bone each inserts on.
# --------------------------------------------------------------------------------------------

h, hl, w = P["h_moment"], P["h_lateral"], P["w_lane"]
TENDONS = [
    # name, (x, y) lane, insertion bone, class, role
    ("mcp_palmar", (h, 0.0), "proximal", "flexor", "mcp flexion (palmar)"),
    ("mcp_dorsal", (-h, 0.0), "proximal", "extensor", "mcp extension (dorsal)"),
    ("mcp_lateral_ccw", (0.0, hl), "proximal", "lateral", "mcp abduction toward +y (counter-clockwise)"),
    ("mcp_lateral_cw", (0.0, -hl), "proximal", "lateral", "mcp abduction toward -y (clockwise)"),
    ("pip_flexor", (h, -w), "middle", "flexor", "pip flexion"),
    ("pip_extensor", (-h, -w), "middle", "extensor", "pip extension"),
    ("dip_flexor", (h, w), "distal", "flexor", "dip flexion"),
    ("dip_extensor", (-h, w), "distal", "extensor", "dip extension"),
]
CHAIN = ["proximal", "middle", "distal"]
Z_PALM_SITE = 12 * MM       # motor sites 12 mm above the metacarpal base, inside the palm
Z_BASE_SHEATH = {"proximal": 9 * MM, "middle": 8 * MM, "distal": 6 * MM}
Z_HEAD_SHEATH = 10 * MM     # sheaths 10 mm before each bone's tip


def bone_length(bone):
    return {"metacarpal": P["L_metacarpal"], "proximal": P["L_proximal"],
            "middle": P["L_middle"], "distal": P["L_distal"]}[bone]


def tendon_route(tendon):
    """[(body, site suffix, position in the body's bone frame)] from the palm to the insertion."""
    name, (x, y), insertion = tendon[0], tendon[1], tendon[2]
    route = [("palm", "palm", (x, y, -Z_PALM_SITE)),
             ("metacarpal", "metacarpal", (x, y, P["L_metacarpal"] - Z_HEAD_SHEATH))]
    for bone in CHAIN:
        if bone == insertion:
            route.append((bone, "insertion", (x, y, Z_BASE_SHEATH[bone])))
            break
        route.append((bone, bone + "_base", (x, y, Z_BASE_SHEATH[bone])))
        route.append((bone, bone + "_head", (x, y, bone_length(bone) - Z_HEAD_SHEATH)))
    return route


# --------------------------------------------------------------------------------------------
# Build the hand.
# --------------------------------------------------------------------------------------------

AZIMUTHS = (90 * DEG, 210 * DEG, 330 * DEG)


def build_hand():
    fingers = [Finger(i + 1, az) for i, az in enumerate(AZIMUTHS)]
    # The object must sit on the vertical axis: build each finger with its base at the axis,
    # then move the bases out by the radial offset of the object centre (the same for all three
    # by symmetry) and up so that the object centre is at z_object.
    probe = Finger(0, AZIMUTHS[0])
    probe.build(0.0, 0.0)
    radial = dot(probe.object_centre, probe.e_r)
    tangential = dot(probe.object_centre, probe.e_t)
    base_radius = -radial
    z_palm = P["z_object"] - probe.object_centre[2]
    for f in fingers:
        f.build(base_radius, z_palm, -tangential)
    hand = dict(fingers=fingers, base_radius=base_radius, z_palm=z_palm,
                object_centre=(0.0, 0.0, P["z_object"]))
    check_hand(hand)
    return hand


def check_hand(hand):
    """Self-checks of the construction (the independent checks are in tests/models)."""
    c_o = hand["object_centre"]
    for f in hand["fingers"]:
        if norm(sub(f.object_centre, c_o)) > 1e-12:
            raise AssertionError("%s: object centre off the axis" % f.name)
        # Every contact: points coincide, normals opposite, relative curvature positive (definite
        # for the 2-DoF contacts, semi-definite with one zero for the hinges).
        for c in f.contacts:
            X1 = f.bones[c["body1"]] * c["X1"] * gauss_frame(c["side1"][0], c["side1"][1], c["alpha1"])
            X2 = f.bones[c["body2"]] * c["X2"] * gauss_frame(c["side2"][0], c["side2"][1], c["alpha2"])
            if norm(sub(X1.p, X2.p)) > 1e-12 or norm(add(col(X1.R, 2), col(X2.R, 2))) > 1e-12:
                raise AssertionError("%s_%s: surfaces do not touch" % (f.name, c["name"]))
            _, eig = relative_curvature(c["side1"], c["alpha1"], c["side2"], c["alpha2"], c["psi"])
            if c["type"] == "rolling" and not eig[0] > 0.0:
                raise AssertionError("%s_%s: relative curvature not positive" % (f.name, c["name"]))
            if c["type"] == "hinge" and not (abs(eig[0]) < 1e-9 and eig[1] > 0.0):
                raise AssertionError("%s_%s: not a 1-DoF hinge" % (f.name, c["name"]))
        # The chain realises the chosen flexions.
        for a, b, key in (("metacarpal", "proximal", "theta_mcp"), ("proximal", "middle", "theta_pip"),
                          ("middle", "distal", "theta_dip")):
            got = relative_flexion(f.bones[a], f.bones[b])
            if abs(got - P[key]) > 1e-9:
                raise AssertionError("%s: %s is %g, wanted %g" % (f.name, key, got, P[key]))
        # The fingertip contact lies below the object's equator (the fingers cradle it).
        if not f.tip_point[2] < c_o[2]:
            raise AssertionError("%s: fingertip contact above the equator" % f.name)
        # No bone comes near the object except through the pad: the object keeps a clearance of
        # 1 mm from every bone's segment envelope (radius r_segment around its axis, the pad aside).
        for bone in CHAIN:
            X = f.bones[bone]
            top = bone_length(bone) - (P["R_tip"] + 2 * MM if bone == "distal" else 0.0)
            d = segment_distance(c_o, X.point((0.0, 0.0, 0.0)), X.point((0.0, 0.0, top)))
            if not d > P["R_object"] + P["r_shaft"] + 1 * MM:
                raise AssertionError("%s_%s: bone touches the object (%g m)" % (f.name, bone, d))
    # The three pads stay apart.
    tips = [f.bones["distal"].point(f.X_D_pad.p) for f in hand["fingers"]]
    for i in range(3):
        if not norm(sub(tips[i], tips[(i + 1) % 3])) > 2 * P["R_tip"] + 5 * MM:
            raise AssertionError("fingertip pads collide")


def segment_distance(p, a, b):
    ab = sub(b, a)
    t = max(0.0, min(1.0, dot(sub(p, a), ab) / dot(ab, ab)))
    return norm(sub(p, add(a, scale(t, ab))))


# --------------------------------------------------------------------------------------------
# Stability of the explicit integration: the highest natural frequency of the linearised
# spring network (contact springs, tendons) on the free bodies, by power iteration on M^-1 K.
# --------------------------------------------------------------------------------------------


def inverse3(A):
    a, b, c = A[0]
    d, e, f = A[1]
    g, h_, i = A[2]
    det = a * (e * i - f * h_) - b * (d * i - f * g) + c * (d * h_ - e * g)
    return (((e * i - f * h_) / det, (c * h_ - b * i) / det, (b * f - c * e) / det),
            ((f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det),
            ((d * h_ - e * g) / det, (b * g - a * h_) / det, (a * e - b * d) / det))


def spring_rows(hand):
    """The linearised springs of the hand: [(kind, row)], row = {dof: coefficient} mapping the
    free bodies' displacements (COM translation, world rotation vector; 6 per body) to the spring's
    deflection. kind: joint_t, joint_r, tip_t, tip_r, tendon. Also the bodies' mass blocks."""
    bodies = []   # (name, mass, COM world, world inertia)
    index = {}
    for f in hand["fingers"]:
        for bone in CHAIN:
            m, com, I = segment_mass(bone_length(bone), bone == "distal")
            X = f.bones[bone]
            Iw = matmul(matmul(X.R, ((I[0], 0, 0), (0, I[1], 0), (0, 0, I[2]))), transpose(X.R))
            index[(f.name, bone)] = len(bodies)
            bodies.append((f.name + "_" + bone, m, X.point(com), Iw))
    I_o = 0.4 * P["m_object"] * P["R_object"] ** 2
    index["object"] = len(bodies)
    bodies.append(("object", P["m_object"], hand["object_centre"],
                   ((I_o, 0, 0), (0, I_o, 0), (0, 0, I_o))))
    rows = []

    def point_row(row, body, point, direction, sign):
        if body is None:
            return
        b = index[body]
        rxd = cross(sub(point, bodies[b][2]), direction)
        for j in range(3):
            row[6 * b + j] = row.get(6 * b + j, 0.0) + sign * direction[j]
            row[6 * b + 3 + j] = row.get(6 * b + 3 + j, 0.0) + sign * rxd[j]

    def rot_row(row, body, axis, sign):
        if body is None:
            return
        b = index[body]
        for j in range(3):
            row[6 * b + 3 + j] = row.get(6 * b + 3 + j, 0.0) + sign * axis[j]

    def contact_rows(kind, C, b1, b2, rot_axes):
        for j in range(3):
            row = {}
            e = tuple(1.0 if i == j else 0.0 for i in range(3))
            point_row(row, b2, C.p, e, 1.0)
            point_row(row, b1, C.p, e, -1.0)
            rows.append((kind + "_t", row))
        for a in rot_axes:
            row = {}
            rot_row(row, b2, a, 1.0)
            rot_row(row, b1, a, -1.0)
            rows.append((kind + "_r", row))

    for f in hand["fingers"]:
        key = lambda bone: None if bone == "metacarpal" else (f.name, bone)
        for c in f.contacts:
            C = f.bones[c["body1"]] * c["X1"] * gauss_frame(c["side1"][0], c["side1"][1], c["alpha1"])
            # Constrained rotations: the spin (about the normal) and, for a hinge, the tangent
            # rotation about x (the rolling axis is y).
            axes = [col(C.R, 2)] + ([col(C.R, 0)] if c["type"] == "hinge" else [])
            contact_rows("joint", C, key(c["body1"]), key(c["body2"]), axes)
        C = f.bones["distal"] * f.X_D_pad * gauss_frame("sphere", (P["R_tip"],), f.alpha_pad)
        contact_rows("tip", C, (f.name, "distal"), "object", [col(C.R, 2)])
        # Tendons: dL = sum over segments of u . (dp_next - dp_prev).
        for t in TENDONS:
            pts = [(site_body(f, b), site_world(hand, f, b, p)) for b, _, p in tendon_route(t)]
            row = {}
            for (ba, pa), (bb, pb) in zip(pts[:-1], pts[1:]):
                u = unit(sub(pb, pa))
                point_row(row, bb, pb, u, 1.0)
                point_row(row, ba, pa, u, -1.0)
            rows.append(("tendon", row))
    return bodies, rows


def largest_generalized_eigenvalue(bodies, rows, coefficient):
    """Largest eigenvalue of M^-1 A, A = sum coefficient[kind] row row^T, by power iteration
    (Rayleigh quotient; A and M are symmetric positive semi-definite)."""
    n = 6 * len(bodies)
    Minv = [(1.0 / m, inverse3(Iw)) for _, m, _, Iw in bodies]

    def apply(x):
        y = [0.0] * n
        for kind, row in rows:
            g = coefficient[kind] * sum(c * x[i] for i, c in row.items())
            for i, c in row.items():
                y[i] += g * c
        return y

    def minv(y):
        z = [0.0] * n
        for b, (mi, Ii) in enumerate(Minv):
            rot = matvec(Ii, y[6 * b + 3:6 * b + 6])
            for j in range(3):
                z[6 * b + j] = mi * y[6 * b + j]
                z[6 * b + 3 + j] = rot[j]
        return z

    def mass_dot(x, y):
        s = 0.0
        for b, (_, m, _, Iw) in enumerate(bodies):
            s += m * dot(x[6 * b:6 * b + 3], y[6 * b:6 * b + 3])
            s += dot(x[6 * b + 3:6 * b + 6], matvec(Iw, y[6 * b + 3:6 * b + 6]))
        return s

    x = [math.sin(1.0 + 0.37 * i) for i in range(n)]
    lam = 0.0
    for _ in range(400):
        Ax = apply(x)
        lam = sum(a * b for a, b in zip(x, Ax)) / mass_dot(x, x)
        x = minv(Ax)
        s = math.sqrt(mass_dot(x, x))
        x = [v / s for v in x]
    return lam


_NETWORK = {}


def network_analysis(hand):
    """omega_max of the spring network (stiffness only), the damping chosen from it, and the
    largest eigenvalue of M^-1 C (the explicit-damping limit)."""
    if _NETWORK:
        return _NETWORK
    bodies, rows = spring_rows(hand)
    stiffness = {"joint_t": P["joint_mu_t"], "joint_r": P["joint_mu_r"], "tip_t": P["tip_mu_t"],
                 "tip_r": P["tip_mu_r"], "tendon": P["k_tendon"]}
    omega = math.sqrt(largest_generalized_eigenvalue(bodies, rows, stiffness))
    # Joints: stiffness-proportional damping, zeta_joint at the network's stiffest mode (a rocking
    # mode of the smallest bones): d = (2 zeta / omega_max) mu. More would leave the explicit
    # damping budget (the criterion in the header) at dt = 2e-4 s.
    beta = 2.0 * P["zeta_joint"] / omega
    joint = (round_sig(beta * P["joint_mu_t"]), round_sig(beta * P["joint_mu_r"]))
    # Fingertips: zeta_tip for the distal bone on its pad: 2 zeta sqrt(mu_t m), 2 zeta sqrt(mu_r I).
    m_d, _, I_d = segment_mass(P["L_distal"], True)
    z = P["zeta_tip"]
    tip = (round_sig(2.0 * z * math.sqrt(P["tip_mu_t"] * m_d)), round_sig(2.0 * z * math.sqrt(P["tip_mu_r"] * I_d[0])))
    damping = {"joint_t": joint[0], "joint_r": joint[1], "tip_t": tip[0], "tip_r": tip[1],
               "tendon": P["d_tendon"]}
    damping_rate = largest_generalized_eigenvalue(bodies, rows, damping)
    m_min = min(b[1] for b in bodies[:-1])
    I_min = min(segment_mass(bone_length(b), b == "distal")[2][2] for b in CHAIN)
    zeta_distal = joint[0] / (2.0 * math.sqrt(P["joint_mu_t"] * m_d))
    _NETWORK.update(omega=omega, damping_rate=damping_rate, m_min=m_min, I_min=I_min,
                    joint_damping=joint, tip_damping=tip, zeta_distal=zeta_distal)
    return _NETWORK


def site_body(f, bone):
    return None if bone in ("palm", "metacarpal") else (f.name, bone)


def site_world(hand, f, bone, p):
    X = f.bones["metacarpal"] if bone == "palm" else f.bones[bone]
    return X.point(p)


# --------------------------------------------------------------------------------------------
# XML output.
# --------------------------------------------------------------------------------------------


def num(x):
    if abs(x) < 1e-15:
        x = 0.0
    s = "%.12g" % x
    if s in ("-0", "-0.0"):
        s = "0"
    return s


def vec(v, sep=" "):
    return sep.join(num(x) for x in v)


def saddle_mesh(kind_params, n_u=40, n_v=12):
    """Closed spool mesh (side surface of revolution plus end caps) in the saddle's surface frame,
    for display only; faces counter-clockwise seen from outside."""
    r_c, a, l = kind_params
    verts, faces = [], []
    vs = [-l / 2 + l * j / (n_v - 1) for j in range(n_v)]
    for v in vs:
        r = r_c + a * v * v
        for i in range(n_u):
            u = 2 * math.pi * i / n_u
            verts.append((r * math.cos(u), r * math.sin(u), v))
    for j in range(n_v - 1):
        for i in range(n_u):
            a0 = j * n_u + i
            a1 = j * n_u + (i + 1) % n_u
            b0, b1 = a0 + n_u, a1 + n_u
            faces.append((a0, a1, b1))
            faces.append((a0, b1, b0))
    bottom, top = len(verts), len(verts) + 1
    verts.append((0.0, 0.0, -l / 2))
    verts.append((0.0, 0.0, l / 2))
    last = (n_v - 1) * n_u
    for i in range(n_u):
        faces.append((bottom, (i + 1) % n_u, i))
        faces.append((top, last + i, last + (i + 1) % n_u))
    vtext = "  ".join(vec(v) for v in verts)
    ftext = "  ".join(" ".join(str(i) for i in f_) for f_ in faces)
    return vtext, ftext


def camera_axes(pos, target, up=(0.0, 0.0, 1.0)):
    f = unit(sub(target, pos))
    x = unit(cross(f, up))
    y = cross(x, f)
    return x + y


def generate():
    hand = build_hand()
    net = network_analysis(hand)
    dt = P["dt"]
    fingers = hand["fingers"]
    c_o = hand["object_centre"]
    jd, td = net["joint_damping"], net["tip_damping"]
    masses = {b: segment_mass(bone_length(b), b == "distal") for b in CHAIN}
    m_min, I_min = net["m_min"], net["I_min"]
    out = []
    w_ = out.append

    # ---- header ------------------------------------------------------------------------------
    w_('<!-- biomorph: the default three-finger biomorphic hand.')
    w_('     GENERATED by scripts/make_hand.py: edit the script, not this file.')
    w_('       /usr/bin/python3 scripts/make_hand.py > models/hand3.xml')
    w_('')
    w_('     Three 4-DoF fingers 120 degrees apart around the vertical axis hang from the palm (the')
    w_('     world) and cradle a free sphere under its equator. Per finger: a metacarpal fixed to the')
    w_('     palm and three FREE bones (proximal, middle, distal: <freejoint/>, no MuJoCo joints')
    w_('     between bones) held together only by biomorph rolling virtual-spring contacts')
    w_('     (plugin instances under <extension>, schema in plugin/README.md):')
    w_('       mcp  saddle joint, two saddles r(v) = r_c + a v^2 crossed at 90 deg, 2-DoF rolling')
    w_('       pip  rolling hinge, cylinder on cylinder (parallel axes), 1-DoF')
    w_('       dip  rolling hinge, 1-DoF')
    w_('       tip  soft finger (2-DoF rolling) between the fingertip pad sphere and the object')
    w_('     12 contacts, 10 free bodies, 24 tendons (two per DoF, agonist-antagonist), 24 motors.')
    w_('     Every motor is a force-free actuator (gain 0, no bias): its ctrl is the motor')
    w_('     displacement q (m) of its tendon end (q > 0 pays out); the plugin computes the tension')
    w_('     t = max(0, k_t (L - L0 - q) + d_t dL/dt + t^).  MuJoCo collides only the object and')
    w_('     the floor; every plugin surface has contype = conaffinity = 0.')
    w_('')
    w_('     Bone frames: origin at the base contact point of the straight finger, z along the bone')
    w_('     toward the tip, x palmar (inside of the curl), y lateral (counter-clockwise about the')
    w_('     hand axis); flexion is a positive rotation about y. The initial pose is built by')
    w_('     chaining contact frames so that every contact touches at one point with opposite')
    w_('     normals; its contact coordinates are written as alpha1, alpha2, psi.')
    w_('')
    w_('     Parameters (SI; the thesis text stops before its chapter 4 numbers, so these are ours):')
    width = max(len(r[1]) for r in TABLE)
    section = None
    for sec, key, value, unit_, reason in TABLE:
        if sec != section:
            w_('     [%s]' % sec)
            section = sec
        w_('       %-*s %-14s %-8s %s' % (width, key, value, unit_, reason))
    w_('     [derived]')
    for b in CHAIN:
        m, com, I = masses[b]
        w_('       %-*s %-14s %-8s %s' % (width, "m_" + b, "%.4g" % m, "kg",
                                         "I = (%.3g, %.3g, %.3g) kg m^2" % I))
    w_('       %-*s %-14s %-8s %s' % (width, "base_radius", "%.4g" % hand["base_radius"], "m",
                                     "metacarpal bases from the hand axis (object on the axis)"))
    w_('       %-*s %-14s %-8s %s' % (width, "z_palm", "%.4g" % hand["z_palm"], "m",
                                     "palm underside height"))
    w_('       %-*s %-14s %-8s %s' % (width, "joint_damping", "%.3g, %.3g" % jd, "SI",
                                     "d = (2 zeta_joint / omega_max) mu at the stiffest mode;"))
    w_('       %-*s %-14s %-8s %s' % (width, "", "", "",
                                     "zeta = %.2f for the distal's translation" % net["zeta_distal"]))
    w_('       %-*s %-14s %-8s %s' % (width, "tip_damping", "%.3g, %.3g" % td, "SI",
                                     "2 zeta_tip sqrt(mu_t m), 2 zeta_tip sqrt(mu_r I): the distal on its pad"))
    w_('     [explicit integration, dt = %g s]' % dt)
    w_('       sqrt(joint_mu_t / m_min) dt = %.3f   (m_min = %.4g kg, the distal)'
       % (math.sqrt(P["joint_mu_t"] / m_min) * dt, m_min))
    w_('       sqrt(joint_mu_r / I_min) dt = %.3f   (I_min = %.3g kg m^2, distal axial)'
       % (math.sqrt(P["joint_mu_r"] / I_min) * dt, I_min))
    w_('       whole network (contacts + tendons, power iteration on M^-1 K):')
    w_('         omega_max = %.0f rad/s, omega_max dt = %.3f; largest eig(M^-1 C) dt = %.3f'
       % (net["omega"], net["omega"] * dt, net["damping_rate"] * dt))
    w_('         semi-implicit Euler is stable for (omega dt)^2 + 2 eig(M^-1 C) dt < 4: here %.2f'
       % ((net["omega"] * dt) ** 2 + 2 * net["damping_rate"] * dt))
    w_('-->')
    w_('<mujoco model="biomorph_hand3">')
    w_('  <compiler angle="radian"/>')
    w_('  <!-- dt = %g s: the plugin\'s springs are explicit (see the header). -->' % dt)
    w_('  <option timestep="%s" integrator="Euler" gravity="0 0 %s"/>' % (num(dt), num(-P["gravity"])))
    w_('  <statistic center="%s" extent="0.25"/>' % vec((0.0, 0.0, c_o[2] + 0.03)))
    w_('  <visual>')
    w_('    <global offwidth="1280" offheight="720"/>')
    w_('    <quality shadowsize="4096" offsamples="4"/>')
    w_('    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.1 0.1 0.1"/>')
    # Contact force arrows (drawn by the plugin, MuJoCo's scale: map.force / stat.meanmass m/N):
    # 0.01 m/N for this hand's mean body mass of 0.0173 kg, 4 mm wide.
    w_('    <map znear="0.005" force="0.000173"/>')
    w_('    <scale forcewidth="0.15"/>')
    w_('  </visual>')
    w_('')
    w_('  <default>')
    w_('    <!-- Plugin surfaces: never collided by MuJoCo (the plugin owns these pairs). -->')
    w_('    <default class="surface">')
    w_('      <geom contype="0" conaffinity="0" group="1" material="cartilage"/>')
    w_('      <!-- The saddles\' geoms are their waist cylinders, hidden (group 3) inside the spool')
    w_('           meshes that show the true saddle shape. -->')
    w_('      <default class="saddle_geom">')
    w_('        <geom type="cylinder" group="3"/>')
    w_('      </default>')
    w_('    </default>')
    w_('    <default class="visual">')
    w_('      <geom contype="0" conaffinity="0" group="1" material="bone"/>')
    w_('    </default>')
    w_('    <default class="sheath">')
    w_('      <site type="sphere" size="0.0011" rgba="0.35 0.35 0.38 1" group="2"/>')
    w_('      <default class="insertion">')
    w_('        <site size="0.0016" rgba="0.15 0.15 0.15 1"/>')
    w_('      </default>')
    w_('      <default class="motor_site">')
    w_('        <site type="box" size="0.002 0.002 0.002" rgba="0.2 0.2 0.22 1"/>')
    w_('      </default>')
    w_('    </default>')
    w_('    <default class="flexor"><tendon width="0.0007" rgba="0.80 0.18 0.16 1"/></default>')
    w_('    <default class="extensor"><tendon width="0.0007" rgba="0.16 0.36 0.85 1"/></default>')
    w_('    <default class="lateral"><tendon width="0.0007" rgba="0.18 0.65 0.30 1"/></default>')
    w_('  </default>')
    w_('')
    w_('  <asset>')
    w_('    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.85 0.88 0.92" rgb2="0.35 0.40 0.48"')
    w_('             width="256" height="256"/>')
    w_('    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.82 0.82 0.80" rgb2="0.70 0.70 0.68"')
    w_('             width="256" height="256"/>')
    w_('    <texture name="ball_tex" type="cube" builtin="checker" rgb1="0.95 0.45 0.10" rgb2="0.98 0.80 0.25"')
    w_('             width="128" height="128"/>')
    w_('    <material name="floor" texture="floor_tex" texrepeat="8 8" reflectance="0.1"/>')
    w_('    <material name="bone" rgba="0.93 0.89 0.78 1" specular="0.3" shininess="0.3"/>')
    w_('    <material name="cartilage" rgba="0.86 0.90 0.93 1" specular="0.5" shininess="0.6"/>')
    w_('    <material name="pad" rgba="0.92 0.70 0.62 1" specular="0.2" shininess="0.2"/>')
    w_('    <material name="palm" rgba="0.30 0.32 0.36 1" specular="0.4" shininess="0.5"/>')
    w_('    <material name="ball" texture="ball_tex" specular="0.4" shininess="0.5"/>')
    vt, ft = saddle_mesh(SADDLE[1])
    w_('    <!-- The saddle r(v) = r_c + a v^2, |v| <= l/2, about z (display only). -->')
    w_('    <mesh name="saddle" vertex="%s"' % vt)
    w_('          face="%s"/>' % ft)
    w_('  </asset>')
    w_('')
    w_('  <worldbody>')
    w_('    <light name="key" pos="0.3 -0.4 0.7" dir="-0.35 0.45 -0.8" directional="true" castshadow="true"')
    w_('           diffuse="0.6 0.6 0.6"/>')
    w_('    <!-- The table: the only geom besides the object that MuJoCo collides. -->')
    w_('    <geom name="floor" type="plane" size="0.4 0.4 0.01" material="floor" contype="1" conaffinity="1"/>')
    # Cameras aim a little above the object so that the whole hand is in the frame.
    aim = add(c_o, (0.0, 0.0, 0.035))
    front = (0.0, -0.36, c_o[2] + 0.07)
    w_('    <camera name="front" pos="%s" xyaxes="%s"/>' % (vec(front), vec(camera_axes(front, aim))))
    top = (0.0, 0.0, c_o[2] + 0.30)
    w_('    <camera name="top" pos="%s" xyaxes="1 0 0 0 1 0"/>' % vec(top))
    side = (0.25, -0.25, c_o[2] + 0.05)
    w_('    <camera name="side" pos="%s" xyaxes="%s"/>' % (vec(side), vec(camera_axes(side, aim))))
    w_('')
    # ---- palm ----
    z_palm = hand["z_palm"]
    X_W_palm = Pose(IDENTITY, (0.0, 0.0, z_palm))
    w_('    <!-- The palm: the world (a static body): a ring carrying three motor packs, one above')
    w_('         each metacarpal, in the metacarpal\'s frame; the motor sites of the 24 tendons are on')
    w_('         the packs\' lower faces, %g mm above the metacarpal bases. -->' % (Z_PALM_SITE / MM))
    w_('    <body name="palm" pos="%s">' % vec(X_W_palm.p))
    hz = 6 * MM
    packs = [X_W_palm.inverse() * f.bones["metacarpal"] for f in fingers]
    centre = packs[0].point((0.0, 0.0, -Z_PALM_SITE - hz))
    ring_r, ring_z = math.hypot(centre[0], centre[1]), centre[2]
    n_ring = 12
    ring = [(ring_r * math.cos(2 * math.pi * i / n_ring), ring_r * math.sin(2 * math.pi * i / n_ring), ring_z)
            for i in range(n_ring)]
    w_('      <!-- ring: radius %.1f mm through the packs\' centres -->' % (ring_r / MM))
    for i in range(n_ring):
        w_('      <geom name="palm_ring%d" class="visual" type="capsule" size="0.004" fromto="%s %s" material="palm"/>'
           % (i + 1, vec(ring[i]), vec(ring[(i + 1) % n_ring])))
    for f, X in zip(fingers, packs):
        w_('      <!-- finger %d motor pack (metacarpal frame: x palmar, y lateral, z down the finger) -->' % f.index)
        w_('      <body name="%s_motors" pos="%s" quat="%s">' % (f.name, vec(X.p), vec(quat_from_matrix(X.R))))
        w_('        <geom name="%s_motor_housing" class="visual" type="box" size="0.014 0.014 %s" pos="0 0 %s"'
           ' material="palm"/>' % (f.name, num(hz), num(-Z_PALM_SITE - hz)))
        for t in TENDONS:
            _, _, p = tendon_route(t)[0]
            w_('        <site name="%s_%s_palm" class="motor_site" pos="%s"/>' % (f.name, t[0], vec(p)))
        w_('      </body>')
    w_('    </body>')
    # ---- fingers ----
    for f in fingers:
        emit_finger(w_, f, hand)
    # ---- object ----
    I_o = 0.4 * P["m_object"] * P["R_object"] ** 2
    w_('')
    w_('    <!-- ============================== the object ============================== -->')
    w_('    <!-- A free sphere, R = %g mm, m = %g g, I = 2/5 m R^2; held on the hand axis by the'
       % (P["R_object"] / MM, P["m_object"] * 1e3))
    w_('         three fingertips below its equator. It collides (MuJoCo) with the floor only. -->')
    w_('    <body name="object" pos="%s">' % vec(c_o))
    w_('      <freejoint name="object"/>')
    w_('      <inertial pos="0 0 0" mass="%s" diaginertia="%s"/>' % (num(P["m_object"]), vec((I_o,) * 3)))
    w_('      <geom name="object_sphere" type="sphere" size="%s" material="ball" contype="1" conaffinity="1"/>'
       % num(P["R_object"]))
    w_('    </body>')
    w_('  </worldbody>')
    w_('')
    # ---- tendons ----
    w_('  <!-- Tendons: MuJoCo spatial tendons through sites = the thesis\'s tendons through sheaths.')
    w_('       MuJoCo adds no force (stiffness and damping 0); the plugin computes the tensions. -->')
    w_('  <tendon>')
    for f in fingers:
        w_('    <!-- finger %d -->' % f.index)
        for t in TENDONS:
            route = tendon_route(t)
            sites = " ".join('<site site="%s_%s_%s"/>' % (f.name, t[0], s) for _, s, _ in route)
            w_('    <spatial name="%s_%s" class="%s">%s</spatial>' % (f.name, t[0], t[3], sites))
    w_('  </tendon>')
    w_('')
    w_('  <!-- Motors: one per tendon, force-free (gain 0, no bias); ctrl = motor displacement q (m). -->')
    w_('  <actuator>')
    rng = P["motor_range"]
    for f in fingers:
        w_('    <!-- finger %d -->' % f.index)
        for t in TENDONS:
            w_('    <general name="%s_%s_motor" tendon="%s_%s" gainprm="0" biastype="none" ctrllimited="true"'
               ' ctrlrange="%s %s"/>' % (f.name, t[0], f.name, t[0], num(-rng), num(rng)))
    w_('  </actuator>')
    w_('')
    # ---- plugin configuration ----
    w_('  <!-- biomorph configuration (plugin/README.md). Stiffness mu_t (N/m), mu_r (N m/rad);')
    w_('       damping d_t (N s/m), d_r (N m s/rad); forces N; alpha (u,v) chart coordinates of')
    w_('       geom1\'s / geom2\'s surface; psi (rad). Every contact is the thesis\'s bilateral')
    w_('       elastic spring (unilateral=false, slip=false): the controller keeps p_n >= fmin')
    w_('       (tests/control runs the hand with unilateral=true slip=true as well). preload = the')
    w_('       controller\'s first request fbar* at this pose (models/hand3_preload.json, from')
    w_('       the preload option of `biomorph analyze`): the hand starts in static equilibrium')
    w_('       with the grasp already squeezed, the motors at 0. -->')
    contacts, tendons = [], []
    for f in fingers:
        contacts.append(("finger %d" % f.index, None))
        for c in f.contacts:
            contacts.append(("%s_%s" % (f.name, c["name"]), contact_data(f, c, jd)))
        tip_quat = object_chart_quat(f)
        data = ("geom1=%s_tip geom2=object_sphere surface1=sphere params1=%s surface2=sphere params2=%s "
                "quat2=%s type=rolling stiffness=%s,%s damping=%s,%s friction=%s fmin=%s fmax=%s "
                "unilateral=false slip=false alpha1=%s alpha2=0,0 psi=0"
                % (f.name, num(P["R_tip"]), num(P["R_object"]), vec(tip_quat, ","),
                   num(P["tip_mu_t"]), num(P["tip_mu_r"]), num(td[0]), num(td[1]),
                   num(P["tip_friction"]), num(P["tip_fmin"]), num(P["tip_fmax"]), vec(f.alpha_pad, ",")))
        preload = contact_preload("%s_tip" % f.name)
        if preload:
            data += " preload=%s" % preload
        contacts.append(("%s_tip" % f.name, data))
        tendons.append(("finger %d (k_t N/m, d_t N s/m, tensions N)" % f.index, None))
        for t in TENDONS:
            tendons.append(("%s_%s" % (f.name, t[0]),
                            "stiffness=%s damping=%s rest_length=auto preload=%s motor=%s_%s_motor tmin=%s tmax=%s"
                            % (num(P["k_tendon"]), num(P["d_tendon"]), tendon_preload("%s_%s" % (f.name, t[0])),
                               f.name, t[0], num(P["t_min"]), num(P["t_max"]))))
    w_('  <extension>')
    for plugin, instances in (("biomorph.contact", contacts), ("biomorph.tendon", tendons)):
        w_('    <plugin plugin="%s">' % plugin)
        for name, data in instances:
            if data is None:
                w_('      <!-- %s -->' % name)
                continue
            w_('      <instance name="%s">' % name)
            for pair in data.split():
                key, value = pair.split("=", 1)
                w_('        <config key="%s" value="%s"/>' % (key, value))
            w_('      </instance>')
        w_('    </plugin>')
    w_('  </extension>')
    w_('')
    w_('  <custom>')
    w_('    <!-- controller (controller/mujoco/controller_settings.h): computed torque on the object,')
    w_('         the hand by the rolling constraints, internal forces by the barrier optimizer -->')
    w_('    <text name="biomorph:controller" data="object=object rate=%s kp=%s kv=%s start=%s duration=%s '
       'translation=0,0,%s axis=0,0,1 angle_deg=%s kappa=%s internal=optimize delay=%s"/>'
       % (num(P["control_rate"]), num(P["kp"]), num(P["kv"]), num(P["traj_start"]),
          num(P["traj_duration"]), num(P["lift"]), num(P["turn"]), num(P["kappa"]),
          "period" if P["command_delay"] else "none"))
    w_('  </custom>')
    w_('</mujoco>')
    return "\n".join(out) + "\n"


def round_sig(x, digits=3):
    return float("%.*g" % (digits, x))


def object_chart_quat(f):
    """Orientation (in the object frame = world at the start) of the object's sphere chart for
    finger f's contact: x toward the contact point, poles along the finger's lateral axis, so the
    contact starts on the chart's equator at (0, 0), far from the poles."""
    x = scale(-1.0, f.tip_normal)
    z = unit(sub(f.e_t, scale(dot(f.e_t, x), x)))  # the lateral axis made orthogonal to x
    y = cross(z, x)
    return quat_from_matrix(columns(x, y, z))


# The reference equilibrium's forces (thesis eq. 2.47's fbar^): computed by the controller from
# this very geometry (`biomorph analyze models/hand3.xml --preload > models/hand3_preload.json`),
# so the hand starts in static equilibrium with the controller's first request instead of
# unloaded. The distribution at the initial state does not depend on the preload itself, so one
# regeneration after a geometry change settles it (tests/models checks the file is current).
PRELOAD_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "models", "hand3_preload.json")
PRELOAD = {"contacts": {}, "tendons": {}}


def load_preload(path):
    global PRELOAD
    if path is None:
        return
    if os.path.exists(path):
        with open(path, encoding="utf-8") as fh:
            PRELOAD = json.load(fh)
    else:
        sys.stderr.write("make_hand.py: no preload file %s: the hand starts unloaded\n" % path)


def contact_preload(name):
    values = PRELOAD["contacts"].get(name)
    return None if values is None else ",".join(repr(float("%.9g" % v)) for v in values)


def tendon_preload(name):
    value = PRELOAD["tendons"].get(name)
    return "0" if value is None else repr(float("%.9g" % value))


def contact_data(f, c, jd):
    parts = ["geom1=%s_%s" % (f.name, c["geom1"]), "geom2=%s_%s" % (f.name, c["geom2"])]
    for i in (1, 2):
        kind, params = c["side%d" % i]
        parts.append("surface%d=%s params%d=%s" % (i, kind, i, vec(params, ",")))
    parts.append("type=%s" % c["type"])
    if c["type"] == "hinge":
        parts.append("hinge_axis=y")
    parts.append("stiffness=%s,%s" % (num(P["joint_mu_t"]), num(P["joint_mu_r"])))
    parts.append("damping=%s,%s" % (num(jd[0]), num(jd[1])))
    parts.append("friction=%s fmin=%s fmax=%s" % (num(P["joint_friction"]), num(P["joint_fmin"]),
                                                 num(P["joint_fmax"])))
    parts.append("unilateral=false slip=false")
    parts.append("alpha1=%s alpha2=%s psi=%s" % (vec(c["alpha1"], ","), vec(c["alpha2"], ","), num(c["psi"])))
    preload = contact_preload("%s_%s" % (f.name, c["name"]))
    if preload:
        parts.append("preload=%s" % preload)
    return " ".join(parts)


BONE_COMMENT = {
    "proximal": "proximal phalanx: saddle base (mcp), cylinder head (pip)",
    "middle": "middle phalanx: cylinder base (pip), cylinder head (dip)",
    "distal": "distal phalanx: cylinder base (dip), fingertip pad sphere",
}


def emit_finger(w_, f, hand):
    X_W_M = f.bones["metacarpal"]
    w_('')
    w_('    <!-- ============================== finger %d (azimuth %g deg) ============================== -->'
       % (f.index, round(f.azimuth / DEG)))
    w_('    <!-- Flexions: mcp %g, pip %g, dip %g deg. Contacts %s_mcp (saddle, rolling), %s_pip and'
       % (round(P["theta_mcp"] / DEG), round(P["theta_pip"] / DEG), round(P["theta_dip"] / DEG), f.name, f.name))
    w_('         %s_dip (rolling hinges), %s_tip (soft finger on the object). Lengths in m. -->' % (f.name, f.name))
    # metacarpal
    Lm, rc = P["L_metacarpal"], P["saddle_rc"]
    w_('    <!-- metacarpal: fixed to the palm (static body), saddle head with its axis lateral -->')
    w_('    <body name="%s_metacarpal" pos="%s" quat="%s">' % (f.name, vec(X_W_M.p), vec(quat_from_matrix(X_W_M.R))))
    w_('      <geom name="%s_metacarpal_shaft" class="visual" type="capsule" size="%s" fromto="0 0 %s 0 0 %s"/>'
       % (f.name, num(P["r_shaft"] + 0.5 * MM), num(-Z_PALM_SITE), num(Lm - rc)))
    emit_saddle(w_, f.name + "_metacarpal_head", head_frame(Lm, rc))
    for t in TENDONS:
        route = tendon_route(t)
        _, s, p = route[1]
        w_('      <site name="%s_%s_%s" class="sheath" pos="%s"/>' % (f.name, t[0], s, vec(p)))
    w_('    </body>')
    # free bones
    for bone in CHAIN:
        X = f.bones[bone]
        L = bone_length(bone)
        m, com, I = segment_mass(L, bone == "distal")
        w_('    <!-- %s: length %g mm, mass %.1f g -->' % (BONE_COMMENT[bone], L / MM, m * 1e3))
        w_('    <body name="%s_%s" pos="%s" quat="%s">' % (f.name, bone, vec(X.p), vec(quat_from_matrix(X.R))))
        w_('      <freejoint name="%s_%s"/>' % (f.name, bone))
        w_('      <inertial pos="%s" mass="%s" diaginertia="%s"/>' % (vec(com), num(m), vec(I)))
        if bone == "proximal":
            base_r, head_r = rc, P["R_proximal_head"]
            emit_saddle(w_, f.name + "_proximal_base", Pose(SADDLE_BASE_AXES, (0.0, 0.0, rc)))
        elif bone == "middle":
            base_r, head_r = P["R_middle_base"], P["R_middle_head"]
        else:
            base_r, head_r = P["R_distal_base"], P["R_tip"]
        if bone != "proximal":
            emit_cylinder(w_, "%s_%s_base" % (f.name, bone), Pose(HINGE_BASE_AXES, (0.0, 0.0, base_r)), base_r,
                          "%s_%s" % (f.name, "pip" if bone == "middle" else "dip"))
        if bone != "distal":
            emit_cylinder(w_, "%s_%s_head" % (f.name, bone), head_frame(L, head_r), head_r,
                          "%s_%s" % (f.name, "pip" if bone == "proximal" else "dip"))
            top = L - head_r
        else:
            top = L - P["R_tip"]
        w_('      <geom name="%s_%s_shaft" class="visual" type="capsule" size="%s" fromto="0 0 %s 0 0 %s"/>'
           % (f.name, bone, num(P["r_shaft"]), num(base_r), num(top)))
        if bone == "distal":
            w_('      <!-- fingertip pad: chart poles along the lateral axis, contact on its equator -->')
            w_('      <geom name="%s_tip" class="surface" type="sphere" size="%s" pos="%s" quat="%s" material="pad"/>'
               % (f.name, num(P["R_tip"]), vec(f.X_D_pad.p), vec(quat_from_matrix(f.X_D_pad.R))))
        for t in TENDONS:
            for b, s, p in tendon_route(t):
                if b == bone:
                    cls = "insertion" if s == "insertion" else "sheath"
                    w_('      <site name="%s_%s_%s" class="%s" pos="%s"/>' % (f.name, t[0], s, cls, vec(p)))
        w_('    </body>')


def emit_saddle(w_, name, X):
    r_c, a, l = SADDLE[1]
    q = vec(quat_from_matrix(X.R))
    w_('      <!-- mcp surface: saddle r_c = %g mm, a = %g 1/m, l = %g mm on geom %s (its waist cylinder) -->'
       % (r_c / MM, a, l / MM, name))
    w_('      <geom name="%s" class="saddle_geom" size="%s %s" pos="%s" quat="%s"/>'
       % (name, num(r_c), num(l / 2), vec(X.p), q))
    w_('      <geom name="%s_shape" class="visual" type="mesh" mesh="saddle" pos="%s" quat="%s" material="cartilage"/>'
       % (name, vec(X.p), q))


def emit_cylinder(w_, name, X, R, contact):
    w_('      <!-- %s surface: cylinder R = %g mm about the lateral axis -->' % (contact, R / MM))
    w_('      <geom name="%s" class="surface" type="cylinder" size="%s %s" pos="%s" quat="%s"/>'
       % (name, num(R), num(P["hinge_half_width"]), vec(X.p), vec(quat_from_matrix(X.R))))


def markdown_table():
    lines = ["| section | parameter | value | unit | reason |", "| --- | --- | --- | --- | --- |"]
    for sec, key, value, unit_, reason in TABLE:
        lines.append("| %s | `%s` | %s | %s | %s |" % (sec, key, value, unit_, reason))
    hand = build_hand()
    for b in CHAIN:
        m, _, I = segment_mass(bone_length(b), b == "distal")
        lines.append("| derived | `m_%s` | %.4g | kg | I = (%.3g, %.3g, %.3g) kg m^2 |" % ((b, m) + I))
    lines.append("| derived | `base_radius` | %.4g | m | metacarpal bases from the hand axis |"
                 % hand["base_radius"])
    lines.append("| derived | `z_palm` | %.4g | m | palm underside height |" % hand["z_palm"])
    net = network_analysis(hand)
    lines.append("| derived | `joint_damping` | %.3g, %.3g | N s/m, N m s/rad | (2 zeta_joint / omega_max) mu at the stiffest mode |"
                 % net["joint_damping"])
    lines.append("| derived | `tip_damping` | %.3g, %.3g | N s/m, N m s/rad | zeta_tip for the distal on its pad |"
                 % net["tip_damping"])
    lines.append("| derived | `omega_max dt` | %.3f | - | highest mode of the spring network times dt |"
                 % (net["omega"] * P["dt"]))
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", help="write the XML here instead of stdout")
    ap.add_argument("--check", metavar="XML", help="exit 1 unless XML equals the generated model")
    ap.add_argument("--table", action="store_true", help="print the parameter table (markdown)")
    ap.add_argument("--check-readme", metavar="MD",
                    help="exit 1 unless MD (models/README.md) contains the parameter table")
    ap.add_argument("--preload", default=PRELOAD_PATH, metavar="JSON",
                    help="preload forces from `biomorph analyze --preload` (default models/hand3_preload.json;"
                         " none: an unloaded hand)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="override a parameter of the table (its unit; degrees for angles), e.g. lateral_tip=0")
    args = ap.parse_args()
    if OVERRIDES:
        sys.stderr.write("make_hand.py: --set: unknown parameter(s) %s\n" % ", ".join(sorted(OVERRIDES)))
        return 2
    load_preload(None if args.preload == "none" else args.preload)
    if args.table:
        sys.stdout.write(markdown_table())
        return 0
    if args.check_readme:
        with open(args.check_readme, encoding="utf-8") as fh:
            if markdown_table() not in fh.read():
                sys.stderr.write("%s: the hand's parameter table is out of date: paste the output of "
                                 "scripts/make_hand.py --table\n" % args.check_readme)
                return 1
        return 0
    xml = generate()
    if args.check:
        with open(args.check, encoding="utf-8") as fh:
            current = fh.read()
        if current != xml:
            sys.stderr.write("%s is out of date: regenerate it with scripts/make_hand.py --out %s\n"
                             % (args.check, args.check))
            return 1
        return 0
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(xml)
    else:
        sys.stdout.write(xml)
    return 0


if __name__ == "__main__":
    sys.exit(main())
