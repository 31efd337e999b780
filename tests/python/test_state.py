"""The plugin's state through MuJoCo's own Python API: mj_resetData, mj_getState / mj_setState
(mjSTATE_INTEGRATION, whose FULLPHYSICS part holds plugin_state) and MjData copies give bitwise the same
continuations, with the controller re-started from the restored state."""

import copy

import mujoco
import numpy as np

import biomorph

# Everything a bitwise continuation needs: FULLPHYSICS (which holds plugin_state) is not enough
# here, because the tendons read their motor displacements from ctrl when mj_step1 computes the
# passive forces, before the controller writes the new command; INTEGRATION adds the controls.
FULL = mujoco.mjtState.mjSTATE_INTEGRATION


def run(model, data, controller, steps):
    """Steps in closed loop; the qpos and contact forces after every 10th step."""
    trace = []
    for step in range(steps):
        controller.step(data)
        if step % 10 == 9:
            trace.append((data.qpos.copy(), biomorph.Plant(model).contact_forces(data)))
    return trace


def same(a, b):
    return len(a) == len(b) and all(np.array_equal(qa, qb) and np.array_equal(fa, fb)
                                    for (qa, fa), (qb, fb) in zip(a, b))


def start(model, data):
    mujoco.mj_forward(model, data)
    controller = biomorph.HandController(model, delay="none")
    controller.reset(data)
    return controller


def saved(model, data, spec=FULL):
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    return state


def test_set_state_replays_the_run_from_the_saved_state(hand_path):
    model = biomorph.load_model(hand_path)
    data = mujoco.MjData(model)
    initial_plugin_state = saved(model, mujoco.MjData(model), mujoco.mjtState.mjSTATE_PLUGIN)
    run(model, data, start(model, data), 100)
    state = saved(model, data)
    first = run(model, data, start(model, data), 100)
    mujoco.mj_setState(model, data, state, FULL)
    assert same(run(model, data, start(model, data), 100), first)
    other = mujoco.MjData(model)
    mujoco.mj_setState(model, other, state, FULL)
    assert same(run(model, other, start(model, other), 100), first)
    # The plugin's state is part of it: restored with the contacts' initial anchors, the run differs.
    assert model.npluginstate > 0
    mujoco.mj_setState(model, other, state, FULL)
    mujoco.mj_setState(model, other, initial_plugin_state, mujoco.mjtState.mjSTATE_PLUGIN)
    assert not same(run(model, other, start(model, other), 100), first)


def test_reset_data_gives_the_fresh_run(hand_path):
    model = biomorph.load_model(hand_path)
    fresh = mujoco.MjData(model)
    expected = run(model, fresh, start(model, fresh), 150)
    data = mujoco.MjData(model)
    run(model, data, start(model, data), 77)
    mujoco.mj_resetData(model, data)
    assert same(run(model, data, start(model, data), 150), expected)


def test_a_copy_of_the_data_continues_like_the_original(hand_path):
    model = biomorph.load_model(hand_path)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for _ in range(60):
        mujoco.mj_step(model, data)
    twin = copy.copy(data)
    for d in (data, twin):
        for _ in range(60):
            mujoco.mj_step(model, d)
        mujoco.mj_forward(model, d)
    plant = biomorph.Plant(model)
    assert np.array_equal(data.qpos, twin.qpos)
    assert np.array_equal(plant.contact_coordinates(data), plant.contact_coordinates(twin))
    assert np.array_equal(plant.contact_forces(data), plant.contact_forces(twin))


def rolling_ball(hand_path):
    """sphere_plane.xml's ball (radius 0.02 m) after its first step, set rolling about the world x
    axis at 40 rad/s (its centre at -0.8 m/s along y): the model, its data and its Plant."""
    model = biomorph.load_model(hand_path.parent / "sphere_plane.xml")
    data = mujoco.MjData(model)
    plant = biomorph.Plant(model)
    mujoco.mj_step(model, data)
    data.qvel[1] -= 0.02 * 40.0
    data.qvel[3] += 40.0
    return model, data, plant


def test_contact_charts_name_the_chart_of_the_coordinates(hand_path):
    """A ball rolled across its chart's poles (sphere_plane.xml, rolling about the world x axis)
    changes charts; the coordinates stay the ball's lowest point in the chart contact_charts names."""
    model, data, plant = rolling_ball(hand_path)
    (ball,) = biomorph.Surface("sphere", [0.02]).alternative_charts
    seen = set()
    for _ in range(500):
        mujoco.mj_step(model, data)
        seen.add(int(plant.contact_charts(data)[0, 1]))
    mujoco.mj_forward(model, data)
    assert plant.contact_charts(data)[0, 0] == 0  # the floor has one chart
    assert seen == {0, 1}
    chart = plant.contact_charts(data)[0, 1]
    surface = biomorph.Surface("sphere", [0.02]) if chart == 0 else ball
    alpha_o = plant.contact_coordinates(data)[0, 2:4]
    # The anchor on the ball (surface frame = the geom's turned by quat2) is at the floor.
    geom = model.geom("ball").id
    q2 = np.array([0.5, -0.5, -0.5, -0.5])
    R_GS = np.empty(9)
    mujoco.mju_quat2Mat(R_GS, q2)
    p_W = data.geom_xpos[geom] + data.geom_xmat[geom].reshape(3, 3) @ R_GS.reshape(3, 3) @ surface.point(alpha_o)
    assert abs(p_W[2]) < 1e-4  # within the spring's deflection of the floor


def test_contact_frame_velocities_follow_a_rolling_ball(hand_path):
    """A ball rolling on the floor (sphere_plane.xml, rolling about the world x axis at 40 rad/s):
    the contact frame's origin (the anchors' midpoint) moves along the floor with the ball's centre,
    -0.02 m * 40 rad/s along y, and at half the ball's speed of settling on its spring normal to it
    (the floor's anchor stays on the floor); its axes (the floor's Gauss frame) do not turn."""
    model, data, plant = rolling_ball(hand_path)
    for _ in range(20):
        mujoco.mj_step(model, data)
    mujoco.mj_forward(model, data)
    motion = plant.contact_frame_velocities(data)
    assert motion.shape == (1, 6)
    centre = data.qvel[0:3]
    assert abs(centre[1] + 0.8) < 0.02  # still rolling at about the set speed
    assert abs(centre[2]) > 1e-3  # settling: the normal part is not zero
    assert np.linalg.norm(motion[0, 0:3] - np.array([centre[0], centre[1], 0.5 * centre[2]])) < 1e-3 * 0.8
    assert np.linalg.norm(motion[0, 3:6]) < 1e-9
