"""pip install . from the repository (scikit-build-core through this CMake project) gives a
package that imports and runs from where pip put it: the extension and biomorph's libraries in
biomorph/, one file each (a wheel has no links), found through RUNPATH $ORIGIN, and MuJoCo's
library through the mujoco package next to it.

    python pip_install_test.py SOURCE_DIR WORK_DIR
"""

import os
import pathlib
import shutil
import subprocess
import sys

source, work = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
shutil.rmtree(work, ignore_errors=True)
target = work / "site"
subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                "--no-build-isolation", "--no-deps", "--target", str(target), f"--config-settings=build-dir={work / 'build'}",
                str(source)], check=True)

package = target / "biomorph"
libraries = sorted(p.name for p in package.iterdir() if ".so" in p.name)
expected = ["_biomorph", "libbiomorph_controller.so", "libbiomorph_plugin.so"]
assert len(libraries) == 3 and all(any(name.startswith(e) for name in libraries) for e in expected), libraries
assert not any(p.is_symlink() for p in package.iterdir())
extension = next(package.glob("_biomorph*.so"))
dynamic = subprocess.run(["readelf", "-d", str(extension)], check=True, capture_output=True, text=True).stdout
assert "[$ORIGIN:$ORIGIN/../mujoco]" in dynamic, dynamic

check = f"""
import biomorph, mujoco, pathlib
assert pathlib.Path(biomorph.__file__).parent == pathlib.Path({str(package)!r}), biomorph.__file__
model = biomorph.load_model({str(source / 'models' / 'hand3.xml')!r})
data = mujoco.MjData(model)
mujoco.mj_forward(model, data)
controller = biomorph.HandController(model)
controller.reset(data)
controller.step(data, 100)
assert controller.report.ok and controller.report.updates >= 15, controller.report  # 20 periods
print("installed biomorph", biomorph.__version__, "for MuJoCo", biomorph.MUJOCO_VERSION, "runs")
"""
env = dict(os.environ, PYTHONPATH=str(target))
subprocess.run([sys.executable, "-c", check], check=True, env=env, cwd=work)
