"""N copies of a biomorph hand in one model, for the per-step scaling benchmark.

Every copy k (k = 0..N-1) keeps its bones, object, contacts, tendons and motors, renamed with the
prefix "h<k>_" (bodies, joints, geoms, sites, tendons, actuators, the plugin instances and the
names their configurations refer to: geom1, geom2, motor), and is shifted by k * spacing along x.
The assets, the floor and the options are shared. The controller element names copy 0's object
(object=h0_object): a model of several hands takes one controller per hand, each given its own
object (biomorph.HandController(model, object="h1_object"), or ControllerSettings::object in C++;
the hand is the moving bodies that chains of biomorph contacts join to it).

    .venv/bin/python bench/compose_hands.py N [--hand models/hand3.xml] [--spacing 0.3] --out FILE
"""

import argparse
import copy
import pathlib
import xml.etree.ElementTree as ET

ROOT = pathlib.Path(__file__).resolve().parents[1]
NAMED = ("name", "site", "sidesite", "tendon", "joint", "body", "geom", "joint1", "joint2", "body1", "body2")
REFERENCES = ("geom1", "geom2", "motor")


def rename(element, prefix):
    for node in element.iter():
        for key in NAMED:
            if key in node.attrib:
                node.set(key, prefix + node.get(key))
        if node.tag == "config" and node.get("key") in REFERENCES:
            node.set("value", prefix + node.get("value"))


def shift(body, dx):
    pos = [float(x) for x in body.get("pos", "0 0 0").split()]
    pos[0] += dx
    body.set("pos", " ".join("%.12g" % x for x in pos))


def first_copy_object(data):
    """The controller element's data with its object renamed to copy 0's ("object" by default)."""
    words = data.split()
    objects = [k for k, w in enumerate(words) if w.startswith("object=")]
    if not objects:
        return " ".join(["object=h0_object"] + words)
    for k in objects:
        words[k] = "object=h0_" + words[k][len("object="):]
    return " ".join(words)


def compose(source, n, spacing):
    tree = ET.parse(source)
    root = tree.getroot()
    root.set("model", "%s_x%d" % (root.get("model", "hand"), n))
    for text in root.iter("text"):
        if text.get("name") == "biomorph:controller":
            text.set("data", first_copy_object(text.get("data", "")))
    world = root.find("worldbody")
    bodies = [b for b in world.findall("body")]
    sections = {tag: root.find(tag) for tag in ("tendon", "actuator")}
    plugins = [p for e in root.findall("extension") for p in e.findall("plugin")]
    originals = {
        "bodies": [copy.deepcopy(b) for b in bodies],
        "tendon": [copy.deepcopy(t) for t in sections["tendon"]],
        "actuator": [copy.deepcopy(a) for a in sections["actuator"]],
        "instances": [[copy.deepcopy(i) for i in p.findall("instance")] for p in plugins],
    }
    for b in bodies:
        world.remove(b)
    for tag in ("tendon", "actuator"):
        for child in list(sections[tag]):
            sections[tag].remove(child)
    for p in plugins:
        for i in p.findall("instance"):
            p.remove(i)
    for k in range(n):
        prefix = "h%d_" % k
        for b in originals["bodies"]:
            b = copy.deepcopy(b)
            rename(b, prefix)
            shift(b, k * spacing)
            world.append(b)
        for tag in ("tendon", "actuator"):
            for child in originals[tag]:
                child = copy.deepcopy(child)
                rename(child, prefix)
                sections[tag].append(child)
        for p, instances in zip(plugins, originals["instances"]):
            for i in instances:
                i = copy.deepcopy(i)
                rename(i, prefix)
                p.append(i)
    ET.indent(tree)
    return tree


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("n", type=int)
    ap.add_argument("--hand", default=str(ROOT / "models" / "hand3.xml"))
    ap.add_argument("--spacing", type=float, default=0.3, help="m along x between the copies")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    compose(args.hand, args.n, args.spacing).write(args.out, encoding="unicode")


if __name__ == "__main__":
    main()
