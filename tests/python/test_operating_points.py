"""The default hand's whole manipulation (3.5 s: hold, a 2.5 s lift of 5 mm and turn of 10 deg, hold)
at the operating points README.md's "Other timesteps and rates" states, other than the main job's:
every plant bound held at every step, no separation, every update successful and the tracking
within bounds about 1.6x above the measured peaks."""

import json
import subprocess

import pytest

from biomorph import make_hand

DURATION = 3.5

# (generator overrides or None for models/hand3.xml, controller --set overrides, bounds on the peak
# position (m) and orientation (deg) errors, measured peaks in the comment).
CASES = {
    # The default hand until 2026-12-24: dt = 1 ms, one update per step at 1 kHz, kp = 1600 / s^2,
    # kv = 80 / s: measured 0.156 mm / 0.511 deg (the main job at dt = 2 ms: 0.152 mm / 0.497 deg).
    "the_hand_at_1_ms_and_1_kHz_with_kp_1600_tracks_as_the_main_job": (
        {"dt": 0.001, "rate": 1000.0, "kp": 1600.0, "kv": 80.0}, [], 0.25e-3, 0.82),
    # The pipelined loop's command held over two physics steps: measured 0.199 mm / 0.626 deg.
    # (At 167 Hz and below this loop diverges: README.md, "Other timesteps and rates".)
    "the_pipelined_loop_at_250_Hz_on_the_default_hand_holds_every_bound": (
        None, ["controller.rate=250"], 0.32e-3, 1.0),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_whole_manipulation_holds_every_bound(name, tmp_path, cli, hand_path):
    overrides, settings, max_position, max_orientation_deg = CASES[name]
    if overrides is None:
        model = hand_path
    else:
        xml, _ = make_hand.generate(overrides)
        model = tmp_path / "hand.xml"
        model.write_text(xml)
    command = [cli, "simulate", str(model), "--duration", str(DURATION), "--video", "none", "--no-plots",
               "--quiet", "--out", str(tmp_path / "out"),
               "--set", "controller.max_position_error=%g" % max_position,
               "--set", "controller.max_orientation_error_deg=%g" % max_orientation_deg]
    for s in settings:
        command += ["--set", s]
    result = subprocess.run(command, capture_output=True, text=True)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert result.returncode == 0, result.stdout + result.stderr
    assert summary["verdict"] == "pass" and summary["failures"] == [] and summary["warnings"] == []
    assert summary["control"]["successful"] == summary["control"]["updates"] > 0
    assert summary["margins"]["separated_steps"] == 0
    assert summary["margins"]["contact"]["value"] > 0 and summary["margins"]["tendon"]["value"] > 0
    assert summary["tracking"]["peak_position_error"] < max_position
    # The move was made: the run spans the whole manipulation and ends near the reference's end.
    assert summary["duration"] == pytest.approx(DURATION, abs=summary["timestep"])
    assert summary["tracking"]["final_position_error"] < max_position
