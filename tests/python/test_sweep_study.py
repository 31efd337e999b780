"""A study file expands to the cases it describes (biomorph.study): products of lists and grids in
order, grids by their closed forms, seeded draws that repeat and stay in range, stable case ids,
and one-line errors naming the file, the table, the key and the value. No case is run here."""

import math

import numpy as np
import pytest

from biomorph import study


def parse(text, tmp_path, model=True):
    path = tmp_path / "study.toml"
    if model:
        (tmp_path / "m.xml").write_text("<mujoco/>\n")
        text = 'model = "m.xml"\n' + text
    path.write_text(text)
    return study.load(path)


def test_lists_and_grids_form_a_product_with_the_last_varying_fastest(tmp_path):
    s = parse('[[vary]]\nname = "a.x"\nvalues = [1, 2]\n'
              '[[vary]]\nname = "controller.kp"\ngrid = { from = 100, to = 400, count = 4 }\n', tmp_path)
    cases = s.cases()
    assert [tuple(c.params.values()) for c in cases] == [(a, k) for a in (1, 2) for k in (100, 200, 300, 400)]
    assert cases[1].overrides == ("a.x=1", "controller.kp=200")
    assert len({c.case_id for c in cases}) == 8


def test_a_log_grid_is_geometric_between_its_ends(tmp_path):
    s = parse('[[vary]]\nname = "f1_tip.friction"\ngrid = { from = 0.1, to = 10.0, count = 5, scale = "log" }\n',
              tmp_path)
    values = [c.params["f1_tip.friction"] for c in s.cases()]
    assert values[0] == pytest.approx(0.1) and values[-1] == pytest.approx(10.0)
    ratios = np.array(values[1:]) / np.array(values[:-1])
    assert np.allclose(ratios, math.sqrt(10.0))


def test_random_draws_repeat_for_a_seed_stay_in_range_and_change_with_the_seed(tmp_path):
    text = ('samples = 50\nseed = %d\n[[vary]]\nname = "controller.kp"\nrandom = { from = 100.0, to = 1000.0, '
            'scale = "log" }\n[[vary]]\nname = "controller.delay"\nrandom = { choice = ["none", "period"] }\n'
            '[[vary]]\nname = "f1_tip.fmax"\nvalues = [8, 9]\n')
    first = [c.params for c in parse(text % 3, tmp_path).cases()]
    again = [c.params for c in parse(text % 3, tmp_path).cases()]
    other = [c.params for c in parse(text % 4, tmp_path).cases()]
    assert first == again and first != other
    assert len(first) == 100   # 2 listed values x 50 draws
    kp = np.array([p["controller.kp"] for p in first])
    assert kp.min() >= 100.0 and kp.max() <= 1000.0
    assert {p["controller.delay"] for p in first} == {"none", "period"}
    # every listed value runs with the same draws
    assert [p["controller.kp"] for p in first[:50]] == [p["controller.kp"] for p in first[50:]]


def test_a_case_keeps_its_id_and_the_id_follows_the_model_and_the_overrides(tmp_path):
    text = 'duration = 0.2\n[[vary]]\nname = "controller.kp"\nvalues = [400, 900]\n'
    ids = [c.case_id for c in parse(text, tmp_path).cases()]
    assert ids == [c.case_id for c in parse(text, tmp_path).cases()]
    assert ids != [c.case_id for c in parse(text.replace("0.2", "0.3"), tmp_path).cases()]
    (tmp_path / "m.xml").write_text("<mujoco model='other'/>\n")
    changed = study.parse(study.tomllib.loads('model = "m.xml"\n' + text), "s", str(tmp_path)).cases()
    assert ids != [c.case_id for c in changed]


def test_checks_fixed_overrides_and_waypoints_become_controller_overrides(tmp_path):
    s = parse('[set]\n"controller.delay" = "none"\n[checks]\nmax_position_error = 0.002\n'
              '[trajectory]\nwaypoints = "0.05,0,0,0,0,0,0; 0.3,0,0,{lift},0,0,{turn}"\nturn = 5\n'
              '[[vary]]\nname = "trajectory.lift"\nvalues = [0.001, 0.003]\n', tmp_path)
    assert s.cases()[1].overrides == ("controller.delay=none", "controller.max_position_error=0.002",
                                      "controller.waypoints=0.05,0,0,0,0,0,0;0.3,0,0,0.003,0,0,5")


def test_generator_parameters_fill_the_hand_of_each_case(tmp_path):
    s = parse('[hand]\nfingers = 4\n[[vary]]\nname = "hand.m_object"\nvalues = [0.1, 0.2]\n', tmp_path, model=False)
    assert [c.hand for c in s.cases()] == [{"fingers": 4, "m_object": 0.1}, {"fingers": 4, "m_object": 0.2}]
    assert all(c.overrides == () for c in s.cases())


BAD = [
    ("an unknown top-level key", 'model = "m.xml"\nduraton = 1\n', "top level: duraton"),
    ("no model and no hand", "duration = 1\n", "model"),
    ("a missing model file", 'model = "nope.xml"\n', "nope.xml"),
    ("a negative duration", 'model = "m.xml"\nduration = -1\n', "duration = -1"),
    ("a parameter without a dot", 'model = "m.xml"\n[[vary]]\nname = "kp"\nvalues = [1]\n', 'name = "kp"'),
    ("an unknown generator parameter", '[hand]\n[[vary]]\nname = "hand.fingerz"\nvalues = [3]\n', "hand.fingerz"),
    ("a bad fixed generator value", "[hand]\nfingers = 9\n", "fingers"),
    ("a grid without a count", 'model = "m.xml"\n[[vary]]\nname = "a.b"\ngrid = { from = 1, to = 2 }\n', "grid"),
    ("a random parameter without samples",
     'model = "m.xml"\n[[vary]]\nname = "a.b"\nrandom = { from = 1.0, to = 2.0 }\n', "samples = 0"),
    ("an empty range", 'model = "m.xml"\nsamples = 2\n[[vary]]\nname = "a.b"\nrandom = { from = 2.0, to = 1.0 }\n',
     "from < to"),
    ("a value with a space", 'model = "m.xml"\n[[vary]]\nname = "a.b"\nvalues = ["x y"]\n', '"x y"'),
    ("values of two types", 'model = "m.xml"\n[[vary]]\nname = "a.b"\nvalues = [1, "x"]\n', "mixes number and text"),
    ("an unknown check", 'model = "m.xml"\n[checks]\nmax_speed = 1\n', "[checks] max_speed"),
    ("a placeholder without a value", 'model = "m.xml"\n[trajectory]\nwaypoints = "0,0,0,0,0,0,0;1,0,0,{z},0,0,0"\n',
     "z"),
    ("a parameter varied twice", 'model = "m.xml"\n[[vary]]\nname = "a.b"\nvalues = [1]\n[[vary]]\nname = "a.b"\n'
     'values = [2]\n', "twice"),
    ("not TOML", 'model = "m.xml\n', "not TOML"),
]


@pytest.mark.parametrize("what, text, named", BAD, ids=[b[0] for b in BAD])
def test_a_bad_study_is_one_line_naming_the_file_and_the_value(tmp_path, what, text, named):
    (tmp_path / "m.xml").write_text("<mujoco/>\n")
    path = tmp_path / "study.toml"
    path.write_text(text)
    with pytest.raises(study.StudyError) as error:
        study.load(path)
    message = str(error.value)
    assert "\n" not in message and str(path) in message and named in message, message
