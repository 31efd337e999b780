#!/usr/bin/env python3
"""Plots from a `biomorph simulate` log (CSV + its JSON sidecar), as PNG files:

  tracking_error.png     object position (mm) and orientation (deg) error over time (thesis Fig. 4.7)
  object_trajectory.png  object position against the reference (thesis Fig. 4.8)
  tensions.png           every tendon tension with its bounds
  contact_forces.png     normal forces with f_min, and friction-cone margins mu p_n - |p_t|

Usage: plot_log.py LOG.csv [--out FOLDER]   (default FOLDER: plots/ beside the log)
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


def read_log(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        columns = {name: [] for name in header}
        for row in reader:
            for name, value in zip(header, row):
                columns[name].append(float(value))
    return header, columns


def sidecar(path):
    stem, _ = os.path.splitext(path)
    try:
        with open(stem + ".json") as f:
            return json.load(f)
    except OSError:
        return {}


def save(fig, folder, name):
    fig.tight_layout()
    path = os.path.join(folder, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("log")
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    try:
        header, c = read_log(args.log)
    except (OSError, StopIteration, ValueError) as e:
        print(f"plot_log.py: cannot read {args.log}: {e}", file=sys.stderr)
        return 2
    info = sidecar(args.log)
    bounds = info.get("bounds", {})
    folder = args.out or os.path.join(os.path.dirname(os.path.abspath(args.log)), "plots")
    os.makedirs(folder, exist_ok=True)
    t = c["time"]
    written = []

    if "position_error_mm" in c:
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
        axes[0].plot(t, c["position_error_mm"], color="tab:blue")
        axes[0].set_ylabel("position error (mm)")
        axes[1].plot(t, c["orientation_error_deg"], color="tab:red")
        axes[1].set_ylabel("orientation error (deg)")
        axes[1].set_xlabel("time (s)")
        axes[0].set_title("Object tracking error")
        for ax in axes:
            ax.grid(True, alpha=0.3)
        written.append(save(fig, folder, "tracking_error.png"))

        fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 6))
        for ax, axis in zip(axes, "xyz"):
            ax.plot(t, [1e3 * v for v in c["p" + axis]], label="object")
            ax.plot(t, [1e3 * v for v in c["ref_p" + axis]], "--", label="reference")
            ax.set_ylabel(f"{axis} (mm)")
            ax.grid(True, alpha=0.3)
        axes[0].legend(loc="best")
        axes[0].set_title("Object position against the reference")
        axes[-1].set_xlabel("time (s)")
        written.append(save(fig, folder, "object_trajectory.png"))

    tendons = [name for name in header if name.startswith("tension:")]
    if tendons:
        fig, ax = plt.subplots(figsize=(8, 5))
        for name in tendons:
            ax.plot(t, c[name], linewidth=0.8)
        tb = bounds.get("tendons", [])
        lows = [b["tmin"] for b in tb if b.get("tmin") is not None]
        highs = [b["tmax"] for b in tb if b.get("tmax") is not None]
        if lows:
            ax.axhline(min(lows), color="k", linestyle="--", linewidth=1, label="t_min")
        if highs:
            ax.axhline(max(highs), color="k", linestyle=":", linewidth=1, label="t_max")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("tension (N)")
        ax.set_title(f"Tendon tensions ({len(tendons)} tendons)")
        ax.grid(True, alpha=0.3)
        if lows or highs:
            ax.legend(loc="best")
        written.append(save(fig, folder, "tensions.png"))

    contacts = [name[3:] for name in header if name.startswith("pn:")]
    if contacts:
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
        for name in contacts:
            axes[0].plot(t, c["pn:" + name], linewidth=0.8, label=name)
            axes[1].plot(t, c["margin_friction:" + name], linewidth=0.8, label=name)
        cb = bounds.get("contacts", [])
        fmins = [b["fmin"] for b in cb if b.get("fmin") is not None]
        if fmins:
            axes[0].axhline(max(fmins), color="k", linestyle="--", linewidth=1, label="f_min")
        axes[1].axhline(0.0, color="k", linestyle="--", linewidth=1)
        axes[0].set_ylabel("normal force p_n (N)")
        axes[1].set_ylabel("mu p_n - |p_t| (N)")
        axes[1].set_xlabel("time (s)")
        axes[0].set_title("Contact normal forces and friction-cone margins")
        for ax in axes:
            ax.grid(True, alpha=0.3)
        if len(contacts) <= 12:
            axes[0].legend(loc="upper right", fontsize=6, ncol=3)
        written.append(save(fig, folder, "contact_forces.png"))

    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
