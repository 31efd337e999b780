"""How the per-step (physics) and per-update (control) costs grow with the number of fingers and
of hands.

Runs build/bench/controller/bench_controller (BM_PhysicsStep, BM_ControlUpdate/0) on hands of 2 to 5
fingers (models/gallery/hand2.xml, models/hand3.xml, models/gallery/hand4.xml and, when the
generator can run, `python -m biomorph.make_hand --set fingers=5`), and BM_PhysicsStep and
BM_EveryHand (one controller per hand, one update of each per control period) on 1, 2, 4 and 8
copies of the default hand in one model (bench/compose_hands.py). Prints tables of medians and
least-squares lines cost = a + b * count.

    PYTHONPATH=build/python .venv/bin/python bench/scaling.py [--repetitions 5] [--timestep DT]

Timings on a shared machine are noisy: the table gives medians of the repetitions; rerun it side
by side with anything it is compared with.
"""

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
BENCH = ROOT / "build" / "bench" / "controller" / "bench_controller"


def hands(tmp):
    out = [(2, ROOT / "models" / "gallery" / "hand2.xml"), (3, ROOT / "models" / "hand3.xml"),
           (4, ROOT / "models" / "gallery" / "hand4.xml")]
    five = pathlib.Path(tmp) / "hand5.xml"
    try:
        subprocess.run([sys.executable, "-m", "biomorph.make_hand", "--set", "fingers=5", "--out", str(five)],
                       check=True, capture_output=True, cwd=ROOT)
        out.append((5, five))
    except (subprocess.CalledProcessError, FileNotFoundError) as error:
        print("(no 5-finger hand: the generator failed: %s)" % getattr(error, "stderr", error), file=sys.stderr)
    return out


def medians(model, repetitions, timestep, filter="BM_PhysicsStep$|BM_ControlUpdate/0$"):
    cmd = [str(BENCH), "--model=%s" % model, "--benchmark_filter=%s" % filter,
           "--benchmark_repetitions=%d" % repetitions, "--benchmark_report_aggregates_only=true",
           "--benchmark_format=json"]
    if timestep:
        cmd.append("--timestep=%g" % timestep)
    result = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    out = {}
    for b in result["benchmarks"]:
        if b.get("aggregate_name") == "median":
            out[b["run_name"]] = b["real_time"]  # microseconds (the benchmarks' unit)
    return out


def fit(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    return my - b * mx, b


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--timestep", type=float, default=0.0, help="override every model's timestep (s)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        rows = []
        for fingers, model in hands(tmp):
            m = medians(model, args.repetitions, args.timestep)
            rows.append((fingers, m["BM_PhysicsStep"], m["BM_ControlUpdate/0"]))
        many = []
        for n in (1, 2, 4, 8):
            path = pathlib.Path(tmp) / ("hands%d.xml" % n)
            subprocess.run([sys.executable, str(ROOT / "bench" / "compose_hands.py"), str(n), "--out", str(path)],
                           check=True)
            m = medians(path, args.repetitions, args.timestep, "BM_PhysicsStep$|BM_EveryHand$")
            many.append((n, m["BM_PhysicsStep"], m["BM_EveryHand"]))
    print("| fingers | physics step (us) | control update (us) |")
    print("| --- | --- | --- |")
    for fingers, step, update in rows:
        print("| %d | %.1f | %.1f |" % (fingers, step, update))
    if len(rows) >= 2:
        xs = [r[0] for r in rows]
        a, b = fit(xs, [r[1] for r in rows])
        c, d = fit(xs, [r[2] for r in rows])
        print("physics step   ~ %.1f + %.1f us per finger" % (a, b))
        print("control update ~ %.1f + %.1f us per finger" % (c, d))
    print()
    print("| hands (3 fingers each) | physics step (us) | control period, every hand updated (us) | per hand (us) |")
    print("| --- | --- | --- | --- |")
    for n, step, period in many:
        print("| %d | %.1f | %.1f | %.1f |" % (n, step, period, period / n))
    a, b = fit([r[0] for r in many], [r[1] for r in many])
    c, d = fit([r[0] for r in many], [r[2] for r in many])
    print("physics step   ~ %.1f + %.1f us per hand" % (a, b))
    print("control period ~ %.1f + %.1f us per hand" % (c, d))


if __name__ == "__main__":
    main()
