"""Design-study throughput: cases per minute of one study on 1 and 2 local worker processes and on a
local Ray cluster, and the sweep's overhead per case against a bare `biomorph simulate` of the same
case (README.md, "Design studies").

The study varies the default hand's controller gain kp, each case DURATION s of simulated time. Each
way is timed as a whole run (biomorph.sweep into a fresh folder, the table and no report) of FEW and
of MANY cases, REPEATS times each, and the medians give the line wall = fixed + per_case x cases:
printed are the whole run of MANY cases (wall seconds, cases per minute), the fixed cost (start-up of
the workers, the table) and the sweep's own cost per case, per_case x workers - the bare simulate's
median wall time (what a case costs a worker beyond running simulate by hand). Ray is started once
(its start-up is printed apart, not counted in its runs).

    PYTHONPATH=build/python BIOMORPH_CLI=build/cli/biomorph .venv/bin/python bench/python/sweep_bench.py \
        [--few 4] [--many 12] [--duration 0.3] [--repeats 3] [--no-ray] [--one-thread]
"""

import argparse
import os
import pathlib
import platform
import statistics
import subprocess
import tempfile
import time

import biomorph.sweep

HAND = pathlib.Path(__file__).resolve().parents[2] / "models" / "hand3.xml"


def study(cases, duration, fixed):
    kps = [float(k) for k in range(600, 600 + 50 * cases, 50)]
    return {"model": str(HAND), "duration": duration, "set": dict(fixed),
            "vary": [{"name": "controller.kp", "values": kps}]}


def timed_sweep(spec, **how):
    with tempfile.TemporaryDirectory(prefix="sweep_bench_") as out:
        t0 = time.perf_counter()
        table = biomorph.sweep.sweep(spec, out=out, progress=False, report=False, **how)
        wall = time.perf_counter() - t0
    assert (table["verdict"] == "pass").all(), table[["controller.kp", "verdict"]]
    return wall


def bare_simulate(cli, duration, repeats, fixed):
    """Median wall seconds of the same case run by hand (no sweep)."""
    walls = []
    with tempfile.TemporaryDirectory(prefix="sweep_bench_bare_") as out:
        for _ in range(repeats):
            t0 = time.perf_counter()
            subprocess.run([cli, "simulate", str(HAND), "--duration", repr(duration), "--out", out, "--video", "none",
                            "--no-plots", "--quiet", "--set", "controller.kp=600.0"]
                           + ["--set=%s=%s" % kv for kv in fixed], check=True,
                           stdout=subprocess.DEVNULL)
            walls.append(time.perf_counter() - t0)
    return statistics.median(walls)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--few", type=int, default=4)
    ap.add_argument("--many", type=int, default=12)
    ap.add_argument("--duration", type=float, default=0.3)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-ray", action="store_true")
    ap.add_argument("--one-thread", action="store_true",
                    help="controller.worker=false: each case on one thread (the default hand's pipelined loop runs "
                         "its update on a second thread; the results are identical)")
    args = ap.parse_args()
    cli = biomorph.sweep.find_cli()
    fixed = [("controller.worker", "false")] if args.one_thread else []
    print("machine: %s, %d CPUs; %d and %d cases of %g s simulated, %d repeats (medians)%s"
          % (platform.processor() or platform.machine(), os.cpu_count(), args.few, args.many, args.duration,
             args.repeats, "; controller.worker=false" if args.one_thread else ""))
    bare = bare_simulate(cli, args.duration, max(args.repeats, 5), fixed)
    print("bare simulate: %.3f s per case (%.1f cases per minute on one core)" % (bare, 60.0 / bare))
    ways = [("1 process", {"workers": 1}, 1), ("2 processes", {"workers": 2}, 2)]
    if not args.no_ray:
        import ray
        t0 = time.perf_counter()
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
        print("ray start-up: %.1f s (not counted below)" % (time.perf_counter() - t0))
        ways.append(("ray, 2 CPUs", {"ray_address": "local"}, 2))
    print("%-12s %14s %14s %10s %18s" % ("way", "wall (s), %d" % args.many, "cases/minute", "fixed (s)",
                                          "overhead/case (s)"))
    for name, how, workers in ways:
        few = statistics.median(timed_sweep(study(args.few, args.duration, fixed), **how) for _ in range(args.repeats))
        many = statistics.median(timed_sweep(study(args.many, args.duration, fixed), **how) for _ in range(args.repeats))
        per_case = (many - few) / (args.many - args.few)
        print("%-12s %14.2f %14.1f %10.2f %18.3f" % (name, many, 60.0 * args.many / many, few - per_case * args.few,
                                                     per_case * workers - bare))
    if not args.no_ray:
        ray.shutdown()


if __name__ == "__main__":
    main()
