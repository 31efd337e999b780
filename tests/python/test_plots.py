"""scripts/plot_log.py on a short real log of the default hand and on a synthetic log of a failed
two-finger run: every figure is a PNG of its stated size with something drawn, each contact and
tendon has its own bound lines at the sidecar's values and inside the panel's y-range, a zero
reference is not drawn, displacement and rotation are measured from the start pose, and a diverging
tail is clipped while the bounds stay in view."""

import importlib.util
import json
import math
import os
import pathlib
import subprocess
import sys

import matplotlib.image
import numpy as np
import pytest

from conftest import HAND

SOURCE = pathlib.Path(os.environ.get("BIOMORPH_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
_spec = importlib.util.spec_from_file_location("plot_log", SOURCE / "scripts" / "plot_log.py")
plot_log = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(plot_log)

DPI = 110
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def expected_size(figure, fingers):
    """(width, height) in pixels as the script's docstring lays the figures out at 110 dpi: the two
    tracking figures fixed, the per-finger figures 4.2 in wide per finger (at least 7 in)."""
    width = max(7.0, 4.2 * fingers)
    inches = {"tracking_error.png": (7, 5), "object_trajectory.png": (10, 6.5), "tensions.png": (width, 4.2 + 0.6),
              "contact_forces.png": (width, 3 * 2.8 + 0.6), "margins.png": (width, 2 * 2.8 + 0.6)}[figure]
    return round(inches[0] * DPI), round(inches[1] * DPI)


def check_image(path, figure, fingers):
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    image = matplotlib.image.imread(str(path))
    assert (image.shape[1], image.shape[0]) == expected_size(figure, fingers)
    rgb = image[..., :3]
    assert rgb.std() > 0.05, "blank page"
    # curves in colour, not only black axes on white
    coloured = (rgb.max(axis=2) - rgb.min(axis=2)) > 0.25
    assert coloured.mean() > 1e-3


def panels_with(figures, figure, text):
    return [p for p in figures[figure]["panels"] if text in p["title"]]


def check_bounds_drawn(figures, info):
    """Every contact's f_min / f_max and every tendon's t_min / t_max from the sidecar is a line at its
    value in a panel whose y-range holds it; infinite (null) bounds have no line."""
    drawn = {}
    for figure in ("contact_forces.png", "tensions.png"):
        for panel in figures[figure]["panels"]:
            for gid, y in panel["bounds"].items():
                lo, hi = panel["ylim"]
                assert lo <= y <= hi, f"{figure} {panel['title']}: {gid} = {y} outside the y-range {panel['ylim']}"
                drawn[gid] = y
    for kind, lo_key, hi_key in (("contacts", "fmin", "fmax"), ("tendons", "tmin", "tmax")):
        for b in info["bounds"][kind]:
            for key in (lo_key, hi_key):
                gid = f"bound:{b['name']}:{key}"
                if b[key] is None:
                    assert gid not in drawn
                else:
                    assert drawn[gid] == pytest.approx(b[key]), gid
    return drawn


@pytest.fixture(scope="module")
def real_run(tmp_path_factory):
    cli = os.environ.get("BIOMORPH_CLI")
    if not cli:
        pytest.fail("BIOMORPH_CLI is not set (run the tests through ctest)")
    out = tmp_path_factory.mktemp("real")
    subprocess.run([cli, "simulate", str(HAND), "--duration", "0.3", "--video", "none", "--no-plots", "--quiet",
                    "--out", str(out)], check=True, capture_output=True)
    figures = plot_log.make_plots(str(out / "log.csv"), str(out / "plots"))
    return figures, json.loads((out / "log.json").read_text())


def test_a_short_run_of_the_default_hand_plots_every_figure_per_finger(real_run):
    figures, info = real_run
    names = [b["name"] for b in info["bounds"]["contacts"] + info["bounds"]["tendons"]]
    fingers = sorted({n.split("_")[0] for n in names})
    assert sorted(figures) == sorted(["tracking_error.png", "object_trajectory.png", "tensions.png",
                                      "contact_forces.png", "margins.png"])
    for figure, entry in figures.items():
        check_image(pathlib.Path(entry["path"]), figure, len(fingers))
    # one panel per finger, titled by it, each with that finger's members as its curves
    tension_panels = figures["tensions.png"]["panels"]
    assert [p["title"].split(":")[0] for p in tension_panels] == fingers
    for panel in tension_panels:
        finger = panel["title"].split(":")[0]
        members = [b["name"] for b in info["bounds"]["tendons"] if b["name"].startswith(finger + "_")]
        assert sorted(panel["curves"]) == sorted(m[len(finger) + 1:] for m in members)


def test_each_finger_has_its_own_colours_and_keeps_them_in_every_figure(real_run):
    figures, _ = real_run
    tensions = {p["title"].split(":")[0]: p["colours"] for p in figures["tensions.png"]["panels"]}
    tendon_margins = {p["title"].split(":")[0]: p["colours"] for p in figures["margins.png"]["panels"]
                      if "tendons" in p["title"]}
    assert tensions == tendon_margins
    # no colour is shared between fingers
    seen = {}
    for finger, colours in tensions.items():
        for colour in colours.values():
            assert seen.setdefault(colour, finger) == finger


def test_a_short_run_draws_each_contacts_own_bounds_at_the_sidecars_values(real_run):
    figures, info = real_run
    drawn = check_bounds_drawn(figures, info)
    # the hand's tips and joints have different bounds, and each is drawn at its own
    assert len({v for k, v in drawn.items() if k.endswith(":fmax")}) >= 2


def test_the_margins_are_in_newtons_and_agree_with_the_logs_columns(real_run, tmp_path):
    figures, info = real_run
    header, columns = plot_log.read_log(str(pathlib.Path(figures["margins.png"]["path"]).parents[1] / "log.csv"))
    tb = {b["name"]: b for b in info["bounds"]["tendons"]}
    for panel in figures["margins.png"]["panels"]:
        assert panel["bounds"]["bound:zero"] == 0.0
        lo, hi = panel["ylim"]
        assert lo < 0.0 < hi
        finger = panel["title"].split(":")[0]
        for short, y in panel["curves"].items():
            name = f"{finger}_{short}"
            if "tendons" in panel["title"]:
                t = columns["tension:" + name]
                upper = math.inf if tb[name]["tmax"] is None else tb[name]["tmax"]
                expected = np.minimum(t - tb[name]["tmin"], upper - t)
            else:
                expected = np.min([columns[f"margin_{k}:{name}"] for k in ("normal", "friction", "module")], axis=0)
            np.testing.assert_allclose(y, expected)


# --- a synthetic failed run ----------------------------------------------------------------------

FINGERS = ("thumb", "index")


def synthetic_log(folder, rows=400, fail_at=300):
    """Two fingers, two contacts and three tendons each; rows 0 and 1 have a zero reference (as before
    the controller's first update); the reference lifts the object 5 mm while turning it 30 deg about
    z; from row `fail_at` the object falls 100 mm and the forces diverge to 1e5 N."""
    t = np.arange(rows) * 1e-2
    s = np.clip(t / t[fail_at - 1], 0, 1)
    p0 = np.array([0.01, -0.02, 0.1])
    lift = np.stack([0 * s, 0 * s, 0.005 * s], axis=1)
    angle = np.radians(30.0) * s
    q_ref = np.stack([np.cos(angle / 2), 0 * s, 0 * s, np.sin(angle / 2)], axis=1)
    p_ref = p0 + lift
    p = p_ref.copy()
    q = q_ref.copy()
    fall = np.clip((np.arange(rows) - fail_at) / (rows - fail_at - 1), 0, 1)
    p[:, 2] -= 0.1 * fall
    p_ref[:2] = 0.0
    q_ref[:2] = 0.0
    error_mm = 1e3 * np.linalg.norm(p - p_ref, axis=1)  # 100 mm in the first rows, as the controller logged it
    error_deg = np.zeros(rows)
    diverge = 1.0 + 1e5 * fall ** 3
    columns = {"time": t}
    for k, axis in enumerate("xyz"):
        columns["p" + axis] = p[:, k]
        columns["ref_p" + axis] = p_ref[:, k]
    for k, axis in enumerate("wxyz"):
        columns["q" + axis] = q[:, k]
        columns["ref_q" + axis] = q_ref[:, k]
    columns.update(position_error_mm=error_mm, orientation_error_deg=error_deg, iterations=np.full(rows, 3),
                   commanded_margin=np.full(rows, 0.5))
    bounds = {"contacts": [], "tendons": []}
    for f, finger in enumerate(FINGERS):
        for h, tendon in enumerate(("flexor", "extensor", "lateral")):
            name = f"{finger}_{tendon}"
            columns["tension:" + name] = (5.0 + h + f + np.sin(10 * t)) * diverge
            bounds["tendons"].append({"name": name, "tmin": 1.0 + h, "tmax": 30.0 + 5 * h})
        for j, contact in enumerate(("joint", "tip")):
            name = f"{finger}_{contact}"
            fmin, fmax = (0.5, 40.0) if contact == "joint" else (0.3, None)
            pn = (10.0 + j) * diverge
            pt = 0.1 * pn
            columns.update({f"pn:{name}": pn, f"pt:{name}": pt, f"spin:{name}": 0 * t,
                            f"margin_normal:{name}": pn - fmin, f"margin_friction:{name}": 0.8 * pn - pt,
                            f"margin_module:{name}": (fmax or math.inf) - np.hypot(pn, pt)})
            bounds["contacts"].append({"name": name, "fmin": fmin, "fmax": fmax, "friction": 0.8})
    header = list(columns)
    with open(folder / "log.csv", "w") as f:
        f.write(",".join(header) + "\n")
        for r in range(rows):
            f.write(",".join("%.9g" % columns[h][r] for h in header) + "\n")
    (folder / "log.json").write_text(json.dumps({"bounds": bounds, "rows": rows}))
    return folder / "log.csv", fail_at


@pytest.fixture(scope="module")
def failed_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("failed")
    log, fail_at = synthetic_log(folder)
    figures = plot_log.make_plots(str(log), str(folder / "plots"))
    return figures, json.loads((folder / "log.json").read_text()), fail_at


def test_a_failed_run_still_shows_every_bound_and_clips_the_diverging_tail(failed_run):
    figures, info, _ = failed_run
    for figure, entry in figures.items():
        check_image(pathlib.Path(entry["path"]), figure, len(FINGERS))
    check_bounds_drawn(figures, info)
    # the tail reaches 1e5 N; the force and tension panels' ranges stay within a few hundred newtons
    for figure in ("tensions.png", "contact_forces.png"):
        for panel in figures[figure]["panels"]:
            assert panel["ylim"][1] < 1e3, (figure, panel["title"], panel["ylim"])
    # the fingers are the log's two name prefixes, in every per-finger figure
    for figure in ("tensions.png", "contact_forces.png", "margins.png"):
        assert sorted({p["title"].split(":")[0] for p in figures[figure]["panels"]}) == sorted(FINGERS)


def test_a_zero_reference_is_not_drawn_and_the_motion_is_measured_from_the_start_pose(failed_run):
    figures, _, fail_at = failed_run
    error = panels_with(figures, "tracking_error.png", "")[0]["curves"]["position error"]
    assert np.isnan(error[:2]).all() and np.isfinite(error[2:]).all()
    assert figures["tracking_error.png"]["panels"][0]["ylim"][1] < 50.0  # not the zero reference's 100 mm
    panels = figures["object_trajectory.png"]["panels"]
    by_label = {p["ylabel"]: p for p in panels}
    z = by_label["displacement z (mm)"]
    assert np.isnan(z["curves"]["reference"][:2]).all()
    # closed form: the reference lifts 5 mm and turns 30 deg about z, both from the start pose
    assert np.nanmax(z["curves"]["reference"]) == pytest.approx(5.0, abs=1e-4)
    assert z["curves"]["object"][fail_at - 1] == pytest.approx(5.0, abs=1e-4)
    rz = by_label["rotation z (deg)"]
    assert rz["curves"]["object"][fail_at - 1] == pytest.approx(30.0, abs=1e-5)
    assert np.nanmax(np.abs(by_label["rotation x (deg)"]["curves"]["object"])) < 1e-5
    # the 5 mm lift fills the view: the 100 mm fall is clipped, the reference's range is shown
    lo, hi = z["ylim"]
    assert lo <= 0.0 and hi >= 5.0 and hi - lo < 80.0
    assert np.nanmin(z["curves"]["object"]) == pytest.approx(-95.0, abs=1e-3)


@pytest.mark.parametrize("quaternion, position, is_pose", [
    ((1, 0, 0, 0), (0.0, 0.0, 0.1), True),
    ((0.5, 0.5, 0.5, 0.5), (0.01, 0.0, 0.0), True),
    ((0, 0, 0, 0), (0.0, 0.0, 0.1), False),    # zero quaternion
    ((1, 0, 0, 0), (0.0, 0.0, 0.0), False),    # zero position
    ((0.9, 0, 0, 0), (0.0, 0.0, 0.1), False),  # not a unit quaternion
    ((math.nan, 0, 0, 0), (0.0, 0.0, 0.1), False),
])
def test_a_reference_is_a_pose_only_with_a_unit_quaternion_and_a_nonzero_position(quaternion, position, is_pose):
    assert bool(plot_log.valid_pose(np.array([position]), np.array([quaternion]))[0]) == is_pose


@pytest.mark.parametrize("values, bounds, holds, clipped", [
    ([1.0, 2.0, 3.0], (0.5, 40.0), (0.5, 40.0), 0),          # the bounds are in view though the data are not near
    ([1.0] * 90 + [1e5] * 10, (0.3,), (0.3, 1.0), 10),       # the diverging tail is clipped
    ([-2.0, 5.0], (0.0,), (-2.0, 5.0), 0),                   # zero in view, all data shown
    ([20.0] * 20 + [80.0, 85.0], (0.0,), (0.0, 85.0), 0),    # beyond the window but inside the padding: shown
    ([math.nan, 1.0, math.inf], (-math.inf, 2.0), (1.0, 2.0), 0),  # non-finite samples and bounds ignored
])
def test_a_y_range_holds_the_bounds_and_clips_far_samples(values, bounds, holds, clipped):
    lo, hi, n = plot_log.y_range([np.array(values)], bounds)
    assert lo <= min(holds) and hi >= max(holds)
    assert n == clipped
    assert math.isfinite(lo) and math.isfinite(hi) and hi - lo < 1e3


def test_a_y_range_is_at_least_its_floor_wide_so_noise_stays_flat():
    noise = 1e-10 * np.sin(np.arange(100))
    lo, hi, n = plot_log.y_range([noise], (0.0,), floor=1.0)
    assert hi - lo >= 1.0 and lo < 0 < hi and n == 0


@pytest.mark.parametrize("text, message", [
    ("time,px\n", "no time column or no rows"),
    ("time,px\n0,1\n0.1\n", "line 3 has 1 fields, the header 2"),
    ("time,px\n0,abc\n", "could not convert string to float"),
    ("", "StopIteration"),
])
def test_a_bad_log_is_a_one_line_error_naming_the_file(tmp_path, text, message):
    log = tmp_path / "log.csv"
    log.write_text(text)
    result = subprocess.run([sys.executable, str(SOURCE / "scripts" / "plot_log.py"), str(log)], capture_output=True,
                            text=True)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and str(log) in lines[0] and message in lines[0], result.stderr
    assert not (tmp_path / "plots").exists() or not any((tmp_path / "plots").iterdir())


def test_without_a_sidecar_the_figures_are_drawn_without_bound_lines(tmp_path):
    log, _ = synthetic_log(tmp_path)
    (tmp_path / "log.json").unlink()
    figures = plot_log.make_plots(str(log), str(tmp_path / "plots"))
    assert len(figures) == 5
    for figure in ("tensions.png", "contact_forces.png"):
        assert all(set(p["bounds"]) <= {"bound:zero"} for p in figures[figure]["panels"])
