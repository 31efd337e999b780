"""The default manipulation from Python: the three-finger hand lifts the ball 5 mm and turns it
10 degrees in closed loop; the plot shows each contact's friction margin (mu p_n - |p_t|, N) on
the plant's own forces and the object's tracking error.

    .venv/bin/python python/examples/manipulation.py [--duration 3.5] [--out margins.png]
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

import biomorph  # noqa: E402

HAND = pathlib.Path(__file__).resolve().parents[2] / "models" / "hand3.xml"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default=str(HAND))
    parser.add_argument("--duration", type=float, default=3.5, help="simulated seconds")
    parser.add_argument("--out", default="margins.png", help="the plot (PNG)")
    args = parser.parse_args()

    model = biomorph.load_model(args.model)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    controller = biomorph.HandController(model, model_path=args.model)
    controller.reset(data)
    plant = biomorph.Plant(model)
    monitor = biomorph.PlantMonitor(model, data)

    period = round(1.0 / controller.settings["rate"] / model.opt.timestep)  # physics steps per update
    times, friction, tracking = [], [], []
    while data.time < args.duration:
        controller.step(data, period)
        monitor.observe(data)
        times.append(data.time)
        friction.append(monitor.margins["contact_friction"])
        tracking.append(controller.report.position_error * 1e3)

    figure, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for k, name in enumerate(plant.contact_names):
        top.plot(times, np.array(friction)[:, k], label=name, linewidth=0.8)
    top.axhline(0.0, color="k", linewidth=0.8)
    top.set_ylabel("friction margin mu p_n - |p_t| (N)")
    top.legend(ncol=4, fontsize="small")
    bottom.plot(times, tracking)
    bottom.set_ylabel("position error (mm)")
    bottom.set_xlabel("time (s)")
    figure.tight_layout()
    figure.savefig(args.out, dpi=120)
    worst = monitor.worst_contact
    print(f"worst contact margin {worst['value']:+.4f} N ({worst['where']} at t = {worst['time']:.3f} s); "
          f"plot: {args.out}")


if __name__ == "__main__":
    main()
