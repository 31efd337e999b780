"""The hand generator (biomorph.make_hand): every parameter of its table has an effect, in its
table's unit; bad values are one-line errors with exit code 2; its output is well-formed XML; and
the preload it regenerates is the regenerated model's own first request."""

import json
import math
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

import biomorph
from biomorph import hand_params, hand_spec, make_hand


def body(xml):
    """The XML without the generator's leading comment (which lists the parameters given)."""
    return re.sub(r"<!--.*?-->", "", xml, count=1, flags=re.S)


def changed(param):
    """Another valid value of `param`, in the table's unit, as overrides."""
    special = {"fingers": {"fingers": 4}, "finger_azimuth": {"finger_azimuth": [100.0, 220.0, 340.0]},
               "object": {"object": "ellipsoid"}, "c_object": {"object": "ellipsoid", "c_object": 0.03},
               "delay": {"delay": 0}}
    if param.name in special:
        return special[param.name]
    return {param.name: param.default * 1.05}


BASE = {"c_object": {"object": "ellipsoid"}}


@pytest.fixture(scope="module")
def default_xml():
    return make_hand.generate(preload=False)[0]


@pytest.mark.parametrize("param", hand_params.TABLE, ids=[p.name for p in hand_params.TABLE])
def test_every_accepted_parameter_changes_the_model(param, default_xml):
    reference = make_hand.generate(BASE.get(param.name), preload=False)[0] if param.name in BASE else default_xml
    xml, _ = make_hand.generate(changed(param), preload=False)
    assert body(xml) != body(reference)


def compiled(overrides):
    xml, _ = make_hand.generate(overrides, preload=False)
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def controller_text(model):
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, "biomorph:controller")
    start = model.text_adr[i]
    text = model.text_data[start:start + model.text_size[i]].rstrip(b"\0").decode()
    return dict(item.split("=", 1) for item in text.split())


@pytest.mark.parametrize("turn", [30.0, -12.5])
def test_the_turn_is_given_in_degrees_and_written_in_degrees(turn):
    model, _ = compiled({"angle_deg": turn})
    assert float(controller_text(model)["angle_deg"]) == pytest.approx(turn, abs=1e-9)


@pytest.mark.parametrize("joint, parent, child, degrees", [
    ("theta_pip", "proximal", "middle", 40.0),
    ("theta_dip", "middle", "distal", 5.0),
])
def test_a_flexion_in_degrees_is_the_angle_between_the_compiled_bones(joint, parent, child, degrees):
    model, data = compiled({joint: degrees})
    for finger in ("f1", "f2", "f3"):
        R_WA = data.body(finger + "_" + parent).xmat.reshape(3, 3)
        R_WB = data.body(finger + "_" + child).xmat.reshape(3, 3)
        # Rotation of B's z axis about A's y (lateral) axis: the flexion (bone frames, hand_geometry).
        z_A = R_WA.T @ R_WB[:, 2]
        assert math.degrees(math.atan2(z_A[0], z_A[2])) == pytest.approx(degrees, abs=1e-9)


@pytest.mark.parametrize("azimuths", [[90.0, 180.0, 300.0], [0.0, 90.0, 180.0, 270.0]])
def test_the_fingers_stand_at_the_given_azimuths(azimuths):
    model, data = compiled({"fingers": len(azimuths), "finger_azimuth": azimuths})
    for k, azimuth in enumerate(azimuths):
        # The metacarpal's lateral axis y is the finger plane's normal e_t = (-sin, cos, 0).
        y_W = data.body("f%d_metacarpal" % (k + 1)).xmat.reshape(3, 3)[:, 1]
        assert math.degrees(math.atan2(-y_W[0], y_W[1])) % 360 == pytest.approx(azimuth % 360, abs=1e-9)


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "biomorph.make_hand", *args], capture_output=True, text=True)


@pytest.mark.parametrize("setting, words", [
    ("fingers=6", "must be in [2, 5]"),
    ("fingers=two", "not an integer"),
    ("R_object=-0.01", "must be > 0"),
    ("R_tip=nan", "not a number"),
    ("finger_azimuth=0,10,20", "closer than 30 deg"),
    ("finger_azimuth=0,120", "one azimuth per finger"),
    ("object=cube", "must be one of sphere, ellipsoid, cylinder"),
    ("c_object=0.03", "a sphere has no second size"),
    ("t_max=0.5", "must be > t_min"),
    ("theta_mcp=55", "beyond the saddle's length"),
    ("no_such_thing=1", "unknown parameter"),
])
def test_a_bad_value_is_a_one_line_error_naming_it_and_exit_code_2(setting, words):
    result = run_cli("--set", setting, "--preload", "none")
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert setting.split("=")[0] in lines[0] and words in lines[0]


def test_the_output_is_well_formed_xml(default_xml):
    root = ET.fromstring(default_xml)
    assert root.tag == "mujoco" and root.get("model") == "biomorph_hand3"
    assert len(root.findall("./extension/plugin/instance")) == 12 + 24


@pytest.mark.parametrize("dt", [0.002, 0.001, 0.0005])
def test_the_file_states_its_timestep_even_at_mujocos_default(dt):
    # MuJoCo's writer leaves out a timestep of 2 ms, its own default; the generator writes it.
    xml, _ = make_hand.generate({"dt": dt, "rate": 1.0 / dt}, preload=False)
    options = ET.fromstring(xml).findall("./option")
    assert len(options) == 1 and float(options[0].get("timestep")) == dt
    assert mujoco.MjModel.from_xml_string(xml).opt.timestep == dt


def test_a_variant_with_negative_values_is_well_formed_xml_too():
    # Its leading comment lists the values given: no "--" may reach it.
    xml, _ = make_hand.generate({"angle_deg": -5.0, "translation_z": -0.002, "tilt_metacarpal": -12.0,
                                 "finger_azimuth": [-90.0, 30.0, 150.0]}, preload=False)
    root = ET.fromstring(xml)
    assert root.get("model") == "biomorph_hand3"


def test_the_regenerated_preload_is_the_models_own_first_request():
    # Written with 9 significant digits; fbar* at rest does not depend on the preload, so the model
    # built with it asks for the same forces again.
    xml, info = make_hand.generate({"fingers": 4})
    stored = {}
    for instance in ET.fromstring(xml).iter("instance"):
        config = {c.get("key"): c.get("value") for c in instance.iter("config")}
        stored[instance.get("name")] = [float(x) for x in config["preload"].split(",")]
    request, report = hand_spec.first_request(mujoco.MjModel.from_xml_string(xml))
    assert report.ok
    assert len(request["contacts"]) == 16 and len(request["tendons"]) == 32
    worst = 0.0
    for group in ("contacts", "tendons"):
        for name, now in request[group].items():
            now = np.atleast_1d(now)
            assert len(stored[name]) == len(now), name
            worst = max(worst, float(np.max(np.abs(np.asarray(stored[name]) - now) / (1.0 + np.abs(now)))))
    assert worst < 1e-7


def test_the_committed_hand_is_the_default_hand_within_round_off(hand_path):
    # Independent of the XML's text: the committed file and a freshly generated one compile to the
    # same poses and masses.
    old = biomorph.load_model(hand_path)
    new = mujoco.MjModel.from_xml_string(make_hand.generate()[0])
    for field in ("qpos0", "body_mass", "body_inertia", "body_ipos", "site_pos", "geom_size", "tendon_length0"):
        np.testing.assert_allclose(getattr(new, field), getattr(old, field), atol=1e-12, err_msg=field)


@pytest.mark.parametrize("relative", ["hand3.xml", "gallery/hand2.xml", "gallery/hand4.xml", "gallery/ellipsoid.xml",
                                      "gallery/cylinder.xml"])
def test_every_committed_generated_model_is_well_formed_xml(hand_path, relative):
    root = ET.parse(hand_path.parent / relative).getroot()
    assert root.tag == "mujoco"
    assert root.find("./custom/text[@name='biomorph:controller']") is not None


def test_the_commanded_forces_are_what_analyze_preload_prints(hand_path, cli):
    printed = json.loads(subprocess.run([cli, "analyze", str(hand_path), "--preload"], check=True,
                                        capture_output=True, text=True).stdout)
    request, _ = hand_spec.first_request(biomorph.load_model(hand_path))
    assert request["contacts"] == printed["contacts"] and request["tendons"] == printed["tendons"]
