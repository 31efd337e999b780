"""Waypoints from Python (HandController(model, waypoints=rows)): the same closed loop, bit for bit,
as the same waypoints in the model's biomorph:controller element; the reference passes through
them and the object follows; settings report them in the key's units; bad rows raise ValueError
naming the row. A trajectory of one's own (HandController(model, trajectory=make)): the same move
written in Python gives the same reference and run as its waypoints, and its errors stop the run
and are raised."""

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


def test_settings_report_the_verdict_keys_with_their_defaults_and_the_elements_values(hand_path):
    default = biomorph.HandController(biomorph.load_model(hand_path)).settings
    assert default["max_position_error"] == 1e-3 and default["max_orientation_error_deg"] == pytest.approx(2.0)
    assert default["allow_separation"] == [] and default["allow_slip"] == []
    xml = hand_path.read_text()
    assert xml.count(MOVE_KEYS) == 1
    keyed = mujoco.MjModel.from_xml_string(xml.replace(
        MOVE_KEYS, MOVE_KEYS + " max_position_error=0.0005 max_orientation_error_deg=0.5 allow_slip=f1_tip,f2_tip"))
    settings = biomorph.HandController(keyed).settings
    assert settings["max_position_error"] == 0.0005
    assert settings["max_orientation_error_deg"] == pytest.approx(0.5, abs=1e-12)
    assert settings["allow_slip"] == ["f1_tip", "f2_tip"] and settings["allow_separation"] == []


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


def minimum_jerk(rows):
    """A trajectory of one's own in Python: the rest-to-rest move of the two waypoints `rows` (a
    lift and a turn about the body z axis), written out in closed form."""
    (t0, *_), (t1, x, y, z, _, _, angle_deg) = rows
    d, angle, T = np.array([x, y, z]), math.radians(angle_deg), t1 - t0

    def make(position, quaternion):
        def evaluate(t):
            u = min(max((t - t0) / T, 0.0), 1.0)
            s = u**3 * (10 - 15 * u + 6 * u * u)
            ds = 30 * u * u * (1 - u) ** 2 / T
            dds = 60 * u * (1 - u) * (1 - 2 * u) / T**2
            turn = np.array([math.cos(s * angle / 2), 0, 0, math.sin(s * angle / 2)])
            q = np.zeros(4)
            mujoco.mju_mulQuat(q, quaternion, turn)
            z_B = np.array([0.0, 0.0, 1.0])
            return position + s * d, q, ds * d, ds * angle * z_B, dds * d, dds * angle * z_B
        return evaluate
    return make


@pytest.mark.parametrize("delay", ["none", "period"])
def test_a_python_trajectory_is_followed_like_the_same_waypoints(hand_path, delay):
    model = biomorph.load_model(hand_path)
    runs = []
    for kwargs in ({"waypoints": ROWS}, {"trajectory": minimum_jerk(ROWS)}):
        data, controller = run(model, delay=delay, **kwargs)
        references, errors = [], []
        for _ in range(STEPS // 100):
            controller.step(data, 100)
            references.append(controller.report.reference_position.copy())
            errors.append(controller.report.position_error)
        runs.append((np.array(references), np.array(errors), data.qpos.copy()))
    (ref_a, err_a, qpos_a), (ref_b, err_b, qpos_b) = runs
    np.testing.assert_allclose(ref_b, ref_a, rtol=0, atol=1e-15)  # the same reference, computed twice
    assert err_b.max() < 0.5e-3 and err_a.max() < 0.5e-3
    np.testing.assert_allclose(qpos_b, qpos_a, rtol=0, atol=1e-9)  # hence the same run, to round-off


def failing_evaluate(t, position, quaternion):
    """Holds the start pose (so that the hand holds the object) until it fails at t = 0.1 s."""
    if t > 0.1:
        raise ZeroDivisionError("boom")
    return position, quaternion, np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)


@pytest.mark.parametrize("evaluate, message", [
    (failing_evaluate, "boom"),
    (lambda t, p, q: (p, np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)),
     "must return quaternion of 4 numbers"),
    (lambda t, p, q: (p, np.array([2.0, 0, 0, 0]), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)),
     "quaternion that is not unit"),
    (lambda t, p, q: (p,), "must return 6 values, got 1"),
])
def test_an_error_in_a_python_trajectory_stops_the_steps_and_is_raised(hand_path, evaluate, message):
    model = biomorph.load_model(hand_path)
    data, controller = run(model, trajectory=lambda position, quaternion: (
        lambda t: evaluate(t, np.array(position), np.array(quaternion))))
    with pytest.raises(RuntimeError, match=message) as error:
        controller.step(data, 1000)  # 0.2 s
    assert "trajectory: evaluate(" in str(error.value)
    assert data.time < 0.2  # stopped at the failing update


def test_a_trajectory_must_be_a_callable_that_makes_a_callable(hand_path):
    model = biomorph.load_model(hand_path)
    with pytest.raises(TypeError, match="trajectory must be a callable"):
        biomorph.HandController(model, trajectory=3)
    with pytest.raises(TypeError, match="must return a callable evaluate"):
        biomorph.HandController(model, trajectory=lambda position, quaternion: None)
    with pytest.raises(ValueError, match="not both"):
        biomorph.HandController(model, waypoints=ROWS, trajectory=minimum_jerk(ROWS))


@pytest.mark.parametrize("delay", ["none", "period"])
def test_a_python_trajectory_runs_the_same_with_and_without_the_worker(hand_path, delay):
    # The trajectory is evaluated on the calling thread only, so the worker keeps its share of the
    # update (the element's default, worker=true) and changes no number.
    model = biomorph.load_model(hand_path)
    finals = []
    for worker in (None, False):
        data, controller = run(model, delay=delay, worker=worker, trajectory=minimum_jerk(ROWS))
        assert controller.settings["worker"] is (worker is None)
        for _ in range(3):
            controller.step(data, 100)
        finals.append((data.qpos.copy(), data.ctrl.copy(), controller.report.updates))
    (qpos_a, ctrl_a, updates_a), (qpos_b, ctrl_b, updates_b) = finals
    assert updates_a == updates_b > 50
    assert np.array_equal(qpos_a, qpos_b) and np.array_equal(ctrl_a, ctrl_b)
