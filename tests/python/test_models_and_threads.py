"""No global state: two models in one process, several MjData of one model stepped in threads
(each with its own controller) give the runs each gives alone."""

import threading

import mujoco
import numpy as np
import pytest

import biomorph
from conftest import MODEL_DIR


def closed_loop(model, steps, delay="none"):
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    controller = biomorph.HandController(model, delay=delay)
    controller.reset(data)
    controller.step(data, steps)
    return data


def test_two_models_at_once_keep_their_own_plants(hand_path):
    hand = biomorph.load_model(hand_path)
    hinge = biomorph.load_model(MODEL_DIR / "rolling_hinge.xml")
    hand_plant, hinge_plant = biomorph.Plant(hand), biomorph.Plant(hinge)
    assert (hand_plant.num_contacts, hand_plant.num_tendons) == (12, 24)
    assert hinge_plant.num_contacts == 1 and hinge_plant.contact_names != hand_plant.contact_names
    hand_data, hinge_data = mujoco.MjData(hand), mujoco.MjData(hinge)
    for _ in range(50):
        mujoco.mj_step(hand, hand_data)
        mujoco.mj_step(hinge, hinge_data)
    mujoco.mj_forward(hand, hand_data)
    mujoco.mj_forward(hinge, hinge_data)
    alone = mujoco.MjData(hand)
    for _ in range(50):
        mujoco.mj_step(hand, alone)
    mujoco.mj_forward(hand, alone)
    assert np.array_equal(hand_plant.contact_forces(hand_data), hand_plant.contact_forces(alone))
    assert hinge_plant.contact_forces(hinge_data).shape == (1, 6)
    with pytest.raises(ValueError, match="another mujoco.MjModel"):
        hand_plant.contact_forces(hinge_data)
    with pytest.raises(TypeError, match="mujoco.MjData"):
        hand_plant.tensions(hand)


@pytest.mark.parametrize("delay", ["none", "period"])
def test_controllers_in_threads_give_the_runs_they_give_alone(hand_path, delay):
    model = biomorph.load_model(hand_path)
    steps = 400
    alone = closed_loop(model, steps, delay).qpos.copy()
    results = [None] * 3
    errors = []

    def worker(i):
        try:
            results[i] = closed_loop(model, steps, delay).qpos.copy()
        except Exception as error:  # reported below: an exception in a thread is otherwise lost
            errors.append(error)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(len(results))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for qpos in results:
        assert np.array_equal(qpos, alone)
