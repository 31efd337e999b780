"""What a case runs is what its row says: a waypoint placeholder reaches the controller's reference
(the case's own log shows the object's reference lifted by the varied amount; the base model is
copied with only its move keys removed), and a value the plugin refuses is a row with verdict
`error` and the plugin's message, not a lost case."""

import pandas as pd

from biomorph import sweep

LIFTS = [0.0005, 0.002]   # m


def test_waypoint_placeholders_and_bad_values_are_each_a_row(tmp_path, hand_path):
    spec = {"model": str(hand_path), "duration": 0.3,
            "trajectory": {"waypoints": "0.05,0,0,0,0,0,0;0.25,0,0,{lift},0,0,2"},
            "vary": [{"name": "trajectory.lift", "values": LIFTS},
                     {"name": "f1_tip.friction", "values": [0.9, -1.0]}]}
    table = sweep(spec, out=tmp_path / "out", workers=2, progress=False)
    assert len(table) == 4
    good = table[table["f1_tip.friction"] == 0.9]
    assert (good["verdict"] == "pass").all()
    for _, r in good.iterrows():
        log = pd.read_csv(tmp_path / "out" / r["case_dir"] / "log.csv")
        lifted = log["ref_pz"].iloc[-1] - log["ref_pz"].iloc[0]
        assert abs(lifted - r["trajectory.lift"]) < 1e-9
    bad = table[table["f1_tip.friction"] == -1.0]
    assert (bad["verdict"] == "error").all() and (bad["exit_code"] == 2).all()
    assert bad["error"].str.contains("f1_tip").all() and bad["error"].str.contains("friction").all()
    # the derived base model differs from the file in the controller's text alone
    derived = next((tmp_path / "out" / "models").glob("waypoints-*.xml")).read_text().splitlines()
    original = hand_path.read_text().splitlines()
    changed = [(a, b) for a, b in zip(original, derived) if a != b]
    assert len(derived) == len(original) and len(changed) == 1
    assert "biomorph:controller" in changed[0][1] and "start=" not in changed[0][1]
    assert (tmp_path / "out" / "report" / "margin_trajectory_lift.png").exists()
