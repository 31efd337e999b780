"""A random study with a seed reproduces bit for bit (its parameter columns and verdicts), and the
same study gives the same table on local processes and on a local Ray cluster (one Ray session for
the module), timings aside. The random draws span a pass/fail boundary: the first pad's f_max below
and above its preloaded force at the initial pose."""

import pandas as pd
import pytest

from biomorph import sweep

ray = pytest.importorskip("ray")

STUDY = """model = "%s"
duration = 0.2
seed = 20261220
samples = 4
[[vary]]
name = "f1_tip.fmax"
random = { from = 1.0, to = 12.0 }
[[vary]]
name = "controller.kp"
random = { from = 400.0, to = 1600.0, scale = "log" }
"""
TIMINGS = ["wall_seconds", "real_time_factor"]


@pytest.fixture(scope="module")
def study_file(tmp_path_factory):
    from conftest import HAND
    path = tmp_path_factory.mktemp("study") / "random.toml"
    path.write_text(STUDY % HAND)
    return path


@pytest.fixture(scope="module")
def local(study_file, tmp_path_factory):
    return sweep(study_file, out=tmp_path_factory.mktemp("local"), workers=2, progress=False, report=False)


@pytest.fixture(scope="module")
def ray_session():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def test_a_seeded_random_study_reproduces_bit_for_bit(study_file, local, tmp_path):
    again = sweep(study_file, out=tmp_path, workers=1, progress=False, report=False)
    columns = ["case_id", "f1_tip.fmax", "controller.kp", "verdict", "exit_code"]
    pd.testing.assert_frame_equal(local[columns], again[columns], check_exact=True)
    assert local["f1_tip.fmax"].map(float.hex).tolist() == again["f1_tip.fmax"].map(float.hex).tolist()
    # the draws span the boundary: the default pad carries ~4-5 N at rest
    assert set(local["verdict"]) == {"pass", "fail"}
    assert (local["f1_tip.fmax"] >= 1.0).all() and (local["f1_tip.fmax"] <= 12.0).all()


def test_the_same_study_on_ray_gives_the_same_table(study_file, local, ray_session, tmp_path):
    on_ray = sweep(study_file, out=tmp_path, ray_address="local", progress=False, report=False)
    assert (tmp_path / "table.parquet").exists()
    pd.testing.assert_frame_equal(local.drop(columns=TIMINGS), on_ray.drop(columns=TIMINGS), check_exact=True)
