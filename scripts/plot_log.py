#!/usr/bin/env python3
"""Plots from a `biomorph simulate` log (CSV + its JSON sidecar), as PNG files:

  tracking_error.png     object position (mm) and orientation (deg) error over time (thesis Fig. 4.7)
  object_trajectory.png  object displacement (mm) and rotation (deg) from its start pose, against the
                         reference's (thesis Fig. 4.8)
  tensions.png           tendon tensions, one panel per finger, with each tendon's t_min and t_max
  contact_forces.png     per finger: normal forces p_n with each contact's f_min, force modules |p|
                         with each contact's f_max, friction-cone margins mu p_n - |p_t|
  margins.png            per finger: the smallest margin of each contact and tendon to its bounds (N)

Fingers are the name prefixes before the first "_" (f1_mcp -> f1); each finger has its own colour
family in every figure. Rows whose reference is not a pose (a zero quaternion or position, as
before the controller's first update) have no reference and no tracking error. A panel's y-range
holds its bounds and the data within a few times their scale; a diverging tail beyond that is
clipped, and the panel says so.

Usage: plot_log.py LOG.csv [--out FOLDER]   (default FOLDER: plots/ beside the log)
As a module: make_plots(log_path, folder) returns, per figure, its path and what each panel drew.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Colour families for fingers, in order of first appearance (cycled beyond six).
FAMILIES = ["Blues", "Oranges", "Greens", "Purples", "Reds", "Greys"]
# Samples farther than this many times a panel's scale (its bounds' and median data's size) are clipped.
CLIP_FACTOR = 3.0


# --- reading -------------------------------------------------------------------------------------

def read_log(path):
    """The CSV's header and its columns as float arrays (empty cells are NaN)."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = []
        for row in reader:
            if len(row) != len(header):
                raise ValueError(f"line {reader.line_num} has {len(row)} fields, the header {len(header)}")
            rows.append([float(v) if v != "" else math.nan for v in row])
    data = np.array(rows, dtype=float).reshape(len(rows), len(header))
    return header, {name: data[:, k] for k, name in enumerate(header)}


def sidecar(path):
    stem, _ = os.path.splitext(path)
    try:
        with open(stem + ".json") as f:
            return json.load(f)
    except OSError:
        return {}


def bound(value, default):
    """A sidecar bound: null (an infinite bound) and a missing one become `default`."""
    return default if value is None else float(value)


def bounds_by_name(info, kind, lo_key, hi_key):
    out = {}
    for b in info.get("bounds", {}).get(kind, []):
        out[b["name"]] = (bound(b.get(lo_key), -math.inf), bound(b.get(hi_key), math.inf), b)
    return out


# --- fingers and colours -------------------------------------------------------------------------

def finger_of(name):
    head, sep, _ = name.partition("_")
    return head if sep else "other"


def group_by_finger(names):
    """{finger: [names]} in order of first appearance."""
    groups = {}
    for n in names:
        groups.setdefault(finger_of(n), []).append(n)
    return groups


def finger_colours(groups, fingers):
    """{name: rgba}: each finger the colour family of its place in `fingers` (every finger of the log,
    so that a finger has the same family in every figure), its members shades from dark to light."""
    colours = {}
    for finger, names in groups.items():
        cmap = plt.get_cmap(FAMILIES[fingers.index(finger) % len(FAMILIES)])
        for i, n in enumerate(names):
            colours[n] = cmap(0.95 - 0.45 * i / max(1, len(names) - 1))
    return colours


# --- poses ---------------------------------------------------------------------------------------

def valid_pose(p, q):
    """Rows whose (position, quaternion) is a pose: a unit quaternion and not the all-zero position."""
    qn = np.linalg.norm(q, axis=1)
    return np.isfinite(qn) & (np.abs(qn - 1.0) < 1e-3) & np.any(p != 0.0, axis=1)


def quat_multiply(a, b):
    w1, x1, y1, z1 = a.T
    w2, x2, y2, z2 = b.T
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], axis=1)


def rotation_vector_deg(q):
    """Rotation vectors (deg) of unit quaternions (w, x, y, z), taking the shorter way round."""
    q = np.where(q[:, :1] < 0, -q, q)
    s = np.linalg.norm(q[:, 1:], axis=1)
    angle = 2.0 * np.arctan2(s, q[:, 0])
    scale = np.where(s > 1e-12, angle / np.maximum(s, 1e-300), 2.0)
    return np.degrees(q[:, 1:] * scale[:, None])


def displacement_from_start(p_W, q_WO, p0_W, q0_WO):
    """Displacement p - p0 (mm, world frame) and rotation R R0^T as a rotation vector (deg, world frame)."""
    q0_inv = np.array([q0_WO[0], -q0_WO[1], -q0_WO[2], -q0_WO[3]])
    return 1e3 * (p_W - p0_W), rotation_vector_deg(quat_multiply(q_WO, np.tile(q0_inv, (len(q_WO), 1))))


# --- y-ranges ------------------------------------------------------------------------------------

def y_range(series, bounds=(), floor=1e-9, pad=0.08):
    """(lo, hi, clipped): a range at least `floor` wide holding every finite bound and the samples
    within CLIP_FACTOR times the panel's scale (the largest of `floor`, the bounds' magnitudes and the
    median sample magnitude) of the samples' median; `clipped` counts the samples outside it."""
    b = np.array([v for v in bounds if np.isfinite(v)], dtype=float)
    v = np.concatenate([np.asarray(s, dtype=float).ravel() for s in series]) if series else np.zeros(0)
    v = v[np.isfinite(v)]
    scale = max([floor] + ([np.max(np.abs(b))] if b.size else []) + ([np.median(np.abs(v))] if v.size else []))
    centre = np.median(v) if v.size else (np.mean(b) if b.size else 0.0)
    keep = v[np.abs(v - centre) <= CLIP_FACTOR * scale]
    core = np.concatenate([b, keep])
    if core.size == 0:
        core = np.array([0.0])
    lo, hi = float(np.min(core)), float(np.max(core))
    if hi - lo < floor:  # at least `floor` wide, so that noise is not magnified into a curve
        start = 0.5 * (lo + hi) - 0.5 * floor
        start = max(start, 0.0) if lo >= 0 else start  # a non-negative panel stays non-negative
        lo, hi = start, start + floor
    span = hi - lo if hi > lo else max(abs(hi), 1.0)
    lo, hi = lo - pad * span, hi + pad * span
    return lo, hi, int(np.count_nonzero((v < lo) | (v > hi)))


def apply_range(ax, series, bounds=(), floor=1e-9):
    lo, hi, clipped = y_range(series, bounds, floor)
    ax.set_ylim(lo, hi)
    if clipped:
        v = np.concatenate([np.asarray(s, dtype=float).ravel() for s in series])
        v = v[np.isfinite(v)]
        far = [f"down to {np.min(v):.3g}"] if np.min(v) < lo else []
        far += [f"up to {np.max(v):.3g}"] if np.max(v) > hi else []
        ax.text(0.99, 0.02, f"clipped: {clipped} samples, " + " and ".join(far), transform=ax.transAxes,
                ha="right", va="bottom", fontsize=7, color="0.3")
    return lo, hi, clipped


# --- figures -------------------------------------------------------------------------------------

def bound_line(ax, value, colour, style, label, gid):
    if np.isfinite(value):
        ax.axhline(value, color=colour, linestyle=style, linewidth=0.9, label=label, gid=gid)


def describe(fig):
    """What each panel of fig drew: title, y label, y-range, bound lines {gid: y} (gids "bound:<name>:<bound>")
    and curves {label: y values} with their colours {label: rgba}."""
    panels = []
    for ax in fig.axes:
        lines = {ln.get_gid(): float(ln.get_ydata()[0]) for ln in ax.get_lines()
                 if (ln.get_gid() or "").startswith("bound:")}
        curves = {ln.get_label(): np.asarray(ln.get_ydata(), dtype=float) for ln in ax.get_lines()
                  if not (ln.get_gid() or "").startswith("bound:")}
        colours = {ln.get_label(): matplotlib.colors.to_rgba(ln.get_color()) for ln in ax.get_lines()
                   if not (ln.get_gid() or "").startswith("bound:")}
        panels.append({"title": ax.get_title(), "ylabel": ax.get_ylabel(), "ylim": tuple(ax.get_ylim()),
                       "bounds": lines, "curves": curves, "colours": colours})
    return panels


def save(fig, folder, name, figures):
    fig.tight_layout()
    path = os.path.join(folder, name)
    fig.savefig(path, dpi=110)
    figures[name] = {"path": path, "panels": describe(fig)}
    plt.close(fig)


def plot_tracking(t, c, folder, figures):
    p = np.stack([c["px"], c["py"], c["pz"]], axis=1)
    q = np.stack([c["qw"], c["qx"], c["qy"], c["qz"]], axis=1)
    p_ref = np.stack([c["ref_px"], c["ref_py"], c["ref_pz"]], axis=1)
    q_ref = np.stack([c["ref_qw"], c["ref_qx"], c["ref_qy"], c["ref_qz"]], axis=1)
    has_ref = valid_pose(p_ref, q_ref)
    no_ref = np.where(has_ref, 1.0, math.nan)

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    for ax, column, unit, colour in ((axes[0], "position_error_mm", "position error (mm)", "tab:blue"),
                                     (axes[1], "orientation_error_deg", "orientation error (deg)", "tab:red")):
        err = c[column] * no_ref
        ax.plot(t, err, color=colour, label=unit.split(" (")[0])
        ax.set_ylabel(unit)
        ax.grid(True, alpha=0.3)
        apply_range(ax, [err], (0.0,), floor=1.0)  # 1 mm, 1 deg
    axes[0].set_title("Object tracking error" + ("" if has_ref.all() else
                                                 f" ({int((~has_ref).sum())} rows before the first reference)"))
    axes[1].set_xlabel("time (s)")
    save(fig, folder, "tracking_error.png", figures)

    # Relative to the object's start pose (its first row); the reference relative to the same pose.
    valid = valid_pose(p, q)
    start = int(np.argmax(valid)) if valid.any() else 0
    d_obj, r_obj = displacement_from_start(p, q, p[start], q[start])
    d_ref, r_ref = displacement_from_start(p_ref, np.where(has_ref[:, None], q_ref, [[1.0, 0, 0, 0]]), p[start],
                                           q[start])
    d_ref[~has_ref] = math.nan
    r_ref[~has_ref] = math.nan
    fig, axes = plt.subplots(3, 2, sharex=True, figsize=(10, 6.5))
    for k, axis in enumerate("xyz"):
        for col, (obj, ref, unit) in enumerate(((d_obj, d_ref, "mm"), (r_obj, r_ref, "deg"))):
            ax = axes[k, col]
            ax.plot(t, obj[:, k], color="tab:blue", label="object")
            ax.plot(t, ref[:, k], "--", color="k", linewidth=1, label="reference")
            ax.set_ylabel(f"{'displacement' if col == 0 else 'rotation'} {axis} ({unit})")
            ax.grid(True, alpha=0.3)
            # The reference bounds the view: the object's excursions beyond a few times it are clipped.
            apply_range(ax, [obj[:, k]], list(ref[has_ref, k]) + [0.0], floor=1.0)
    axes[0, 0].set_title("Object displacement from its start pose (world axes)")
    axes[0, 1].set_title("Object rotation from its start pose (rotation vector)")
    axes[0, 0].legend(loc="best", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    save(fig, folder, "object_trajectory.png", figures)


def finger_panels(n_fingers, rows, width_per_finger=4.2, height_per_row=2.8):
    fig, axes = plt.subplots(rows, n_fingers, sharex=True, squeeze=False,
                             figsize=(max(7.0, width_per_finger * n_fingers), height_per_row * rows + 0.6))
    return fig, axes


def plot_tensions(t, c, tendons, fingers, info, folder, figures):
    groups = group_by_finger(tendons)
    colours = finger_colours(groups, fingers)
    tb = bounds_by_name(info, "tendons", "tmin", "tmax")
    fig, axes = finger_panels(len(groups), 1, height_per_row=4.2)
    for ax, (finger, names) in zip(axes[0], groups.items()):
        values, lims = [], []
        for n in names:
            ax.plot(t, c["tension:" + n], color=colours[n], linewidth=0.9, label=n[len(finger) + 1:] or n)
            values.append(c["tension:" + n])
            lo, hi, _ = tb.get(n, (math.nan, math.nan, None))
            bound_line(ax, lo, colours[n], "--", None, f"bound:{n}:tmin")
            bound_line(ax, hi, colours[n], ":", None, f"bound:{n}:tmax")
            lims += [lo, hi]
        apply_range(ax, values, lims)
        ax.set_title(f"{finger}: {len(names)} tendons (t_min --, t_max ..)")
        ax.set_xlabel("time (s)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=6, ncol=2)
    axes[0, 0].set_ylabel("tension (N)")
    save(fig, folder, "tensions.png", figures)


def contact_module(c, n):
    return np.hypot(c["pn:" + n], c["pt:" + n])


def plot_contacts(t, c, contacts, fingers, info, folder, figures):
    groups = group_by_finger(contacts)
    colours = finger_colours(groups, fingers)
    cb = bounds_by_name(info, "contacts", "fmin", "fmax")
    fig, axes = finger_panels(len(groups), 3)
    for col, (finger, names) in enumerate(groups.items()):
        normal, module, friction = axes[0, col], axes[1, col], axes[2, col]
        lows, highs = [], []
        for n in names:
            short = n[len(finger) + 1:] or n
            lo, hi, _ = cb.get(n, (math.nan, math.nan, None))
            normal.plot(t, c["pn:" + n], color=colours[n], linewidth=0.9, label=short)
            bound_line(normal, lo, colours[n], "--", None, f"bound:{n}:fmin")
            module.plot(t, contact_module(c, n), color=colours[n], linewidth=0.9, label=short)
            bound_line(module, hi, colours[n], ":", None, f"bound:{n}:fmax")
            friction.plot(t, c["margin_friction:" + n], color=colours[n], linewidth=0.9, label=short)
            lows.append(lo)
            highs.append(hi)
        apply_range(normal, [c["pn:" + n] for n in names], lows)
        apply_range(module, [contact_module(c, n) for n in names], highs)
        friction.axhline(0.0, color="k", linewidth=1, gid="bound:zero")
        apply_range(friction, [c["margin_friction:" + n] for n in names], (0.0,))
        normal.set_title(f"{finger}: normal force p_n, f_min --")
        module.set_title(f"{finger}: force module |p|, f_max ..")
        friction.set_title(f"{finger}: friction cone margin mu p_n - |p_t|")
        normal.legend(loc="best", fontsize=6, ncol=2)
        friction.set_xlabel("time (s)")
        for ax in axes[:, col]:
            ax.grid(True, alpha=0.3)
    axes[0, 0].set_ylabel("p_n (N)")
    axes[1, 0].set_ylabel("|p| (N)")
    axes[2, 0].set_ylabel("margin (N)")
    save(fig, folder, "contact_forces.png", figures)


def smallest_margins(c, contacts, tendons, info):
    """{name: per-row smallest margin (N)}: a contact's of its normal, friction and module margins
    (the log's columns), a tendon's of t - t_min and t_max - t (the sidecar's bounds)."""
    tb = bounds_by_name(info, "tendons", "tmin", "tmax")
    out = {}
    for n in contacts:
        out[n] = np.min(np.stack([c["margin_normal:" + n], c["margin_friction:" + n], c["margin_module:" + n]]), axis=0)
    for n in tendons:
        lo, hi, _ = tb.get(n, (-math.inf, math.inf, None))
        tension = c["tension:" + n]
        out[n] = np.minimum(tension - lo, hi - tension)
    return out


def plot_margins(t, c, contacts, tendons, fingers, info, folder, figures):
    margins = smallest_margins(c, contacts, tendons, info)
    fig, axes = finger_panels(len(fingers), 2)
    for col, finger in enumerate(fingers):
        for row, (kind, names) in enumerate((("contacts", contacts), ("tendons", tendons))):
            ax = axes[row, col]
            mine = [n for n in names if finger_of(n) == finger]
            colours = finger_colours({finger: mine}, fingers)
            series = []
            for n in mine:
                m = margins[n]
                if np.all(np.isinf(m)):
                    continue  # no finite bound
                ax.plot(t, m, color=colours[n], linewidth=0.9, label=n[len(finger) + 1:] or n)
                series.append(m)
            ax.axhline(0.0, color="k", linewidth=1.2, gid="bound:zero")
            lo, _, _ = apply_range(ax, series, (0.0,))
            ax.axhspan(lo, 0.0, color="tab:red", alpha=0.08)  # violated
            ax.set_title(f"{finger}: smallest margin of each of {len(mine)} {kind}")
            ax.grid(True, alpha=0.3)
            if series:
                ax.legend(loc="best", fontsize=6, ncol=2)
            elif mine:
                ax.text(0.5, 0.5, "no finite bounds (no sidecar?)", transform=ax.transAxes, ha="center")
        axes[-1, col].set_xlabel("time (s)")
    axes[0, 0].set_ylabel("contact margin (N)")
    axes[1, 0].set_ylabel("tendon margin (N)")
    save(fig, folder, "margins.png", figures)


def make_plots(log_path, folder):
    """Writes the figures of the log into folder; returns {file name: {"path", "panels": describe()}}."""
    header, c = read_log(log_path)
    if "time" not in c or len(c["time"]) == 0:
        raise ValueError("no time column or no rows")
    info = sidecar(log_path)
    os.makedirs(folder, exist_ok=True)
    t = c["time"]
    figures = {}
    if "position_error_mm" in c:
        plot_tracking(t, c, folder, figures)
    tendons = [name[len("tension:"):] for name in header if name.startswith("tension:")]
    contacts = [name[len("pn:"):] for name in header if name.startswith("pn:")]
    fingers = list(group_by_finger(contacts + tendons))
    if tendons:
        plot_tensions(t, c, tendons, fingers, info, folder, figures)
    if contacts:
        plot_contacts(t, c, contacts, fingers, info, folder, figures)
    if contacts or tendons:
        plot_margins(t, c, contacts, tendons, fingers, info, folder, figures)
    return figures


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("log")
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    folder = args.out or os.path.join(os.path.dirname(os.path.abspath(args.log)), "plots")
    try:
        figures = make_plots(args.log, folder)
    except (OSError, StopIteration, ValueError, KeyError) as e:
        print(f"plot_log.py: cannot plot {args.log}: {type(e).__name__}: {e}", file=sys.stderr)
        return 2
    for figure in figures.values():
        print(figure["path"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
