"""Shared fixtures of the Python package's tests: paths to the repository's models and to the
build's CLI and controller benchmark, given by CMake through the environment
(tests/python/CMakeLists.txt)."""

import os
import pathlib

import pytest

MODEL_DIR = pathlib.Path(os.environ.get("BIOMORPH_MODEL_DIR", pathlib.Path(__file__).parents[2] / "models"))
HAND = MODEL_DIR / "hand3.xml"


@pytest.fixture
def hand_path():
    return HAND


@pytest.fixture
def cli():
    path = os.environ.get("BIOMORPH_CLI")
    if not path:
        pytest.fail("BIOMORPH_CLI is not set (run the tests through ctest)")
    return path


@pytest.fixture
def bench_controller():
    path = os.environ.get("BIOMORPH_BENCH_CONTROLLER")
    if not path:
        pytest.skip("the benchmarks are not built (BIOMORPH_BUILD_BENCH=OFF)")
    return path
