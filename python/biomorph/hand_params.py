"""The hand generator's parameter table: every parameter with its section, default, unit and reason.

Values are given (``--set NAME=VALUE``, :func:`parse_overrides`) and shown (:func:`markdown_table`)
in the table's unit; :class:`HandParams` holds them in SI (angles in radians). Bad values raise
:class:`ParameterError` with a one-line message naming the parameter and the value.
"""

import math
from dataclasses import dataclass
from typing import Callable, Optional

MM = 1e-3
SHAPES = ("sphere", "ellipsoid", "cylinder")


class ParameterError(ValueError):
    """A parameter name or value the generator cannot build a hand from (one line)."""


@dataclass(frozen=True)
class Param:
    section: str
    name: str
    default: object   # in the table's unit
    unit: str
    reason: str
    kind: str = "float"                        # float | int | text | list
    check: Optional[Callable[[object], str]] = None  # returns "" or what is wrong


def positive(x):
    return "" if x > 0 else "must be > 0"


def non_negative(x):
    return "" if x >= 0 else "must be >= 0"


def between(lo, hi):
    return lambda x: "" if lo <= x <= hi else "must be in [%g, %g]" % (lo, hi)


def shape(x):
    return "" if x in SHAPES else "must be one of %s" % ", ".join(SHAPES)


def delay(x):
    return "" if x in (0, 1) else "must be 0 or 1"


P = Param
TABLE = [
    P("simulation", "dt", 2e-3, "s", "the plugin's springs are implicit (plugin/README.md, Integration): stable at any dt for their linear part",
      check=positive),
    P("simulation", "gravity", 9.81, "m/s^2", "along -z", check=non_negative),
    P("hand", "fingers", 3, "-", "number of fingers, 2 to 5", kind="int", check=between(2, 5)),
    P("hand", "finger_azimuth", None, "deg",
      "azimuth of each finger about the hand axis (one per finger, counter-clockwise from +x); "
      "default: evenly spaced from 90, so a gap faces -y (camera front) for three", kind="list"),
    P("geometry", "L_metacarpal", 40 * MM, "m", "palm to the mcp contact point (static bone)", check=positive),
    P("geometry", "L_proximal", 45 * MM, "m", "base contact to head contact, human index ~45 mm", check=positive),
    P("geometry", "L_middle", 25 * MM, "m", "human index middle phalanx ~25 mm", check=positive),
    P("geometry", "L_distal", 20 * MM, "m", "base contact to fingertip, human ~20 mm", check=positive),
    P("geometry", "r_segment", 9 * MM, "m", "radius of the lumped segment (mass model)", check=positive),
    P("geometry", "r_shaft", 4.5 * MM, "m", "visual bone shaft (capsule) radius", check=positive),
    P("geometry", "saddle_rc", 7 * MM, "m", "saddle waist radius r_c (both saddles)", check=positive),
    P("geometry", "saddle_a", 30.0, "1/m", "saddle parabola coefficient a: 2a = 60 < 1/r_c = 143", check=positive),
    P("geometry", "saddle_l", 16 * MM, "m", "saddle length l: radius 7 -> 8.9 mm at the ends", check=positive),
    P("geometry", "R_proximal_head", 8 * MM, "m", "pip cylinder on the proximal bone", check=positive),
    P("geometry", "R_middle_base", 7.5 * MM, "m", "pip cylinder on the middle bone", check=positive),
    P("geometry", "R_middle_head", 7 * MM, "m", "dip cylinder on the middle bone", check=positive),
    P("geometry", "R_distal_base", 6.5 * MM, "m", "dip cylinder on the distal bone", check=positive),
    P("geometry", "hinge_half_width", 8 * MM, "m", "half length of the hinge cylinders", check=positive),
    P("geometry", "R_tip", 8 * MM, "m", "fingertip pad sphere, human pad ~8 mm", check=positive),
    P("object", "object", "sphere", "-", "the object's shape: sphere, ellipsoid (spheroid, polar axis vertical) "
      "or cylinder (axis vertical)", kind="text", check=shape),
    P("object", "R_object", 28 * MM, "m", "sphere radius; equatorial semi-axis of the ellipsoid; cylinder radius",
      check=positive),
    P("object", "c_object", None, "m", "ellipsoid: polar semi-axis; cylinder: half height (a sphere has none)",
      check=positive),
    P("object", "m_object", 0.080, "kg", "a wooden ball of radius 28 mm (density ~870 kg/m^3)", check=positive),
    P("pose", "tilt_metacarpal", -10.0, "deg", "metacarpals hang 10 deg outward from vertical", check=between(-60, 60)),
    P("pose", "theta_mcp", 15.0, "deg", "mcp flexion, rolled from the straight finger (no abduction)",
      check=between(-60, 60)),
    P("pose", "theta_pip", 30.0, "deg", "pip flexion, rolled from the straight finger", check=between(-90, 120)),
    P("pose", "theta_dip", 20.0, "deg", "dip flexion, rolled from the straight finger", check=between(-90, 120)),
    P("pose", "delta_tip", 35.0, "deg", "pad contact point: from the palmar direction toward the tip "
      "(a cylinder object sets it: the pad normal must be horizontal)", check=between(-89, 89)),
    P("pose", "lateral_tip", 25.0, "deg", "pad contact point: toward the pad's lateral (-y) side, so the contact "
      "normal leaves the finger's flexion plane (at 0 the soft-finger hand Jacobian is singular)",
      check=between(-80, 80)),
    P("pose", "z_object", 0.10, "m", "object centre height above the floor", check=positive),
    P("mass", "rho_segment", 1900.0, "kg/m^3", "bone density (segment lumped as a solid cylinder)", check=positive),
    P("mass", "rho_pad", 1100.0, "kg/m^3", "soft tissue of the fingertip pad", check=positive),
    P("contacts", "joint_mu_t", 2.0e4, "N/m", "joints: 1 mm per 20 N of tendon load; sets omega_max (below)",
      check=positive),
    P("contacts", "joint_mu_r", 1.0, "N m/rad", "joint spin / blocked rotation: 0.05 rad at 0.05 N m", check=positive),
    P("contacts", "tip_mu_t", 5.0e3, "N/m", "soft pad: 1 mm at 5 N (human pads 1-5 N/mm)", check=positive),
    P("contacts", "tip_mu_r", 0.02, "N m/rad", "torsion of the pad: 0.1 rad at 2 N mm", check=positive),
    P("contacts", "tip_friction", 0.9, "-", "skin on wood/plastic 0.8-1.0", check=positive),
    P("contacts", "tip_fmin", 0.3, "N", "keeps the grasp from going slack", check=non_negative),
    P("contacts", "tip_fmax", 10.0, "N", "comfortable pinch force limit", check=positive),
    P("contacts", "joint_friction", 1.0, "-", "controller cone for joints (ligaments carry shear)", check=positive),
    P("contacts", "joint_fmin", 0.5, "N", "joints stay compressed", check=non_negative),
    P("contacts", "zeta_joint", 0.5, "-", "joint damping ratio at the spring network's stiffest mode",
      check=non_negative),
    P("contacts", "zeta_tip", 0.5, "-", "pad damping ratio for the distal bone on its pad", check=non_negative),
    P("contacts", "joint_fmax", 40.0, "N", "about the sum of the crossing tendons' tensions at t_max", check=positive),
    P("tendons", "k_tendon", 3.0e3, "N/m", "elastic tendon: 20 mm stretch at t_max = 60 N", check=positive),
    P("tendons", "d_tendon", 8.0, "N s/m", "plugin key damping: zeta ~0.12 for a finger swinging about the mcp "
      "(sized for the explicit damping budget at dt = 2e-4 s)", check=non_negative),
    P("tendons", "t_min", 1.0, "N", "never slack (thesis 2.5.2)", check=non_negative),
    P("tendons", "t_max", 20.0, "N", "motor/cable limit; the barrier centres tensions between the bounds, so it sets "
      "the co-contraction level", check=positive),
    P("tendons", "h_moment", 10 * MM, "m", "palmar/dorsal offset of sheaths and insertions (moment arm)",
      check=positive),
    P("tendons", "h_lateral", 11 * MM, "m", "lateral offset of the two abduction tendons", check=positive),
    P("tendons", "w_lane", 3.5 * MM, "m", "lateral spacing of the pip and dip tendons from the mcp lane",
      check=positive),
    P("tendons", "motor_range", 0.05, "m", "ctrl range of every motor (+-): pays out or pulls in 50 mm",
      check=positive),
    P("controller", "rate", 500.0, "Hz", "one update per physics step (dt = 2 ms), as the thesis computes FB at every "
      "simulation step (end of 3.4)", check=positive),
    P("controller", "delay", 1, "periods", "1: the command of the state at t applies at t + 1/rate, the "
      "update running on a second core while the physics steps (delay=period); 0: at t (delay=none)",
      kind="int", check=delay),
    P("controller", "kp", 3200.0, "1/s^2", "object pose gain: natural frequency 56.6 rad/s (the tracking lag scales "
      "~1/kp)", check=positive),
    P("controller", "kv", 113.1, "1/s", "object velocity gain: critically damped with kp (2 sqrt(kp))", check=positive),
    P("controller", "start", 0.5, "s", "hold the grasp for 0.5 s, then move", check=non_negative),
    P("controller", "duration", 2.5, "s", "minimum-jerk rest-to-rest motion", check=positive),
    P("controller", "translation_z", 5 * MM, "m", "lift the object 5 mm (+z)"),
    P("controller", "angle_deg", 10.0, "deg", "and turn it 10 deg about the vertical axis"),
    P("controller", "kappa", 0.5, "N", "barrier margin kappa: bounds are kept with ~0.5 N to spare", check=positive),
]
del P
BY_NAME = {p.name: p for p in TABLE}


def default_azimuths(fingers):
    """Evenly spaced azimuths (deg), the first at 90."""
    return [90.0 + 360.0 * k / fingers for k in range(fingers)]


def parse_value(param, text):
    """The value of `text` (the table's unit) for `param`; ParameterError if it is not one."""
    where = "%s=%s" % (param.name, text)
    if param.kind == "text":
        value = text.strip()
    else:
        try:
            if param.kind == "list":
                value = [float(x) for x in text.split(",")]
                if not all(math.isfinite(x) for x in value):
                    raise ValueError
            elif param.kind == "int":
                value = int(text)
            else:
                value = float(text)
                if not math.isfinite(value):
                    raise ValueError
        except ValueError:
            expected = {"list": "a comma-separated list of numbers", "int": "an integer"}.get(param.kind, "a number")
            raise ParameterError("%s: not %s" % (where, expected)) from None
    problem = param.check(value) if param.check else ""
    if problem:
        raise ParameterError("%s: %s (%s)" % (where, problem, param.unit))
    return value


def parse_overrides(pairs):
    """{name: value in the table's unit} from ["NAME=VALUE", ...]."""
    out = {}
    for text in pairs:
        if "=" not in text:
            raise ParameterError("--set %s: expected NAME=VALUE" % text)
        name, value = text.split("=", 1)
        name = name.strip()
        if name not in BY_NAME:
            raise ParameterError("--set %s: unknown parameter %r (see --table)" % (text, name))
        out[name] = parse_value(BY_NAME[name], value)
    return out


class HandParams:
    """The parameters of one hand in SI units (angles in radians), from the table's defaults and the
    given overrides (in the table's units). Attribute access: params.R_tip, params.finger_azimuth."""

    def __init__(self, overrides=None):
        given = dict(overrides or {})
        for name, value in given.items():
            if name not in BY_NAME:
                raise ParameterError("unknown parameter %r (see --table)" % name)
        self.given = given
        shown = {}
        for p in TABLE:
            shown[p.name] = given.get(p.name, p.default)
        n = shown["fingers"]
        if shown["finger_azimuth"] is None:
            shown["finger_azimuth"] = default_azimuths(n)
        az = shown["finger_azimuth"]
        where = "finger_azimuth=%s" % ",".join("%g" % a for a in az)
        if len(az) != n:
            raise ParameterError("%s: needs one azimuth per finger (fingers=%d)" % (where, n))
        ordered = sorted(a % 360.0 for a in az)
        gaps = [(ordered[(i + 1) % n] - ordered[i]) % 360.0 for i in range(n)]
        if min(gaps) < 30.0:
            raise ParameterError("%s: fingers closer than 30 deg collide" % where)
        if shown["object"] == "sphere":
            if shown["c_object"] is not None:
                raise ParameterError("c_object=%g: a sphere has no second size (object=sphere)" % shown["c_object"])
        elif shown["c_object"] is None:
            shown["c_object"] = shown["R_object"]
        if shown["object"] == "cylinder" and "delta_tip" in given:
            raise ParameterError("delta_tip=%g: a cylinder object sets the pad contact point (its normal is "
                                 "horizontal)" % given["delta_tip"])
        if not shown["t_max"] > shown["t_min"]:
            raise ParameterError("t_max=%g: must be > t_min=%g (N)" % (shown["t_max"], shown["t_min"]))
        for lo, hi in (("tip_fmin", "tip_fmax"), ("joint_fmin", "joint_fmax")):
            if not shown[hi] > shown[lo]:
                raise ParameterError("%s=%g: must be > %s=%g (N)" % (hi, shown[hi], lo, shown[lo]))
        self.shown = shown
        for p in TABLE:
            value = shown[p.name]
            if p.unit == "deg":
                value = [math.radians(a) for a in value] if p.kind == "list" else math.radians(value)
            setattr(self, p.name, value)


def format_value(param, value):
    if value is None:
        return "-"
    if param.kind == "list":
        return ", ".join("%g" % v for v in value)
    if param.kind in ("int", "text"):
        return str(value)
    return "%.4g" % value


def table_rows(params):
    """(section, name, value text, unit, reason) of every parameter, in the table's unit."""
    return [(p.section, p.name, format_value(p, params.shown[p.name]), p.unit, p.reason) for p in TABLE]
