"""Type stubs of biomorph._biomorph (python/src): the engine plugins' queries and the hand controller."""

from typing import Callable, Optional, Sequence, TypedDict

import mujoco
import numpy as np
import numpy.typing as npt

MUJOCO_VERSION: str

class ConfigError(ValueError): ...
class SurfaceError(ValueError): ...

class Margins(TypedDict):
    contact_normal: npt.NDArray[np.float64]    # (num_contacts,) p_n - f_min, N
    contact_friction: npt.NDArray[np.float64]  # (num_contacts,) mu p_n - |p_t|, N
    contact_module: npt.NDArray[np.float64]    # (num_contacts,) f_max - |p|, N
    tendon_lower: npt.NDArray[np.float64]      # (num_tendons,) t - t_min, N
    tendon_upper: npt.NDArray[np.float64]      # (num_tendons,) t_max - t, N

class CommandedForces(TypedDict):
    contacts: dict[str, list[float]]  # name -> preload-key components (N, N m)
    tendons: dict[str, float]         # name -> tension (N)

class WorstMargin(TypedDict):
    value: float  # N
    where: str
    time: float   # s

def plugins_registered() -> bool: ...
def has_controller(model: mujoco.MjModel) -> bool: ...
def _live_instances() -> int: ...

class Plant:
    def __init__(self, model: mujoco.MjModel) -> None: ...
    @property
    def num_contacts(self) -> int: ...
    @property
    def num_tendons(self) -> int: ...
    @property
    def contact_names(self) -> list[str]: ...
    @property
    def tendon_names(self) -> list[str]: ...
    def contact_index(self, name: str) -> int: ...
    def tendon_index(self, name: str) -> int: ...
    def contact_forces(self, data: mujoco.MjData) -> npt.NDArray[np.float64]: ...       # (nc, 6), contact frame
    def contact_deflections(self, data: mujoco.MjData) -> npt.NDArray[np.float64]: ...  # (nc, 6), contact frame
    def contact_coordinates(self, data: mujoco.MjData) -> npt.NDArray[np.float64]: ...  # (nc, 5) eta
    def contact_charts(self, data: mujoco.MjData) -> npt.NDArray[np.int32]: ...  # (nc, 2) atlas chart of alpha1, alpha2
    def contact_origins(self, data: mujoco.MjData) -> npt.NDArray[np.float64]: ...      # (nc, 3), world, m
    def contact_rotations(self, data: mujoco.MjData) -> npt.NDArray[np.float64]: ...    # (nc, 3, 3) R_WC
    def contact_frame_velocities(self, data: mujoco.MjData) -> npt.NDArray[np.float64]: ...  # (nc, 6) [v; w], world
    def separated(self, data: mujoco.MjData) -> npt.NDArray[np.bool_]: ...
    def slipping(self, data: mujoco.MjData) -> npt.NDArray[np.bool_]: ...
    def contact_status(self, data: mujoco.MjData) -> list[str]: ...
    def tensions(self, data: mujoco.MjData) -> npt.NDArray[np.float64]: ...        # (nt,), N
    def tendon_lengths(self, data: mujoco.MjData) -> npt.NDArray[np.float64]: ...  # (nt,), m
    def tendon_stretches(self, data: mujoco.MjData) -> npt.NDArray[np.float64]: ...  # (nt,), m
    def potential_energy(self, data: mujoco.MjData) -> float: ...  # J
    def margins(self, data: mujoco.MjData) -> Margins: ...
    def reseat(self, data: mujoco.MjData) -> None: ...

class PlantMonitor:
    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None: ...
    def observe(self, data: mujoco.MjData) -> None: ...
    @property
    def margins(self) -> Margins: ...
    @property
    def worst_contact(self) -> WorstMargin: ...
    @property
    def worst_tendon(self) -> WorstMargin: ...
    @property
    def separations(self) -> int: ...
    @property
    def non_finite(self) -> bool: ...
    @property
    def observations(self) -> int: ...

class ControlReport:
    time: float
    updates: int
    attempts: int
    position_error: float     # m
    orientation_error: float  # rad
    internal_dimension: int
    iterations: int
    commanded_margin: float   # N
    clamped_motors: int
    ok: bool
    message: str
    @property
    def optimizer_status(self) -> str: ...
    @property
    def worst_constraint(self) -> tuple[str, int]: ...
    @property
    def reference_position(self) -> npt.NDArray[np.float64]: ...    # (3,), world, m
    @property
    def reference_quaternion(self) -> npt.NDArray[np.float64]: ...  # (4,) w, x, y, z

class HandController:
    def __init__(self, model: mujoco.MjModel, *, model_path: str = "", object: Optional[str] = None,
                 delay: Optional[str] = None,
                 worker: Optional[bool] = None, waypoints: Optional[npt.ArrayLike] = None,
                 trajectory: Optional[Callable[[npt.NDArray[np.float64], npt.NDArray[np.float64]],
                                               Callable[[float], tuple]]] = None) -> None: ...
    def reset(self, data: mujoco.MjData) -> None: ...
    def step(self, data: mujoco.MjData, nstep: int = 1) -> bool: ...
    def update(self, data: mujoco.MjData) -> bool: ...
    def update_now(self, data: mujoco.MjData) -> None: ...
    def commanded_forces(self, data: mujoco.MjData) -> CommandedForces: ...  # fbar* of the last update
    @property
    def report(self) -> ControlReport: ...
    @property
    def settings(self) -> dict: ...
    @property
    def latency(self) -> float: ...
    @property
    def object_body(self) -> int: ...
    @property
    def dofs(self) -> list[int]: ...       # the hand's dofs, ascending (the object's among them)
    @property
    def bodies_left_out(self) -> str: ...  # the moving bodies not this controller's, '' if none

def step_hands(data: mujoco.MjData, controllers: Sequence[HandController], nstep: int = 1) -> bool: ...

class Surface:
    def __init__(self, kind: str, params: Sequence[float]) -> None: ...
    @property
    def kind(self) -> str: ...
    # alpha = (u, v); every result in the surface frame S.
    def point(self, alpha: Sequence[float]) -> npt.NDArray[np.float64]: ...     # (3,) m
    def normal(self, alpha: Sequence[float]) -> npt.NDArray[np.float64]: ...    # (3,) outward unit
    def chart(self, alpha: Sequence[float]) -> dict[str, npt.NDArray[np.float64]]: ...  # c, c_u, ... c_vv
    def gauss_frame(self, alpha: Sequence[float]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def metric(self, alpha: Sequence[float]) -> npt.NDArray[np.float64]: ...     # (2, 2) M, eq. 1.39
    def curvature(self, alpha: Sequence[float]) -> npt.NDArray[np.float64]: ...  # (2, 2) K, eq. 1.41
    def torsion(self, alpha: Sequence[float]) -> npt.NDArray[np.float64]: ...    # (2,) T, eq. 1.39
    def project(self, p_S: Sequence[float], alpha_guess: Sequence[float]) -> npt.NDArray[np.float64]: ...
    def domain(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], bool]: ...
    def regularity(self, alpha: Sequence[float]) -> float: ...  # [0, 1], 0 at a singular point: cos(latitude)
    @property
    def alternative_charts(self) -> list[Surface]: ...  # the atlas beyond this chart (sphere, ellipsoid)
