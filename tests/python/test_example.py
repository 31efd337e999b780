"""The README's example script runs the manipulation and writes a plot that is not blank."""

import os
import pathlib
import subprocess
import sys

import matplotlib.image

EXAMPLE = pathlib.Path(os.environ.get("BIOMORPH_SOURCE_DIR", pathlib.Path(__file__).parents[2])) / "python" / \
    "examples" / "manipulation.py"


def test_the_example_plots_the_friction_margins(tmp_path, hand_path):
    out = tmp_path / "margins.png"
    result = subprocess.run([sys.executable, str(EXAMPLE), "--model", str(hand_path), "--duration", "0.2",
                             "--out", str(out)], capture_output=True, text=True, check=True)
    assert "worst contact margin +" in result.stdout
    image = matplotlib.image.imread(str(out))
    assert image.shape[0] > 400 and image.shape[1] > 600
    # Lines drawn: many distinct colours, and far from a single background value.
    assert len({tuple(p) for p in image.reshape(-1, image.shape[2])[::7]}) > 50
    assert image[..., :3].std() > 0.05
