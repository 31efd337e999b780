"""A design study: one TOML file naming a base hand, the parameters to vary and the checks, and the
list of cases it expands to (README.md, "Design studies").

    model = "../models/hand3.xml"        # the base model (relative to this file), or a [hand] table
    duration = 0.3                       # simulated seconds of every case
    seed = 1                             # the random samples' seed
    samples = 8                          # draws of the random parameters

    [set]                                # fixed --set overrides of every case
    "controller.delay" = "none"
    [checks]                             # the verdict's controller keys, fixed for every case
    max_position_error = 0.002
    [hand]                               # generator parameters (python -m biomorph.make_hand)
    fingers = 3
    [trajectory]                         # waypoints, {NAME} filled by trajectory.NAME parameters
    waypoints = "0.05,0,0,0,0,0,0;0.3,0,0,{lift},0,0,{turn}"
    lift = 0.002                         # a placeholder's value when it is not varied
    turn = 0

    [[vary]]
    name = "f1_mcp.fmax"                 # ELEMENT.KEY, hand.NAME or trajectory.NAME
    values = [20, 30, 40]                # a list ...
    [[vary]]
    name = "controller.kp"
    grid = { from = 400, to = 1600, count = 3, scale = "log" }   # ... a grid ...
    [[vary]]
    name = "hand.tip_friction"
    random = { from = 0.6, to = 1.2 }    # ... or `samples` random draws (scale, integer, choice)

The lists and grids form a Cartesian product (the last one varying fastest); the random parameters
are drawn together `samples` times from numpy's default generator seeded with `seed`, and every
point of the product runs with every draw. Each case has an id, a hash of everything that defines
its run (the model's bytes or the generator's parameters, the duration, the overrides), so a case
keeps its id across reruns and studies. Errors are StudyError, one line naming the file, the table,
the key and the value.
"""

import dataclasses
import hashlib
import itertools
import json
import math
import os
import re
import string
import tomllib

import numpy as np

from biomorph import hand_params

# The controller keys of the verdict (README.md, "The controller's settings").
CHECK_KEYS = ("max_position_error", "max_orientation_error_deg", "allow_separation", "allow_slip")
# The minimum-jerk move's keys, which waypoints replace.
MOVE_KEYS = ("start", "duration", "translation", "axis", "angle_deg")
TOP_KEYS = {"model", "duration", "seed", "samples", "set", "checks", "hand", "trajectory", "vary"}
MAX_CASES = 100000


class StudyError(ValueError):
    """A study file that cannot be run (one line: file, table, key, value)."""


@dataclasses.dataclass(frozen=True)
class Parameter:
    name: str            # as in the study: ELEMENT.KEY, hand.NAME or trajectory.NAME
    kind: str            # "set", "hand" or "trajectory"
    values: tuple = ()   # a list or a grid
    random: dict = None  # {"from", "to", "scale", "integer"} or {"choice": [...]}


@dataclasses.dataclass(frozen=True)
class Case:
    case_id: str
    params: dict         # parameter name -> value, in the study's order
    overrides: tuple     # "ELEMENT.KEY=VALUE" for biomorph simulate --set, in order
    hand: dict           # generator parameters (None: the study's model file)


@dataclasses.dataclass
class Study:
    path: str                     # the study file ("" for a dict)
    model: str                    # absolute path of the base model, or None with `hand`
    hand: dict                    # fixed generator parameters, or None
    duration: float
    seed: int
    samples: int
    fixed: list                   # [(ELEMENT.KEY, value)]
    trajectory: dict              # {"waypoints": template, NAME: default} or None
    parameters: list              # [Parameter]

    def varied(self):
        return [p.name for p in self.parameters]

    def cases(self):
        return expand(self)


def format_value(value):
    """A parameter's value as simulate's --set and the generator's --set read it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)   # the shortest text that reads back as this double
    return str(value)


def _fail(where, key, value, problem):
    raise StudyError("%s: %s %s = %s %s" % (where[0], where[1], key, json.dumps(value, default=str), problem))


def _number(where, key, value):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        _fail(where, key, value, "must be a finite number")
    return value


def _scalar(where, key, value):
    if isinstance(value, (bool, int, float)):
        if isinstance(value, float) and not math.isfinite(value):
            _fail(where, key, value, "must be finite")
        return value
    if isinstance(value, str) and value and not any(c.isspace() for c in value):
        return value
    _fail(where, key, value, "must be a number, a boolean or a text without spaces")


def _kind(where, name, trajectory):
    if not isinstance(name, str) or "." not in name or name.startswith(".") or name.endswith("."):
        _fail(where, "name", name, "must be ELEMENT.KEY (a plugin instance or controller), hand.NAME or "
                                   "trajectory.NAME")
    head, key = name.split(".", 1)
    if head == "hand":
        if key not in hand_params.BY_NAME:
            _fail(where, "name", name, "is not a generator parameter (python -m biomorph.make_hand --table)")
        return "hand"
    if head == "trajectory":
        if trajectory is None or key not in _placeholders(trajectory["waypoints"]):
            _fail(where, "name", name, "is not a {placeholder} of [trajectory] waypoints")
        return "trajectory"
    return "set"


def _placeholders(template):
    return [f for _, f, _, _ in string.Formatter().parse(template) if f]


def _one_type(where, key, values):
    """The values of one parameter are all numbers, all booleans or all texts (one table column)."""
    kinds = {"boolean" if isinstance(v, bool) else "text" if isinstance(v, str) else "number" for v in values}
    if len(kinds) > 1:
        _fail(where, key, values, "mixes %s: give one type per parameter" % " and ".join(sorted(kinds)))
    return tuple(values)


def _grid(where, spec):
    known = {"from", "to", "count", "scale"}
    if not isinstance(spec, dict) or set(spec) - known or not {"from", "to", "count"} <= set(spec):
        _fail(where, "grid", spec, "must be { from = A, to = B, count = N [, scale = \"linear\" | \"log\"] }")
    lo, hi = _number(where, "grid.from", spec["from"]), _number(where, "grid.to", spec["to"])
    count = spec["count"]
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        _fail(where, "grid.count", count, "must be an integer >= 1")
    scale = spec.get("scale", "linear")
    if scale == "log":
        if lo <= 0 or hi <= 0:
            _fail(where, "grid", spec, "a log grid needs from and to > 0")
        values = np.geomspace(lo, hi, count)
    elif scale == "linear":
        values = np.linspace(lo, hi, count)
    else:
        _fail(where, "grid.scale", scale, "must be \"linear\" or \"log\"")
    if all(isinstance(v, int) for v in (spec["from"], spec["to"])) and all(float(v).is_integer() for v in values):
        return tuple(int(v) for v in values)
    return tuple(float(v) for v in values)


def _random(where, spec):
    if not isinstance(spec, dict):
        _fail(where, "random", spec, "must be a table { from = A, to = B } or { choice = [...] }")
    if "choice" in spec:
        if set(spec) != {"choice"} or not isinstance(spec["choice"], list) or not spec["choice"]:
            _fail(where, "random", spec, "with choice takes only a non-empty list")
        return {"choice": list(_one_type(where, "random.choice", [_scalar(where, "random.choice", v)
                                                                    for v in spec["choice"]]))}
    if set(spec) - {"from", "to", "scale", "integer"} or not {"from", "to"} <= set(spec):
        _fail(where, "random", spec, "must be { from = A, to = B [, scale = \"log\"] [, integer = true] }")
    lo, hi = _number(where, "random.from", spec["from"]), _number(where, "random.to", spec["to"])
    if not lo < hi:
        _fail(where, "random", spec, "needs from < to")
    scale, integer = spec.get("scale", "linear"), spec.get("integer", False)
    if scale not in ("linear", "log") or (scale == "log" and lo <= 0):
        _fail(where, "random.scale", scale, "must be \"linear\" or \"log\" (with from > 0)")
    if not isinstance(integer, bool) or (integer and not (float(lo).is_integer() and float(hi).is_integer())):
        _fail(where, "random.integer", integer, "must be a boolean, with integer from and to")
    return {"from": lo, "to": hi, "scale": scale, "integer": integer}


def _table(where, data, key):
    value = data.get(key, {})
    if not isinstance(value, dict):
        _fail(where, key, value, "must be a table")
    return value


def parse(data, path="", base_dir="."):
    """The Study described by `data` (a study file's TOML as a dict); relative paths from base_dir."""
    name = path or "study"
    unknown = sorted(set(data) - TOP_KEYS)
    if unknown:
        _fail((name, "top level:"), unknown[0], data[unknown[0]], "is not a study key (%s)" % ", ".join(sorted(TOP_KEYS)))
    top = (name, "top level:")
    hand = data.get("hand")
    if hand is not None:
        hand = dict(_table(top, data, "hand"))
        try:
            hand_params.parse_overrides(["%s=%s" % (k, format_value(v)) for k, v in hand.items()])
        except ValueError as e:
            raise StudyError("%s: [hand] %s" % (name, " ".join(str(e).split()))) from None
    model = data.get("model")
    if (model is None) == (hand is None):
        _fail(top, "model", model, "or a [hand] table must be given (one of them)")
    if model is not None:
        if not isinstance(model, str):
            _fail(top, "model", model, "must be a path")
        model = os.path.abspath(os.path.join(base_dir, model))
        if not os.path.isfile(model):
            _fail(top, "model", data["model"], "is not a readable file (%s)" % model)
    duration = _number(top, "duration", data.get("duration", 1.0))
    if not 0 < duration <= 1e6:
        _fail(top, "duration", duration, "must be in (0, 1e6] s")
    seed, samples = data.get("seed", 0), data.get("samples", 0)
    for key, value in (("seed", seed), ("samples", samples)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            _fail(top, key, value, "must be an integer >= 0")

    fixed = []
    where = (name, "[set]")
    for key, value in _table(top, data, "set").items():
        if _kind(where, key, None) != "set":
            _fail(where, key, value, "is not ELEMENT.KEY (generator parameters go in [hand])")
        fixed.append((key, _scalar(where, key, value)))
    where = (name, "[checks]")
    for key, value in _table(top, data, "checks").items():
        if key not in CHECK_KEYS:
            _fail(where, key, value, "is not a check key (%s)" % ", ".join(CHECK_KEYS))
        fixed.append(("controller." + key, _scalar(where, key, value)))

    trajectory = data.get("trajectory")
    if trajectory is not None:
        trajectory = dict(_table(top, data, "trajectory"))
        where = (name, "[trajectory]")
        template = trajectory.get("waypoints")
        if not isinstance(template, str):
            _fail(where, "waypoints", template, "must be a text t,x,y,z,rx,ry,rz;... with {NAME} placeholders")
        for key, value in trajectory.items():
            if key != "waypoints":
                if key not in _placeholders(template):
                    _fail(where, key, value, "is not a {placeholder} of waypoints")
                _number(where, key, value)

    parameters, seen = [], set()
    vary = data.get("vary", [])
    if not isinstance(vary, list):
        _fail(top, "vary", vary, "must be an array of tables [[vary]]")
    for i, spec in enumerate(vary):
        where = (name, "[[vary]] #%d:" % (i + 1))
        if not isinstance(spec, dict) or set(spec) - {"name", "values", "grid", "random"}:
            _fail(where, "keys", sorted(spec) if isinstance(spec, dict) else spec,
                  "must be name and one of values, grid, random")
        pname = spec.get("name")
        kind = _kind(where, pname, trajectory)
        if pname in seen:
            _fail(where, "name", pname, "is varied twice")
        seen.add(pname)
        given = [k for k in ("values", "grid", "random") if k in spec]
        if len(given) != 1:
            _fail(where, "name", pname, "needs exactly one of values, grid, random")
        if given[0] == "values":
            values = spec["values"]
            if not isinstance(values, list) or not values:
                _fail(where, "values", values, "must be a non-empty list")
            parameters.append(Parameter(pname, kind, _one_type(where, "values", [_scalar(where, "values", v)
                                                                                 for v in values])))
        elif given[0] == "grid":
            parameters.append(Parameter(pname, kind, _grid(where, spec["grid"])))
        else:
            parameters.append(Parameter(pname, kind, random=_random(where, spec["random"])))
        if kind == "hand" and hand is None:
            _fail(where, "name", pname, "varies a generator parameter, but the study has a model file, not [hand]")
    randoms = [p for p in parameters if p.random is not None]
    if randoms and samples < 1:
        _fail(top, "samples", samples, "must be >= 1 with random parameters (%s)" % randoms[0].name)
    if samples and not randoms:
        _fail(top, "samples", samples, "needs a parameter with random = {...}")
    if trajectory is not None:
        missing = [f for f in _placeholders(trajectory["waypoints"])
                   if f not in trajectory and "trajectory." + f not in seen]
        if missing:
            _fail((name, "[trajectory]"), missing[0], None, "has no value: give it or vary trajectory.%s" % missing[0])
    study = Study(path, model, hand, float(duration), seed, samples, fixed, trajectory, parameters)
    count = math.prod(len(p.values) for p in parameters if p.random is None) * max(samples, 1)
    if count > MAX_CASES:
        _fail(top, "cases", count, "is more than %d cases" % MAX_CASES)
    return study


def load(path):
    """The Study of a TOML file."""
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as e:
        raise StudyError("%s: cannot read: %s" % (path, e.strerror)) from None
    except tomllib.TOMLDecodeError as e:
        raise StudyError("%s: not TOML: %s" % (path, e)) from None
    return parse(data, str(path), os.path.dirname(os.path.abspath(path)))


def draw(study):
    """The random parameters' `samples` draws: a list of {name: value}, the same for the same seed."""
    randoms = [p for p in study.parameters if p.random is not None]
    rng = np.random.default_rng(study.seed)
    draws = []
    for _ in range(study.samples if randoms else 1):
        row = {}
        for p in randoms:
            r = p.random
            if "choice" in r:
                row[p.name] = r["choice"][int(rng.integers(len(r["choice"])))]
            elif r["integer"]:
                row[p.name] = int(rng.integers(int(r["from"]), int(r["to"]) + 1))
            elif r["scale"] == "log":
                row[p.name] = float(math.exp(rng.uniform(math.log(r["from"]), math.log(r["to"]))))
            else:
                row[p.name] = float(rng.uniform(r["from"], r["to"]))
        draws.append(row)
    return draws


def _model_identity(study):
    if study.model is None:
        return {"hand": study.hand}
    with open(study.model, "rb") as fh:
        return {"model_sha256": hashlib.sha256(fh.read()).hexdigest()}


def expand(study):
    """Every case of the study, in its order."""
    listed = [p for p in study.parameters if p.random is None]
    identity = _model_identity(study)
    cases = []
    for point in itertools.product(*(p.values for p in listed)):
        for sample in draw(study):
            values = dict(zip((p.name for p in listed), point))
            values.update(sample)
            params = {p.name: values[p.name] for p in study.parameters}
            overrides = ["%s=%s" % (k, format_value(v)) for k, v in study.fixed]
            overrides += ["%s=%s" % (k, format_value(v)) for k, v in params.items() if "." in k
                          and k.split(".", 1)[0] not in ("hand", "trajectory")]
            if study.trajectory is not None:
                fill = {k: v for k, v in study.trajectory.items() if k != "waypoints"}
                fill.update({k.split(".", 1)[1]: v for k, v in params.items() if k.startswith("trajectory.")})
                text = study.trajectory["waypoints"].format(**{k: format_value(v) for k, v in fill.items()})
                overrides.append("controller.waypoints=" + re.sub(r"\s+", "", text))
            hand = None
            if study.hand is not None:
                hand = dict(study.hand)
                hand.update({k.split(".", 1)[1]: v for k, v in params.items() if k.startswith("hand.")})
            key = dict(identity, hand=hand, duration=study.duration, overrides=overrides,
                       waypoints=study.trajectory is not None)
            digest = hashlib.sha256(json.dumps(key, sort_keys=True, default=format_value).encode()).hexdigest()
            cases.append(Case(digest[:16], params, tuple(overrides), hand))
    return cases
