"""`biomorph sweep` over two generator parameters of the default hand, the object's mass (the load)
and the pads' friction coefficient: a separate `analyze` scan of the same generated hands says
where the grasp is feasible at the initial pose, and the sweep's verdicts agree on both sides of
that boundary. Also: the table holds every case (Parquet and CSV the same), the report its plots,
and a rerun runs nothing again."""

import json
import os
import subprocess
import sys

import pandas as pd
import pytest

MASSES = [0.1, 0.5, 1.0]       # kg; the default ball is 0.08 kg
FRICTIONS = [0.3, 0.9]         # the default pad is 0.9
STUDY = """duration = 0.2
[hand]
[[vary]]
name = "hand.m_object"
values = %s
[[vary]]
name = "hand.tip_friction"
values = %s
""" % (MASSES, FRICTIONS)


def analyze(cli, tmp_path, mass, friction):
    """(feasible, smallest margin) of `biomorph analyze --json` on the generated hand."""
    model = tmp_path / ("scan_%g_%g.xml" % (mass, friction))
    subprocess.run([sys.executable, "-m", "biomorph.make_hand", "--set", "m_object=%r" % mass,
                    "--set", "tip_friction=%r" % friction, "--out", str(model)], check=True)
    done = subprocess.run([cli, "analyze", str(model), "--json"], capture_output=True, text=True)
    result = json.loads(done.stdout)
    assert done.returncode == (0 if result["feasible"] else 1)
    return result["feasible"], result["smallest_margin"]["value"]


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    cli = os.environ["BIOMORPH_CLI"]
    tmp = tmp_path_factory.mktemp("boundary")
    (tmp / "study.toml").write_text(STUDY)
    done = subprocess.run([cli, "sweep", str(tmp / "study.toml"), "--out", str(tmp / "out"), "--workers", "2"],
                          capture_output=True, text=True)
    return cli, tmp, done


def test_the_sweeps_verdicts_match_the_analyze_scan_on_both_sides(swept):
    cli, tmp, done = swept
    assert done.returncode == 1, done.stderr   # some cases fail
    table = pd.read_parquet(tmp / "out" / "table.parquet")
    assert len(table) == len(MASSES) * len(FRICTIONS)
    sides = set()
    for _, r in table.iterrows():
        feasible, margin = analyze(cli, tmp, r["hand.m_object"], r["hand.tip_friction"])
        assert abs(margin) > 0.03, "a grid point on the boundary proves nothing"
        sides.add(feasible)
        assert (r["verdict"] == "pass") == feasible, (r["hand.m_object"], r["hand.tip_friction"], margin)
        if not feasible:   # the plant starts at the infeasible request: the bound fails at once
            assert r["first_check"] == "contact_bound" and r["first_time"] == 0.0
            assert r["contact_margin"] < 0
        else:
            assert r["contact_margin"] > 0 and r["failed_checks"] == ""
    assert sides == {True, False}


def test_the_table_is_written_twice_alike_and_the_report_has_its_plots(swept):
    _, tmp, _ = swept
    out = tmp / "out"
    parquet, csv = pd.read_parquet(out / "table.parquet"), pd.read_csv(out / "table.csv", keep_default_na=False)
    assert list(parquet["case_id"]) == list(csv["case_id"])
    assert list(parquet["verdict"]) == list(csv["verdict"])
    assert parquet["hand.m_object"].tolist() == csv["hand.m_object"].tolist()
    for name in ("margin_hand_m_object.png", "margin_hand_tip_friction.png", "pass_fail_map.png", "report.md"):
        assert (out / "report" / name).stat().st_size > 0
    for case_dir in parquet["case_dir"]:
        assert json.loads((out / case_dir / "case.json").read_text())["exit_code"] in (0, 1)


def test_a_rerun_runs_no_case_again(swept):
    cli, tmp, _ = swept
    before = {p: p.stat().st_mtime_ns for p in (tmp / "out" / "cases").glob("*/summary.json")}
    again = subprocess.run([cli, "sweep", str(tmp / "study.toml"), "--out", str(tmp / "out")],
                           capture_output=True, text=True)
    assert again.returncode == 1
    assert "6 finished before, 0 to run" in again.stderr
    assert before == {p: p.stat().st_mtime_ns for p in (tmp / "out" / "cases").glob("*/summary.json")}


def test_a_bad_study_through_the_program_is_one_line_and_exit_code_2(cli, tmp_path):
    (tmp_path / "bad.toml").write_text('model = "nowhere.xml"\n')
    done = subprocess.run([cli, "sweep", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "out")],
                          capture_output=True, text=True)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "bad.toml" in lines[0] and "nowhere.xml" in lines[0], done.stderr
    assert not (tmp_path / "out" / "cases").exists() or not any((tmp_path / "out" / "cases").iterdir())


def test_the_programs_sweep_passes_every_argument_on_its_help_too(cli):
    done = subprocess.run([cli, "sweep", "--help"], capture_output=True, text=True, env=dict(
        os.environ, PYTHONPATH=""))   # the program puts the build's package on the path itself
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage: biomorph sweep") and "--ray ADDRESS" in done.stdout
