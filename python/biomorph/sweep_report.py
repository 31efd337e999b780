"""The sweep's short report, written next to its table (matplotlib, Agg): for each varied numeric
parameter the smallest plant margin of every case against it, coloured by verdict; for a study of two
listed or gridded parameters the pass/fail map over their grid; and report.md, which lists them with
the counts."""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLORS = {"pass": "tab:green", "fail": "tab:red", "diverged": "tab:purple", "error": "tab:gray"}


def _numeric(column):
    return column.map(lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)).all()


def _file(name):
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def _save(fig, folder, name):
    path = os.path.join(folder, name)
    tmp = os.path.join(folder, "." + name + ".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, path)
    return name


def write(table, study, folder):
    """Writes the plots and report.md into `folder`; returns the plots' file names."""
    os.makedirs(folder, exist_ok=True)
    margin = np.fmin(table["contact_margin"].astype(float), table["tendon_margin"].astype(float))
    written = []
    for name in study.varied():
        if not _numeric(table[name]):
            continue
        fig, ax = plt.subplots(figsize=(6, 4))
        for verdict, color in COLORS.items():
            rows = table["verdict"] == verdict
            if rows.any():
                ax.scatter(table.loc[rows, name].astype(float), margin[rows], color=color, label=verdict, s=24)
        ax.axhline(0.0, color="black", lw=0.8)
        ax.set_xlabel(name)
        ax.set_ylabel("smallest plant margin over the run (N)")
        ax.set_title("margin against %s" % name)
        ax.legend(fontsize=8)
        fig.tight_layout()
        written.append(_save(fig, folder, "margin_%s.png" % _file(name)))
    grid = [p for p in study.parameters if p.random is None]
    if len(study.parameters) == 2 and len(grid) == 2 and all(_numeric(table[p.name]) for p in grid):
        x, y = grid[1].name, grid[0].name
        fig, ax = plt.subplots(figsize=(6, 5))
        for verdict, color in COLORS.items():
            rows = table["verdict"] == verdict
            if rows.any():
                ax.scatter(table.loc[rows, x].astype(float), table.loc[rows, y].astype(float), color=color,
                           label=verdict, s=160, marker="s")
        for xi, yi, m in zip(table[x].astype(float), table[y].astype(float), margin):
            if np.isfinite(m):
                ax.annotate("%+.2g N" % m, (xi, yi), xytext=(0, 11), textcoords="offset points", fontsize=8,
                            ha="center", va="bottom")
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.set_title("pass/fail map (each case's smallest plant margin)")
        ax.margins(0.15)
        ax.legend(fontsize=8, loc="best")
        fig.tight_layout()
        written.append(_save(fig, folder, "pass_fail_map.png"))
    counts = table["verdict"].value_counts()
    lines = ["# Sweep report", "", "study: %s" % (study.path or "(a dict)"), "",
             "| verdict | cases |", "| --- | --- |"]
    lines += ["| %s | %d |" % (v, counts.get(v, 0)) for v in COLORS]
    lines += ["", "table: ../table.parquet, ../table.csv", ""] + ["![%s](%s)" % (w, w) for w in written]
    tmp = os.path.join(folder, ".report.md.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
    os.replace(tmp, os.path.join(folder, "report.md"))
    return written
