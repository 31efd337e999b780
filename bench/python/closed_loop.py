"""Python closed-loop stepping overhead per control period, against the C++ loop.

Three ways to run the same closed loop on the default hand (delay = period, the model's
setting, or --delay none), each timed over the same simulated span, repeated, medians printed:
  cpp        controller.step(data, N): the whole span in one call (the C++ loop, as the CLI's)
  period     one controller.step(data, steps_per_period) call per control period
  python     a Python loop of controller.step(data) per physics step, plus a read of the contact
             forces, the tensions and the margins (PlantMonitor.observe) every control period
The overhead is the difference per control period (microseconds).

    PYTHONPATH=build/python .venv/bin/python bench/python/closed_loop.py [--span 0.5] [--repeats 7] [--delay none]
"""

import argparse
import os
import pathlib
import platform
import statistics
import time

import mujoco

import biomorph

HAND = pathlib.Path(__file__).resolve().parents[2] / "models" / "hand3.xml"


DELAY = None  # the model's (period); --delay none for the thesis's loop on one thread


def fresh(model):
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    controller = biomorph.HandController(model, delay=DELAY)
    controller.reset(data)
    controller.step(data, 50)  # past the first updates (allocation of warm starts, thread start)
    return data, controller


def run_cpp(model, steps, per_period):
    data, controller = fresh(model)
    t0 = time.perf_counter()
    controller.step(data, steps)
    return time.perf_counter() - t0


def run_period(model, steps, per_period):
    data, controller = fresh(model)
    t0 = time.perf_counter()
    for _ in range(steps // per_period):
        controller.step(data, per_period)
    return time.perf_counter() - t0


def run_python(model, steps, per_period):
    data, controller = fresh(model)
    plant = biomorph.Plant(model)
    monitor = biomorph.PlantMonitor(model, data)
    t0 = time.perf_counter()
    for step in range(steps):
        controller.step(data)
        if step % per_period == per_period - 1:
            plant.contact_forces(data)
            plant.tensions(data)
            monitor.observe(data)
            monitor.margins
    return time.perf_counter() - t0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--span", type=float, default=0.5, help="simulated seconds per run")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--delay", choices=["none", "period"], default=None,
                        help="override the model's command delay (default: the model's, period)")
    args = parser.parse_args()
    global DELAY
    DELAY = args.delay
    model = biomorph.load_model(HAND)
    controller = biomorph.HandController(model)
    per_period = round(1.0 / controller.settings["rate"] / model.opt.timestep)
    periods = round(args.span * controller.settings["rate"])
    steps = periods * per_period
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"{periods} control periods of {per_period} physics steps, {args.repeats} repeats")
    runs = {"cpp": run_cpp, "period": run_period, "python": run_python}
    times = {name: [] for name in runs}
    for _ in range(args.repeats):  # interleaved, so that the machine's load drifts over all three alike
        for name, run in runs.items():
            times[name].append(run(model, steps, per_period))
    medians = {name: statistics.median(t) for name, t in times.items()}
    for name in runs:
        print(f"{name:7s} median {medians[name] * 1e6 / periods:8.1f} us per control period "
              f"(real-time factor {args.span / medians[name]:.3f})")
    for name in ("period", "python"):
        print(f"overhead {name:7s} {(medians[name] - medians['cpp']) * 1e6 / periods:+8.1f} us per control period "
              f"({100.0 * (medians[name] / medians['cpp'] - 1.0):+.2f} %)")


if __name__ == "__main__":
    main()
