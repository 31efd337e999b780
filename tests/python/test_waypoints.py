"""Waypoints from Python (HandController(model, waypoints=rows)): the same closed loop, bit for bit,
as the same waypoints in the model's biomorph:controller element; the reference passes through
them and the object follows; settings report them in the key's units; bad rows raise ValueError
naming the row."""

import math

import mujoco
import numpy as np
import pytest

import biomorph

# The model's minimum-jerk move, and waypoints that move within the first 0.4 s of the run: hold
# to 0.05 s, lift 2 mm and turn 3 deg about the vertical by 0.3 s.
MOVE_KEYS = "start=0.5 duration=2.5 translation=0,0,0.005 axis=0,0,1 angle_deg=10"
ROWS = np.array([[0.05, 0, 0, 0, 0, 0, 0], [0.3, 0, 0, 0.002, 0, 0, 3.0]])
KEY = "waypoints=" + ";".join(",".join(repr(float(x)) for x in row) for row in ROWS)
STEPS = 2000  # 0.4 s at the model's 0.2 ms timestep


def run(model, **kwargs):
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    controller = biomorph.HandController(model, **kwargs)
    controller.reset(data)
    return data, controller


def object_pose(model, data):
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    return data.xpos[body].copy(), data.xquat[body].copy()


def test_an_array_runs_the_same_loop_as_the_key(hand_path):
    xml = hand_path.read_text()
    assert xml.count(MOVE_KEYS) == 1, "models/hand3.xml's controller element has changed"
    keyed = mujoco.MjModel.from_xml_string(xml.replace(MOVE_KEYS, KEY))
    model = biomorph.load_model(hand_path)
    states = []
    for m, kwargs in ((keyed, {}), (model, {"waypoints": ROWS})):
        data, controller = run(m, **kwargs)
        controller.step(data, STEPS)
        states.append((data.qpos.copy(), controller.report.reference_position.copy()))
    assert np.array_equal(states[0][0], states[1][0])
    assert np.array_equal(states[0][1], states[1][1])


def test_the_reference_passes_through_the_waypoints_and_the_object_follows(hand_path):
    model = biomorph.load_model(hand_path)
    data, controller = run(model, waypoints=ROWS, delay="none")
    p0, q0 = object_pose(model, data)
    controller.step(data, round(ROWS[-1, 0] / model.opt.timestep) + 1)  # up to the update at the last time
    report = controller.report
    assert report.ok
    assert report.time == pytest.approx(ROWS[-1, 0], abs=1e-9)
    np.testing.assert_allclose(report.reference_position - p0, ROWS[-1, 1:4], atol=1e-12)
    # R = R0 Exp(r) with r about the start body frame's z: q = q0 (cos a/2, 0, 0, sin a/2).
    half = math.radians(ROWS[-1, 6]) / 2
    expected = np.zeros(4)
    mujoco.mju_mulQuat(expected, q0, np.array([math.cos(half), 0, 0, math.sin(half)]))
    np.testing.assert_allclose(report.reference_quaternion, expected, atol=1e-12)
    # Tracked (measured: ~0.1 mm and ~0.3 deg) after 2 mm and 3 deg.
    p, q = object_pose(model, data)
    assert report.position_error < 0.5e-3 and np.linalg.norm(p - p0 - ROWS[-1, 1:4]) < 0.5e-3
    assert report.orientation_error < math.radians(1.0)


def test_settings_report_the_waypoints_in_the_keys_units(hand_path):
    model = biomorph.load_model(hand_path)
    controller = biomorph.HandController(model, waypoints=ROWS)
    np.testing.assert_allclose(controller.settings["waypoints"], ROWS, rtol=1e-15, atol=0)
    default = biomorph.HandController(model).settings
    assert default["waypoints"].shape == (0, 7)
    assert default["angle_deg"] == pytest.approx(10.0)  # the element's angle_deg, in degrees


@pytest.mark.parametrize("rows, message", [
    (np.zeros((2, 6)), "waypoints must be an (n, 7) array"),
    (np.zeros(7), "waypoints must be an (n, 7) array"),
    (ROWS[:1], "needs at least two waypoints"),
    (np.array([[0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 0.001, 0, 0, 0]]), "row 1 has time 0 s, not after"),
    (np.array([[0, 0.001, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0, 0]]), "row 0 must be the start pose"),
    (np.array([[0, 0, 0, 0, 0, 0, 0], [1, 0, 0, np.nan, 0, 0, 0]]), "row 1 has a value that is not finite"),
])
def test_bad_rows_raise_a_value_error_naming_the_row(hand_path, rows, message):
    model = biomorph.load_model(hand_path)
    with pytest.raises(ValueError) as error:
        biomorph.HandController(model, waypoints=rows)
    assert message in str(error.value)
