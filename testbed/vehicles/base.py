"""What a vehicle kind is: an MJCF model, its parameter dataclass, and how to read and write it.

A :class:`VehicleKind` is everything :mod:`testbed.plants.vehicles.world` needs to put n copies
of a vehicle in a MuJoCo world and to exchange states and commands with all of them at once
through index arrays (a :class:`KindIndex`, computed once). Register one with
:func:`testbed.register_vehicle`; the built-in kinds are the modules beside this one.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any, Protocol, TypeAlias

import mujoco
import numpy as np
import numpy.typing as npt

from tracking import PlanarState, RigidBodyState

FloatArray: TypeAlias = npt.NDArray[np.float64]
IntArray: TypeAlias = npt.NDArray[np.intp]

MODELS_DIR = Path(__file__).resolve().parents[2] / "models"
ROOT_BODY = "base"
MEDIUM_FILES: dict[str, Path] = {"air": MODELS_DIR / "scenes" / "air.xml", "sea": MODELS_DIR / "scenes" / "sea.xml"}


@dataclass(frozen=True)
class SceneInfo:
    """The medium a vehicle is put in: density kg/m³, viscosity Pa s, |gravity| m/s²."""

    density: float
    viscosity: float
    gravity: float


@cache
def _scene_options(medium: str) -> tuple[float, float, float]:
    option = mujoco.MjSpec.from_file(str(MEDIUM_FILES[medium])).option
    return float(option.density), float(option.viscosity), float(np.linalg.norm(option.gravity))


def scene_info(medium: str, density: float | None = None, viscosity: float | None = None) -> SceneInfo:
    """The medium's density, viscosity and gravity as its scene file gives them, with overrides."""
    rho, beta, g = _scene_options(medium)
    return SceneInfo(rho if density is None else density, beta if viscosity is None else viscosity, g)


@dataclass(frozen=True)
class KindIndex:
    """Index arrays of the n_k agents of one kind in a compiled model, computed once.

    agents: (n_k,) global agent numbers (0-based; MJCF prefix a{i}/). body: (n_k,) root body ids.
    qpos, qvel: (n_k, k) addresses of the kind's joints, in the order of ``VehicleKind.joints``.
    ctrl: (n_k, nu) actuator ids in the kind's ctrl layout. sensors: name -> (n_k, dim)
    sensordata addresses. base: (n_k, 3) world position of the root body at qpos = 0 (slide
    joints measure offsets from it). commands, forces: the arrays ``ctrl`` indexes for the
    commands and the measured actuator outputs when they are not MuJoCo's (compiled rotors:
    testbed.plants.vehicles.rotors); None: ``data.ctrl`` and ``data.actuator_force``.
    """

    kind: str
    agents: IntArray
    body: IntArray
    qpos: IntArray
    qvel: IntArray
    ctrl: IntArray
    sensors: dict[str, IntArray]
    base: FloatArray
    commands: FloatArray | None = None
    forces: FloatArray | None = None


class VehicleKind(Protocol):
    """A kind of vehicle (see the module docstring). Arrays are stacked over the kind's agents."""

    @property
    def name(self) -> str:
        """As scenarios spell it (``plant.vehicle``)."""
        ...

    @property
    def params_type(self) -> type:
        """The parameter dataclass; its defaults equal the MJCF file."""
        ...

    @property
    def mjcf(self) -> Path:
        """The vehicle file; its root body is named "base"."""
        ...

    @property
    def medium(self) -> str:
        """"air" or "sea": the scene it is put in."""
        ...

    @property
    def planar(self) -> bool:
        """Moves in the world xy plane only (needs a 2-D formation)."""
        ...

    @property
    def flying(self) -> bool:
        """Can hold an altitude (flies in planar formations at plant.altitude)."""
        ...

    @property
    def joints(self) -> tuple[str, ...]:
        """Unprefixed joint names, the order of KindIndex.qpos/qvel."""
        ...

    @property
    def actuators(self) -> tuple[str, ...]:
        """Unprefixed actuator names: the ctrl layout."""
        ...

    @property
    def sensors(self) -> tuple[str, ...]:
        """Unprefixed sensor names the kind reads."""
        ...

    def check(self, params: Any, scene: SceneInfo) -> None:
        """Raise ValueError naming the parameter if ``params`` cannot be realised in ``scene``."""
        ...

    def apply(self, spec: mujoco.MjSpec, params: Any, scene: SceneInfo) -> None:
        """Edit a copy of the vehicle's MJCF so that it equals ``params`` (masses, limits, lags)."""
        ...

    def initial_state(self, p0: FloatArray, v0: FloatArray, yaw0: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(qpos (n_k, nq), qvel (n_k, nv)) for world positions, velocities (n_k, 3) and yaws (n_k,)."""
        ...

    def hover_ctrl(self, params: Any) -> FloatArray | None:
        """Controls (nu,) (and actuator states) that hold the vehicle at hover, or None (no hover)."""
        ...

    def read_state(self, data: mujoco.MjData, index: KindIndex, gravity: FloatArray) -> RigidBodyState | PlanarState:
        """The measured state of every agent of the kind (the state type its trackers take)."""
        ...

    def positions(self, data: mujoco.MjData, index: KindIndex) -> FloatArray:
        """World positions (n_k, 3), m."""
        ...

    def velocities(self, data: mujoco.MjData, index: KindIndex) -> FloatArray:
        """World velocities (n_k, 3), m/s."""
        ...

    def acceleration_limits(self, params: Any, tracker: Any) -> tuple[float, float]:
        """(horizontal, vertical up) acceleration it sustains under ``tracker``, m/s²."""
        ...


def identity_quats(n: int) -> FloatArray:
    q = np.zeros((n, 4))
    q[:, 0] = 1.0
    return q


def set_drag(spec: mujoco.MjSpec, drag_coefficient: float, density: float, geom: str = "drag") -> None:
    """The blunt-drag coefficient of the ellipsoid fluid model on ``geom`` (a sphere of radius r) so
    that it applies -drag_coefficient |v| v (N) at ``density``: C_b = c_d / (density pi r²)."""
    g = spec.geom(geom)
    coefs = np.array(g.fluid_coefs)
    radius = float(g.size[0])
    coefs[0] = 0.0 if density <= 0.0 else drag_coefficient / (density * np.pi * radius**2)
    g.fluid_coefs = coefs


def fluid_guard(body: Any, scene: SceneInfo) -> None:
    """Where the world has a fluid, keep MuJoCo's inertia-box fluid model off ``body`` (its forces are
    computed elsewhere): a tiny massless ellipsoid-model geom with zero coefficients (its Stokes
    drag, 6 pi viscosity 1e-6 m, is all that remains: 1e-6 N s/m at 0.05 Pa s)."""
    if scene.density <= 0 and scene.viscosity <= 0:
        return
    body.add_geom(name="fluid_off", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[1e-6, 0, 0], mass=0.0,
                  contype=0, conaffinity=0, group=4, fluid_ellipsoid=1, fluid_coefs=[0, 0, 0, 0, 0])


def set_lag(actuator: Any, time_constant: float) -> None:
    """A first-order (``dyntype="filter"``) actuator's time constant, s."""
    dyn = np.array(actuator.dynprm)
    dyn[0] = time_constant
    actuator.dynprm = dyn
