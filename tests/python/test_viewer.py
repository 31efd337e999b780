"""python -m biomorph.view in MuJoCo's interactive viewer, on a virtual X display (Xvfb): the
window shows the hand, and the plugin's force arrows. Two screenshots of the same final state,
with and without the arrows: the pixels that differ are where the arrows are, and they carry the
arrows' margin colours (red -> yellow -> green: saturated, no blue)."""

import os
import shutil
import subprocess
import sys
import time

import matplotlib.image
import numpy as np
import pytest

DURATION = 0.2  # simulated seconds before the picture


@pytest.fixture(scope="module")
def display():
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        pytest.fail("no Xvfb on PATH (scripts/setup.sh installs the Debian package xvfb)")
    read_end, write_end = os.pipe()
    server = subprocess.Popen([xvfb, "-displayfd", str(write_end), "-screen", "0", "1280x960x24", "-nolisten", "tcp"],
                              pass_fds=(write_end,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_end)
    with os.fdopen(read_end) as pipe:
        number = pipe.readline().strip()
    if not number:
        server.kill()
        pytest.fail("Xvfb did not start")
    yield f":{number}"
    server.terminate()
    server.wait(timeout=10)


def screenshot(display, model, path, *extra):
    env = dict(os.environ, DISPLAY=display, MUJOCO_GL="glfw")
    viewer = subprocess.Popen([sys.executable, "-m", "biomorph.view", str(model), "--duration", str(DURATION),
                               "--close-after", "30", "--camera", "front", *extra], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    try:
        line = viewer.stdout.readline()
        assert "simulated to" in line, f"viewer said {line!r}, stderr: {viewer.stderr.read()}"
        # The final state is drawn once two pictures a second apart agree (a loaded machine may
        # take a while to show the first frames).
        previous = None
        for attempt in range(30):
            time.sleep(1.0)
            subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-f", "x11grab", "-i", display, "-frames:v", "1",
                            str(path)], check=True, env=env, timeout=60)
            picture = matplotlib.image.imread(str(path))[:, :, :3]
            if previous is not None and np.array_equal(picture, previous):
                break
            previous = picture
    finally:
        viewer.terminate()
        viewer.wait(timeout=30)
    return matplotlib.image.imread(str(path))[:, :, :3]


def test_the_viewer_shows_the_hand_and_the_force_arrows(display, hand_path, tmp_path):
    with_arrows = screenshot(display, hand_path, tmp_path / "arrows.png")
    without = screenshot(display, hand_path, tmp_path / "plain.png", "--no-force-arrows")
    # The hand: bone-coloured pixels (warm, bright, unsaturated; material "bone" 0.93 0.89 0.78).
    r, g, b = without[..., 0], without[..., 1], without[..., 2]
    bone = (r > 0.45) & (r > b + 0.04) & (g > b) & (r - b < 0.35)
    assert bone.sum() > 2000, f"only {bone.sum()} bone-coloured pixels"
    # The arrows: where the two pictures differ, saturated red-to-green colours.
    changed = np.abs(with_arrows - without).max(axis=2) > 0.15
    assert changed.sum() > 200, f"only {changed.sum()} pixels change with the arrows"
    colours = with_arrows[changed]
    saturated = (colours.max(axis=1) - colours.min(axis=1) > 0.3) & (colours[:, 2] < 0.35)
    assert saturated.mean() > 0.5, f"{saturated.mean():.2f} of the changed pixels have an arrow colour"
