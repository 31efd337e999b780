"""Frames per second of MuJoCo's own Python renderer (mujoco.Renderer on OSMesa) for a model.

The baseline of render_bench: the same wheel, model, image size and frame schedule as biomorph's
renderer. MUJOCO_GL=osmesa is set here before mujoco is imported (the renderer picks its GL
context from it). The model's offscreen framebuffer is sized to the image, as biomorph's renderer
sizes its own, and the default free camera is used, as render_bench does.

  python mujoco_renderer_fps.py --model=M.xml [--plugin=libbiomorph_plugin.so] [--width=640]
         [--height=480] [--fps=30] [--seconds=2]

Simulates `seconds` of the model with mj_step; at every frame instant k / fps it updates the scene
and renders one RGB image into a preallocated array. Prints one line of key=value figures:
  frames, setup_s (model load to first context), render_s (sum of update_scene + render),
  render_median_ms (per frame), loop_s (the whole simulate+render loop), renderer (mjr_getRendererInfo).
Exit status 2 with a one-line message on bad input.
"""

import argparse
import os
import statistics
import sys
import time

os.environ["MUJOCO_GL"] = "osmesa"


def main():
  parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
  parser.add_argument("--model", required=True)
  parser.add_argument("--plugin", action="append", default=[],
                      help="plugin library to load with mj_loadPluginLibrary first")
  parser.add_argument("--width", type=int, default=640)
  parser.add_argument("--height", type=int, default=480)
  parser.add_argument("--fps", type=float, default=30.0)
  parser.add_argument("--seconds", type=float, default=2.0)
  args = parser.parse_args()
  if args.width <= 0 or args.height <= 0 or not args.fps > 0 or not args.seconds > 0:
    print("mujoco_renderer_fps: width, height, fps and seconds must be positive", file=sys.stderr)
    return 2

  import mujoco  # pylint: disable=g-import-not-at-top
  import numpy as np  # pylint: disable=g-import-not-at-top

  start = time.perf_counter()
  for library in args.plugin:
    mujoco.mj_loadPluginLibrary(library)
  try:
    model = mujoco.MjModel.from_xml_path(args.model)
  except ValueError as e:
    print(f"mujoco_renderer_fps: cannot load model '{args.model}': {e}".replace("\n", " "), file=sys.stderr)
    return 2
  model.vis.global_.offwidth = args.width
  model.vis.global_.offheight = args.height
  data = mujoco.MjData(model)
  mujoco.mj_forward(model, data)
  renderer = mujoco.Renderer(model, height=args.height, width=args.width)
  setup = time.perf_counter() - start
  info = mujoco.MjrRendererInfo() if hasattr(mujoco, "MjrRendererInfo") else None
  renderer_name = "?"
  if info is not None:
    mujoco.mjr_getRendererInfo(info)
    renderer_name = f"{info.renderer}/{info.backend}"

  image = np.empty((args.height, args.width, 3), dtype=np.uint8)
  per_frame = []
  k = 0
  loop_start = time.perf_counter()
  while data.time < args.seconds:
    # Frame k is taken at the first step time t >= k / fps (render/frame_clock.h's rule).
    while k / args.fps <= data.time + 1e-9 * max(1.0, abs(data.time)):
      t0 = time.perf_counter()
      renderer.update_scene(data)
      renderer.render(out=image)
      per_frame.append(time.perf_counter() - t0)
      k += 1
    mujoco.mj_step(model, data)
  loop = time.perf_counter() - loop_start
  renderer.close()
  print(f"frames={len(per_frame)} setup_s={setup:.4f} render_s={sum(per_frame):.4f} "
        f"render_median_ms={1e3 * statistics.median(per_frame):.3f} loop_s={loop:.4f} "
        f"renderer={renderer_name} mujoco={mujoco.__version__}")
  return 0


if __name__ == "__main__":
  sys.exit(main())
