"""Any MJCF multirotor: a free-joint body with N >= 4 rotors, read from the model file.

What is read (documented for model authors in models/README.md, "Multirotor models"):

- the body: the one body with a free joint (a child of the world); mass, inertia and centre of
  mass are the compiled model's (its whole subtree, welded), never edited;
- the rotors, either the actuators with a site transmission on that body (or a body welded to
  it): hub = the site, thrust axis = the gear's force direction in the site frame, torque ratio
  and spin = the gear's torque along the axis per newton, thrust limits = ctrlrange times the
  gear, motor time constant = dynprm[0] of a ``filter``/``filterexact`` actuator; or the sites
  named by ``<custom><text name="rotor_sites" data="s0 s1 ..."/>`` (thrust along each site's z);
- ``<custom><numeric>`` values, one number for every rotor or one per rotor in rotor order:
  ``rotor_thrust_coefficient`` k_f N/(rad/s)^2 (required), ``rotor_time_constant`` s (required
  unless the actuators give it), ``rotor_torque_coefficient`` k_m N m/(rad/s)^2 and
  ``rotor_spin`` (+1/-1) and ``rotor_speed_range`` (min max, rad/s) for site rotors,
  ``rotor_drag`` (k_d k_z, N/(m/s)/(rad/s)), ``fuselage_drag`` (c_x c_y c_z, N/(m/s)^2),
  ``rotor_radius`` m (needed by ground effect and downwash).

A model that lacks something gets one :class:`ModelError` naming the file and the element.
In a world the rotor actuators, custom elements and keyframes are removed from the attached copy
and the rotors run in compiled code (testbed.plants.vehicles.rotors): MuJoCo's site actuators
would cost O(n^2) for n vehicles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cache
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from testbed.vehicles.base import MODELS_DIR, FloatArray, KindIndex, SceneInfo, fluid_guard
from tracking import GeometricGains, RigidBodyState
from tracking.multirotor import MultirotorOptions, MultirotorParams
from tracking.rotations import yaw_quat

PRESETS = ("crazyflie", "hexarotor")
"""Model names a scenario may give instead of a path: models/<name>/<name>.xml."""
_SITE_TRN = int(mujoco.mjtTrn.mjTRN_SITE)
_FILTERS = (int(mujoco.mjtDyn.mjDYN_FILTER), int(mujoco.mjtDyn.mjDYN_FILTEREXACT))


class ModelError(ValueError):
    """A multirotor model that cannot be used; the message names the file and the element."""


@dataclass(frozen=True, eq=False)
class MultirotorModel:
    """What a multirotor MJCF file holds (see the module docstring).

    body, joint: names of the free-joint body and its joint. actuators: names of the rotor
    actuators (removed in a world; empty for site rotors). body_com: (3,) the root body's own
    centre of mass, body frame (where xfrc_applied acts). params: the vehicle, options off.
    """

    path: Path
    body: str
    joint: str
    actuators: tuple[str, ...]
    body_com: FloatArray
    params: MultirotorParams


def resolve_model(model: str, base: Path) -> Path:
    """A preset name (``crazyflie``) or a path relative to ``base`` (the scenario's folder)."""
    if model in PRESETS:
        return MODELS_DIR / model / f"{model}.xml"
    p = Path(model).expanduser()
    return p if p.is_absolute() else (base / p)


def _numeric(model: mujoco.MjModel, name: str) -> FloatArray | None:
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, name)
    if i < 0:
        return None
    adr, size = int(model.numeric_adr[i]), int(model.numeric_size[i])
    return np.array(model.numeric_data[adr:adr + size], dtype=np.float64)


def _text(model: mujoco.MjModel, name: str) -> str | None:
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, name)
    if i < 0:
        return None
    adr, size = int(model.text_adr[i]), int(model.text_size[i])
    return bytes(model.text_data[adr:adr + size]).decode().rstrip("\x00")


def _per_rotor(model: mujoco.MjModel, name: str, n: int, where: str, width: int = 1) -> FloatArray | None:
    value = _numeric(model, name)
    if value is None:
        return None
    if value.size == width:
        return np.tile(value, (n, 1)) if width > 1 else np.full(n, value[0])
    if value.size == width * n:
        return value.reshape(n, width) if width > 1 else value
    raise ModelError(f"{where}: <numeric name=\"{name}\"> has {value.size} values; give {width} (all rotors) "
                     f"or {width * n} ({width} per rotor, {n} rotors)")


def _subtree(model: mujoco.MjModel, root: int) -> list[int]:
    return [b for b in range(model.nbody) if _is_under(model, b, root)]


def _is_under(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return False


@cache
def _read_cached(path: str, mtime: float) -> MultirotorModel:
    return _read(Path(path))


def read_model(path: Path) -> MultirotorModel:
    """The multirotor in ``path``; raises ModelError naming the file and what is missing or wrong."""
    if not path.is_file():
        raise ModelError(f"{path}: no such model file")
    return _read_cached(str(path.resolve()), path.stat().st_mtime)


def _read(path: Path) -> MultirotorModel:
    where = str(path)
    try:
        spec = mujoco.MjSpec.from_file(str(path))
        model = spec.compile()
    except (ValueError, mujoco.FatalError) as exc:
        raise ModelError(f"{where}: MuJoCo cannot load it: {str(exc).strip()}") from None
    free = [j for j in range(model.njnt) if int(model.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_FREE)]
    if not free:
        raise ModelError(f"{where}: no body with a free joint (<freejoint/>): a multirotor is one free rigid body")
    if len(free) > 1:
        listed = ", ".join(model.body(int(model.jnt_bodyid[j])).name or "?" for j in free)
        raise ModelError(f"{where}: {len(free)} bodies with a free joint ({listed}); a multirotor model holds one")
    root = int(model.jnt_bodyid[free[0]])
    body_name, joint_name = model.body(root).name, model.joint(free[0]).name
    if not body_name or not joint_name:
        raise ModelError(f"{where}: the free-joint body and its joint need names (<body name=...>, "
                         f"<freejoint name=...>)")
    bodies = set(_subtree(model, root))
    data = mujoco.MjData(model)
    data.qpos[model.jnt_qposadr[free[0]]:model.jnt_qposadr[free[0]] + 7] = [0, 0, 0, 1, 0, 0, 0]
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    rot0, pos0 = data.xmat[root].reshape(3, 3), data.xpos[root]

    acts = [a for a in range(model.nu) if int(model.actuator_trntype[a]) == _SITE_TRN
            and int(model.site_bodyid[model.actuator_trnid[a, 0]]) in bodies]
    sites_text = _text(model, "rotor_sites")
    if acts and sites_text is not None:
        raise ModelError(f"{where}: rotors given twice (site actuators and <text name=\"rotor_sites\">); keep one")
    if acts:
        site_ids = [int(model.actuator_trnid[a, 0]) for a in acts]
    elif sites_text is not None:
        site_ids = []
        for s in sites_text.split():
            sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, s)
            if sid < 0 or int(model.site_bodyid[sid]) not in bodies:
                raise ModelError(f"{where}: <text name=\"rotor_sites\"> names site {s!r}, which is not a site of "
                                 f"body {body_name!r}")
            site_ids.append(sid)
    else:
        raise ModelError(f"{where}: no rotors: give thrust actuators on sites of body {body_name!r} "
                         f"(<general site=... gear=\"0 0 1 0 0 k\" ctrlrange=...>) or "
                         f"<custom><text name=\"rotor_sites\" data=\"...\"/></custom>")
    n = len(site_ids)
    if n < 4:
        raise ModelError(f"{where}: {n} rotor(s); a multirotor needs at least 4")

    pos = np.empty((n, 3))
    axis = np.empty((n, 3))
    for i, sid in enumerate(site_ids):
        pos[i] = rot0.T @ (data.site_xpos[sid] - pos0)
        axis[i] = rot0.T @ data.site_xmat[sid].reshape(3, 3)[:, 2]
    kf = _per_rotor(model, "rotor_thrust_coefficient", n, where)
    if kf is None:
        raise ModelError(f"{where}: missing <custom><numeric name=\"rotor_thrust_coefficient\" data=\"k_f\"/>: "
                         f"the rotor thrust coefficient, N/(rad/s)^2 (thrust = k_f w^2)")
    if np.any(kf <= 0):
        raise ModelError(f"{where}: <numeric name=\"rotor_thrust_coefficient\">: must be > 0, got {kf.min():g}")
    tau_num = _per_rotor(model, "rotor_time_constant", n, where)
    if acts:
        gear = model.actuator_gear[acts]
        force = np.linalg.norm(gear[:, :3], axis=1)
        for i, a in enumerate(acts):
            if force[i] <= 0:
                raise ModelError(f"{where}: actuator {model.actuator(a).name!r}: its gear has no force (gear[0:3] = 0)")
            lo_c, hi_c = model.actuator_ctrlrange[a]
            if lo_c > hi_c:
                raise ModelError(f"{where}: actuator {model.actuator(a).name!r}: ctrlrange inverted ({lo_c:g} .. "
                                 f"{hi_c:g}): the rotor's thrust limits need min < max")
            if not model.actuator_ctrllimited[a]:
                raise ModelError(f"{where}: actuator {model.actuator(a).name!r}: no ctrlrange (the rotor's thrust "
                                 f"limits)")
        local = gear[:, :3] / force[:, None]
        for i, sid in enumerate(site_ids):
            axis[i] = rot0.T @ data.site_xmat[sid].reshape(3, 3) @ local[i]
        ratio = np.einsum("ij,ij->i", gear[:, 3:6], local) / force
        gain = model.actuator_gainprm[acts, 0]
        limits = model.actuator_ctrlrange[acts] * (force * gain)[:, None]
        for i, a in enumerate(acts):
            lo, hi = limits[i]
            if not hi > lo:
                raise ModelError(f"{where}: actuator {model.actuator(a).name!r}: ctrlrange inverted or empty "
                                 f"({model.actuator_ctrlrange[a][0]:g} .. {model.actuator_ctrlrange[a][1]:g})")
            if lo < 0:
                raise ModelError(f"{where}: actuator {model.actuator(a).name!r}: ctrlrange below 0 (a rotor pushes "
                                 f"one way)")
        speed = np.sqrt(limits / kf[:, None])
        spin = np.sign(ratio)
        km = np.abs(ratio) * kf
        if _numeric(model, "rotor_speed_range") is not None:
            raise ModelError(f"{where}: <numeric name=\"rotor_speed_range\"> with rotor actuators: their ctrlrange "
                             f"gives the limits; keep one")
        dyn = model.actuator_dyntype[acts]
        tau_act = np.where(np.isin(dyn, _FILTERS), model.actuator_dynprm[acts, 0], np.nan)
        tau = tau_num if tau_num is not None else tau_act
        if tau_num is not None and np.all(np.isfinite(tau_act)) and not np.allclose(tau_num, tau_act):
            raise ModelError(f"{where}: <numeric name=\"rotor_time_constant\"> differs from the actuators' dynprm")
        names: tuple[str, ...] = tuple(model.actuator(a).name for a in acts)
    else:
        km_ = _per_rotor(model, "rotor_torque_coefficient", n, where)
        spin_ = _per_rotor(model, "rotor_spin", n, where)
        rng = _per_rotor(model, "rotor_speed_range", n, where, width=2)
        for name, value in (("rotor_torque_coefficient", km_), ("rotor_spin", spin_), ("rotor_speed_range", rng)):
            if value is None:
                raise ModelError(f"{where}: site rotors need <custom><numeric name=\"{name}\">")
        assert km_ is not None and spin_ is not None and rng is not None
        if np.any(np.abs(np.abs(spin_) - 1.0) > 0):
            raise ModelError(f"{where}: <numeric name=\"rotor_spin\">: each value is +1 or -1")
        km, spin, speed = km_, spin_, rng
        tau = tau_num if tau_num is not None else np.full(n, np.nan)
        names = ()
    if tau is None or np.any(~np.isfinite(tau)):
        raise ModelError(f"{where}: missing the motor time constant: <custom><numeric name=\"rotor_time_constant\" "
                         f"data=\"tau\"/> (s), or filter actuators (dyntype=\"filter\" dynprm=\"tau\")")
    if np.any(tau <= 0):
        raise ModelError(f"{where}: rotor time constant must be > 0, got {float(np.min(tau)):g} s")
    if np.any(km < 0):
        raise ModelError(f"{where}: <numeric name=\"rotor_torque_coefficient\">: must be >= 0")
    if np.any(speed[:, 0] < 0) or np.any(~(speed[:, 1] > speed[:, 0])):
        raise ModelError(f"{where}: rotor speed range inverted, empty or negative: need 0 <= min < max rad/s")

    rotor_drag = _numeric(model, "rotor_drag")
    if rotor_drag is not None and (rotor_drag.size != 2 or np.any(rotor_drag < 0)):
        raise ModelError(f"{where}: <numeric name=\"rotor_drag\">: two values k_d k_z >= 0")
    fuselage = _numeric(model, "fuselage_drag")
    if fuselage is not None and (fuselage.size not in (1, 3) or np.any(fuselage < 0)):
        raise ModelError(f"{where}: <numeric name=\"fuselage_drag\">: one value or c_x c_y c_z, each >= 0")
    radius = _numeric(model, "rotor_radius")
    if radius is not None and (radius.size != 1 or radius[0] <= 0):
        raise ModelError(f"{where}: <numeric name=\"rotor_radius\">: one value > 0")

    mass, inertia, com = _rigid_body(model, data, root, rot0, pos0)
    if mass <= 0:
        raise ModelError(f"{where}: body {body_name!r} has no mass")
    fus = np.zeros(3) if fuselage is None else np.broadcast_to(fuselage, (3,))
    params = MultirotorParams(
        mass=mass, inertia=inertia, com=com, rotor_position=pos, rotor_axis=axis, rotor_spin=spin,
        thrust_coefficient=kf, torque_coefficient=km, speed_min=speed[:, 0].copy(), speed_max=speed[:, 1].copy(),
        time_constant=np.asarray(tau, dtype=np.float64),
        rotor_drag=(0.0, 0.0) if rotor_drag is None else (float(rotor_drag[0]), float(rotor_drag[1])),
        fuselage_drag=(float(fus[0]), float(fus[1]), float(fus[2])),
        rotor_radius=0.0 if radius is None else float(radius[0]),
        gravity=float(np.linalg.norm(model.opt.gravity)), name=path.stem,
    )
    try:
        params.allocator()
    except ValueError as exc:
        raise ModelError(f"{where}: the rotors: {exc}") from None
    body_com = rot0.T @ (data.xipos[root] - pos0)
    return MultirotorModel(path, body_name, joint_name, names, body_com, params)


def _rigid_body(model: mujoco.MjModel, data: mujoco.MjData, root: int, rot0: FloatArray,
                pos0: FloatArray) -> tuple[float, FloatArray, FloatArray]:
    """Mass, inertia (3, 3) about the centre of mass and the centre of mass (3,), body frame, of the
    subtree of ``root`` (every body welded to it)."""
    bodies = _subtree(model, root)
    mass = float(sum(model.body_mass[b] for b in bodies))
    if mass <= 0:
        return 0.0, np.zeros((3, 3)), np.zeros(3)
    com_w = sum(model.body_mass[b] * data.xipos[b] for b in bodies) / mass
    inertia = np.zeros((3, 3))
    for b in bodies:
        r_i = data.ximat[b].reshape(3, 3)
        d = data.xipos[b] - com_w
        inertia += r_i @ np.diag(model.body_inertia[b]) @ r_i.T + model.body_mass[b] * (d @ d * np.eye(3)
                                                                                        - np.outer(d, d))
    return mass, rot0.T @ inertia @ rot0, rot0.T @ (com_w - pos0)


VISUAL_GROUP = 2
"""Geoms in this group (menagerie's visual class) only draw: a world's copy drops them."""


def strip_rotors(spec: mujoco.MjSpec, model: MultirotorModel, scene: SceneInfo) -> None:
    """Remove from an attached copy what the compiled rotors replace or what only costs: the rotor
    actuators, the custom elements, the sensors (the state is read from qpos, qvel and qacc: an
    ideal IMU at the body origin; an accelerometer alone makes MuJoCo run an extra pass over all
    bodies every step), the sites (the rotors' hubs are in the compiled rotors), the visual geoms,
    and MuJoCo's fluid forces on the vehicle's geoms (the fuselage drag is computed with the
    rotors); where the world has a fluid (``scene``), a tiny ellipsoid geom with zero coefficients
    keeps MuJoCo's inertia-box fluid model off the body."""
    for name in model.actuators:
        spec.delete(spec.actuator(name))
    for item in [*spec.numerics, *spec.texts, *spec.sensors, *spec.sites]:
        spec.delete(item)
    body = spec.body(model.body)
    for geom in list(spec.geoms):
        if geom.group == VISUAL_GROUP or (geom.fluid_ellipsoid and not (geom.contype or geom.conaffinity)):
            spec.delete(geom)
    for geom in spec.geoms:
        geom.fluid_ellipsoid = 0
    fluid_guard(body, scene)


class MultirotorKind:
    """Any MJCF multirotor (``plant: {vehicle: multirotor, model: ...}``); unbound until ``with_model``."""

    params_type = MultirotorOptions
    medium = "air"
    planar = False
    flying = True
    uses_fluid = False  # the rotors compute the fuselage drag
    needs_model = True
    presets = PRESETS
    sensors: tuple[str, ...] = ()

    def __init__(self, model: MultirotorModel | None = None, label: str | None = None) -> None:
        self.model = model
        self.name = "multirotor" if model is None else f"multirotor:{label or model.path.stem}"

    def with_model(self, path: Path, label: str | None = None) -> MultirotorKind:
        """This kind bound to the model in ``path`` (ModelError if it cannot be used)."""
        return MultirotorKind(read_model(path), label)

    def _bound(self) -> MultirotorModel:
        if self.model is None:
            raise RuntimeError("the multirotor kind needs a model (with_model)")
        return self.model

    @property
    def mjcf(self) -> Path:
        return self._bound().path

    @property
    def root_body(self) -> str:
        return self._bound().body

    @property
    def joints(self) -> tuple[str, ...]:
        return (self._bound().joint,)

    @property
    def actuators(self) -> tuple[str, ...]:
        m = self._bound()
        return m.actuators or tuple(f"rotor{i}" for i in range(m.params.n_rotors))

    def check(self, params: MultirotorOptions, scene: SceneInfo) -> None:
        if not math.isclose(params.gravity, scene.gravity):
            raise ValueError(f"gravity {params.gravity} differs from the scene's {scene.gravity}")
        if self.model is not None and (params.ground_effect or params.downwash) and self.model.params.rotor_radius <= 0:
            raise ValueError(f"ground_effect and downwash need the rotor radius: {self.model.path} has no "
                             f"<custom><numeric name=\"rotor_radius\">")

    def vehicle_params(self, params: MultirotorOptions) -> MultirotorParams:
        """The vehicle the trackers and the rotor physics use, with the scenario's options."""
        return replace(self._bound().params, ground_effect=params.ground_effect, downwash=params.downwash,
                       gravity=params.gravity)

    def rotor_agent_com(self, params: MultirotorOptions) -> FloatArray:
        return self._bound().body_com

    def apply(self, spec: mujoco.MjSpec, params: MultirotorOptions, scene: SceneInfo) -> None:
        strip_rotors(spec, self._bound(), scene)

    def initial_state(self, p0: FloatArray, v0: FloatArray, yaw0: FloatArray) -> tuple[FloatArray, FloatArray]:
        n = p0.shape[0]
        return np.concatenate([p0, yaw_quat(yaw0)], axis=1), np.concatenate([v0, np.zeros((n, 3))], axis=1)

    def hover_ctrl(self, params: MultirotorOptions) -> FloatArray:
        return self.vehicle_params(params).hover_thrusts()

    def read_state(self, data: mujoco.MjData, index: KindIndex, gravity: FloatArray) -> RigidBodyState:
        return free_body_state(data, index)

    def positions(self, data: mujoco.MjData, index: KindIndex) -> FloatArray:
        out: FloatArray = data.qpos[index.qpos[:, 0:3]]
        return out

    def velocities(self, data: mujoco.MjData, index: KindIndex) -> FloatArray:
        out: FloatArray = data.qvel[index.qvel[:, 0:3]]
        return out

    def acceleration_limits(self, params: MultirotorOptions, tracker: Any) -> tuple[float, float]:
        return multirotor_limits(self.vehicle_params(params), tracker)


def free_body_state(data: mujoco.MjData, index: KindIndex) -> RigidBodyState:
    """The state of free-joint vehicles read from the joint: qpos, qvel, and qacc of the last step
    as the measured acceleration (world, of the body origin); the rotors' measured thrusts."""
    qpos = data.qpos[index.qpos]
    qvel = data.qvel[index.qvel]
    forces = data.actuator_force if index.forces is None else index.forces
    return RigidBodyState(position=qpos[:, 0:3], velocity=qvel[:, 0:3], quat=qpos[:, 3:7],
                          angular_velocity=qvel[:, 3:6], acceleration=data.qacc[index.qvel[:, 0:3]],
                          actuator_force=forces[index.ctrl], angular_acceleration=data.qacc[index.qvel[:, 3:6]])


def multirotor_limits(vehicle: MultirotorParams, tracker: Any) -> tuple[float, float]:
    """(horizontal, vertical up) accelerations within the tracker's tilt and collective limits, m/s²."""
    gains = getattr(tracker, "gains", None)
    if not isinstance(gains, GeometricGains):
        gains = GeometricGains()
    g = vehicle.gravity
    f_hi = vehicle.allocator().collective_range[1]
    return g * math.tan(gains.max_tilt), gains.max_collective_fraction * f_hi / vehicle.mass - g
