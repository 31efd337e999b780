"""The jointed MuJoCo-native analog of a biomorph hand, for the side-by-side benchmark.

Reads a generated biomorph hand (default models/hand3.xml) and writes the same bones, masses,
inertias, geometry, sites and spatial tendons as plain MuJoCo, with no engine plugin:
  - every finger is a kinematic chain metacarpal -> proximal -> middle -> distal (the bones' world
    poses are the biomorph model's initial ones);
  - the bone contacts become joints at the centre of the proximal bone's head: the saddle MCP two
    hinges (flexion about the head's cylinder axis, abduction about the axis normal to it and to
    the bone), the PIP and DIP one hinge each (flexion about the head's cylinder axis);
  - the fingertips touch the object through MuJoCo contacts (the pad spheres and the object sphere
    collide, condim 4: friction and torsional friction, the biomorph contacts' friction);
  - every tendon keeps its sites and gets a MuJoCo position actuator (kp = the biomorph tendon's
    stiffness, kv = its damping, pull only: forcerange [-tmax, 0]), commanded to the length at
    which it pulls with the biomorph model's preload: a position-controlled grasp holding the
    object, the natural "motor behind a series elasticity" of MuJoCo.

    .venv/bin/python bench/native/make_native_hand.py [--hand models/hand3.xml] [--timestep 2e-4] --out FILE

The writer loads the result with MuJoCo (no plugin registered) and prints its sizes.
"""

import argparse
import pathlib
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]


def quat_to_matrix(q):
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, dtype=float))
    return m.reshape(3, 3)


def matrix_to_quat(R):
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(R, dtype=float).reshape(9))
    return q


def floats(text, default):
    return np.array([float(x) for x in text.split()]) if text else np.array(default, dtype=float)


def pose(body):
    return floats(body.get("pos"), [0, 0, 0]), quat_to_matrix(floats(body.get("quat"), [1, 0, 0, 0]))


def set_pose(body, p, R):
    body.set("pos", " ".join("%.12g" % x for x in p))
    body.set("quat", " ".join("%.12g" % x for x in matrix_to_quat(R)))


def geom_axis(geom):
    """The geom's local z (a cylinder's axis) in its body's frame."""
    return quat_to_matrix(floats(geom.get("quat"), [1, 0, 0, 0]))[:, 2]


def hinge(name, pos, axis, damping):
    j = ET.Element("joint", name=name, type="hinge", damping="%g" % damping)
    j.set("pos", " ".join("%.12g" % x for x in pos))
    j.set("axis", " ".join("%.12g" % x for x in axis / np.linalg.norm(axis)))
    return j


def convert(source, timestep, joint_damping):
    tree = ET.parse(source)
    root = tree.getroot()
    root.set("model", root.get("model", "hand") + "_native")
    # The biomorph tendon settings (by instance name = tendon name), then no plugin at all.
    tendon_law = {}
    for extension in root.findall("extension"):
        for plugin in extension.findall("plugin"):
            if plugin.get("plugin") != "biomorph.tendon":
                continue
            for instance in plugin.findall("instance"):
                cfg = {c.get("key"): c.get("value") for c in instance.findall("config")}
                tendon_law[instance.get("name")] = cfg
        root.remove(extension)
    for custom in root.findall("custom"):
        root.remove(custom)
    option = root.find("option")
    if timestep:
        option.set("timestep", "%g" % timestep)

    world = root.find("worldbody")
    bodies = {b.get("name"): b for b in world.findall("body")}
    fingers = sorted({name.split("_")[0] for name in bodies if name.endswith("_metacarpal")})
    for f in fingers:
        chain = [bodies["%s_%s" % (f, bone)] for bone in ("metacarpal", "proximal", "middle", "distal")]
        world_pose = [pose(b) for b in chain]
        for k in range(1, 4):
            parent, child = chain[k - 1], chain[k]
            p_W_P, R_W_P = world_pose[k - 1]
            p_W_C, R_W_C = world_pose[k]
            world.remove(child)
            parent.append(child)
            set_pose(child, R_W_P.T @ (p_W_C - p_W_P), R_W_P.T @ R_W_C)
            for joint in child.findall("joint"):
                child.remove(joint)
            # The joint: the centre of the parent's head, expressed in the child's frame.
            head = next(g for g in parent.findall("geom")
                        if g.get("name", "").endswith("_head") and g.get("class") in ("saddle_geom", "surface"))
            c_P = floats(head.get("pos"), [0, 0, 0])
            axis_P = geom_axis(head)
            c_C = R_W_C.T @ (p_W_P + R_W_P @ c_P - p_W_C)
            axis_C = R_W_C.T @ R_W_P @ axis_P
            inertial = child.find("inertial")
            at = list(child).index(inertial) + 1 if inertial is not None else 0
            name = child.get("name")
            child.insert(at, hinge(name + "_flexion", c_C, axis_C, joint_damping))
            if k == 1:  # the saddle MCP: abduction about the axis normal to flexion and the bone
                child.insert(at + 1, hinge(name + "_abduction", c_C, np.cross(axis_C, [0.0, 0.0, 1.0]),
                                           joint_damping))
        tip = next(g for g in chain[3].findall("geom") if g.get("name") == "%s_tip" % f)
        for key, value in (("contype", "1"), ("conaffinity", "1"), ("condim", "4"), ("friction", "1 0.005 0.0001")):
            tip.set(key, value)
    obj = world.find("body[@name='object']")
    sphere = obj.find("geom")
    for key, value in (("contype", "1"), ("conaffinity", "1"), ("condim", "4"), ("friction", "1 0.005 0.0001")):
        sphere.set(key, value)
    # The bones touch only the object: no contact among the chain's own geoms.
    # Tendons: no spring of their own; each one's position actuator is its elasticity and motor.
    for spatial in root.iter("spatial"):
        for key in ("springlength", "stiffness", "damping"):
            spatial.attrib.pop(key, None)
    actuator = root.find("actuator")
    for general in list(actuator):
        actuator.remove(general)
    for spatial in root.iter("spatial"):
        law = tendon_law[spatial.get("name")]
        position = ET.SubElement(actuator, "position", name=spatial.get("name") + "_motor", tendon=spatial.get("name"))
        position.set("kp", law.get("stiffness", "3000"))
        position.set("kv", law.get("damping", "0"))
        position.set("forcelimited", "true")
        position.set("forcerange", "-%s 0" % law.get("tmax", "20"))
        position.set("ctrllimited", "false")
    # The runner sets ctrl = L - preload / kp at the initial state (the preloads: custom numeric).
    ET.indent(tree)
    return tree, tendon_law


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hand", default=str(ROOT / "models" / "hand3.xml"))
    ap.add_argument("--timestep", type=float, default=0.0, help="seconds (0: the biomorph model's)")
    ap.add_argument("--joint-damping", type=float, default=0.002, help="N m s / rad, every hinge")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    tree, law = convert(args.hand, args.timestep, args.joint_damping)
    out = pathlib.Path(args.out)
    # Meshes and textures are referenced relative to the source; write next to nothing: inline paths.
    tree.write(out, encoding="unicode")
    model = mujoco.MjModel.from_xml_path(str(out))
    preload = [float(law[model.tendon(i).name].get("preload", "0")) for i in range(model.ntendon)]
    # The tensions the grasp holds (N, tendon order), for the runner: <numeric name="native:preload">.
    custom = ET.SubElement(tree.getroot(), "custom")
    ET.SubElement(custom, "numeric", name="native:preload", size=str(len(preload)),
                  data=" ".join("%.9g" % p for p in preload))
    tree.write(out, encoding="unicode")
    print("%s: nq %d, nv %d, ntendon %d, nu %d, timestep %g" % (out, model.nq, model.nv, model.ntendon, model.nu,
                                                              model.opt.timestep))


if __name__ == "__main__":
    main()
