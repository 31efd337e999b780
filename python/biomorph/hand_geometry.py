"""The geometry of a generated biomorphic hand: bone poses, contacts, the object, masses, tendon
routes and the explicit-integration analysis of the spring network (thesis chapter 4).

Each finger: a metacarpal fixed to the palm and three free bones (proximal, middle, distal) held
together by biomorph's rolling contacts (mcp saddle joint, pip and dip rolling hinges) and touching
the object with a soft fingertip pad. The pose is built by chaining contact frames
(plugin/kinematics/contact_kinematics.h): the body carrying surface o is placed so that its contact
frame C_o(alpha_o) equals C_f(alpha_f) R_psi, so every contact's two surfaces touch at one point
with opposite normals; the charts are biomorph's own (biomorph.Surface). Poses are numpy
rotation matrices and MuJoCo's quaternion functions (mju_*).

Bone frame B (every bone, the metacarpal included): origin at the base contact point of the
straight finger, z along the bone toward the tip, x palmar (toward the inside of the curl), y
lateral (counter-clockwise about the hand's vertical axis). Flexion is a positive rotation about y.
"""

import math

import mujoco
import numpy as np

from biomorph import Surface

MM = 1e-3
CHAIN = ("proximal", "middle", "distal")
Z_PALM_SITE = 12 * MM       # motor sites 12 mm above the metacarpal base, inside the palm
Z_BASE_SHEATH = {"proximal": 9 * MM, "middle": 8 * MM, "distal": 6 * MM}
Z_HEAD_SHEATH = 10 * MM     # sheaths 10 mm before each bone's tip


class GeometryError(ValueError):
    """The parameters give no valid hand (surfaces apart, bones through the object, ...)."""


def quat_of(R):
    """MuJoCo's unit quaternion (w, x, y, z) of rotation matrix R, w >= 0."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=float).reshape(9))
    return -q if q[0] < 0 else q


class Pose:
    """A rigid transform X_AB: rotation R (B's axes in A, 3x3) and translation p (B's origin in A)."""

    def __init__(self, R=None, p=None):
        self.R = np.eye(3) if R is None else np.asarray(R, dtype=float)
        self.p = np.zeros(3) if p is None else np.asarray(p, dtype=float)

    def __mul__(self, other):
        return Pose(self.R @ other.R, self.R @ other.p + self.p)

    def inverse(self):
        return Pose(self.R.T, -self.R.T @ self.p)

    def point(self, v):
        return self.R @ np.asarray(v, dtype=float) + self.p

    @property
    def quat(self):
        return quat_of(self.R)


def columns(x, y, z):
    return np.column_stack([x, y, z]).astype(float)


def psi_rotation(psi):
    """R_psi of contact_kinematics.h: the orientation of C_o in C_f."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [-s, -c, 0.0], [0.0, 0.0, -1.0]])


def psi_of(R_CfCo):
    """The psi with R_psi = R_CfCo (the two frames' normals opposite)."""
    return math.atan2(-R_CfCo[0, 1], R_CfCo[0, 0])


def gauss_pose(surface, alpha):
    R, p = surface.gauss_frame(alpha)
    return Pose(R, p)


# Surface frames in the bone frame (columns x_S, y_S, z_S in bone coordinates). A head surface has
# its chart origin at the bone's tip, u growing toward palmar; a base surface has its chart origin
# at the base, u (cylinders) or v (the saddle) growing toward palmar.
HEAD_AXES = columns((0, 0, 1), (1, 0, 0), (0, 1, 0))          # axis along +y
HINGE_BASE_AXES = columns((0, 0, -1), (1, 0, 0), (0, -1, 0))  # axis along -y
SADDLE_BASE_AXES = columns((0, 0, -1), (0, 1, 0), (1, 0, 0))  # axis along +x (palmar)
PAD_AXES = columns((1, 0, 0), (0, 0, 1), (0, -1, 0))          # poles along -+y


class Side:
    """One surface of a contact: its kind and parameters (the MJCF keys) and the biomorph.Surface."""

    def __init__(self, kind, params):
        self.kind, self.params = kind, tuple(float(x) for x in params)
        self.surface = Surface(kind, list(self.params))


def segment_mass(P, L, with_pad=False):
    """Lumped segment: a solid cylinder of radius r_segment from z = 0 to L (bone density); the
    distal also carries the pad sphere. Returns mass, COM (bone frame), principal inertia (the bone
    axes are principal: everything lies on the z axis)."""
    r, rho = P.r_segment, P.rho_segment
    m_c = rho * math.pi * r * r * L
    parts = [(m_c, L / 2.0, m_c * (3 * r * r + L * L) / 12.0, m_c * r * r / 2.0)]
    if with_pad:
        Rt = P.R_tip
        m_p = P.rho_pad * 4.0 / 3.0 * math.pi * Rt ** 3
        I_p = 0.4 * m_p * Rt * Rt
        parts.append((m_p, P.L_distal - Rt, I_p, I_p))
    m = sum(q[0] for q in parts)
    zc = sum(q[0] * q[1] for q in parts) / m
    I_t = sum(q[2] + q[0] * (q[1] - zc) ** 2 for q in parts)
    I_a = sum(q[3] for q in parts)
    return m, np.array([0.0, 0.0, zc]), np.array([I_t, I_t, I_a])


def object_inertia(P):
    """Principal inertia of the homogeneous object (its geom frame; z the axis of revolution)."""
    m, a = P.m_object, P.R_object
    if P.object == "sphere":
        return np.full(3, 0.4 * m * a * a)
    c = P.c_object
    if P.object == "ellipsoid":
        return np.array([m * (a * a + c * c) / 5.0, m * (a * a + c * c) / 5.0, 0.4 * m * a * a])
    return np.array([m * (3 * a * a + 4 * c * c) / 12.0, m * (3 * a * a + 4 * c * c) / 12.0, 0.5 * m * a * a])


def object_side(P):
    """The object's surface: its MJCF surface kind and parameters."""
    if P.object == "sphere":
        return Side("sphere", (P.R_object,))
    if P.object == "ellipsoid":
        return Side("ellipsoid", (P.R_object, P.c_object))
    return Side("cylinder", (P.R_object, P.c_object))


def bone_length(P, bone):
    return {"metacarpal": P.L_metacarpal, "proximal": P.L_proximal, "middle": P.L_middle,
            "distal": P.L_distal}[bone]


def head_frame(L, R):
    return Pose(HEAD_AXES, (0.0, 0.0, L - R))


def bisect(f, lo, hi, target):
    """x in [lo, hi] with f(x) = target, f increasing (f(hi) > target required by the caller)."""
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f(mid) < target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def saddle_arc(P, s):
    """Arc length of the saddle profile r = r_c + a v^2 from the waist to v = s."""
    k = 2.0 * P.saddle_a
    return 0.5 * s * math.sqrt(1.0 + (k * s) ** 2) + math.asinh(k * s) / (2.0 * k)


def saddle_flexion_coordinates(P, theta):
    """Contact coordinates of the mcp after rolling from the straight pose by a flexion theta: the
    contact moves by the same arc on both saddles, phi on the metacarpal's waist circle and v along
    the proximal saddle's axis; the proximal's rotation is phi - atan(2 a v) (the tilt of the
    profile's normal), which increases with v because 1/r_c > 2a."""
    def rotation_of(s):
        return saddle_arc(P, s) / P.saddle_rc - math.atan(2.0 * P.saddle_a * s)

    if not rotation_of(0.5 * P.saddle_l) > theta:
        raise GeometryError("theta_mcp=%g: the mcp flexion is beyond the saddle's length saddle_l=%g"
                            % (math.degrees(theta), P.saddle_l))
    s = bisect(rotation_of, 0.0, 0.5 * P.saddle_l, theta)
    return (saddle_arc(P, s) / P.saddle_rc, 0.0), (0.0, s), -0.5 * math.pi


def hinge_flexion_coordinates(theta, R1, R2):
    """Two cylinders rolled from the straight pose by theta: arcs R1 u1 = R2 u2, u1 + u2 = theta."""
    return (theta * R2 / (R1 + R2), 0.0), (theta * R1 / (R1 + R2), 0.0), 0.0


class Contact:
    def __init__(self, name, body1, geom1, X1, side1, body2, geom2, X2, side2, alpha1, alpha2, psi, kind):
        self.name, self.kind = name, kind
        self.body1, self.geom1, self.X1, self.side1 = body1, geom1, X1, side1
        self.body2, self.geom2, self.X2, self.side2 = body2, geom2, X2, side2
        self.alpha1, self.alpha2, self.psi = tuple(alpha1), tuple(alpha2), psi


def place_on_contact(X_W_F, X_F_Sf, side_f, alpha_f, psi, side_o, alpha_o, X_O_So):
    """X_W_O such that C_o(alpha_o) = C_f(alpha_f) R_psi: the two surfaces touch at one point with
    opposite normals (the ideal contact of contact_kinematics.h)."""
    C_f = gauss_pose(side_f.surface, alpha_f)
    C_o = gauss_pose(side_o.surface, alpha_o)
    return X_W_F * X_F_Sf * C_f * Pose(psi_rotation(psi)) * C_o.inverse() * X_O_So.inverse()


class Finger:
    """One finger at `azimuth` (rad): its bone poses X_W_B and its three joint contacts."""

    def __init__(self, P, index, azimuth):
        self.P, self.index, self.name, self.azimuth = P, index, "f%d" % index, azimuth
        self.e_r = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
        self.e_t = np.array([-math.sin(azimuth), math.cos(azimuth), 0.0])
        self.e_z = np.array([0.0, 0.0, 1.0])
        self.saddle = Side("saddle", (P.saddle_rc, P.saddle_a, P.saddle_l))
        self.pad = Side("sphere", (P.R_tip,))
        self.bones, self.contacts = {}, []

    def cylinder(self, R):
        return Side("cylinder", (R, self.P.hinge_half_width))

    def build(self, base, delta_tip):
        """Chains the bones from the metacarpal whose base is at `base` (world); the pad contact
        point is delta_tip (rad) from the palmar direction toward the tip."""
        P, g = self.P, self.P.tilt_metacarpal
        z_b = -math.sin(g) * self.e_r - math.cos(g) * self.e_z
        x_b = -math.cos(g) * self.e_r + math.sin(g) * self.e_z
        X_W_M = Pose(columns(x_b, self.e_t, z_b), base)
        self.bones = {"metacarpal": X_W_M}
        self.contacts = []

        # mcp: saddle on the metacarpal head (axis lateral) and on the proximal base (axis palmar).
        X_M_S1 = head_frame(P.L_metacarpal, P.saddle_rc)
        X_P_S2 = Pose(SADDLE_BASE_AXES, (0.0, 0.0, P.saddle_rc))
        a1, a2, psi = saddle_flexion_coordinates(P, P.theta_mcp)
        self.bones["proximal"] = place_on_contact(X_W_M, X_M_S1, self.saddle, a1, psi, self.saddle, a2, X_P_S2)
        self.contacts.append(Contact("mcp", "metacarpal", "metacarpal_head", X_M_S1, self.saddle,
                                     "proximal", "proximal_base", X_P_S2, self.saddle, a1, a2, psi, "rolling"))
        # pip and dip: cylinder on cylinder, parallel axes.
        for name, parent, child, L, R1, R2, theta in (
                ("pip", "proximal", "middle", P.L_proximal, P.R_proximal_head, P.R_middle_base, P.theta_pip),
                ("dip", "middle", "distal", P.L_middle, P.R_middle_head, P.R_distal_base, P.theta_dip)):
            X_H = head_frame(L, R1)
            X_B = Pose(HINGE_BASE_AXES, (0.0, 0.0, R2))
            a1, a2, psi = hinge_flexion_coordinates(theta, R1, R2)
            s1, s2 = self.cylinder(R1), self.cylinder(R2)
            self.bones[child] = place_on_contact(self.bones[parent], X_H, s1, a1, psi, s2, a2, X_B)
            self.contacts.append(Contact(name, parent, parent + "_head", X_H, s1, child, child + "_base", X_B, s2,
                                         a1, a2, psi, "hinge"))

        # Fingertip pad: a sphere at the tip of the distal bone; the contact point is delta_tip from
        # the palmar direction toward the tip and lateral_tip toward the -y pole (poles lateral).
        self.X_D_pad = Pose(PAD_AXES, (0.0, 0.0, P.L_distal - P.R_tip))
        self.alpha_pad = (delta_tip, P.lateral_tip)
        self.X_WCtip = self.bones["distal"] * self.X_D_pad * gauss_pose(self.pad.surface, self.alpha_pad)


def relative_flexion(X_W_A, X_W_B):
    """Angle of B's z axis from A's z axis about A's y axis (planar fingers)."""
    zB = X_W_B.R[:, 2]
    return math.atan2(zB @ X_W_A.R[:, 0], zB @ X_W_A.R[:, 2])


class ObjectContact:
    """Where the pad touches the object: the object surface's frame S in the object frame, its
    chart coordinates alpha_o and the contact angle psi (C_o = C_f R_psi)."""

    def __init__(self, X_O_S, alpha, psi):
        self.X_O_S, self.alpha, self.psi = X_O_S, tuple(alpha), psi


def object_contact(P, X_WCtip, e_t):
    """(X_O_S, alpha_o): the object surface's frame in the object frame and the chart coordinates
    of its point whose outward normal is the pad's opposite, for the pad contact frame X_WCtip (the
    object frame has the world's orientation). A sphere's chart is turned per finger so the contact
    starts on its equator at (0, 0), its poles along the finger's lateral axis e_t (made orthogonal
    to the normal); the spheroid's and the cylinder's charts are their geoms' (axis vertical)."""
    m = -X_WCtip.R[:, 2]   # the object's outward normal at the contact
    if P.object == "sphere":
        z = e_t - (e_t @ m) * m
        z /= np.linalg.norm(z)
        return Pose(columns(m, np.cross(z, m), z)), (0.0, 0.0)
    if P.object == "ellipsoid":
        # The spheroid's normal at (u, v) is along (c cos v cos u, c cos v sin u, a sin v).
        a, c = P.R_object, P.c_object
        return Pose(), (math.atan2(m[1], m[0]), math.atan2(c * m[2], a * math.hypot(m[0], m[1])))
    if abs(m[2]) > 1e-9:
        raise GeometryError("object=cylinder: the pad normal is not horizontal (n_z = %g)" % m[2])
    return Pose(), (math.atan2(m[1], m[0]), 0.0)


class Hand:
    """The whole hand: fingers, the object's pose and contacts; checked on construction."""

    def __init__(self, P):
        self.P = P
        self.object = object_side(P)
        delta = P.delta_tip if P.object != "cylinder" else self.cylinder_delta_tip()
        probe = self.finger(0, P.finger_azimuth[0], delta, np.zeros(3))
        centre = probe.object_centre
        # The object sits on the vertical axis: the bases move out by the probe's radial offset
        # (the same for every finger by symmetry: the object is a body of revolution about z), along
        # e_t by its tangential one (a lateral pad contact), and up so the centre is at z_object.
        self.base_radius = -(centre @ probe.e_r)
        self.base_tangential = -(centre @ probe.e_t)
        self.z_palm = P.z_object - centre[2]
        self.object_centre = np.array([0.0, 0.0, P.z_object])
        self.fingers = []
        for i, az in enumerate(P.finger_azimuth):
            e_r = np.array([math.cos(az), math.sin(az), 0.0])
            e_t = np.array([-math.sin(az), math.cos(az), 0.0])
            base = self.base_radius * e_r + self.base_tangential * e_t + np.array([0.0, 0.0, self.z_palm])
            self.fingers.append(self.finger(i + 1, az, delta, base))
        self.check()

    def finger(self, index, azimuth, delta_tip, base):
        f = Finger(self.P, index, azimuth)
        f.build(base, delta_tip)
        X_O_S, alpha = object_contact(self.P, f.X_WCtip, f.e_t)
        C_o = gauss_pose(self.object.surface, alpha)
        # Object frame = world orientation: its centre is the contact point minus the chart point.
        f.object_centre = f.X_WCtip.p - X_O_S.R @ C_o.p
        R_WCo = X_O_S.R @ C_o.R
        f.object_contact = ObjectContact(X_O_S, alpha, psi_of(f.X_WCtip.R.T @ R_WCo))
        return f

    def cylinder_delta_tip(self):
        """delta_tip that makes the pad normal horizontal at the table's flexions (a cylinder's side
        has horizontal normals only); the contact check of check() confirms it."""
        def n_z(delta):
            f = Finger(self.P, 0, self.P.finger_azimuth[0])
            f.build(np.zeros(3), delta)
            return f.X_WCtip.R[2, 2]
        lo, hi = math.radians(-80), math.radians(80)
        sign = 1.0 if n_z(hi) > n_z(lo) else -1.0
        if not sign * n_z(lo) < 0.0 < sign * n_z(hi):
            raise GeometryError("object=cylinder: no pad contact point has a horizontal normal at this pose")
        return bisect(lambda d: sign * n_z(d), lo, hi, 0.0)

    def contact_frames(self, f, c):
        X1 = f.bones[c.body1] * c.X1 * gauss_pose(c.side1.surface, c.alpha1)
        X2 = f.bones[c.body2] * c.X2 * gauss_pose(c.side2.surface, c.alpha2)
        return X1, X2

    def inside_object(self, p, clearance):
        """True if world point p lies within `clearance` of the object (an inflated object)."""
        d = p - self.object_centre
        a, c = self.P.R_object + clearance, (self.P.c_object or self.P.R_object) + clearance
        if self.P.object == "cylinder":
            return math.hypot(d[0], d[1]) < a and abs(d[2]) < c
        return (d[0] ** 2 + d[1] ** 2) / a ** 2 + d[2] ** 2 / c ** 2 < 1.0

    def check(self):
        """Self-checks of the construction (the independent checks are in tests/models)."""
        P = self.P
        for f in self.fingers:
            if np.linalg.norm(f.object_centre - self.object_centre) > 1e-9:
                raise GeometryError("%s: the object centre is off the hand axis" % f.name)
            for c in f.contacts:
                X1, X2 = self.contact_frames(f, c)
                if np.linalg.norm(X1.p - X2.p) > 1e-12 or np.linalg.norm(X1.R[:, 2] + X2.R[:, 2]) > 1e-12:
                    raise GeometryError("%s_%s: the surfaces do not touch" % (f.name, c.name))
                eig = np.linalg.eigvalsh(relative_curvature(c.side1.surface, c.alpha1, c.side2.surface,
                                                            c.alpha2, c.psi))
                if c.kind == "rolling" and not eig[0] > 0.0:
                    raise GeometryError("%s_%s: relative curvature not positive" % (f.name, c.name))
                if c.kind == "hinge" and not (abs(eig[0]) < 1e-9 and eig[1] > 0.0):
                    raise GeometryError("%s_%s: not a 1-DoF hinge" % (f.name, c.name))
            for a, b, key in (("metacarpal", "proximal", "theta_mcp"), ("proximal", "middle", "theta_pip"),
                              ("middle", "distal", "theta_dip")):
                got = relative_flexion(f.bones[a], f.bones[b])
                if abs(got - getattr(P, key)) > 1e-9:
                    raise GeometryError("%s: %s is %g, wanted %g" % (f.name, key, got, getattr(P, key)))
            # The pad touches the object where its chart says, with opposite normals and the angle psi.
            oc = f.object_contact
            C_o = Pose(None, self.object_centre) * oc.X_O_S * gauss_pose(self.object.surface, oc.alpha)
            if (np.linalg.norm(C_o.p - f.X_WCtip.p) > 1e-12 or
                    np.linalg.norm(f.X_WCtip.R @ psi_rotation(oc.psi) - C_o.R) > 1e-9):
                raise GeometryError("%s_tip: the pad and the object do not touch" % f.name)
            if f.X_WCtip.p[2] > self.object_centre[2] + 1e-9:
                raise GeometryError("%s: the fingertip contact is above the object's centre (the fingers "
                                    "cradle it from below)" % f.name)
            # No bone comes near the object except through the pad: 1 mm of clearance around each
            # bone's shaft (radius r_shaft on its axis, the pad aside).
            for bone in CHAIN:
                X = f.bones[bone]
                top = bone_length(P, bone) - (P.R_tip + 2 * MM if bone == "distal" else 0.0)
                for t in np.linspace(0.0, 1.0, 41):
                    if self.inside_object(X.point((0.0, 0.0, t * top)), P.r_shaft + 1 * MM):
                        raise GeometryError("%s_%s: the bone touches the object" % (f.name, bone))
        tips = [f.bones["distal"].point(f.X_D_pad.p) for f in self.fingers]
        for i in range(len(tips)):
            for j in range(i + 1, len(tips)):
                if not np.linalg.norm(tips[i] - tips[j]) > 2 * P.R_tip + 5 * MM:
                    raise GeometryError("the fingertip pads of f%d and f%d collide" % (i + 1, j + 1))


def relative_curvature(surface_f, alpha_f, surface_o, alpha_o, psi):
    """K_f + R_psi K_o R_psi (2x2, eq. 1.44)."""
    c, s = math.cos(psi), math.sin(psi)
    Rp = np.array([[c, -s], [-s, -c]])
    return surface_f.curvature(alpha_f) + Rp @ surface_o.curvature(alpha_o) @ Rp


# --------------------------------------------------------------------------------------------
# Tendons: lanes (x, y offsets in the bone frame) and the bone each inserts on.
# --------------------------------------------------------------------------------------------

def tendons(P):
    """[(name, (x, y) lane, insertion bone, class, role)], the same for every finger."""
    h, hl, w = P.h_moment, P.h_lateral, P.w_lane
    return [
        ("mcp_palmar", (h, 0.0), "proximal", "flexor", "mcp flexion (palmar)"),
        ("mcp_dorsal", (-h, 0.0), "proximal", "extensor", "mcp extension (dorsal)"),
        ("mcp_lateral_ccw", (0.0, hl), "proximal", "lateral", "mcp abduction toward +y (counter-clockwise)"),
        ("mcp_lateral_cw", (0.0, -hl), "proximal", "lateral", "mcp abduction toward -y (clockwise)"),
        ("pip_flexor", (h, -w), "middle", "flexor", "pip flexion"),
        ("pip_extensor", (-h, -w), "middle", "extensor", "pip extension"),
        ("dip_flexor", (h, w), "distal", "flexor", "dip flexion"),
        ("dip_extensor", (-h, w), "distal", "extensor", "dip extension"),
    ]


def tendon_route(P, tendon):
    """[(bone, site suffix, position in the bone frame)] from the palm to the insertion; the palm's
    motor site is given in the metacarpal's frame."""
    name, (x, y), insertion = tendon[0], tendon[1], tendon[2]
    route = [("palm", "palm", (x, y, -Z_PALM_SITE)),
             ("metacarpal", "metacarpal", (x, y, P.L_metacarpal - Z_HEAD_SHEATH))]
    for bone in CHAIN:
        if bone == insertion:
            route.append((bone, "insertion", (x, y, Z_BASE_SHEATH[bone])))
            break
        route.append((bone, bone + "_base", (x, y, Z_BASE_SHEATH[bone])))
        route.append((bone, bone + "_head", (x, y, bone_length(P, bone) - Z_HEAD_SHEATH)))
    return route


# --------------------------------------------------------------------------------------------
# Stability of the explicit integration: the highest natural frequency of the linearised spring
# network (contact springs, tendons) on the free bodies, the largest eigenvalue of M^-1 K.
# --------------------------------------------------------------------------------------------

def round_sig(x, digits=3):
    return float("%.*g" % (digits, x))


def spring_network(hand):
    """The linearised springs of the hand: kinds (joint_t, joint_r, tip_t, tip_r, tendon), the rows
    J (springs x 6 per free body: COM translation, world rotation vector) mapping the bodies'
    displacements to the springs' deflections, and the mass matrix M."""
    P = hand.P
    bodies, index = [], {}   # (mass, COM world, world inertia)
    for f in hand.fingers:
        for bone in CHAIN:
            m, com, I = segment_mass(P, bone_length(P, bone), bone == "distal")
            X = f.bones[bone]
            index[(f.name, bone)] = len(bodies)
            bodies.append((m, X.point(com), X.R @ np.diag(I) @ X.R.T))
    index["object"] = len(bodies)
    bodies.append((P.m_object, hand.object_centre, np.diag(object_inertia(P))))
    n = 6 * len(bodies)
    kinds, rows = [], []

    def point_row(row, body, point, direction, sign):
        if body is not None:
            b = index[body]
            row[6 * b:6 * b + 3] += sign * direction
            row[6 * b + 3:6 * b + 6] += sign * np.cross(point - bodies[b][1], direction)

    def rot_row(row, body, axis, sign):
        if body is not None:
            b = index[body]
            row[6 * b + 3:6 * b + 6] += sign * axis

    def contact_rows(kind, C, b1, b2, rot_axes):
        for e in np.eye(3):
            row = np.zeros(n)
            point_row(row, b2, C.p, e, 1.0)
            point_row(row, b1, C.p, e, -1.0)
            kinds.append(kind + "_t")
            rows.append(row)
        for a in rot_axes:
            row = np.zeros(n)
            rot_row(row, b2, a, 1.0)
            rot_row(row, b1, a, -1.0)
            kinds.append(kind + "_r")
            rows.append(row)

    for f in hand.fingers:
        def key(bone):
            return None if bone in ("palm", "metacarpal") else (f.name, bone)
        for c in f.contacts:
            C, _ = hand.contact_frames(f, c)
            # Constrained rotations: the spin (about the normal) and, for a hinge, the tangent
            # rotation about x (the rolling axis is y).
            axes = [C.R[:, 2]] + ([C.R[:, 0]] if c.kind == "hinge" else [])
            contact_rows("joint", C, key(c.body1), key(c.body2), axes)
        contact_rows("tip", f.X_WCtip, (f.name, "distal"), "object", [f.X_WCtip.R[:, 2]])
        # Tendons: dL = sum over segments of u . (dp_next - dp_prev).
        for t in tendons(P):
            pts = [(key(b), site_world(f, b, p)) for b, _, p in tendon_route(P, t)]
            row = np.zeros(n)
            for (ba, pa), (bb, pb) in zip(pts[:-1], pts[1:]):
                u = (pb - pa) / np.linalg.norm(pb - pa)
                point_row(row, bb, pb, u, 1.0)
                point_row(row, ba, pa, u, -1.0)
            kinds.append("tendon")
            rows.append(row)
    M = np.zeros((n, n))
    for b, (m, _, I) in enumerate(bodies):
        M[6 * b:6 * b + 3, 6 * b:6 * b + 3] = m * np.eye(3)
        M[6 * b + 3:6 * b + 6, 6 * b + 3:6 * b + 6] = I
    return kinds, np.array(rows), M


def largest_generalized_eigenvalue(kinds, J, M, coefficient):
    """Largest eigenvalue of M^-1 A, A = J^T diag(coefficient[kind]) J (symmetric: through the
    Cholesky factor of M)."""
    k = np.array([coefficient[kind] for kind in kinds])
    A = J.T @ (k[:, None] * J)
    L = np.linalg.cholesky(M)
    Linv = np.linalg.inv(L)
    return float(np.linalg.eigvalsh(Linv @ A @ Linv.T)[-1])


def site_world(f, bone, p):
    X = f.bones["metacarpal"] if bone == "palm" else f.bones[bone]
    return X.point(p)


def network_analysis(hand):
    """omega_max of the spring network (stiffness only), the damping chosen from it, and the
    largest eigenvalue of M^-1 C (the explicit-damping limit)."""
    P = hand.P
    kinds, J, M = spring_network(hand)
    stiffness = {"joint_t": P.joint_mu_t, "joint_r": P.joint_mu_r, "tip_t": P.tip_mu_t,
                 "tip_r": P.tip_mu_r, "tendon": P.k_tendon}
    omega = math.sqrt(largest_generalized_eigenvalue(kinds, J, M, stiffness))
    # Joints: stiffness-proportional damping, zeta_joint at the network's stiffest mode (a rocking
    # mode of the smallest bones): d = (2 zeta / omega_max) mu (sized for the explicit damping
    # budget at dt = 2e-4 s, (omega dt)^2 + 2 eig(M^-1 C) dt < 4; the implicit step has none).
    beta = 2.0 * P.zeta_joint / omega
    joint = (round_sig(beta * P.joint_mu_t), round_sig(beta * P.joint_mu_r))
    # Fingertips: zeta_tip for the distal bone on its pad: 2 zeta sqrt(mu_t m), 2 zeta sqrt(mu_r I).
    m_d, _, I_d = segment_mass(P, P.L_distal, True)
    z = P.zeta_tip
    tip = (round_sig(2.0 * z * math.sqrt(P.tip_mu_t * m_d)), round_sig(2.0 * z * math.sqrt(P.tip_mu_r * I_d[0])))
    damping = {"joint_t": joint[0], "joint_r": joint[1], "tip_t": tip[0], "tip_r": tip[1], "tendon": P.d_tendon}
    damping_rate = largest_generalized_eigenvalue(kinds, J, M, damping)
    return dict(omega=omega, damping_rate=damping_rate, joint_damping=joint, tip_damping=tip,
                stable=(omega * P.dt) ** 2 + 2 * damping_rate * P.dt)
