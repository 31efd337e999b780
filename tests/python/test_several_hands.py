"""Several hands in one model (bench/compose_hands.py), one controller per hand: each controller's
hand is the bodies that chains of biomorph contacts join to its object, so the hands' columns are
disjoint, and each hand, a shifted copy of the default hand, is controlled as the default hand
alone is, to round-off; biomorph.step_hands steps them all in C++ with the numbers of a Python loop;
the command line warns that the bodies of the other hands are left alone."""

import subprocess
import sys

import mujoco
import numpy as np
import pytest

import biomorph
from conftest import MODEL_DIR


@pytest.fixture
def two_hands(tmp_path, hand_path):
    path = tmp_path / "two_hands.xml"
    subprocess.run([sys.executable, str(MODEL_DIR.parent / "bench" / "compose_hands.py"), "2", "--hand",
                    str(hand_path), "--out", str(path)], check=True)
    return path


def controllers(model, path, delay=None):
    return [biomorph.HandController(model, model_path=str(path), delay=delay),
            biomorph.HandController(model, model_path=str(path), object="h1_object", delay=delay)]


def test_each_hand_has_its_own_disjoint_columns_and_names_the_other(two_hands, hand_path):
    model = biomorph.load_model(two_hands)
    single = biomorph.load_model(hand_path)
    c0, c1 = controllers(model, two_hands)
    assert c0.settings["object"] == "h0_object" and c1.settings["object"] == "h1_object"
    assert len(c0.dofs) == len(c1.dofs) == single.nv
    assert not set(c0.dofs) & set(c1.dofs)
    assert sorted(c0.dofs + c1.dofs) == list(range(model.nv))
    assert c0.bodies_left_out.startswith('body "h1_') and c0.bodies_left_out.endswith(" and 9 other moving bodies are")
    assert c1.bodies_left_out.startswith('body "h0_')


# The pipelined loop (the model's delay=period: each update's distribution on its controller's
# worker while the physics steps on) and the instantaneous one (delay=none: each controller's
# worker prepares the model's one implicit step, once).
@pytest.mark.parametrize("delay", ["period", "none"])
def test_each_hand_is_controlled_as_the_default_hand_alone(two_hands, hand_path, delay):
    model = biomorph.load_model(two_hands)
    data = mujoco.MjData(model)
    hands = controllers(model, two_hands, delay)
    single = biomorph.load_model(hand_path)
    single_data = mujoco.MjData(single)
    alone = biomorph.HandController(single, model_path=str(hand_path), delay=delay)
    mujoco.mj_forward(model, data)
    mujoco.mj_forward(single, single_data)

    # The first update at the initial state: the same commanded forces, contact by contact.
    for c in hands:
        c.update_now(data)
    alone.update_now(single_data)
    expected = alone.commanded_forces(single_data)
    for k, c in enumerate(hands):
        forces = c.commanded_forces(data)
        assert len(forces["contacts"]) == len(expected["contacts"])
        for name, f in expected["contacts"].items():
            np.testing.assert_allclose(forces["contacts"]["h%d_%s" % (k, name)], f, rtol=0, atol=1e-7)
        for name, t in expected["tendons"].items():
            assert forces["tendons"]["h%d_%s" % (k, name)] == pytest.approx(t, abs=1e-7)

    # A closed loop of 0.4 s: both controllers between MuJoCo's two step phases, against the hand alone.
    mujoco.mj_resetData(model, data)
    mujoco.mj_resetData(single, single_data)
    mujoco.mj_forward(model, data)
    mujoco.mj_forward(single, single_data)
    objects = [model.body("h%d_object" % k) for k in range(2)]
    start = [data.xpos[o.id].copy() for o in objects]
    single_start = single_data.xpos[single.body("object").id].copy()
    steps = int(round(0.4 / model.opt.timestep))
    for _ in range(steps):
        mujoco.mj_step1(model, data)
        for c in hands:
            c.update(data)
        mujoco.mj_step2(model, data)
        assert alone.step(single_data)
    moved = single_data.xpos[single.body("object").id] - single_start
    for k, c in enumerate(hands):
        report = c.report
        assert report.ok and report.updates == alone.report.updates > 100, report
        assert report.commanded_margin > 0.0, report
        assert report.commanded_margin == pytest.approx(alone.report.commanded_margin, abs=1e-6)
        np.testing.assert_allclose(data.xpos[objects[k].id] - start[k], moved, rtol=0, atol=1e-8)


def test_step_hands_takes_the_loop_of_the_two_phases_bit_for_bit(two_hands):
    model = biomorph.load_model(two_hands)
    by_loop, by_call = mujoco.MjData(model), mujoco.MjData(model)
    loop_hands, call_hands = controllers(model, two_hands), controllers(model, two_hands)
    for data in (by_loop, by_call):
        mujoco.mj_forward(model, data)
    for _ in range(100):
        mujoco.mj_step1(model, by_loop)
        for c in loop_hands:
            c.update(by_loop)
        mujoco.mj_step2(model, by_loop)
    assert biomorph.step_hands(by_call, call_hands, 100)
    assert by_call.time == by_loop.time
    assert np.array_equal(by_call.qpos, by_loop.qpos) and np.array_equal(by_call.ctrl, by_loop.ctrl)
    assert [c.report.updates for c in call_hands] == [c.report.updates for c in loop_hands]


def test_step_hands_refuses_controllers_of_another_model_or_of_another_kind(two_hands):
    model, other = biomorph.load_model(two_hands), biomorph.load_model(two_hands)
    data = mujoco.MjData(model)
    hands = controllers(model, two_hands)
    with pytest.raises(ValueError, match="every controller must be made on the same model"):
        biomorph.step_hands(data, [hands[0], biomorph.HandController(other, object="h1_object")])
    with pytest.raises(TypeError, match="controllers must be biomorph.HandController, not int"):
        biomorph.step_hands(data, [hands[0], 3])
    with pytest.raises(ValueError, match="at least one"):
        biomorph.step_hands(data, [])


def test_the_command_line_warns_that_the_other_hand_is_left_alone(two_hands, cli, tmp_path):
    run = subprocess.run([cli, "simulate", str(two_hands), "--duration", "0.01", "--video", "none", "--out",
                          str(tmp_path / "out")], capture_output=True, text=True)
    assert ("warning: %s: body \"h1_" % two_hands) in run.stderr, run.stderr
    assert ("9 other moving bodies are not joined to the controller's object \"h0_object\" by any chain of "
            "biomorph contacts: the controller leaves them alone") in run.stderr, run.stderr
