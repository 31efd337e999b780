"""A biomorphic hand as a ``mujoco.MjSpec``: bodies, geoms, sites, spatial tendons, force-free motors,
the ``biomorph.contact`` / ``biomorph.tendon`` plugin instances and the ``biomorph:controller``
text, from :class:`biomorph.hand_geometry.Hand`. :func:`build_model_xml` also regenerates the
preload (the controller's first request fbar* at the initial pose, thesis eq. 2.47) and returns
MuJoCo's own XML (``MjSpec.to_xml``).
"""

import contextlib
import ctypes
import math
import pathlib
import re

import mujoco
import numpy as np

from biomorph import HandController
from biomorph import hand_geometry as hg
from biomorph.hand_geometry import CHAIN, MM, Z_PALM_SITE, Pose

# Contact force arrows (drawn by the plugin, MuJoCo's scale map.force / stat.meanmass m/N): 1.875 mm/N
# at the default hand's mean body mass of 0.0173 kg, so that the largest (mcp, ~38 N) end above the
# floor in any MuJoCo viewer, as `biomorph simulate`'s fitted default draws them; 4 mm wide.
MAP_FORCE = 3.24e-5


def num(x):
    """A number as the configuration text: 12 significant digits, no negative zero."""
    if abs(x) < 1e-15:
        x = 0.0
    s = "%.12g" % x
    return "0" if s in ("-0", "-0.0") else s


def vec(v, sep=","):
    return sep.join(num(x) for x in v)


def preload_text(values):
    """A preload as configuration text: 9 significant digits; components below 1e-9 (N, N m) are the
    distribution's round-off and written as 0, so that the generated files do not follow its last bits."""
    return ",".join(repr(float("%.9g" % v)) if abs(v) >= 1e-9 else "0.0" for v in values)


def saddle_mesh(params, n_u=40, n_v=12):
    """Closed spool mesh (surface of revolution r(v) = r_c + a v^2 plus end caps) in the saddle's
    surface frame, for display only; faces counter-clockwise seen from outside."""
    r_c, a, l = params
    verts, faces = [], []
    for j in range(n_v):
        v = -l / 2 + l * j / (n_v - 1)
        r = r_c + a * v * v
        for i in range(n_u):
            u = 2 * math.pi * i / n_u
            verts.append((r * math.cos(u), r * math.sin(u), v))
    for j in range(n_v - 1):
        for i in range(n_u):
            a0, a1 = j * n_u + i, j * n_u + (i + 1) % n_u
            faces += [(a0, a1, a1 + n_u), (a0, a1 + n_u, a0 + n_u)]
    bottom, top, last = len(verts), len(verts) + 1, (n_v - 1) * n_u
    verts += [(0.0, 0.0, -l / 2), (0.0, 0.0, l / 2)]
    for i in range(n_u):
        faces += [(bottom, (i + 1) % n_u, i), (top, last + i, last + (i + 1) % n_u)]
    return np.array(verts).ravel().tolist(), np.array(faces).ravel().tolist()


def camera_quat(pos, target, up=(0.0, 0.0, 1.0)):
    """The camera orientation looking from pos at target (MuJoCo cameras look along -z)."""
    f = np.asarray(target, float) - np.asarray(pos, float)
    f /= np.linalg.norm(f)
    x = np.cross(f, up)
    x /= np.linalg.norm(x)
    y = np.cross(x, f)
    return hg.quat_of(hg.columns(x, y, -f))


def add_defaults(spec):
    surface = spec.add_default("surface", spec.default)
    surface.geom.contype, surface.geom.conaffinity, surface.geom.group = 0, 0, 1
    surface.geom.material = "cartilage"
    # The saddles' geoms are their waist cylinders, hidden (group 3) inside the spool meshes.
    saddle = spec.add_default("saddle_geom", surface)
    saddle.geom.type, saddle.geom.group = mujoco.mjtGeom.mjGEOM_CYLINDER, 3
    visual = spec.add_default("visual", spec.default)
    visual.geom.contype, visual.geom.conaffinity, visual.geom.group = 0, 0, 1
    visual.geom.material = "bone"
    sheath = spec.add_default("sheath", spec.default)
    sheath.site.type, sheath.site.group = mujoco.mjtGeom.mjGEOM_SPHERE, 2
    sheath.site.size[0], sheath.site.rgba = 0.0011, [0.35, 0.35, 0.38, 1]   # a sphere: the radius only
    insertion = spec.add_default("insertion", sheath)
    insertion.site.size[0], insertion.site.rgba = 0.0016, [0.15, 0.15, 0.15, 1]
    motor = spec.add_default("motor_site", sheath)
    motor.site.type, motor.site.size = mujoco.mjtGeom.mjGEOM_BOX, [0.002, 0.002, 0.002]
    motor.site.rgba = [0.2, 0.2, 0.22, 1]
    for name, rgba in (("flexor", (0.80, 0.18, 0.16, 1)), ("extensor", (0.16, 0.36, 0.85, 1)),
                       ("lateral", (0.18, 0.65, 0.30, 1))):
        d = spec.add_default(name, spec.default)
        d.tendon.width, d.tendon.rgba = 0.0007, list(rgba)


def add_assets(spec, P):
    T = mujoco.mjtTexture
    spec.add_texture(name="sky", type=T.mjTEXTURE_SKYBOX, builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
                     rgb1=[0.85, 0.88, 0.92], rgb2=[0.35, 0.40, 0.48], width=256, height=256)
    spec.add_texture(name="floor_tex", type=T.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                     rgb1=[0.82, 0.82, 0.80], rgb2=[0.70, 0.70, 0.68], width=256, height=256)
    spec.add_texture(name="ball_tex", type=T.mjTEXTURE_CUBE, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                     rgb1=[0.95, 0.45, 0.10], rgb2=[0.98, 0.80, 0.25], width=128, height=128)
    floor = spec.add_material(name="floor", texrepeat=[8, 8], reflectance=0.1)
    floor.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor_tex"
    for name, rgba, specular, shininess in (("bone", (0.93, 0.89, 0.78, 1), 0.3, 0.3),
                                            ("cartilage", (0.86, 0.90, 0.93, 1), 0.5, 0.6),
                                            ("pad", (0.92, 0.70, 0.62, 1), 0.2, 0.2),
                                            ("palm", (0.30, 0.32, 0.36, 1), 0.4, 0.5)):
        spec.add_material(name=name, rgba=list(rgba), specular=specular, shininess=shininess)
    ball = spec.add_material(name="ball", specular=0.4, shininess=0.5)
    ball.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "ball_tex"
    vert, face = saddle_mesh((P.saddle_rc, P.saddle_a, P.saddle_l))
    spec.add_mesh(name="saddle", uservert=vert, userface=face)


def add_palm(spec, hand):
    """The palm: the world (a static body), a ring carrying one motor pack above each metacarpal, in
    the metacarpal's frame; the motor sites are on the packs' lower faces."""
    P, world = hand.P, spec.worldbody
    X_W_palm = Pose(None, (0.0, 0.0, hand.z_palm))
    palm = world.add_body(name="palm", pos=X_W_palm.p.tolist())
    hz = 6 * MM
    packs = [X_W_palm.inverse() * f.bones["metacarpal"] for f in hand.fingers]
    centre = packs[0].point((0.0, 0.0, -Z_PALM_SITE - hz))
    ring_r, ring_z, n_ring = math.hypot(centre[0], centre[1]), centre[2], 12
    ring = [(ring_r * math.cos(2 * math.pi * i / n_ring), ring_r * math.sin(2 * math.pi * i / n_ring), ring_z)
            for i in range(n_ring)]
    visual = spec.find_default("visual")
    for i in range(n_ring):
        palm.add_geom(visual, name="palm_ring%d" % (i + 1), type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[0.004, 0, 0],
                      fromto=list(ring[i]) + list(ring[(i + 1) % n_ring]), material="palm")
    motor_site = spec.find_default("motor_site")
    for f, X in zip(hand.fingers, packs):
        pack = palm.add_body(name="%s_motors" % f.name, pos=X.p.tolist(), quat=X.quat.tolist())
        pack.add_geom(visual, name="%s_motor_housing" % f.name, type=mujoco.mjtGeom.mjGEOM_BOX,
                      size=[0.014, 0.014, hz], pos=[0, 0, -Z_PALM_SITE - hz], material="palm")
        for t in hg.tendons(P):
            _, _, p = hg.tendon_route(P, t)[0]
            pack.add_site(motor_site, name="%s_%s_palm" % (f.name, t[0]), pos=list(p))


def add_sites(spec, body, f, P, bone):
    for t in hg.tendons(P):
        for b, suffix, p in hg.tendon_route(P, t):
            if b == bone:
                cls = spec.find_default("insertion" if suffix == "insertion" else "sheath")
                body.add_site(cls, name="%s_%s_%s" % (f.name, t[0], suffix), pos=list(p))


def add_finger(spec, hand, f):
    P, world = hand.P, spec.worldbody
    visual, surface = spec.find_default("visual"), spec.find_default("surface")
    saddle_geom = spec.find_default("saddle_geom")
    G = mujoco.mjtGeom

    def saddle(body, name, X):
        body.add_geom(saddle_geom, name=name, size=[P.saddle_rc, P.saddle_l / 2, 0], pos=X.p.tolist(),
                      quat=X.quat.tolist())
        body.add_geom(visual, name=name + "_shape", type=G.mjGEOM_MESH, meshname="saddle", pos=X.p.tolist(),
                      quat=X.quat.tolist(), material="cartilage")

    def cylinder(body, name, X, R):
        body.add_geom(surface, name=name, type=G.mjGEOM_CYLINDER, size=[R, P.hinge_half_width, 0],
                      pos=X.p.tolist(), quat=X.quat.tolist())

    X_W_M = f.bones["metacarpal"]
    meta = world.add_body(name="%s_metacarpal" % f.name, pos=X_W_M.p.tolist(), quat=X_W_M.quat.tolist())
    meta.add_geom(visual, name="%s_metacarpal_shaft" % f.name, type=G.mjGEOM_CAPSULE,
                  size=[P.r_shaft + 0.5 * MM, 0, 0], fromto=[0, 0, -Z_PALM_SITE, 0, 0, P.L_metacarpal - P.saddle_rc])
    saddle(meta, f.name + "_metacarpal_head", hg.head_frame(P.L_metacarpal, P.saddle_rc))
    add_sites(spec, meta, f, P, "metacarpal")
    for bone in CHAIN:
        X = f.bones[bone]
        L = hg.bone_length(P, bone)
        m, com, I = hg.segment_mass(P, L, bone == "distal")
        body = world.add_body(name="%s_%s" % (f.name, bone), pos=X.p.tolist(), quat=X.quat.tolist(),
                              mass=m, ipos=com.tolist(), inertia=I.tolist(), explicitinertial=True)
        body.add_freejoint(name="%s_%s" % (f.name, bone))
        if bone == "proximal":
            base_r, head_r = P.saddle_rc, P.R_proximal_head
            saddle(body, f.name + "_proximal_base", Pose(hg.SADDLE_BASE_AXES, (0.0, 0.0, P.saddle_rc)))
        elif bone == "middle":
            base_r, head_r = P.R_middle_base, P.R_middle_head
        else:
            base_r, head_r = P.R_distal_base, P.R_tip
        if bone != "proximal":
            cylinder(body, "%s_%s_base" % (f.name, bone), Pose(hg.HINGE_BASE_AXES, (0.0, 0.0, base_r)), base_r)
        if bone != "distal":
            cylinder(body, "%s_%s_head" % (f.name, bone), hg.head_frame(L, head_r), head_r)
        top = L - head_r
        body.add_geom(visual, name="%s_%s_shaft" % (f.name, bone), type=G.mjGEOM_CAPSULE, size=[P.r_shaft, 0, 0],
                      fromto=[0, 0, base_r, 0, 0, top])
        if bone == "distal":
            # The fingertip pad: chart poles along the lateral axis.
            body.add_geom(surface, name="%s_tip" % f.name, type=G.mjGEOM_SPHERE, size=[P.R_tip, 0, 0],
                          pos=f.X_D_pad.p.tolist(), quat=f.X_D_pad.quat.tolist(), material="pad")
        add_sites(spec, body, f, P, bone)


def add_object(spec, hand):
    P = hand.P
    body = spec.worldbody.add_body(name="object", pos=hand.object_centre.tolist(), mass=P.m_object,
                                   ipos=[0, 0, 0], inertia=hg.object_inertia(P).tolist(), explicitinertial=True)
    body.add_freejoint(name="object")
    G = mujoco.mjtGeom
    kind, size = {"sphere": (G.mjGEOM_SPHERE, [P.R_object, 0, 0]),
                  "ellipsoid": (G.mjGEOM_ELLIPSOID, [P.R_object, P.R_object, P.c_object or 0]),
                  "cylinder": (G.mjGEOM_CYLINDER, [P.R_object, P.c_object or 0, 0])}[P.object]
    # The object collides (MuJoCo) with the floor only.
    body.add_geom(name=object_geom(P), type=kind, size=size, material="ball", contype=1, conaffinity=1)


def object_geom(P):
    return "object_" + P.object


def contact_config(hand, f, c, joint_damping):
    P = hand.P
    cfg = {"geom1": "%s_%s" % (f.name, c.geom1), "geom2": "%s_%s" % (f.name, c.geom2),
           "surface1": c.side1.kind, "params1": vec(c.side1.params),
           "surface2": c.side2.kind, "params2": vec(c.side2.params), "type": c.kind}
    if c.kind == "hinge":
        cfg["hinge_axis"] = "y"
    cfg.update({"stiffness": vec((P.joint_mu_t, P.joint_mu_r)), "damping": vec(joint_damping),
                "friction": num(P.joint_friction), "fmin": num(P.joint_fmin), "fmax": num(P.joint_fmax),
                "unilateral": "false", "slip": "false", "alpha1": vec(c.alpha1), "alpha2": vec(c.alpha2),
                "psi": num(c.psi)})
    return cfg


def tip_config(hand, f, tip_damping):
    P, oc = hand.P, f.object_contact
    cfg = {"geom1": "%s_tip" % f.name, "geom2": object_geom(P), "surface1": "sphere", "params1": num(P.R_tip),
           "surface2": hand.object.kind, "params2": vec(hand.object.params)}
    if P.object == "sphere":
        cfg["quat2"] = vec(oc.X_O_S.quat)
    cfg.update({"type": "rolling", "stiffness": vec((P.tip_mu_t, P.tip_mu_r)), "damping": vec(tip_damping),
                "friction": num(P.tip_friction), "fmin": num(P.tip_fmin), "fmax": num(P.tip_fmax),
                "unilateral": "false", "slip": "false", "alpha1": vec(f.alpha_pad), "alpha2": vec(oc.alpha),
                "psi": num(oc.psi)})
    return cfg


def controller_text(P):
    return ("object=object rate=%s kp=%s kv=%s start=%s duration=%s translation=0,0,%s axis=0,0,1 angle_deg=%s "
            "kappa=%s internal=optimize delay=%s"
            % (num(P.rate), num(P.kp), num(P.kv), num(P.start), num(P.duration), num(P.translation_z),
               num(math.degrees(P.angle_deg)), num(P.kappa), "period" if P.delay else "none"))


def build_spec(hand, name, preload=None, comment=""):
    """The hand's MjSpec. preload: {'contacts': {name: [..]}, 'tendons': {name: t}} or None (unloaded);
    comment: the XML's leading comment (MuJoCo's writer puts it first inside <mujoco>)."""
    P = hand.P
    net = hg.network_analysis(hand)
    spec = mujoco.MjSpec()
    spec.modelname = name
    if "--" in comment:
        raise ValueError("an XML comment may not contain '--'")
    spec.comment = comment
    spec.compiler.degree = False
    spec.option.timestep = P.dt
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    spec.option.gravity = [0.0, 0.0, -P.gravity]
    spec.stat.center = [0.0, 0.0, P.z_object + 0.03]
    spec.stat.extent = 0.25
    vis = spec.visual
    vis.global_.offwidth, vis.global_.offheight = 1280, 720
    vis.quality.shadowsize, vis.quality.offsamples = 4096, 4
    vis.headlight.ambient, vis.headlight.diffuse = [0.35] * 3, [0.45] * 3
    vis.headlight.specular = [0.1] * 3
    vis.map.znear, vis.map.force = 0.005, MAP_FORCE
    vis.scale.forcewidth = 0.15
    add_defaults(spec)
    add_assets(spec, P)

    world = spec.worldbody
    world.add_light(name="key", pos=[0.3, -0.4, 0.7], dir=[-0.35, 0.45, -0.8],
                    type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, castshadow=True, diffuse=[0.6, 0.6, 0.6])
    # The table: the only geom besides the object that MuJoCo collides.
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.4, 0.4, 0.01], material="floor",
                   contype=1, conaffinity=1)
    c_o = hand.object_centre
    aim = c_o + np.array([0.0, 0.0, 0.035])   # a little above the object: the whole hand in frame
    front, top, side = (0.0, -0.36, c_o[2] + 0.07), (0.0, 0.0, c_o[2] + 0.30), (0.25, -0.25, c_o[2] + 0.05)
    world.add_camera(name="front", pos=list(front), quat=camera_quat(front, aim).tolist())
    world.add_camera(name="top", pos=list(top), quat=[1, 0, 0, 0])
    world.add_camera(name="side", pos=list(side), quat=camera_quat(side, aim).tolist())
    add_palm(spec, hand)
    for f in hand.fingers:
        add_finger(spec, hand, f)
    add_object(spec, hand)

    # Tendons: MuJoCo spatial tendons through sites = the thesis's tendons through sheaths. MuJoCo
    # adds no force (stiffness and damping 0); the plugin computes the tensions. Motors: one per
    # tendon, force-free (gain 0, no bias): ctrl = motor displacement q (m), q > 0 pays out.
    for f in hand.fingers:
        for t in hg.tendons(P):
            tendon = spec.add_tendon(spec.find_default(t[3]), name="%s_%s" % (f.name, t[0]))
            for _, suffix, _ in hg.tendon_route(P, t):
                tendon.wrap_site("%s_%s_%s" % (f.name, t[0], suffix))
    for f in hand.fingers:
        for t in hg.tendons(P):
            spec.add_actuator(name="%s_%s_motor" % (f.name, t[0]), target="%s_%s" % (f.name, t[0]),
                              trntype=mujoco.mjtTrn.mjTRN_TENDON, gainprm=[0.0] * 10, biasprm=[0.0] * 10,
                              biastype=mujoco.mjtBias.mjBIAS_NONE, ctrllimited=True,
                              ctrlrange=[-P.motor_range, P.motor_range])

    preload = preload or {"contacts": {}, "tendons": {}}
    spec.activate_plugin("biomorph.contact")
    spec.activate_plugin("biomorph.tendon")
    for f in hand.fingers:
        for c in f.contacts:
            add_instance(spec, "biomorph.contact", "%s_%s" % (f.name, c.name),
                         contact_config(hand, f, c, net["joint_damping"]), preload["contacts"])
        add_instance(spec, "biomorph.contact", "%s_tip" % f.name, tip_config(hand, f, net["tip_damping"]),
                     preload["contacts"])
    for f in hand.fingers:
        for t in hg.tendons(P):
            name = "%s_%s" % (f.name, t[0])
            cfg = {"stiffness": num(P.k_tendon), "damping": num(P.d_tendon), "rest_length": "auto",
                   "preload": preload_text([preload["tendons"].get(name, 0.0)]), "motor": name + "_motor",
                   "tmin": num(P.t_min), "tmax": num(P.t_max)}
            add_instance(spec, "biomorph.tendon", name, cfg, {})
    spec.add_text(name="biomorph:controller", data=controller_text(P))
    return spec, net


def add_instance(spec, plugin, name, config, preloads):
    if name in preloads:
        config["preload"] = preload_text(preloads[name])
    instance = spec.add_plugin(name=name, plugin_name=plugin, active=True)
    instance.config = config


def first_request(model):
    """fbar*: the controller's first request at the model's initial pose (motors at rest), as
    `biomorph analyze --preload` computes it."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    controller = HandController(model)
    controller.reset(data)
    controller.update_now(data)
    report = controller.report
    if not report.ok:
        raise hg.GeometryError("the controller cannot hold this hand at its initial pose: " + report.message)
    return controller.commanded_forces(data), report


@contextlib.contextmanager
def xml_precision(digits):
    """MuJoCo's XML writer with `digits` significant digits (its default, 6, would move the bodies
    by ~4e-7 m and open the contacts by as much: 0.01 N at a joint). MuJoCo exports the setting
    (thread-local, src/xml/xml_numeric_format.h) without a Python binding: called through ctypes."""
    library = ctypes.CDLL(str(next(pathlib.Path(mujoco.__file__).parent.glob("libmujoco.so*"))))
    library._mjPRIVATE__get_xml_precision.restype = ctypes.c_int
    library._mjPRIVATE__set_xml_precision.argtypes = [ctypes.c_int]
    before = library._mjPRIVATE__get_xml_precision()
    library._mjPRIVATE__set_xml_precision(digits)
    try:
        yield
    finally:
        library._mjPRIVATE__set_xml_precision(before)


def with_timestep(xml, timestep):
    """MuJoCo's writer leaves out an <option> attribute at MuJoCo's default (a timestep of 2 ms);
    the hand's file states its timestep whatever it is, so that a reader sees it."""
    if re.search(r"<option\b[^>]*\btimestep=", xml):
        return xml
    if "<option" in xml:
        return xml.replace("<option", '<option timestep="%s"' % repr(timestep), 1)
    at = xml.index("<compiler")
    end = xml.index("\n", at) + 1
    return xml[:end] + '\n  <option timestep="%s"/>\n' % repr(timestep) + xml[end:]


def build_model_xml(hand, name, preload=True, comment=""):
    """(xml, info): MuJoCo's XML of the hand. With preload, every contact and tendon carries the
    controller's first request at the initial pose of the model as written (one pass settles it:
    fbar* at rest does not depend on the preload). info: the network analysis and, with preload,
    the first request and the controller's report."""
    spec, net = build_spec(hand, name, None, comment)
    with xml_precision(12):
        xml = with_timestep(spec.to_xml(), spec.option.timestep)
    info = {"network": net}
    if preload:
        request, report = first_request(mujoco.MjModel.from_xml_string(xml))
        spec, net = build_spec(hand, name, request, comment)
        with xml_precision(12):
            xml = with_timestep(spec.to_xml(), spec.option.timestep)
        info.update(preload=request, report=report)
    return xml, info
