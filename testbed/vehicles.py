"""Vehicle plants: the guidance's desired accelerations tracked by MuJoCo vehicles.

Multi-rate loop (zero-order hold between ticks): physics every ``sim.dt``; tracking every
``k_track`` physics steps (``tracking.rate``); guidance every ``k_guid`` steps (``guidance.rate``),
a whole multiple of the tracking period. The guidance sees measured states (plus optional noise);
its estimator states advance by forward Euler at the guidance rate, as on board. Between tracking
ticks MuJoCo runs ``mj_step(nstep=k)`` without Python. An ideal twin (exact double integrators
with the same law, no noise) starts from the same state and runs beside the vehicles.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from guidance.graph import FloatArray
from testbed import kernels
from testbed.build import Built
from testbed.errors import InputError
from testbed.loop import IdealPlant
from testbed.scenario import Scenario, VehicleSpec

KIND = {"point-mass": "point_mass", "quadrotor": "quadrotor", "vessel": "vessel",
        "vessel-underactuated": "vessel_underactuated"}
TRACKERS = {
    "point-mass": ("inversion", "indi"),
    "quadrotor": ("geometric", "geometric-indi"),
    "vessel": ("fully-actuated",),
    "vessel-underactuated": ("underactuated",),
}
FLYING = ("point-mass", "quadrotor")
DEFAULT_ALTITUDE = 2.0  # m, flying agents of a planar formation


@dataclass(frozen=True)
class Group:
    """Agents (0-based, scenario order) on one vehicle with one tracker; ``field`` locates it."""

    spec: VehicleSpec
    agents: np.ndarray
    field: str


def _dataclass_from(cls: type, values: dict[str, Any], file: str, field: str) -> Any:
    names = [f.name for f in dataclasses.fields(cls)]
    kwargs: dict[str, Any] = {}
    for key, value in values.items():
        if key not in names:
            close = difflib.get_close_matches(key, names, n=1, cutoff=0.6)
            hint = f"; did you mean '{close[0]}'?" if close else f"; expected one of: {', '.join(names)}"
            raise InputError(f"unknown key '{key}'{hint}", file=file, field=f"{field}.{key}")
        default = getattr(cls(), key)
        if isinstance(default, tuple):
            if not isinstance(value, list | tuple) or len(value) != len(default):
                raise InputError(f"expected a list of {len(default)} numbers", file=file, field=f"{field}.{key}")
            value = tuple(float(x) for x in value)
        elif isinstance(default, float | int) and not isinstance(default, bool):
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(f"expected a number, got {value!r}", file=file, field=f"{field}.{key}")
            value = float(value)
        vals = value if isinstance(value, tuple) else (value,)
        if any(isinstance(x, float) and not math.isfinite(x) for x in vals):
            raise InputError("expected finite numbers", file=file, field=f"{field}.{key}")
        if any(isinstance(x, float) and x < 0 for x in vals) and key != "gravity":
            raise InputError(f"expected non-negative values, got {value!r}", file=file, field=f"{field}.{key}")
        kwargs[key] = value
    return cls(**kwargs)


def vehicle_groups(scn: Scenario, n: int, file: str) -> list[Group]:
    """The plant's groups, each agent in exactly one; checks vehicles against the dimension."""
    plant = scn.plant
    specs = plant if isinstance(plant, list) else [plant]
    groups: list[Group] = []
    owner = np.full(n, -1)
    for gi, spec in enumerate(specs):
        assert isinstance(spec, VehicleSpec)
        field = f"plant[{gi}]" if isinstance(plant, list) else "plant"
        if spec.agents is None:
            if isinstance(plant, list) and len(specs) > 1:
                raise InputError("in a fleet of several groups each group lists its agents", file=file,
                                 field=f"{field}.agents")
            agents = np.arange(n)
        else:
            agents = np.asarray(spec.agents, dtype=int) - 1
            if agents.size == 0:
                raise InputError("a group needs at least one agent", file=file, field=f"{field}.agents")
            if (agents >= n).any():
                bad = int(agents[agents >= n][0]) + 1
                raise InputError(f"agent {bad} does not exist (the formation has {n})", file=file,
                                 field=f"{field}.agents")
        for a in agents:
            if owner[a] >= 0:
                raise InputError(f"agent {a + 1} is already in plant group {owner[a] + 1}", file=file,
                                 field=f"{field}.agents")
            owner[a] = gi
        if spec.tracker is not None and spec.tracker not in TRACKERS[spec.vehicle]:
            raise InputError(f"tracker {spec.tracker} does not drive a {spec.vehicle}; expected one of: "
                             f"{', '.join(TRACKERS[spec.vehicle])}", file=file, field=f"{field}.tracker")
        if spec.vehicle.startswith("vessel") and scn.dimension != 2:
            raise InputError("vessels move in the plane: they need dimension 2", file=file, field=f"{field}.vehicle")
        if spec.altitude is not None and (scn.dimension != 2 or spec.vehicle not in FLYING):
            raise InputError("altitude applies to flying vehicles in a planar (dimension 2) formation", file=file,
                             field=f"{field}.altitude")
        groups.append(Group(spec, agents, field))
    missing = np.flatnonzero(owner < 0)
    if missing.size:
        raise InputError(f"agent {missing[0] + 1} is on no vehicle", file=file, field="plant")
    return groups


def whole_steps(period: float, dt: float, what: str, file: str, field: str) -> int:
    k = period / dt
    if abs(k - round(k)) > 1e-6 * max(1.0, k) or round(k) < 1:
        raise InputError(f"the {what} period {period:g} s is not a whole number of physics steps "
                         f"(sim.dt {dt:g} s gives {k:.6g})", file=file, field=field)
    return round(k)


def rates(scn: Scenario, file: str) -> tuple[int, int]:
    """(k_track, k_guid) in physics steps, checked to be whole numbers."""
    dt = scn.sim.dt
    k_track = 1 if scn.tracking.rate is None else whole_steps(1 / scn.tracking.rate, dt, "tracking", file,
                                                              "tracking.rate")
    k_guid = k_track if scn.guidance.rate is None else whole_steps(1 / scn.guidance.rate, dt, "guidance", file,
                                                                    "guidance.rate")
    if k_guid % k_track:
        raise InputError(f"the guidance period ({k_guid} physics steps) must be a whole number of tracking periods "
                         f"({k_track} steps)", file=file, field="guidance.rate")
    return k_track, k_guid


def _params_and_tracker(group: Group, scn: Scenario, file: str) -> tuple[Any, Any]:
    import tracking as tr

    spec = group.spec
    kind = KIND[spec.vehicle]
    params_cls = {"point_mass": tr.PointMassParams, "quadrotor": tr.QuadrotorParams}.get(kind, tr.VesselParams)
    params = _dataclass_from(params_cls, spec.params, file, f"{group.field}.params")
    name = spec.tracker or TRACKERS[spec.vehicle][0]
    gains_field = f"{group.field}.gains"
    tracker: Any
    if name in ("inversion", "indi"):
        if spec.gains:
            raise InputError("the point-mass trackers take no gains", file=file, field=gains_field)
        tracker = tr.PointMassInversion(params) if name == "inversion" else tr.PointMassINDI(params)
    elif name in ("geometric", "geometric-indi"):
        gains = _dataclass_from(tr.GeometricGains, spec.gains, file, gains_field) if spec.gains else \
            tr.GeometricGains.from_bandwidth(params)
        cls = tr.GeometricController if name == "geometric" else tr.QuadrotorINDI
        tracker = cls(params, gains)
    elif name == "fully-actuated":
        gains = _dataclass_from(tr.HeadingGains, spec.gains, file, gains_field)
        tracker = tr.FullyActuatedVessel(params, gains, heading=spec.heading)
    else:
        gains = _dataclass_from(tr.HeadingGains, spec.gains, file, gains_field)
        tracker = tr.UnderactuatedVessel(params, gains)
    if spec.vehicle in FLYING and scn.dimension == 2:
        tracker = tr.AltitudeHold(tracker, spec.altitude or DEFAULT_ALTITUDE, scn.tracking.altitude_stiffness,
                                  scn.tracking.altitude_damping)
    if scn.guidance.law.startswith("first-order"):
        tracker = tr.VelocityLoop(tracker, scn.tracking.velocity_gain)
    return params, tracker


def acceleration_limits(vehicle: str, params: Any, gains: Any = None) -> tuple[float, float]:
    """(horizontal, vertical up) acceleration a vehicle can sustain, m/s² (vessels: both surge).

    Quadrotors: within the tilt and collective limits of the tracker's ``gains`` (default gains if None)."""
    if vehicle == "point-mass":
        g = params.gravity
        return g * math.tan(params.max_tilt), params.max_thrust / params.mass - g
    if vehicle == "quadrotor":
        import tracking as tr

        gains = gains if gains is not None else tr.GeometricGains()
        g = params.gravity
        return (g * math.tan(gains.max_tilt),
                gains.max_collective_fraction * 4 * params.max_rotor_thrust / params.mass - g)
    a = params.max_force[0] / params.mass
    return a, a


def check_vehicles(built: Built) -> list[str]:
    """Validate the vehicle part of a scenario (raises InputError); returns warnings."""
    scn, file = built.scenario, built.file
    if scn.plant == "ideal":
        warn = []
        if scn.sensors.position_noise or scn.sensors.velocity_noise:
            warn.append("sensors noise applies to vehicle plants only; the ideal plant measures exactly")
        if scn.guidance.rate is not None or scn.tracking.rate is not None:
            warn.append("guidance.rate and tracking.rate apply to vehicle plants only; the ideal plant evaluates "
                        "the law at every integrator stage")
        return warn
    rates(scn, file)
    groups = vehicle_groups(scn, built.formation.n, file)
    warnings = []
    u0, _ = built.law.rates(built.p0, built.v0, built.law.initial_state())
    if built.law.order == 1:
        u0 = scn.tracking.velocity_gain * (u0 - built.v0)
    for group in groups:
        params, tracker = _params_and_tracker(group, scn, file)
        while hasattr(tracker, "tracker"):  # VelocityLoop / AltitudeHold wrap the vehicle's tracker
            tracker = tracker.tracker
        horiz, up = acceleration_limits(group.spec.vehicle, params, getattr(tracker, "gains", None))
        a = u0[group.agents]
        h = np.linalg.norm(a[:, :2], axis=1)
        worst = int(np.argmax(h))
        if h[worst] > horiz:
            warnings.append(f"agent {group.agents[worst] + 1}: the initial desired acceleration {h[worst]:.3g} m/s² "
                            f"exceeds what a {group.spec.vehicle} sustains ({horiz:.3g} m/s²); lower c1/c2 or start "
                            f"closer to the shape")
        if scn.dimension == 3 and a[:, 2].max(initial=-np.inf) > up:
            i = int(np.argmax(a[:, 2]))
            warnings.append(f"agent {group.agents[i] + 1}: initial desired climb {a[i, 2]:.3g} m/s² exceeds "
                            f"{up:.3g} m/s²")
    return warnings


class VehiclePlant:
    """A MuJoCo fleet under the scenario's guidance and trackers (see the module docstring)."""

    def __init__(self, built: Built):
        from testbed.world import build_world

        scn = built.scenario
        self.built = built
        self.law = built.law
        self.dt = scn.sim.dt
        self.steps = 0
        n, m = built.formation.n, built.formation.dimension
        self.n, self.m = n, m
        self.k_track, self.k_guid = rates(scn, built.file)
        self.groups = vehicle_groups(scn, n, built.file)
        kinds = [""] * n
        params_of: list[Any] = [None] * n
        self.trackers = []
        for group in self.groups:
            params, tracker = _params_and_tracker(group, scn, built.file)
            self.trackers.append(tracker)
            for a in group.agents:
                kinds[a] = KIND[group.spec.vehicle]
                params_of[a] = params
        p3 = np.zeros((n, 3))
        v3 = np.zeros((n, 3))
        p3[:, :m] = built.p0
        v3[:, :m] = built.v0
        for group in self.groups:
            if m == 2 and group.spec.vehicle in FLYING:
                p3[group.agents, 2] = group.spec.altitude or DEFAULT_ALTITUDE
        self.medium = "sea" if any(k.startswith("vessel") for k in kinds) else "air"
        self.wind = np.asarray(scn.wind.velocity, dtype=float)
        if self.wind.shape != (3,):
            raise InputError("wind velocity needs 3 components (world frame)", file=built.file, field="wind.velocity")
        try:
            self.world = build_world(
                list(zip(kinds, params_of, strict=True)), p3, v3, medium=self.medium, timestep=self.dt,
                integrator=scn.world.integrator, collide=scn.world.collide, wind=tuple(self.wind),
                density=scn.world.density, viscosity=scn.world.viscosity,
            )
        except ValueError as exc:
            raise InputError(str(exc), file=built.file, field="plant") from None
        # rows of each group inside its kind's arrays (the world indexes by kind)
        self._rows = []
        for group in self.groups:
            kind_agents = list(self.world.agents(KIND[group.spec.vehicle]))
            self._rows.append(np.array([kind_agents.index(a) for a in group.agents]))
        self.kinds = self.world.kinds
        self.s = self.law.initial_state()
        self.law_rates = kernels.fast_rates(self.law) if scn.tracking.backend == "auto" else self.law.rates
        self.noise_rng = built.rng
        self.sensors = scn.sensors
        self.gusts = [(g.start, g.start + g.duration, np.asarray(g.velocity, float)) for g in scn.wind.gusts]
        for i, g in enumerate(scn.wind.gusts):
            if len(g.velocity) != 3:
                raise InputError("gust velocity needs 3 components", file=built.file, field=f"wind.gusts[{i}].velocity")
        self._wind_now = self.wind.copy()
        # zero-order-held commands and measurements
        self.command = np.zeros((n, m))  # the law's output: desired acceleration (or velocity)
        self.accel_desired = np.zeros((n, m))  # what the trackers are asked for (velocity loop applied)
        self.p_true = built.p0.copy()
        self.v_true = built.v0.copy()
        self.a_meas = np.zeros((n, m))
        self.quat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
        self.saturated = np.zeros(n, dtype=bool)
        self._sq_err = np.zeros(n)
        self._max_err = np.zeros(n)
        self._sat_count = np.zeros(n)
        self._ticks = 0
        self._fast = [self._make_fast(group, tracker)
                      for group, tracker in zip(self.groups, self.trackers, strict=True)]
        self._fast_calls = self._bind_fast_calls()
        self._kin_index = self._kinematics_index()
        self.twin = IdealPlant(self.law, built.p0, built.v0, self.dt, "rk4", scn.sim.duration)
        self.max_gap = 0.0
        self._read_kinematics()
        self._gap = np.linalg.norm(self.p_true - self.twin.p, axis=1)
        self._guidance_tick()
        self._tracking_tick()

    def _make_fast(self, group: Group, tracker: Any) -> Any:
        """The compiled tick for a group that is a whole vehicle kind under 3-D second-order guidance."""
        from testbed.fast_tracking import make_fast_tracker

        kind = KIND[group.spec.vehicle]
        if self.built.scenario.tracking.backend == "numpy":
            return None
        if self.m != 3 or self.law.order != 2 or len(group.agents) != len(self.world.agents(kind)):
            return None
        ft = make_fast_tracker(tracker, self.world, kind)
        if ft is None:
            return None
        # the kernel walks the kind's rows; row r is global agent world.agents(kind)[r]
        return ft, np.ascontiguousarray(self.world.agents(kind), dtype=np.int64)

    def _bind_fast_calls(self) -> list[tuple[tuple[Any, ...], tuple[Any, ...]]] | None:
        """When every group has a compiled tick: the kernel's arguments before and after the command,
        bound once (MjData's arrays and the plant's outputs never move; only ``command`` is replaced
        at each guidance tick). Reading MjData's attributes and the tracker's fields per tick costs
        more than the kernel itself for small fleets."""
        if not self._fast or any(f is None for f in self._fast):
            return None
        from testbed.fast_tracking import _tick

        self._tick_kernel = _tick  # resolved once: an import statement per tick costs a microsecond
        d = self.world.data
        post = (self.accel_desired, self.a_meas, self.quat, self.saturated, self._sq_err, self._max_err,
                self._sat_count)
        calls = []
        for ft, kind_agents in self._fast:
            pre = (ft.mode, d.qpos, d.qvel, d.qacc, d.sensordata, d.actuator_force, d.ctrl, ft.qpos, ft.qvel,
                   ft.ctrl, ft.base, ft.sens_quat, ft.sens_acc, ft.gravity, ft.fparams, ft.mixer, ft.wind,
                   kind_agents)
            calls.append((pre, post))
        return calls

    def _kinematics_index(self) -> tuple[np.ndarray, np.ndarray, np.ndarray | None] | None:
        """For a fleet of one vehicle kind: gather indices (n, m) into qpos and qvel, and the base
        offsets to add to the positions (None for free joints), so that reading the kinematics is
        two ``np.take`` into the plant's arrays (the same values as World.positions/velocities)."""
        if len(self.world.index) != 1:
            return None
        ((kind, ix),) = self.world.index.items()
        if not np.array_equal(ix.agents, np.arange(self.n)):
            return None
        m = self.m
        qpos = np.ascontiguousarray(ix.qpos[:, :m], dtype=np.intp)
        qvel = np.ascontiguousarray(ix.qvel[:, :m], dtype=np.intp)
        base = None if kind == "quadrotor" else np.ascontiguousarray(ix.base[:, :m], dtype=np.float64)
        return qpos, qvel, base

    # --- the multi-rate loop ---------------------------------------------------------------

    def _read_kinematics(self) -> None:
        """Positions and velocities of every agent, guidance frame (what the guidance measures)."""
        if self._kin_index is not None:
            qpos, qvel, base = self._kin_index
            d = self.world.data
            np.take(d.qpos, qpos, out=self.p_true, mode="clip")
            if base is not None:
                np.add(base, self.p_true, out=self.p_true)
            np.take(d.qvel, qvel, out=self.v_true, mode="clip")
            return
        m = self.m
        self.p_true[...] = self.world.positions()[:, :m]
        self.v_true[...] = self.world.velocities()[:, :m]

    def _guidance_tick(self) -> None:
        p, v = self.p_true, self.v_true
        sens = self.sensors
        if sens.position_noise > 0:
            p = p + self.noise_rng.normal(0.0, sens.position_noise, p.shape)
        if sens.velocity_noise > 0:
            v = v + self.noise_rng.normal(0.0, sens.velocity_noise, v.shape)
        with np.errstate(all="ignore"):
            u, ds = self.law_rates(p, v, self.s)
            self.s = self.s + (self.k_guid * self.dt) * ds
        self.command = u

    def _update_wind(self) -> None:
        t = self.steps * self.dt
        wind = self.wind.copy()
        for start, end, vel in self.gusts:
            if start <= t < end:
                wind += vel
        if not np.array_equal(wind, self._wind_now):
            self.world.set_wind(wind)
            self._wind_now = wind

    def _tracking_tick(self) -> None:
        if self.gusts:
            self._update_wind()
        if self._fast_calls is not None:  # every group compiled: the kernels with their bound arguments
            command, tick_kernel = self.command, self._tick_kernel
            for pre, post in self._fast_calls:
                tick_kernel(*pre, command, *post)
            self._ticks += 1
            return
        from testbed.fast_tracking import tick

        m = self.m
        ctrl_by_kind: dict[str, np.ndarray] = {}
        slow: list[np.ndarray] = []
        for group, rows, tracker, fast in zip(self.groups, self._rows, self.trackers, self._fast, strict=True):
            agents = group.agents
            if fast is not None:
                ft, kind_agents = fast
                tick(ft, self.world.data, kind_agents, self.command, self.accel_desired, self.a_meas, self.quat,
                     self.saturated, self._sq_err, self._max_err, self._sat_count)
                continue
            slow.append(agents)
            kind = KIND[group.spec.vehicle]
            st = self.world.read_state(kind)
            sub = _subset(st, rows) if len(rows) != st.position.shape[0] else st
            self.a_meas[agents] = sub.acceleration[:, :m]
            if hasattr(sub, "quat"):
                self.quat[agents] = sub.quat
            else:
                half = 0.5 * sub.yaw
                zero = np.zeros_like(half)
                self.quat[agents] = np.stack([np.cos(half), zero, zero, np.sin(half)], axis=1)
            cmd = self.command[agents]
            if self.law.order == 1:
                a_des = tracker.desired_accel(cmd, sub)
                out = tracker.tracker.command(a_des, sub)
            else:
                a_des = cmd
                out = tracker.command(a_des, sub)
            self.accel_desired[agents] = a_des[:, :m]
            self.saturated[agents] = out.saturated
            if kind not in ctrl_by_kind:
                ctrl_by_kind[kind] = self.world.data.ctrl[self.world.index[kind].ctrl].copy()
            ctrl_by_kind[kind][rows] = out.ctrl
        for kind, ctrl in ctrl_by_kind.items():
            self.world.write_ctrl(kind, ctrl)
        if slow:  # the compiled ticks accumulate their own agents' statistics
            idx = np.concatenate(slow)
            err = np.linalg.norm(self.a_meas[idx] - self.accel_desired[idx], axis=1)
            self._sq_err[idx] += err * err
            self._max_err[idx] = np.maximum(self._max_err[idx], err)
            self._sat_count[idx] += self.saturated[idx]
        self._ticks += 1

    def advance_to(self, step: int) -> None:
        import mujoco

        k_t, k_g = self.k_track, self.k_guid
        model, data = self.world.model, self.world.data
        fresh = False  # p_true, v_true already read at the current step
        stepped = False
        while self.steps < step:
            nxt = min(step, (self.steps // k_t + 1) * k_t)
            # World.step without its kinematics refresh (mj_step recomputes it from qpos; nothing
            # between ticks reads xpos): refreshed once below, so that xpos matches at the samples
            mujoco.mj_step(model, data, nstep=nxt - self.steps)
            stepped, fresh = True, False
            self.steps = nxt
            if self.steps % k_t == 0:
                if self.steps % k_g == 0:
                    self._read_kinematics()
                    fresh = True
                    self._guidance_tick()
                self._tracking_tick()
        if stepped:
            mujoco.mj_kinematics(model, data)
        if not fresh:
            self._read_kinematics()
        self.twin.advance_to(step)
        d = self.p_true - self.twin.p
        self._gap = np.sqrt(np.add.reduce(d * d, axis=1))  # np.linalg.norm(d, axis=1), without its overhead
        gap = float(self._gap.max(initial=0.0))
        self.max_gap = max(self.max_gap, gap)

    # --- what the loop reads -----------------------------------------------------------------

    def state(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        return self.p_true, self.v_true, self.s

    def extras(self) -> dict[str, FloatArray]:
        return {
            "accel_desired": self.accel_desired,
            "accel_tracked": self.a_meas,
            "ideal_p": self.twin.p,
            "ideal_v": self.twin.v,
            "gap": self._gap,  # computed by advance_to from the same p_true and twin
            "quat": self.quat,
            "saturated": self.saturated.astype(float),
        }

    _RESET_WARNINGS = ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC")

    def fault(self) -> str | None:
        """Why the physics can no longer be trusted: MuJoCo resets the state on a bad qpos/qvel/qacc."""
        if not hasattr(self, "_reset_warnings"):  # resolved once: the enum lookup costs more than the check
            import mujoco

            self._reset_warnings = [(name, self.world.data.warning[int(getattr(mujoco.mjtWarning, name))])
                                    for name in self._RESET_WARNINGS]
        for name, w in self._reset_warnings:
            if w.number:
                return f"MuJoCo reported {name} (the simulation state was reset) {w.number} time(s)"
        return None

    def summary(self) -> dict[str, object]:
        from testbed.metrics import state_block

        p, v, s = self.twin.state()
        ideal = state_block(self.built.formation, self.steps * self.dt, p, v, self.law.mu_hat(s))
        ticks = max(self._ticks, 1)
        warnings = self.world.warnings()
        return {
            "ideal": ideal,
            "tracking": {
                "accel_rms_error": np.sqrt(self._sq_err / ticks),
                "accel_max_error": self._max_err,
                "max_gap_to_ideal": self.max_gap,
                "saturated_fraction": self._sat_count / ticks,
                "tracking_steps": self.k_track,
                "guidance_steps": self.k_guid,
                "ticks": self._ticks,
            },
            "vehicles": [{"vehicle": g.spec.vehicle, "tracker": g.spec.tracker or TRACKERS[g.spec.vehicle][0],
                          "agents": (g.agents + 1).tolist()} for g in self.groups],
            "mujoco_warnings": warnings,
        }


def _subset(state: Any, rows: np.ndarray) -> Any:
    return dataclasses.replace(
        state, **{f.name: (None if getattr(state, f.name) is None else getattr(state, f.name)[rows])
                  for f in dataclasses.fields(state)}
    )


def make_vehicle_plant(built: Built) -> VehiclePlant:
    return VehiclePlant(built)
