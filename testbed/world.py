"""Assemble MuJoCo worlds of many vehicles and read/write them with index arrays.

``build_world`` loads a medium scene (models/scenes/air.xml or sea.xml), attaches one copy of a
vehicle file per agent with the prefix ``a{i}/`` (i from 0, in the order given), after editing the
copy so that the MJCF equals the agent's parameter dataclass (tracking.PointMassParams,
QuadrotorParams, VesselParams). Several kinds can share a world.

``World`` keeps, per vehicle kind, numpy index arrays into qpos, qvel, qacc, ctrl,
actuator_force and sensordata computed once; reading or writing all agents of a kind is one
fancy-index gather or scatter, with no Python loop over agents per step.

Timing of what ``read_state`` returns after ``step``: position, orientation and velocities are
those of the current state (``data.time``, from qpos/qvel); measured accelerations and actuator
forces are those the last physics step computed, one timestep earlier (``data.time - timestep``),
as an onboard accelerometer would report them. ``step`` refreshes the kinematics so that
``data.xpos`` matches ``read_state(...).position``.

Ctrl layout per kind (columns of ``write_ctrl``):
    point_mass:            thrust_x, thrust_y, thrust_z (world, N)
    quadrotor:             rotor0 .. rotor3 (N; PX4 quad-X order, see models/quadrotor)
    vessel:                force_surge (N), force_sway (N), moment_yaw (N m), body frame
    vessel_underactuated:  force_surge (N), moment_yaw (N m)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, TypeAlias

import mujoco
import numpy as np
import numpy.typing as npt

from tracking import PlanarState, PointMassParams, QuadrotorParams, RigidBodyState, VesselParams
from tracking.quadrotor import ROTOR_SPIN, rotor_positions
from tracking.rotations import quat_to_rotmat, yaw_quat

FloatArray: TypeAlias = npt.NDArray[np.float64]
IntArray: TypeAlias = npt.NDArray[np.intp]

VehicleKind = Literal["point_mass", "quadrotor", "vessel", "vessel_underactuated"]
Medium = Literal["air", "sea"]
VehicleParams: TypeAlias = PointMassParams | QuadrotorParams | VesselParams
Integrator = Literal["euler", "rk4", "implicit", "implicitfast", "discrete"]

MODELS_DIR = Path(__file__).resolve().parent.parent / "models"
VEHICLE_FILES: dict[str, Path] = {
    "point_mass": MODELS_DIR / "point_mass_quadrotor" / "point_mass_quadrotor.xml",
    "quadrotor": MODELS_DIR / "quadrotor" / "quadrotor.xml",
    "vessel": MODELS_DIR / "vessel" / "vessel.xml",
    "vessel_underactuated": MODELS_DIR / "vessel" / "vessel_underactuated.xml",
}
MEDIUM_FILES: dict[str, Path] = {"air": MODELS_DIR / "scenes" / "air.xml", "sea": MODELS_DIR / "scenes" / "sea.xml"}
ACTUATORS: dict[str, tuple[str, ...]] = {
    "point_mass": ("thrust_x", "thrust_y", "thrust_z"),
    "quadrotor": ("rotor0", "rotor1", "rotor2", "rotor3"),
    "vessel": ("force_surge", "force_sway", "moment_yaw"),
    "vessel_underactuated": ("force_surge", "moment_yaw"),
}
JOINTS: dict[str, tuple[str, ...]] = {
    "point_mass": ("x", "y", "z"),
    "quadrotor": ("root",),
    "vessel": ("x", "y", "yaw"),
    "vessel_underactuated": ("x", "y", "yaw"),
}
PARAMS_TYPE: dict[str, type] = {
    "point_mass": PointMassParams,
    "quadrotor": QuadrotorParams,
    "vessel": VesselParams,
    "vessel_underactuated": VesselParams,
}
PLANAR_KINDS = ("vessel", "vessel_underactuated")
ROOT_BODY = "base"

# Collision filtering (a pair collides if contype_a & conaffinity_b or contype_b & conaffinity_a).
# World geoms keep contype = conaffinity = 1. Flying agents get (2, 1): they touch the world
# (the floor) but never each other; with collide=True they keep the file's (1, 1). Vessels have
# no vertical motion, so they never touch world geoms (a floor at z = 0 would pin them): (0, 0),
# or (4, 4) with collide=True, so that vessels touch vessels only.
_COLLISION_BITS: dict[tuple[bool, bool], tuple[int, int] | None] = {
    # (planar, collide) -> (contype, conaffinity); None keeps the file's values
    (False, False): (2, 1),
    (False, True): None,
    (True, False): (0, 0),
    (True, True): (4, 4),
}


def default_params(kind: str) -> VehicleParams:
    """The parameter dataclass whose defaults equal the vehicle file of ``kind``."""
    params: VehicleParams = PARAMS_TYPE[kind]()
    return params


def drag_fluidcoef(drag_coefficient: float, density: float, radius: float) -> float:
    """Blunt-drag coefficient of the ellipsoid fluid model for a sphere of ``radius`` m giving
    -drag_coefficient |v| v (N) at ``density`` kg/m^3: Cb = c_d / (density pi r^2); 0 if density is 0."""
    if density <= 0.0:
        return 0.0
    return drag_coefficient / (density * math.pi * radius**2)


@dataclass(frozen=True)
class VesselHydrodynamics:
    """How VesselParams are realised in MuJoCo at a given medium density and viscosity.

    Quadratic surge and sway damping come from MuJoCo's inertia-box fluid model, which applies
    -2 rho r_j r_k |v_i| v_i along each body axis (and -rho r_z (r_x^4 + r_y^4) |r| r / 2 in yaw),
    r being the half-sizes of the body's equivalent inertia box. The box is chosen through the
    body inertia (Ixx, Iyy do not affect a planar vessel otherwise) and, where needed, by moving
    part of the mass and yaw inertia into joint armature (exact: the planar joints are world x, y
    and yaw, and the mass is isotropic). Linear damping: body-frame site dampers (surge, sway,
    exact) and the yaw hinge's damping, both net of the fluid model's viscous terms.

    body_mass: kg. body_inertia: (Ixx, Iyy, Izz) kg m^2. slide_armature: kg on joints x and y.
    yaw_armature: kg m^2. damper: (surge, sway) N s/m, the site dampers' coefficients.
    yaw_damping: (linear N m s, quadratic N m s^2) of the hinge. semi_axes: inertia box (m).
    """

    body_mass: float
    body_inertia: tuple[float, float, float]
    slide_armature: float
    yaw_armature: float
    damper: tuple[float, float]
    yaw_damping: tuple[float, float]
    semi_axes: tuple[float, float, float]


def vessel_hydrodynamics(params: VesselParams, density: float, viscosity: float = 0.0) -> VesselHydrodynamics:
    """MJCF numbers that make MuJoCo's vessel equal the Fossen model of ``params`` (see above)."""
    m, iz = params.mass, params.inertia_z
    du, dv, dr = params.linear_damping
    duu, dvv, drr = params.quadratic_damping
    if density <= 0.0 or duu <= 0.0 or dvv <= 0.0:
        raise ValueError(
            "vessels need density > 0 and positive surge and sway quadratic damping "
            f"(got density {density}, quadratic_damping {params.quadratic_damping})"
        )
    q = duu / dvv  # r_y / r_x
    if drr > 0.0:
        rx = (4.0 * drr / (dvv * (1.0 + q**4))) ** (1.0 / 3.0)
        body_mass = min(m, 3.0 * iz / (rx**2 * (1.0 + q**2)))
    else:
        body_mass = m
        rx = math.sqrt(3.0 * iz / (m * (1.0 + q**2)))
    ry = q * rx
    rz = dvv / (2.0 * density * rx)
    body_izz = body_mass * rx**2 * (1.0 + q**2) / 3.0
    yaw_quadratic = drr - 0.5 * density * rz * (rx**4 + ry**4)  # hinge share of N_|r|r
    if abs(yaw_quadratic) < 1e-12 * max(drr, 1.0):
        yaw_quadratic = 0.0  # the fluid model supplies all of it (rounding)
    r_eq = (rx + ry + rz) / 3.0
    viscous_linear = 6.0 * math.pi * viscosity * r_eq
    viscous_yaw = 8.0 * math.pi * viscosity * r_eq**3
    return VesselHydrodynamics(
        body_mass=body_mass,
        body_inertia=(body_mass / 3.0 * (ry**2 + rz**2), body_mass / 3.0 * (rx**2 + rz**2), body_izz),
        slide_armature=m - body_mass,
        yaw_armature=max(iz - body_izz, 0.0),
        damper=(du - viscous_linear, dv - viscous_linear),
        yaw_damping=(dr - viscous_yaw, yaw_quadratic),
        semi_axes=(rx, ry, rz),
    )


def _apply_point_mass(spec: mujoco.MjSpec, p: PointMassParams, density: float) -> None:
    spec.body(ROOT_BODY).mass = p.mass
    h = p.max_horizontal_thrust
    for name, lo, hi in (("thrust_x", -h, h), ("thrust_y", -h, h), ("thrust_z", 0.0, p.max_thrust)):
        act = spec.actuator(name)
        act.ctrlrange = [lo, hi]
        dyn = np.array(act.dynprm)
        dyn[0] = p.time_constant
        act.dynprm = dyn
    _apply_drag(spec, p.drag_coefficient, density)


def _apply_drag(spec: mujoco.MjSpec, drag_coefficient: float, density: float) -> None:
    geom = spec.geom("drag")
    coefs = np.array(geom.fluid_coefs)
    coefs[0] = drag_fluidcoef(drag_coefficient, density, float(geom.size[0]))
    geom.fluid_coefs = coefs


def _apply_quadrotor(spec: mujoco.MjSpec, p: QuadrotorParams, density: float) -> None:
    body = spec.body(ROOT_BODY)
    body.mass = p.mass
    body.inertia = list(p.inertia)
    pos = rotor_positions(p)
    for i in range(4):
        spec.site(f"rotor{i}").pos = pos[i]
        act = spec.actuator(f"rotor{i}")
        act.ctrlrange = [0.0, p.max_rotor_thrust]
        act.gear = [0.0, 0.0, 1.0, 0.0, 0.0, float(ROTOR_SPIN[i]) * p.yaw_torque_coefficient]
        dyn = np.array(act.dynprm)
        dyn[0] = p.rotor_time_constant
        act.dynprm = dyn
    _apply_drag(spec, p.drag_coefficient, density)


def _apply_vessel(spec: mujoco.MjSpec, p: VesselParams, density: float, viscosity: float, kind: str) -> None:
    h = vessel_hydrodynamics(p, density, viscosity)
    body = spec.body(ROOT_BODY)
    body.mass = h.body_mass
    body.inertia = list(h.body_inertia)
    spec.joint("x").armature = h.slide_armature
    spec.joint("y").armature = h.slide_armature
    yaw = spec.joint("yaw")
    yaw.armature = h.yaw_armature
    yaw.damping = [h.yaw_damping[0], h.yaw_damping[1], 0.0]
    for name, kv in (("damper_surge", h.damper[0]), ("damper_sway", h.damper[1])):
        act = spec.actuator(name)
        bias = np.array(act.biasprm)
        bias[2] = -kv
        act.biasprm = bias
    limits = {"force_surge": p.max_force[0], "force_sway": p.max_force[1], "moment_yaw": p.max_force[2]}
    for name in ACTUATORS[kind]:
        spec.actuator(name).ctrlrange = [-limits[name], limits[name]]


@dataclass(frozen=True)
class KindIndex:
    """Index arrays of the agents of one vehicle kind (n_k agents), computed once.

    agents: (n_k,) global agent numbers (0-based; prefix a{i}/). body: (n_k,) root body ids.
    qpos, qvel: (n_k, k) addresses of the vehicle's joints (point mass x y z; quadrotor free joint
    7 / 6; vessel x y yaw). ctrl: (n_k, nu) actuator ids in the ctrl layout of the kind.
    sensors: name -> (n_k, dim) sensordata addresses (e.g. "imu_acc"). base: (n_k, 3) world
    position of the root body at qpos = 0 (slide joints measure offsets from it).
    """

    kind: str
    agents: IntArray
    body: IntArray
    qpos: IntArray
    qvel: IntArray
    ctrl: IntArray
    sensors: dict[str, IntArray]
    base: FloatArray


@dataclass
class World:
    """A compiled MuJoCo world of agents with per-kind index arrays (see module docstring)."""

    model: mujoco.MjModel
    data: mujoco.MjData
    spec: mujoco.MjSpec
    kinds_of_agents: tuple[str, ...]
    params: tuple[VehicleParams, ...]
    index: dict[str, KindIndex]
    medium: str
    _initial: tuple[FloatArray, FloatArray, FloatArray, FloatArray] = field(repr=False)
    _gravity: FloatArray = field(repr=False)

    @property
    def n(self) -> int:
        """Number of agents."""
        return len(self.kinds_of_agents)

    @property
    def kinds(self) -> tuple[str, ...]:
        """Vehicle kinds present, in order of first appearance."""
        return tuple(self.index)

    @property
    def timestep(self) -> float:
        """Physics timestep, s."""
        return float(self.model.opt.timestep)

    @property
    def time(self) -> float:
        """Simulation time, s."""
        return float(self.data.time)

    def agents(self, kind: str) -> IntArray:
        """Global agent numbers (n_k,) of ``kind``."""
        return self.index[kind].agents

    def actuator_names(self, kind: str) -> tuple[str, ...]:
        """Ctrl layout of ``kind`` (unprefixed actuator names, one per ctrl column)."""
        return ACTUATORS[kind]

    def step(self, nstep: int = 1) -> None:
        """Advance ``nstep`` physics steps with the current ctrl, then refresh the kinematics."""
        mujoco.mj_step(self.model, self.data, nstep=nstep)
        mujoco.mj_kinematics(self.model, self.data)

    def reset(self) -> None:
        """Back to the initial state given to ``build_world`` (time 0, warnings cleared)."""
        mujoco.mj_resetData(self.model, self.data)
        qpos, qvel, act, ctrl = self._initial
        self.data.qpos[:] = qpos
        self.data.qvel[:] = qvel
        self.data.act[:] = act
        self.data.ctrl[:] = ctrl
        mujoco.mj_forward(self.model, self.data)

    def write_ctrl(self, kind: str, ctrl: FloatArray) -> None:
        """Set the controls (n_k, nu) of all agents of ``kind`` (clamped by MuJoCo to ctrlrange)."""
        self.data.ctrl[self.index[kind].ctrl] = ctrl

    def read_state(self, kind: str) -> RigidBodyState | PlanarState:
        """State of all agents of ``kind``: PlanarState for vessels, RigidBodyState otherwise."""
        if kind in PLANAR_KINDS:
            return self.read_planar_state(kind)
        return self.read_rigid_state(kind)

    def read_rigid_state(self, kind: str) -> RigidBodyState:
        """RigidBodyState of the point masses or quadrotors of ``kind`` (see module docstring)."""
        ix = self.index[kind]
        d = self.data
        n = ix.agents.shape[0]
        force = d.actuator_force[ix.ctrl]
        if kind == "point_mass":
            quat = np.zeros((n, 4))
            quat[:, 0] = 1.0
            return RigidBodyState(
                position=ix.base + d.qpos[ix.qpos],
                velocity=d.qvel[ix.qvel],
                quat=quat,
                angular_velocity=np.zeros((n, 3)),
                acceleration=d.qacc[ix.qvel],
                actuator_force=force,
            )
        qpos = d.qpos[ix.qpos]
        qvel = d.qvel[ix.qvel]
        # accelerometer: specific force in the IMU frame at the last step, rotated with the
        # orientation of that same step: a = R f + g
        rot = quat_to_rotmat(d.sensordata[ix.sensors["imu_quat"]])
        accel = np.einsum("nij,nj->ni", rot, d.sensordata[ix.sensors["imu_acc"]]) + self._gravity
        return RigidBodyState(
            position=qpos[:, 0:3],
            velocity=qvel[:, 0:3],
            quat=qpos[:, 3:7],
            angular_velocity=qvel[:, 3:6],
            acceleration=accel,
            actuator_force=force,
            angular_acceleration=d.qacc[ix.qvel[:, 3:6]],
        )

    def read_planar_state(self, kind: str) -> PlanarState:
        """PlanarState of the vessels of ``kind`` (see module docstring)."""
        ix = self.index[kind]
        d = self.data
        qpos = d.qpos[ix.qpos]
        qvel = d.qvel[ix.qvel]
        yaw = qpos[:, 2]
        c, s = np.cos(yaw), np.sin(yaw)
        body_velocity = np.stack(
            [c * qvel[:, 0] + s * qvel[:, 1], -s * qvel[:, 0] + c * qvel[:, 1], qvel[:, 2]], axis=1
        )
        return PlanarState(
            position=ix.base[:, :2] + qpos[:, :2],
            yaw=yaw,
            body_velocity=body_velocity,
            acceleration=d.qacc[ix.qvel[:, :2]],
            actuator_force=d.actuator_force[ix.ctrl],
        )

    def positions(self) -> FloatArray:
        """World positions (n, 3) of all agents' root bodies, m, in agent order."""
        out = np.empty((self.n, 3))
        for kind, ix in self.index.items():
            if kind == "quadrotor":
                out[ix.agents] = self.data.qpos[ix.qpos[:, 0:3]]
            elif kind in PLANAR_KINDS:
                out[ix.agents, :2] = ix.base[:, :2] + self.data.qpos[ix.qpos[:, :2]]
                out[ix.agents, 2] = ix.base[:, 2]
            else:
                out[ix.agents] = ix.base + self.data.qpos[ix.qpos]
        return out

    def velocities(self) -> FloatArray:
        """World velocities (n, 3) of all agents, m/s, in agent order (vessels: z = 0)."""
        out = np.zeros((self.n, 3))
        for kind, ix in self.index.items():
            if kind == "quadrotor":
                out[ix.agents] = self.data.qvel[ix.qvel[:, 0:3]]
            elif kind in PLANAR_KINDS:
                out[ix.agents, :2] = self.data.qvel[ix.qvel[:, :2]]
            else:
                out[ix.agents] = self.data.qvel[ix.qvel]
        return out

    def set_wind(self, wind: Sequence[float] | FloatArray) -> None:
        """Set the medium's velocity (3,) m/s. It enters every fluid force: the drag of flying
        vehicles, and for vessels the quadratic hydrodynamic damping (as a current), but not their
        linear damping."""
        self.model.opt.wind[:] = np.asarray(wind, dtype=np.float64)

    def warnings(self) -> dict[str, int]:
        """MuJoCo warning counters by name (e.g. {"mjWARN_BADQACC": 0, ...})."""
        names = [w for w in mujoco.mjtWarning.__members__ if w != "mjNWARNING"]
        return {name: int(self.data.warning[int(mujoco.mjtWarning.__members__[name])].number) for name in names}


def _integrator(name: str) -> mujoco.mjtIntegrator:
    try:
        value: mujoco.mjtIntegrator = getattr(mujoco.mjtIntegrator, "mjINT_" + name.upper())
    except AttributeError as exc:
        raise ValueError(f"unknown integrator {name!r}") from exc
    return value


def build_world(
    agents: Sequence[tuple[str, VehicleParams | None]],
    initial_positions: FloatArray | Sequence[Sequence[float]],
    initial_velocities: FloatArray | Sequence[Sequence[float]] | None = None,
    medium: str = "air",
    timestep: float = 0.002,
    integrator: str = "implicitfast",
    collide: bool = False,
    wind: Sequence[float] = (0.0, 0.0, 0.0),
    density: float | None = None,
    viscosity: float | None = None,
    initial_yaw: FloatArray | Sequence[float] | None = None,
    hover_start: bool = True,
) -> World:
    """Compile a world of ``len(agents)`` vehicles in ``medium`` ("air" or "sea").

    agents: (kind, params or None for the defaults) per agent; kinds "point_mass", "quadrotor",
    "vessel", "vessel_underactuated". initial_positions, initial_velocities: (n, 3) world m, m/s
    (vessels use x, y; their z places the hull, normally 0). initial_yaw: (n,) rad (point masses
    ignore it). density, viscosity: medium values (None: the scene's). hover_start: flying
    vehicles start with thrust and actuator state at hover (m g). collide: let agents touch
    each other (flying agents always touch world geoms such as the floor, vessels never do).
    """
    n = len(agents)
    p0 = np.asarray(initial_positions, dtype=np.float64).reshape(n, 3)
    v0 = (
        np.zeros((n, 3))
        if initial_velocities is None
        else np.asarray(initial_velocities, dtype=np.float64).reshape(n, 3)
    )
    yaw0 = np.zeros(n) if initial_yaw is None else np.asarray(initial_yaw, dtype=np.float64).reshape(n)
    if medium not in MEDIUM_FILES:
        raise ValueError(f"unknown medium {medium!r}; choose from {sorted(MEDIUM_FILES)}")
    scene = mujoco.MjSpec.from_file(str(MEDIUM_FILES[medium]))
    scene.option.timestep = timestep
    scene.option.integrator = _integrator(integrator)
    if density is not None:
        scene.option.density = density
    if viscosity is not None:
        scene.option.viscosity = viscosity
    scene.option.wind = list(wind)
    rho = float(scene.option.density)
    beta = float(scene.option.viscosity)
    gravity = float(np.linalg.norm(scene.option.gravity))

    templates: dict[str, mujoco.MjSpec] = {}
    resolved: list[VehicleParams] = []
    for i, (kind, given) in enumerate(agents):
        if kind not in VEHICLE_FILES:
            raise ValueError(f"agent {i + 1}: unknown vehicle kind {kind!r}; choose from {sorted(VEHICLE_FILES)}")
        params = default_params(kind) if given is None else given
        if not isinstance(params, PARAMS_TYPE[kind]):
            raise TypeError(f"agent {i + 1}: {kind} needs {PARAMS_TYPE[kind].__name__}, got {type(params).__name__}")
        if isinstance(params, PointMassParams | QuadrotorParams) and not math.isclose(params.gravity, gravity):
            raise ValueError(f"agent {i + 1}: params.gravity {params.gravity} differs from the scene's {gravity}")
        resolved.append(params)
        if kind not in templates:
            template = mujoco.MjSpec.from_file(str(VEHICLE_FILES[kind]))
            for key in list(template.keys):
                template.delete(key)
            template.body(ROOT_BODY).pos = [0.0, 0.0, 0.0]
            _copy_options(scene, template)
            bits = _COLLISION_BITS[(kind in PLANAR_KINDS, collide)]
            if bits is not None:
                for geom in template.geoms:
                    if geom.contype or geom.conaffinity:
                        geom.contype, geom.conaffinity = bits
            templates[kind] = template
        child = templates[kind].copy()
        if isinstance(params, PointMassParams):
            _apply_point_mass(child, params, rho)
        elif isinstance(params, QuadrotorParams):
            _apply_quadrotor(child, params, rho)
        else:
            _apply_vessel(child, params, rho, beta, kind)
        frame = scene.worldbody.add_frame(pos=p0[i])
        scene.attach(child, prefix=f"a{i}/", frame=frame)

    model = scene.compile()
    data = mujoco.MjData(model)
    kinds_of_agents = tuple(kind for kind, _ in agents)
    index: dict[str, KindIndex] = {}
    for kind in dict.fromkeys(kinds_of_agents):
        ids = np.array([i for i, k in enumerate(kinds_of_agents) if k == kind], dtype=np.intp)
        index[kind] = _kind_index(model, kind, ids)

    for kind, ix in index.items():
        k = ix.agents
        if kind == "quadrotor":
            qpos = np.concatenate([p0[k], yaw_quat(yaw0[k])], axis=1)
            qvel = np.concatenate([v0[k], np.zeros((k.shape[0], 3))], axis=1)
        elif kind in PLANAR_KINDS:
            qpos = np.column_stack([np.zeros((k.shape[0], 2)), yaw0[k]])
            qvel = np.column_stack([v0[k, :2], np.zeros(k.shape[0])])
        else:
            qpos = np.zeros((k.shape[0], 3))
            qvel = v0[k]
        data.qpos[ix.qpos] = qpos
        data.qvel[ix.qvel] = qvel
        if hover_start and kind not in PLANAR_KINDS:
            hover = np.zeros((k.shape[0], ix.ctrl.shape[1]))
            for row, agent in enumerate(k):
                p = resolved[agent]
                if isinstance(p, PointMassParams):
                    hover[row, 2] = p.mass * p.gravity
                elif isinstance(p, QuadrotorParams):
                    hover[row, :] = p.hover_thrust
            data.ctrl[ix.ctrl] = hover
            data.act[model.actuator_actadr[ix.ctrl]] = hover
    mujoco.mj_forward(model, data)
    initial = (data.qpos.copy(), data.qvel.copy(), data.act.copy(), data.ctrl.copy())
    return World(
        model=model,
        data=data,
        spec=scene,
        kinds_of_agents=kinds_of_agents,
        params=tuple(resolved),
        index=index,
        medium=medium,
        _initial=initial,
        _gravity=np.asarray(model.opt.gravity, dtype=np.float64).copy(),
    )


def _copy_options(scene: mujoco.MjSpec, child: mujoco.MjSpec) -> None:
    """Give the child the scene's options, so that attaching reports no conflict (the scene's win)."""
    for name in ("timestep", "integrator", "gravity", "wind", "density", "viscosity"):
        setattr(child.option, name, getattr(scene.option, name))


def _kind_index(model: mujoco.MjModel, kind: str, agents: IntArray) -> KindIndex:
    """Index arrays of the agents ``agents`` (all of ``kind``) in a compiled model."""
    qpos_rows: list[list[int]] = []
    qvel_rows: list[list[int]] = []
    ctrl_rows: list[list[int]] = []
    body_ids: list[int] = []
    sensor_rows: dict[str, list[list[int]]] = {}
    sensor_names = ("imu_acc", "imu_quat", "imu_gyro", "imu_vel") if kind == "quadrotor" else ("imu_acc",)
    for i in agents:
        prefix = f"a{i}/"
        qpos: list[int] = []
        qvel: list[int] = []
        for name in JOINTS[kind]:
            j = model.joint(prefix + name)
            width = {0: 7, 1: 4, 2: 1, 3: 1}[int(model.jnt_type[j.id])]
            dofs = {0: 6, 1: 3, 2: 1, 3: 1}[int(model.jnt_type[j.id])]
            qpos += list(range(int(model.jnt_qposadr[j.id]), int(model.jnt_qposadr[j.id]) + width))
            qvel += list(range(int(model.jnt_dofadr[j.id]), int(model.jnt_dofadr[j.id]) + dofs))
        qpos_rows.append(qpos)
        qvel_rows.append(qvel)
        ctrl_rows.append([model.actuator(prefix + name).id for name in ACTUATORS[kind]])
        body_ids.append(model.body(prefix + ROOT_BODY).id)
        for name in sensor_names:
            sid = model.sensor(prefix + name).id
            adr, dim = int(model.sensor_adr[sid]), int(model.sensor_dim[sid])
            sensor_rows.setdefault(name, []).append(list(range(adr, adr + dim)))
    body = np.array(body_ids, dtype=np.intp)
    return KindIndex(
        kind=kind,
        agents=agents,
        body=body,
        qpos=np.array(qpos_rows, dtype=np.intp),
        qvel=np.array(qvel_rows, dtype=np.intp),
        ctrl=np.array(ctrl_rows, dtype=np.intp),
        sensors={name: np.array(rows, dtype=np.intp) for name, rows in sensor_rows.items()},
        base=np.array(model.body_pos[body], dtype=np.float64),  # children of the world body
    )
