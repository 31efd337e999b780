"""`biomorph simulate`'s force-arrow options and legend in the picture: --force-scale refuses what
is not a finite number > 0 with a one-line error naming it; the legend (bottom half, at the right
edge) and the status line (top quarter, at the left edge) are the only pixels --no-text removes;
a larger --force-scale changes the arrows and the legend."""

import subprocess

import matplotlib.image
import numpy as np
import pytest

from conftest import HAND

WIDTH, HEIGHT = 640, 360


def snapshot(cli, tmp_path, *options):
    png = tmp_path / f"snap{len(list(tmp_path.iterdir()))}.png"
    subprocess.run([cli, "simulate", str(HAND), "--duration", "0.002", "--video", "none", "--log", "none", "--quiet",
                    "--width", str(WIDTH), "--height", str(HEIGHT), "--snapshot", str(png), *options],
                   check=True, capture_output=True)
    return matplotlib.image.imread(str(png))[..., :3]


def changed(a, b):
    """Rows and columns of the pixels that differ."""
    return np.argwhere(np.any(a != b, axis=2))


@pytest.mark.parametrize("value", ["0", "-0.002", "nan", "inf", "1e400", "abc"])
def test_a_force_scale_that_is_not_a_finite_positive_number_is_a_one_line_error(cli, tmp_path, value):
    result = subprocess.run([cli, "simulate", str(HAND), "--duration", "0.002", "--video", "none", "--log", "none",
                             "--quiet", "--force-scale", value, "--out", str(tmp_path / "o")],
                            capture_output=True, text=True)
    assert result.returncode == 2
    lines = (result.stdout + result.stderr).strip().splitlines()
    assert len(lines) == 1 and "--force-scale" in lines[0] and value in lines[0], lines
    assert not (tmp_path / "o").exists()


def test_the_legend_sits_in_the_bottom_right_corner_and_no_text_removes_it(cli, tmp_path):
    with_text = snapshot(cli, tmp_path)
    without = snapshot(cli, tmp_path, "--no-text")
    diff = changed(with_text, without)
    legend = diff[diff[:, 0] > HEIGHT / 2]
    status = diff[diff[:, 0] < HEIGHT / 4]
    assert len(legend) > 1000 and len(status) > 100
    # the legend against the right edge, the status line against the left one
    assert legend[:, 1].max() > 0.95 * WIDTH and legend[:, 1].min() > 0.25 * WIDTH
    assert status[:, 1].min() < 0.05 * WIDTH
    rest = diff[(diff[:, 0] >= HEIGHT / 4) & (diff[:, 0] <= HEIGHT / 2)]
    assert len(rest) == 0, (rest.min(axis=0), rest.max(axis=0))
    assert len(legend) + len(status) == len(diff), "pixels changed outside the legend and the status line"


def test_a_larger_force_scale_lengthens_the_arrows_and_the_legend_bar(cli, tmp_path):
    small = snapshot(cli, tmp_path, "--force-scale", "0.001", "--no-text")
    large = snapshot(cli, tmp_path, "--force-scale", "0.003", "--no-text")
    assert len(changed(small, large)) > 200  # the arrows
    small_legend = snapshot(cli, tmp_path, "--force-scale", "0.001")
    large_legend = snapshot(cli, tmp_path, "--force-scale", "0.003")
    corner = (slice(HEIGHT // 2, HEIGHT), slice(WIDTH // 2, WIDTH))
    assert np.any(small_legend[corner] != large_legend[corner])
