"""The vehicle groups of a scenario: which agents fly or sail what, with which tracker.

Everything the vehicle plant needs is resolved here, once, when the scenario is assembled: each
group's agents (every agent in exactly one group), its parameter dataclass and tracker (wrapped
for first-order laws and for flying vehicles of planar formations), the periods, the medium.
Problems are InputErrors naming the field; what would only be a poor run (an initial desired
acceleration beyond what a vehicle sustains) is a warning.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

import tracking as tr
from guidance.laws import Law
from testbed.assemble.sensing import imperfect
from testbed.config.dataclass_models import dataclass_from_model
from testbed.config.schema import Scenario, VehicleSpec
from testbed.config.timing import rates, whole_steps
from testbed.errors import InputError
from testbed.plants.vehicles.fleet import DEFAULT_ALTITUDE, Fleet, Group
from testbed.plants.vehicles.own_state import OwnStateConfig
from testbed.plugins.trackers import TrackerOptions, trackers_for
from testbed.plugins.vehicles import VEHICLES
from testbed.vehicles.base import scene_info
from testbed.vehicles.multirotor import ModelError, resolve_model


def _agents(scn: Scenario, spec: VehicleSpec, field: str, n: int, owner: np.ndarray, gi: int) -> np.ndarray:
    if spec.agents is None:
        if len(scn.groups) > 1:
            raise InputError("in a fleet of several groups each group lists its agents", field=f"{field}.agents")
        agents = np.arange(n)
    else:
        agents = np.asarray(spec.agents, dtype=int) - 1
        if agents.size == 0:
            raise InputError("a group needs at least one agent", field=f"{field}.agents")
        if (agents >= n).any():
            bad = int(agents[agents >= n][0]) + 1
            raise InputError(f"agent {bad} does not exist (the formation has {n})", field=f"{field}.agents")
    for a in agents:
        if owner[a] >= 0:
            raise InputError(f"agent {a + 1} is already in plant group {owner[a] + 1}", field=f"{field}.agents")
        owner[a] = gi
    return agents


def group_kind(spec: VehicleSpec, field: str) -> Any:
    """The vehicle kind of a group in the world: the registered kind, or the one bound to the
    group's ``model`` (a preset name or a file, made absolute when the scenario was validated)."""
    kind: Any = VEHICLES.get(spec.vehicle).kind
    model = getattr(spec, "model", None)
    if model is None or not getattr(kind, "needs_model", False):
        return kind
    try:
        return kind.with_model(resolve_model(model, Path.cwd()), label=model)
    except ModelError as exc:
        raise InputError(str(exc), field=f"{field}.model") from None


def own_state_config(spec: VehicleSpec, field: str, kind: Any, dt: float, period: float) -> OwnStateConfig | None:
    """The group's own-state estimate, checked (None: its trackers read the truth)."""
    os = spec.own_state
    if os is None or os.source == "truth":
        return None
    if not kind.flying:  # a vessel: the filter runs on x and y, the gyro reads the yaw rate
        if os.imu.accel_bias[2] != 0.0:
            raise InputError(f"a {spec.vehicle} has no vertical motion: its filter runs on x and y, so the "
                             "accelerometer's z bias is never read; set it to 0",
                             field=f"{field}.own_state.imu.accel_bias")
        if os.imu.gyro_bias[0] != 0.0 or os.imu.gyro_bias[1] != 0.0:
            raise InputError(f"a {spec.vehicle} neither rolls nor pitches: only the yaw-rate gyro (z) is read, so "
                             "the roll and pitch biases must be 0", field=f"{field}.own_state.imu.gyro_bias")
    fix_steps = whole_steps(1 / os.fixes.rate, dt, "position fix", f"{field}.own_state.fixes.rate")
    ticks = os.imu.delay / period
    if abs(ticks - round(ticks)) > 1e-6 * max(1.0, ticks):
        raise InputError(f"the IMU delay {os.imu.delay:g} s is not a whole number of tracking periods "
                         f"({period:g} s)", field=f"{field}.own_state.imu.delay")
    ab, gb = os.imu.accel_bias, os.imu.gyro_bias
    imu = tr.ImuParams(os.imu.accel_noise, (ab[0], ab[1], ab[2]), os.imu.accel_bias_walk, os.imu.bias_prior,
                       os.imu.gyro_noise, (gb[0], gb[1], gb[2]), os.imu.delay)
    return OwnStateConfig(imu, tr.FixParams(1 / os.fixes.rate, os.fixes.noise), fix_steps, round(ticks))


def build_fleet(scn: Scenario, law: Law, n: int) -> Fleet | None:
    """The fleet of a vehicle scenario (None for the ideal plant)."""
    if not scn.groups:
        return None
    fields = [f"plant[{gi}]" if isinstance(scn.plant, list) else "plant" for gi in range(len(scn.groups))]
    kinds = [group_kind(g, f) for g, f in zip(scn.groups, fields, strict=True)]
    medium = "sea" if any(k.medium == "sea" for k in kinds) else "air"
    scene = scene_info(medium, scn.world.density, scn.world.viscosity)
    owner = np.full(n, -1)
    groups = []
    period, hold = scn.sim.dt * rates(scn).track, scn.sim.dt * rates(scn).guide
    for gi, spec in enumerate(scn.groups):
        field = fields[gi]
        kind = kinds[gi]
        agents = _agents(scn, spec, field, n, owner, gi)
        vehicle = VEHICLES.get(spec.vehicle)
        tracker_name = spec.tracker or vehicle.tracker
        entry = next(t for t in trackers_for(spec.vehicle) if t.name == tracker_name)
        params = dataclass_from_model(kind.params_type, spec.params_model)
        try:
            kind.check(params, scene)
        except ValueError as exc:
            raise InputError(str(exc), field=f"{field}.params") from None
        gains = None if entry.gains is None else dataclass_from_model(entry.gains, spec.gains_model)
        # a model-based vehicle's trackers get the vehicle as read from its model
        tracker_params = kind.vehicle_params(params) if getattr(kind, "needs_model", False) else params
        inner = entry.factory(tracker_params, gains, TrackerOptions(heading=spec.heading, period=period,
                                                                                  hold=hold))
        tracker: Any = inner
        if vehicle.kind.flying and scn.dimension == 2:
            tracker = tr.AltitudeHold(tracker, spec.altitude or DEFAULT_ALTITUDE, scn.tracking.altitude_stiffness,
                                      scn.tracking.altitude_damping)
        if law.order == 1:
            tracker = tr.VelocityLoop(tracker, scn.tracking.velocity_gain)
        own = own_state_config(spec, field, kind, scn.sim.dt, period)
        groups.append(Group(spec, vehicle, entry, agents, field, params, tracker, inner, kind, own))
    missing = np.flatnonzero(owner < 0)
    if missing.size:
        raise InputError(f"agent {missing[0] + 1} is on no vehicle", field="plant")
    return Fleet(tuple(groups), rates(scn), medium, scene)


def fleet_warnings(scn: Scenario, fleet: Fleet, law: Law, p0: np.ndarray, v0: np.ndarray) -> list[str]:
    """Initial desired accelerations beyond what a group's vehicles sustain."""
    warnings = []
    u0, _ = law.rates(p0, v0, law.initial_state())
    if law.order == 1:
        u0 = scn.tracking.velocity_gain * (u0 - v0)
    for group in fleet.groups:
        horiz, up = group.world_kind.acceleration_limits(group.params, group.vehicle_tracker)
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


def ideal_plant_warnings(scn: Scenario) -> list[str]:
    """Fields that only vehicle plants use, set for the ideal plant."""
    warn = []
    if scn.sensors.position_noise or scn.sensors.velocity_noise:
        warn.append("sensors noise applies to vehicle plants only; the ideal plant measures exactly")
    if scn.guidance.rate is not None or scn.tracking.rate is not None:
        warn.append("guidance.rate and tracking.rate apply to vehicle plants only; the ideal plant evaluates "
                    "the law at every integrator stage")
    if imperfect(scn) and "integrator" in scn.sim.model_fields_set:
        warn.append(f"with an imperfect network the ideal plant integrates exactly under each agent's held input "
                    f"(exact-hold); sim.integrator {scn.sim.integrator} is not used")
    return warn
