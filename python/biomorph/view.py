"""python -m biomorph.view MODEL: a biomorph model in MuJoCo's interactive viewer.

The controller (the model's biomorph:controller element) runs in closed loop unless
--no-controller; the plugin draws the contact force arrows (MuJoCo's "Contact Force" flag, on by
default here) and the contact points. The simulation runs at real time, or as fast as it can
when that is slower; --duration stops it at a simulated time and keeps the window open
(--close-after closes it that many wall seconds later: for scripts and tests).
"""

import argparse
import sys
import time

import mujoco
import mujoco.viewer

import biomorph


def _arguments(argv):
    parser = argparse.ArgumentParser(prog="python -m biomorph.view", description=__doc__.splitlines()[0])
    parser.add_argument("model", help="MJCF file with biomorph plugins")
    parser.add_argument("--no-controller", action="store_true", help="the plant alone, motors at rest")
    parser.add_argument("--no-force-arrows", action="store_true", help="start with the force arrows off")
    parser.add_argument("--camera", default=None, help="a named camera of the model (default: the free camera)")
    parser.add_argument("--lookat", type=float, nargs=3, default=None, metavar=("X", "Y", "Z"),
                        help="free camera: point looked at (m; default: the model's statistic center)")
    parser.add_argument("--distance", type=float, default=None,
                        help="free camera: distance (m; default: the model's statistic extent)")
    parser.add_argument("--azimuth", type=float, default=None, help="free camera: azimuth (deg)")
    parser.add_argument("--elevation", type=float, default=None, help="free camera: elevation (deg)")
    parser.add_argument("--ui", action="store_true", help="show MuJoCo's side panels")
    parser.add_argument("--duration", type=float, default=None,
                        help="stop simulating at this simulated time (s); default: run until closed")
    parser.add_argument("--close-after", type=float, default=None,
                        help="close the viewer this many wall seconds after the simulation stopped")
    args = parser.parse_args(argv)
    for name in ("duration", "close_after", "distance"):
        value = getattr(args, name)
        if value is not None and not (value >= 0 and value < float("inf")):
            parser.error(f"--{name.replace('_', '-')} must be a finite number >= 0, not {value}")
    for name in ("azimuth", "elevation"):
        value = getattr(args, name)
        if value is not None and not abs(value) < float("inf"):
            parser.error(f"--{name} must be a finite number, not {value}")
    if args.lookat is not None and not all(abs(v) < float("inf") for v in args.lookat):
        parser.error(f"--lookat must be three finite numbers, not {args.lookat}")
    free = [args.lookat, args.distance, args.azimuth, args.elevation]
    if args.camera is not None and any(v is not None for v in free):
        parser.error(f"--camera {args.camera} is a model camera; --lookat, --distance, --azimuth and --elevation "
                     "apply only to the free camera")
    return args


def _set_camera(viewer, model, args):
    """The model camera args.camera, or the free camera looking at the model's statistic center."""
    camera = viewer.cam
    if args.camera is not None:
        camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        camera.fixedcamid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, args.camera)
        return
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = args.lookat if args.lookat is not None else model.stat.center
    camera.distance = args.distance if args.distance is not None else model.stat.extent
    if args.azimuth is not None:
        camera.azimuth = args.azimuth
    if args.elevation is not None:
        camera.elevation = args.elevation


def main(argv=None) -> int:
    args = _arguments(argv)
    try:
        model = biomorph.load_model(args.model)
    except ValueError as error:
        print(f"biomorph.view: {error}", file=sys.stderr)
        return 2
    if args.camera is not None and mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, args.camera) < 0:
        print(f"biomorph.view: {args.model}: no camera named '{args.camera}'", file=sys.stderr)
        return 2
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    controller = None
    if not args.no_controller and biomorph.has_controller(model):
        controller = biomorph.HandController(model, model_path=args.model)
        controller.reset(data)

    with mujoco.viewer.launch_passive(model, data, show_left_ui=args.ui, show_right_ui=args.ui) as viewer:
        with viewer.lock():
            viewer.opt.flags[mujoco.mjtVisFlag.mjVIS_CONTACTFORCE] = not args.no_force_arrows
            _set_camera(viewer, model, args)
        wall_start = time.monotonic()
        sim_start = data.time
        stopped_at = None
        while viewer.is_running():
            if stopped_at is None:
                # Simulate up to the present wall time (at most 1/30 s of it per frame).
                target = sim_start + (time.monotonic() - wall_start)
                frame_end = time.monotonic() + 1.0 / 30.0
                with viewer.lock():
                    while data.time < target and time.monotonic() < frame_end:
                        if args.duration is not None and data.time >= args.duration:
                            break
                        if controller:
                            controller.step(data)
                        else:
                            mujoco.mj_step(model, data)
                    if args.duration is not None and data.time >= args.duration:
                        mujoco.mj_forward(model, data)  # the plugin's outputs at the final state
                        stopped_at = time.monotonic()
                        print(f"biomorph.view: simulated to t = {data.time:.4f} s", flush=True)
            viewer.sync()
            if stopped_at is not None and args.close_after is not None:
                if time.monotonic() - stopped_at >= args.close_after:
                    break
            time.sleep(0.005)
    return 0


if __name__ == "__main__":
    sys.exit(main())
