"""Assemble MuJoCo worlds of many vehicles and read/write them with index arrays.

``build_world`` loads a medium scene (models/scenes/air.xml or sea.xml), attaches one copy of a
vehicle file per agent with the prefix ``a{i}/`` (i from 0, in the order given), after editing the
copy so that the MJCF equals the agent's parameter dataclass (the kind's ``apply``). Several kinds
can share a world; what is specific to a kind is its :class:`VehicleKind`.

``World`` keeps, per vehicle kind, numpy index arrays into qpos, qvel, qacc, ctrl,
actuator_force and sensordata computed once; reading or writing all agents of a kind is one
fancy-index gather or scatter, with no Python loop over agents per step.

Timing of what ``read_state`` returns after ``step``: position, orientation and velocities are
those of the current state (``data.time``, from qpos/qvel); measured accelerations and actuator
forces are those the last physics step computed, one timestep earlier (``data.time - timestep``),
as an onboard accelerometer would report them. ``step`` refreshes the kinematics so that
``data.xpos`` matches ``read_state(...).position``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from testbed.plants.vehicles.hulls import HullAgent
from testbed.plants.vehicles.rotors import RotorAgent, RotorBank
from testbed.plugins.vehicles import VEHICLES
from testbed.vehicles.base import (
    MEDIUM_FILES,
    ROOT_BODY,
    FloatArray,
    IntArray,
    KindIndex,
    SceneInfo,
    VehicleKind,
)
from tracking import PlanarState, RigidBodyState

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
_JOINT_WIDTH = {int(mujoco.mjtJoint.mjJNT_FREE): (7, 6), int(mujoco.mjtJoint.mjJNT_BALL): (4, 3),
                int(mujoco.mjtJoint.mjJNT_SLIDE): (1, 1), int(mujoco.mjtJoint.mjJNT_HINGE): (1, 1)}


def kind_of(kind: str | VehicleKind) -> VehicleKind:
    """A registered vehicle kind by name, or the kind itself."""
    if not isinstance(kind, str):
        return kind
    entries = VEHICLES.entries()
    if kind not in entries:
        raise ValueError(f"unknown vehicle kind {kind!r}; choose from {', '.join(entries)}")
    return entries[kind].kind


def default_params(kind: str | VehicleKind) -> Any:
    """The parameter dataclass whose defaults equal the vehicle file of ``kind``."""
    return kind_of(kind).params_type()


@dataclass
class World:
    """A compiled MuJoCo world of agents with per-kind index arrays (see module docstring).

    gravity: (3,) m/s², the model's gravity vector.
    """

    model: mujoco.MjModel
    data: mujoco.MjData
    spec: mujoco.MjSpec
    kinds_of_agents: tuple[str, ...]
    params: tuple[Any, ...]
    index: dict[str, KindIndex]
    kind_objects: dict[str, VehicleKind]
    medium: str
    gravity: FloatArray
    _initial: tuple[FloatArray, FloatArray, FloatArray, FloatArray] = field(repr=False)
    rotors: RotorBank | None = None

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
        return self.kind_objects[kind].actuators

    def physics(self, nstep: int) -> None:
        """Advance ``nstep`` physics steps with the current commands (the compiled rotors, when the
        world has multirotors, write their wrenches before each step); no kinematics refresh."""
        if self.rotors is not None:
            self.rotors.step(nstep)
        else:
            mujoco.mj_step(self.model, self.data, nstep=nstep)

    def step(self, nstep: int = 1) -> None:
        """Advance ``nstep`` physics steps with the current ctrl, then refresh the kinematics."""
        self.physics(nstep)
        mujoco.mj_kinematics(self.model, self.data)

    def ctrl_array(self, kind: str) -> FloatArray:
        """The array ``index[kind].ctrl`` indexes for commands: data.ctrl, or the rotors' commands."""
        commands = self.index[kind].commands
        return self.data.ctrl if commands is None else commands

    def force_array(self, kind: str) -> FloatArray:
        """The array ``index[kind].ctrl`` indexes for measured actuator outputs."""
        forces = self.index[kind].forces
        return self.data.actuator_force if forces is None else forces

    def reset(self) -> None:
        """Back to the initial state given to ``build_world`` (time 0, warnings cleared)."""
        mujoco.mj_resetData(self.model, self.data)
        qpos, qvel, act, ctrl = self._initial
        self.data.qpos[:] = qpos
        self.data.qvel[:] = qvel
        self.data.act[:] = act
        self.data.ctrl[:] = ctrl
        if self.rotors is not None:
            self.rotors.reset()
        mujoco.mj_forward(self.model, self.data)

    def write_ctrl(self, kind: str, ctrl: FloatArray) -> None:
        """Set the controls (n_k, nu) of all agents of ``kind`` (clamped by MuJoCo to ctrlrange, or
        by the rotors to their speed limits)."""
        self.ctrl_array(kind)[self.index[kind].ctrl] = ctrl

    def read_state(self, kind: str) -> RigidBodyState | PlanarState:
        """State of all agents of ``kind`` (the type its trackers take)."""
        return self.kind_objects[kind].read_state(self.data, self.index[kind], self.gravity)

    def read_rigid_state(self, kind: str) -> RigidBodyState:
        """RigidBodyState of the agents of ``kind`` (a flying kind)."""
        state = self.read_state(kind)
        if not isinstance(state, RigidBodyState):
            raise TypeError(f"{kind} reports a {type(state).__name__}")
        return state

    def read_planar_state(self, kind: str) -> PlanarState:
        """PlanarState of the agents of ``kind`` (a vessel)."""
        state = self.read_state(kind)
        if not isinstance(state, PlanarState):
            raise TypeError(f"{kind} reports a {type(state).__name__}")
        return state

    def positions(self) -> FloatArray:
        """World positions (n, 3) of all agents' root bodies, m, in agent order."""
        out = np.empty((self.n, 3))
        for kind, ix in self.index.items():
            out[ix.agents] = self.kind_objects[kind].positions(self.data, ix)
        return out

    def velocities(self) -> FloatArray:
        """World velocities (n, 3) of all agents, m/s, in agent order (vessels: z = 0)."""
        out = np.zeros((self.n, 3))
        for kind, ix in self.index.items():
            out[ix.agents] = self.kind_objects[kind].velocities(self.data, ix)
        return out

    def set_wind(self, wind: Sequence[float] | FloatArray) -> None:
        """Set the air's velocity (3,) m/s: the drag of flying vehicles (vessels see the current,
        :meth:`set_current`, not the wind)."""
        self.model.opt.wind[:] = np.asarray(wind, dtype=np.float64)

    def set_current(self, current: Sequence[float] | FloatArray) -> None:
        """Set the water current (2,) world m/s that the vessels' hydrodynamics see."""
        if self.rotors is not None:
            self.rotors.current[:] = np.asarray(current, dtype=np.float64)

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


def _template(kind: VehicleKind, scene: mujoco.MjSpec, collide: bool) -> mujoco.MjSpec:
    template = mujoco.MjSpec.from_file(str(kind.mjcf))
    for key in list(template.keys):
        template.delete(key)
    template.body(getattr(kind, "root_body", ROOT_BODY)).pos = [0.0, 0.0, 0.0]
    for name in ("timestep", "integrator", "gravity", "wind", "density", "viscosity"):
        # the scene's options, so that attaching reports no conflict (the scene's win)
        setattr(template.option, name, getattr(scene.option, name))
    bits = _COLLISION_BITS[(kind.planar, collide)]
    if bits is not None:
        for geom in template.geoms:
            if geom.contype or geom.conaffinity:
                geom.contype, geom.conaffinity = bits
    return template


def build_world(
    agents: Sequence[tuple[str | VehicleKind, Any]],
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
    current: Sequence[float] = (0.0, 0.0),
) -> World:
    """Compile a world of ``len(agents)`` vehicles in ``medium`` ("air" or "sea").

    agents: (kind, params or None for the defaults) per agent; a kind is a registered vehicle name
    ("point-mass", "quadrotor", "vessel", "vessel-underactuated") or a VehicleKind.
    initial_positions, initial_velocities: (n, 3) world m, m/s (vessels use x, y; their z places
    the hull, normally 0). initial_yaw: (n,) rad (point masses ignore it). density, viscosity:
    medium values (None: the scene's). hover_start: flying vehicles start with thrust and actuator
    state at hover. collide: let agents touch each other (flying agents always touch world geoms
    such as the floor, vessels never do). current: (2,) world m/s, the water's (vessels only).
    """
    n = len(agents)
    p0 = np.asarray(initial_positions, dtype=np.float64).reshape(n, 3)
    v0 = np.zeros((n, 3)) if initial_velocities is None else np.asarray(initial_velocities, np.float64).reshape(n, 3)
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
    info = SceneInfo(float(scene.option.density), float(scene.option.viscosity),
                     float(np.linalg.norm(scene.option.gravity)))

    kinds = [kind_of(k) for k, _ in agents]
    objects = {k.name: k for k in kinds}
    # no vehicle here leaves its drag to MuJoCo's fluid model (the rotors compute theirs): no fluid
    # in the compiled world, and the vehicles' copies need no guard against it
    fluid = any(getattr(k, "uses_fluid", True) for k in kinds)
    apply_info = info if fluid else SceneInfo(0.0, 0.0, info.gravity)
    templates: dict[str, mujoco.MjSpec] = {}
    resolved: list[Any] = []
    for i, (kind, (_, given)) in enumerate(zip(kinds, agents, strict=True)):
        params = kind.params_type() if given is None else given
        if not isinstance(params, kind.params_type):
            raise TypeError(f"agent {i + 1}: {kind.name} needs {kind.params_type.__name__}, "
                            f"got {type(params).__name__}")
        try:
            kind.check(params, info)
        except ValueError as exc:
            raise ValueError(f"agent {i + 1}: {exc}") from None
        resolved.append(params)
        if kind.name not in templates:
            templates[kind.name] = _template(kind, scene, collide)
        child = templates[kind.name].copy()
        kind.apply(child, params, apply_info)
        frame = scene.worldbody.add_frame(pos=p0[i])
        scene.attach(child, prefix=f"a{i}/", frame=frame)

    if not fluid:
        scene.option.density = 0.0
        scene.option.viscosity = 0.0
    model = scene.compile()
    data = mujoco.MjData(model)
    kinds_of_agents = tuple(k.name for k in kinds)
    index: dict[str, KindIndex] = {}
    rotor_agents: list[RotorAgent] = []
    rotor_hover: list[FloatArray] = []
    hull_agents: list[HullAgent] = []
    for name in dict.fromkeys(kinds_of_agents):
        ids = np.array([i for i, k in enumerate(kinds_of_agents) if k == name], dtype=np.intp)
        rotor_kind: Any = objects[name]
        offset = (sum(h.layout.n for h in hull_agents) if hasattr(rotor_kind, "hull_layout")
                  else sum(h.shape[0] for h in rotor_hover))
        index[name] = kind_index(model, objects[name], ids, rotor_offset=offset)
        if hasattr(rotor_kind, "hull_layout"):
            ix = index[name]
            for row, a in enumerate(ids):
                b = int(ix.body[row])
                hull_agents.append(HullAgent(b, int(ix.qpos[row, 0]), int(ix.qvel[row, 0]), resolved[a],
                                             rotor_kind.hull_layout(resolved[a]), float(model.body_mass[b]),
                                             float(model.body_inertia[b, 2])))
        if hasattr(rotor_kind, "vehicle_params"):
            ix = index[name]
            for row, a in enumerate(ids):
                vp = rotor_kind.vehicle_params(resolved[a])
                rotor_agents.append(RotorAgent(int(ix.body[row]), int(ix.qpos[row, 0]), int(ix.qvel[row, 0]), vp,
                                               np.asarray(rotor_kind.rotor_agent_com(resolved[a]), dtype=np.float64)))
                rotor_hover.append(vp.hover_thrusts() if hover_start else np.zeros(vp.n_rotors))
    rotors = (RotorBank(model, data, rotor_agents, info.density, hull_agents, current)
              if rotor_agents or hull_agents else None)
    if rotors is not None:
        for name in index:
            if hasattr(objects[name], "vehicle_params"):
                index[name] = dataclasses.replace(index[name], commands=rotors.command, forces=rotors.thrust)
            elif hasattr(objects[name], "hull_layout"):
                index[name] = dataclasses.replace(index[name], commands=rotors.hull_command,
                                                  forces=rotors.hull_thrust)

    for name, ix in index.items():
        kind, k = objects[name], ix.agents
        qpos, qvel = kind.initial_state(p0[k], v0[k], yaw0[k])
        data.qpos[ix.qpos] = qpos
        data.qvel[ix.qvel] = qvel
        if ix.commands is not None:  # compiled rotors: their state is set below
            continue
        hover = [kind.hover_ctrl(resolved[a]) for a in k] if hover_start else []
        if hover and all(h is not None for h in hover):
            data.ctrl[ix.ctrl] = np.stack(hover)  # type: ignore[arg-type]
            data.act[model.actuator_actadr[ix.ctrl]] = np.stack(hover)  # type: ignore[arg-type]
    if rotor_agents and rotors is not None:
        thrust = np.concatenate(rotor_hover)
        kf = rotors.rotor[:, 6]
        rotors.set_hover(np.clip(np.sqrt(thrust / kf), rotors.rotor[:, 8], rotors.rotor[:, 9]), thrust)
    elif rotors is not None:
        rotors.refresh()
    mujoco.mj_forward(model, data)
    initial = (data.qpos.copy(), data.qvel.copy(), data.act.copy(), data.ctrl.copy())
    return World(model=model, data=data, spec=scene, kinds_of_agents=kinds_of_agents, params=tuple(resolved),
                 index=index, kind_objects=objects, medium=medium,
                 gravity=np.asarray(model.opt.gravity, dtype=np.float64).copy(), _initial=initial, rotors=rotors)


def kind_index(model: mujoco.MjModel, kind: VehicleKind, agents: IntArray, rotor_offset: int = 0) -> KindIndex:
    """Index arrays of the agents ``agents`` (all of ``kind``) in a compiled model. A kind with
    compiled rotors (``vehicle_params``) or hull (``hull_layout``) has no MuJoCo actuators: its ctrl
    rows number its rotors (thrusters) consecutively from ``rotor_offset`` in the world's RotorBank."""
    rotor_kind = hasattr(kind, "vehicle_params") or hasattr(kind, "hull_layout")
    root = getattr(kind, "root_body", ROOT_BODY)
    qpos_rows: list[list[int]] = []
    qvel_rows: list[list[int]] = []
    ctrl_rows: list[list[int]] = []
    body_ids: list[int] = []
    sensor_rows: dict[str, list[list[int]]] = {}
    for i in agents:
        prefix = f"a{i}/"
        qpos: list[int] = []
        qvel: list[int] = []
        for name in kind.joints:
            j = model.joint(prefix + name)
            width, dofs = _JOINT_WIDTH[int(model.jnt_type[j.id])]
            qpos += list(range(int(model.jnt_qposadr[j.id]), int(model.jnt_qposadr[j.id]) + width))
            qvel += list(range(int(model.jnt_dofadr[j.id]), int(model.jnt_dofadr[j.id]) + dofs))
        qpos_rows.append(qpos)
        qvel_rows.append(qvel)
        if rotor_kind:
            nu = len(kind.actuators)
            ctrl_rows.append(list(range(rotor_offset, rotor_offset + nu)))
            rotor_offset += nu
        else:
            ctrl_rows.append([model.actuator(prefix + name).id for name in kind.actuators])
        body_ids.append(model.body(prefix + root).id)
        for name in kind.sensors:
            sid = model.sensor(prefix + name).id
            adr, dim = int(model.sensor_adr[sid]), int(model.sensor_dim[sid])
            sensor_rows.setdefault(name, []).append(list(range(adr, adr + dim)))
    body = np.array(body_ids, dtype=np.intp)
    return KindIndex(
        kind=kind.name,
        agents=agents,
        body=body,
        qpos=np.array(qpos_rows, dtype=np.intp),
        qvel=np.array(qvel_rows, dtype=np.intp),
        ctrl=np.array(ctrl_rows, dtype=np.intp),
        sensors={name: np.array(rows, dtype=np.intp) for name, rows in sensor_rows.items()},
        base=np.array(model.body_pos[body], dtype=np.float64),  # children of the world body
    )
