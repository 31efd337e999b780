"""import biomorph refuses a mujoco package of another version than the one it was built against,
before it loads its library, with a message naming both versions."""

import os
import subprocess
import sys

import mujoco

import biomorph


def test_the_build_matches_the_running_mujoco():
    assert biomorph.MUJOCO_VERSION == mujoco.__version__
    assert biomorph.plugins_registered()


def test_another_mujoco_version_is_refused_naming_both(tmp_path):
    fake = tmp_path / "mujoco"
    fake.mkdir()
    (fake / "__init__.py").write_text('__version__ = "3.2.7"\n')
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]))
    result = subprocess.run([sys.executable, "-c", "import biomorph"], env=env, capture_output=True, text=True)
    assert result.returncode != 0
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith("ImportError:")
    assert "3.2.7" in last and biomorph.MUJOCO_VERSION in last
