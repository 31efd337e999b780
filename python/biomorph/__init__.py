"""biomorph: biomorphic hands on MuJoCo.

Importing biomorph registers its engine plugins, ``biomorph.contact`` (virtual-spring rolling
contacts) and ``biomorph.tendon`` (tension-only elastic tendons), with the ``mujoco`` package, so
``mujoco.MjModel.from_xml_path`` loads models that declare them under ``<extension>``; it refuses
a ``mujoco`` of another version than the one biomorph was built against.

    import mujoco, biomorph
    model = biomorph.load_model("models/hand3.xml")
    data = mujoco.MjData(model)
    controller = biomorph.HandController(model)
    mujoco.mj_forward(model, data)
    controller.reset(data)
    controller.step(data, 1000)              # 1000 physics steps of model.opt.timestep
    plant = biomorph.Plant(model)
    mujoco.mj_forward(model, data)
    plant.contact_forces(data)               # (contacts, 6) in each contact frame, N and N m
    plant.margins(data)["contact_friction"]  # mu p_n - |p_t| per contact, N

Units are SI (m, rad, N, N m, s); frames are named in each method's docstring.
"""

import os as _os

import mujoco as _mujoco

from biomorph._build_info import MUJOCO_VERSION as _BUILT_FOR_MUJOCO
from biomorph._build_info import VERSION as __version__

if _mujoco.__version__ != _BUILT_FOR_MUJOCO:
    raise ImportError(
        f"biomorph {__version__} was built for MuJoCo {_BUILT_FOR_MUJOCO}, but the mujoco package "
        f"imported is {_mujoco.__version__} ({_os.path.dirname(_mujoco.__file__)}): install "
        f"mujoco=={_BUILT_FOR_MUJOCO} (pip install -r requirements.txt) or rebuild biomorph against it")

from biomorph._biomorph import (  # noqa: E402  (after the version check: this loads the plugin)
    ConfigError,
    ControlReport,
    HandController,
    Plant,
    PlantMonitor,
    Surface,
    SurfaceError,
    has_controller,
    plugins_registered,
    step_hands,
)

if not plugins_registered():
    raise ImportError("biomorph: the engine plugins did not register with libmujoco "
                      "(see MuJoCo's warning above)")

MUJOCO_VERSION = _BUILT_FOR_MUJOCO


def load_model(path) -> _mujoco.MjModel:
    """The model in MJCF file `path` (str or os.PathLike), with biomorph's plugins.

    Raises ValueError with MuJoCo's compiler message, which for a bad plugin configuration names
    the instance, the key and the value, folded onto one line.
    """
    try:
        return _mujoco.MjModel.from_xml_path(_os.fspath(path))
    except ValueError as error:
        raise ValueError(" ".join(str(error).split())) from None


__all__ = [
    "ConfigError",
    "ControlReport",
    "HandController",
    "MUJOCO_VERSION",
    "Plant",
    "PlantMonitor",
    "Surface",
    "SurfaceError",
    "has_controller",
    "load_model",
    "plugins_registered",
]


def __getattr__(name):
    # biomorph.sweep, the design-study runner (a callable module: biomorph.sweep(study, out=...)),
    # imported on first use so that `import biomorph` does not load pandas.
    if name == "sweep":
        import importlib
        return importlib.import_module("biomorph.sweep")
    raise AttributeError("module 'biomorph' has no attribute %r" % name)
