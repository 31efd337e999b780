"""A sweep stopped midway, by SIGTERM to its process or SIGKILL to its whole process group, and run
again with the same --out completes its study with every case once in the table: no case that had
finished is run again, and only the cases in flight at the stop (at most one per worker) run twice.
Every simulate invocation is counted by a marker file that a wrapper of the CLI leaves."""

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

WORKERS = 2
KPS = [400, 500, 600, 700, 800, 900, 1000, 1100]
STUDY = 'model = "%s"\nduration = 0.2\n[[vary]]\nname = "controller.kp"\nvalues = %s\n'


def wrapper(tmp_path, cli):
    """A biomorph that leaves MARKS/<case id>.<pid> and then is the real one."""
    marks = tmp_path / "marks"
    marks.mkdir()
    script = tmp_path / "biomorph"
    script.write_text('#!/bin/sh\nprev=""\nfor a in "$@"; do [ "$prev" = "--out" ] && out="$a"; prev="$a"; done\n'
                      ': > "%s/$(basename "$out").$$"\nexec "%s" "$@"\n' % (marks, cli))
    script.chmod(0o755)
    return script, marks


def started(marks):
    counts = {}
    for p in marks.iterdir():
        case = p.name.split(".")[0]
        counts[case] = counts.get(case, 0) + 1
    return counts


def finished(out):
    return {p.parent.name for p in (out / "cases").glob("*/case.json")}


@pytest.mark.parametrize("stop", ["SIGTERM to the sweep", "SIGKILL to its process group"])
def test_a_stopped_sweep_resumes_with_no_case_lost_or_run_twice(tmp_path, hand_path, cli, stop):
    (tmp_path / "study.toml").write_text(STUDY % (hand_path, KPS))
    script, marks = wrapper(tmp_path, cli)
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "biomorph.sweep", str(tmp_path / "study.toml"), "--out", str(out),
            "--workers", str(WORKERS), "--biomorph", str(script), "--no-report"]
    sweep = subprocess.Popen(argv, start_new_session=True, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while len(finished(out)) < 2 and sweep.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert sweep.poll() is None, "the sweep ended before it was stopped: %s" % sweep.stderr.read()
    if stop.startswith("SIGTERM"):
        sweep.send_signal(signal.SIGTERM)
        assert sweep.wait(timeout=60) == 130
        assert "interrupted" in sweep.stderr.read()
    else:
        os.killpg(sweep.pid, signal.SIGKILL)
        sweep.wait(timeout=60)
    # nothing of the stopped sweep runs on: its process group empties
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        try:
            os.killpg(sweep.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.05)
    else:
        pytest.fail("processes of the stopped sweep are still running")
    done_before, started_before = finished(out), started(marks)
    assert 2 <= len(done_before) < len(KPS)
    in_flight = set(started_before) - done_before
    assert len(in_flight) <= WORKERS
    if stop.startswith("SIGTERM"):   # the stopped sweep wrote the table of what it had finished
        assert len(pd.read_parquet(out / "table.parquet")) == len(done_before)

    again = subprocess.run(argv, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    counts = started(marks)
    table = pd.read_parquet(out / "table.parquet")
    assert sorted(table["controller.kp"]) == KPS and (table["verdict"] == "pass").all()
    assert set(counts) == set(table["case_id"]) == finished(out)
    for case in done_before:
        assert counts[case] == 1, "a finished case ran again"
    assert sum(counts.values()) == len(KPS) + len(in_flight)
    for case in table["case_id"]:
        assert json.loads((out / "cases" / case / "case.json").read_text())["case_id"] == case
