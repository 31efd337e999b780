"""Type stubs of the biomorph package."""

import os
from typing import Union

import mujoco

from biomorph._biomorph import (ConfigError as ConfigError, ControlReport as ControlReport,
                                HandController as HandController, Plant as Plant, PlantMonitor as PlantMonitor,
                                Surface as Surface, SurfaceError as SurfaceError,
                                has_controller as has_controller, plugins_registered as plugins_registered,
                                step_hands as step_hands)

__version__: str
MUJOCO_VERSION: str

def load_model(path: Union[str, os.PathLike]) -> mujoco.MjModel: ...

# The design-study runner, imported on first use; the module is callable: biomorph.sweep(study, out=...).
from biomorph import sweep as sweep
