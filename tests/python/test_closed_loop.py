"""The closed loop driven from Python is the CLI's closed loop: the same log, character for
character (the CLI prints 6 to 9 significant digits; both loops run the same C++ steps on the
same mjData operations, so any difference in a bit of the state would show within a few rows of
a chaotic contact simulation as a differing digit)."""

import subprocess

import mujoco

import biomorph
import log_format

DURATION = 0.6  # s: the hold phase and the first 300 control updates of the default hand


def python_log(path, log_every):
    model = biomorph.load_model(path)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    controller = biomorph.HandController(model, model_path=str(path))
    controller.reset(data)
    plant = biomorph.Plant(model)
    monitor = biomorph.PlantMonitor(model, data)
    monitor.observe(data)
    lines = [log_format.header(plant), log_format.row(model, data, controller, plant, monitor)]
    steps = round(DURATION / model.opt.timestep)
    for step in range(steps):
        controller.step(data)
        monitor.observe(data)
        if (step + 1) % log_every == 0:
            lines.append(log_format.row(model, data, controller, plant, monitor))
    return lines, controller, monitor


def test_the_python_loop_writes_the_cli_log(hand_path, cli, tmp_path):
    log = tmp_path / "log.csv"
    subprocess.run([cli, "simulate", str(hand_path), "--duration", str(DURATION), "--video", "none", "--log", str(log),
                    "--no-plots", "--quiet", "--log-every", "5"], check=True, capture_output=True)
    expected = log.read_text().splitlines()
    lines, controller, monitor = python_log(hand_path, log_every=5)
    assert len(lines) == len(expected) > 50
    for number, (mine, theirs) in enumerate(zip(lines, expected)):
        assert mine == theirs, f"line {number + 1} differs"
    # The loop did control: updates ran, succeeded and kept the plant's bounds.
    assert controller.report.updates >= 250 and controller.report.ok
    assert monitor.worst_contact["value"] > 0 and monitor.worst_tendon["value"] > 0


def test_stepping_one_at_a_time_equals_stepping_many_in_one_call(hand_path):
    states = []
    for chunks in ([1] * 200, [200]):
        model = biomorph.load_model(hand_path)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        controller = biomorph.HandController(model)
        controller.reset(data)
        for n in chunks:
            controller.step(data, n)
        states.append(data.qpos.copy())
    assert (states[0] == states[1]).all()
