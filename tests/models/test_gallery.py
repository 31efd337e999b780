"""The gallery (models/gallery, python -m biomorph.make_hand --gallery): each model holds what its
variant says (read from the compiled model, not from the generator), its force distribution at the
initial pose keeps every bound (`biomorph analyze --json`), and a short closed loop with a small
lift and turn passes `biomorph simulate`'s verdict with tight tracking tolerances."""

import json
import math
import os
import pathlib
import subprocess

import mujoco
import pytest

import biomorph
from biomorph.make_hand import GALLERY

MODEL_DIR = pathlib.Path(os.environ.get("BIOMORPH_MODEL_DIR", pathlib.Path(__file__).parents[2] / "models"))
GALLERY_DIR = MODEL_DIR / "gallery"
# What each model must contain: fingers, the object's MuJoCo geom type, size (geom_size) and mass.
G = mujoco.mjtGeom
EXPECTED = {
    "hand2": (2, G.mjGEOM_SPHERE, [0.028], 0.08),
    "hand4": (4, G.mjGEOM_SPHERE, [0.028], 0.08),
    "ellipsoid": (3, G.mjGEOM_ELLIPSOID, [0.028, 0.028, 0.034], 0.08),
    "cylinder": (3, G.mjGEOM_CYLINDER, [0.026, 0.03], 0.08),
}
# The closed loop: 1.5 s (hold 0.2 s, then a 1 s minimum-jerk lift of 3 mm and turn of 5 deg, then
# hold). Measured worst tracking errors 0.11-0.31 mm (hand2 the largest) and 0.16-0.54 deg: bounds
# 1.6x and 1.9x above the largest.
DURATION = 1.5
MAX_POSITION_ERROR = 0.5e-3   # m
MAX_ORIENTATION_ERROR = 1.0   # deg


def _cli():
    cli = os.environ.get("BIOMORPH_CLI")
    if not cli:
        pytest.fail("BIOMORPH_CLI is not set (run the tests through ctest)")
    return cli


def test_the_gallery_is_the_expected_set_of_models():
    assert set(EXPECTED) == set(GALLERY) == {p.stem for p in GALLERY_DIR.glob("*.xml")}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_each_model_holds_what_its_variant_says(name):
    fingers, geom_type, size, mass = EXPECTED[name]
    model = biomorph.load_model(GALLERY_DIR / (name + ".xml"))
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, i) for i in range(model.nbody)]
    assert sorted(n for n in names if n.endswith("_distal")) == ["f%d_distal" % (k + 1) for k in range(fingers)]
    plant = biomorph.Plant(model)
    assert plant.num_contacts == 4 * fingers     # mcp, pip, dip, tip per finger
    assert plant.num_tendons == 8 * fingers == model.nu == model.ntendon
    assert model.nv == 6 * (3 * fingers + 1)     # three free bones per finger and the object
    tips = [c for c in plant.contact_names if c.endswith("_tip")]
    assert len(tips) == fingers
    obj = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == obj]
    assert len(geoms) == 1
    assert model.geom_type[geoms[0]] == geom_type
    assert list(model.geom_size[geoms[0]][:len(size)]) == pytest.approx(size, abs=1e-12)
    assert model.body_mass[obj] == pytest.approx(mass, abs=1e-12)
    # The fingers evenly spaced about the object, which sits on the hand axis.
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    centre = data.body("object").xpos
    azimuths = sorted(math.degrees(math.atan2(*(data.body("f%d_metacarpal" % (k + 1)).xpos - centre)[1::-1])) % 360
                      for k in range(fingers))
    gaps = [(azimuths[(k + 1) % fingers] - azimuths[k]) % 360 for k in range(fingers)]
    assert gaps == pytest.approx([360.0 / fingers] * fingers, abs=1e-6)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_analyze_finds_every_bound_kept_at_the_initial_pose(name):
    result = subprocess.run([_cli(), "analyze", str(GALLERY_DIR / (name + ".xml")), "--json"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["feasible"] and report["verdict"] == "feasible"
    assert report["optimizer"]["status"] == "converged"
    assert report["optimizer"]["smallest_margin"] > 0
    for c in report["contacts"]:
        margins = [c["margin_normal"], c["margin_friction"]] + ([c["margin_module"]] if c["margin_module"] else [])
        assert min(margins) > 0, c["name"]
    for t in report["tendons"]:
        margins = [t["margin_lower"]] + ([t["margin_upper"]] if t["margin_upper"] is not None else [])
        assert min(margins) > 0, t["name"]


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_a_short_closed_loop_passes_its_verdict_with_tight_tracking(name, tmp_path):
    """`biomorph simulate`'s verdict with the tracking tolerances set to the bounds above: every
    plant bound held at every step, no separation, tracking within 0.5 mm / 1 deg."""
    result = subprocess.run([_cli(), "simulate", str(GALLERY_DIR / (name + ".xml")), "--duration", str(DURATION),
                             "--video", "none", "--no-plots", "--quiet", "--out", str(tmp_path),
                             "--set", "controller.max_position_error=%g" % MAX_POSITION_ERROR,
                             "--set", "controller.max_orientation_error_deg=%g" % MAX_ORIENTATION_ERROR],
                            capture_output=True, text=True)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert result.returncode == 0, result.stdout + result.stderr
    assert summary["verdict"] == "pass" and summary["failures"] == []
    # One update per step (the generator's rate), the first command one period late.
    assert summary["control"]["successful"] == summary["control"]["updates"] >= round(DURATION / summary["timestep"]) - 1
    assert summary["margins"]["separated_steps"] == 0
    assert summary["tracking"]["peak_position_error"] < MAX_POSITION_ERROR
    # The lift and the turn were made: the object ends at the reference's end (the log's last row).
    with open(tmp_path / "log.csv") as fh:
        header = fh.readline().strip().split(",")
        last = fh.readlines()[-1].strip().split(",")
    row = dict(zip(header, map(float, last)))
    assert row["pz"] == pytest.approx(0.1 + 0.003, abs=MAX_POSITION_ERROR)
    assert row["ref_pz"] == pytest.approx(0.1 + 0.003, abs=1e-9)
