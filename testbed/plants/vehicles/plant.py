"""Vehicle plants: the guidance's desired accelerations tracked by MuJoCo vehicles.

Multi-rate loop (zero-order hold between ticks): physics every ``sim.dt``; tracking every
``rates.track`` physics steps (``tracking.rate``); guidance every ``rates.guide`` steps
(``guidance.rate``), a whole multiple of the tracking period. The guidance sees measured states
(plus optional noise); its estimator states advance by forward Euler at the guidance rate, as on
board. Between tracking ticks MuJoCo runs ``mj_step(nstep=k)`` without Python. An ideal twin
(exact double integrators with the same law, no noise) starts from the same state and runs beside
the vehicles. Everything here was checked when the scenario was assembled
(:mod:`testbed.assemble.fleet`): constructing the plant raises no input error.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import mujoco
import numpy as np

import tracking as tr
from guidance.graph import FloatArray, relative_positions, squared_errors
from guidance.laws import Law
from testbed.config.schema import Scenario
from testbed.metrics.state import state_block
from testbed.metrics.trace import ErrorTrace
from testbed.plants.ideal.kernels import ErrorObserver, ViewRates, fast_rates
from testbed.plants.ideal.plant import IdealPlant
from testbed.plants.vehicles.estimated_data import EstimatedData, reads_imu
from testbed.plants.vehicles.fleet import Fleet, Group
from testbed.plants.vehicles.own_state import GroupEstimator
from testbed.plants.vehicles.ticks import make_fast_tracker, tick
from testbed.plants.vehicles.world import build_world
from testbed.sensing.network import Network
from tracking.rotations import yaw_quat

_RESET_WARNINGS = ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC")


class VehiclePlant:
    """A MuJoCo fleet under the scenario's guidance and trackers (see the module docstring)."""

    def __init__(self, scn: Scenario, law: Law, p0: FloatArray, v0: FloatArray, fleet: Fleet,
                 rng: np.random.Generator, network: Network | None = None):
        self.scenario, self.fleet = scn, fleet
        self.law = law
        self.dt = scn.sim.dt
        self.steps = 0
        formation = law.formation
        n, m = formation.n, formation.dimension
        self.n, self.m = n, m
        self.k_track, self.k_guid = fleet.rates.track, fleet.rates.guide
        self.groups: tuple[Group, ...] = fleet.groups
        kinds: list[Any] = [None] * n
        params_of: list[Any] = [None] * n
        p3 = np.zeros((n, 3))
        v3 = np.zeros((n, 3))
        p3[:, :m] = p0
        v3[:, :m] = v0
        for group in self.groups:
            for a in group.agents:
                kinds[a] = group.world_kind
                params_of[a] = group.params
            if m == 2 and group.world_kind.flying:
                p3[group.agents, 2] = group.altitude
        self.wind = np.asarray(scn.wind.velocity, dtype=float)
        self.world = build_world(
            list(zip(kinds, params_of, strict=True)), p3, v3, medium=fleet.medium, timestep=self.dt,
            integrator=scn.world.integrator, collide=scn.world.collide, wind=tuple(self.wind),
            density=scn.world.density, viscosity=scn.world.viscosity, current=tuple(scn.world.current),
        )
        # rows of each group inside its kind's arrays (the world indexes by kind)
        self._rows = []
        for group in self.groups:
            kind_agents = list(self.world.agents(group.world_kind.name))
            self._rows.append(np.array([kind_agents.index(a) for a in group.agents]))
        self.s = self.law.initial_state()
        self.law_rates = fast_rates(self.law) if scn.tracking.backend == "auto" else self.law.rates
        self.noise_rng = rng
        self.sensors = scn.sensors
        self.network = network  # None: a perfect network (the law sees the measured truth)
        self.view_rates = None if network is None else ViewRates.of(self.law)
        self._ds_held = np.zeros(self.s.shape[0])
        self._tails = np.asarray(formation.graph.tails)
        self.gusts = [(g.start, g.start + g.duration, np.asarray(g.velocity, float)) for g in scn.wind.gusts]
        self._wind_now = self.wind.copy()
        # zero-order-held commands and measurements
        self.command = np.zeros((n, m))  # the law's output: desired acceleration (or velocity)
        self._feedforward = scn.tracking.velocity_feedforward
        self._accel_ff = np.zeros((n, m))  # first-order laws: the desired velocity's rate, world m/s^2
        self._guided = False
        self.accel_desired = np.zeros((n, m))  # what the trackers are asked for (velocity loop applied)
        self.p_true = np.array(p0, dtype=np.float64)
        self.v_true = np.array(v0, dtype=np.float64)
        self.a_meas = np.zeros((n, m))
        self.quat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
        self.saturated = np.zeros(n, dtype=bool)
        self._sq_err = np.zeros(n)
        self._max_err = np.zeros(n)
        self._sat_count = np.zeros(n)
        self._ticks = 0
        self._estimators = self._make_estimators(rng)
        self._fast = [self._make_fast(group) for group in self.groups]
        # a compiled group on an estimate reads it from copies of MjData's arrays
        self._est_data = [None if f is None or e is None else
                          EstimatedData(self.world.data, self.world.index[g.world_kind.name], rows)
                          for g, rows, f, e in zip(self.groups, self._rows, self._fast, self._estimators, strict=True)]
        self._scratch = (np.zeros((n, m)), np.zeros((n, 4)), np.zeros(n), np.zeros(n), np.zeros(n))
        self._fast_calls = self._bind_fast_calls()
        self._kin_index = self._kinematics_index()
        # The twin steps once per tracking period, not per physics step: nothing it is compared with
        # changes faster, RK4's error at that step stays far below any gap worth reading, and at
        # n = 1000 its law evaluations were the largest cost beyond MuJoCo's own.
        self._twin_stride = self.k_track
        self.twin = IdealPlant(self.law, p0, v0, self.dt * self._twin_stride, "rk4", scn.sim.duration)
        self._twin_state = self.twin.state()
        self.max_gap = 0.0
        self.trace = ErrorTrace(squared_errors(relative_positions(self.p_true, formation.graph), formation.d2_head))
        self._observe = ErrorObserver(self.law, self.trace.buf)
        self._reset_warnings = [(name, self.world.data.warning[int(getattr(mujoco.mjtWarning, name))])
                                for name in _RESET_WARNINGS]
        self._read_kinematics()
        self._gap = np.linalg.norm(self.p_true - self.twin.p, axis=1)
        self._guidance_tick()
        self._tracking_tick()

    def _make_fast(self, group: Group) -> tuple[Any, np.ndarray] | None:
        """The compiled tick for a group that is a whole vehicle kind under second-order guidance, in 3-D
        (or 2-D: vessels, and flying vehicles under their altitude hold)."""
        kind = group.world_kind.name
        if self.scenario.tracking.backend == "numpy":
            return None
        if self.law.order != 2 or len(group.agents) != len(self.world.agents(kind)):
            return None
        held = group.world_kind.flying and type(group.tracker) is tr.AltitudeHold
        if self.m != 3 and not (self.m == 2 and (group.world_kind.planar or held)):
            return None
        ft = make_fast_tracker(group.tracker, self.world, kind)
        if ft is None or (group.own_state is not None and reads_imu(ft)):
            return None
        # the kernel walks the kind's rows; row r is global agent world.agents(kind)[r]
        return ft, np.ascontiguousarray(self.world.agents(kind), dtype=np.int64)

    def _make_estimators(self, rng: np.random.Generator) -> list[GroupEstimator | None]:
        """The own-state filter of each group whose trackers use an estimate (numpy path)."""
        if all(g.own_state is None for g in self.groups):
            return [None] * len(self.groups)
        est_rng = rng.spawn(1)[0]  # a child stream: the guidance's sensor noise draws do not move
        out: list[GroupEstimator | None] = []
        for group, rows in zip(self.groups, self._rows, strict=True):
            if group.own_state is None:
                out.append(None)
                continue
            st = _subset(self.world.read_state(group.world_kind.name), rows)
            out.append(GroupEstimator(group.own_state, st, self.k_track * self.dt, est_rng))
        return out

    def _bind_fast_calls(self) -> list[tuple[Any, tuple[Any, ...], tuple[Any, ...]]] | None:
        """When every group has a compiled tick: the kernel's arguments before and after the command,
        bound once (MjData's arrays and the plant's outputs never move; only ``command`` is replaced
        at each guidance tick). Reading MjData's attributes and the tracker's fields per tick costs
        more than the kernel itself for small fleets."""
        if not self._fast or any(f is None for f in self._fast) or any(e is not None for e in self._estimators):
            return None
        post = (self.accel_desired, self.a_meas, self.quat, self.saturated, self._sq_err, self._max_err,
                self._sat_count)
        calls = []
        for fast in self._fast:
            assert fast is not None
            ft, kind_agents = fast
            calls.append((ft.kernel, (*ft.arguments(self.world.data), kind_agents), post))
        return calls

    def _kinematics_index(self) -> tuple[np.ndarray, np.ndarray, np.ndarray | None] | None:
        """For a fleet of one vehicle kind on free or slide joints: gather indices (n, m) into qpos
        and qvel, and the base offsets to add to the positions (None for free joints), so that
        reading the kinematics is two ``np.take`` into the plant's arrays (the same values as
        World.positions/velocities)."""
        if len(self.world.index) != 1:
            return None
        (ix,) = self.world.index.values()
        if not np.array_equal(ix.agents, np.arange(self.n)):
            return None
        m = self.m
        qpos = np.ascontiguousarray(ix.qpos[:, :m], dtype=np.intp)
        qvel = np.ascontiguousarray(ix.qvel[:, :m], dtype=np.intp)
        free = ix.qpos.shape[1] == 7  # a free joint: qpos holds the world position itself
        base = None if free else np.ascontiguousarray(ix.base[:, :m], dtype=np.float64)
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
        self._observe(p, self.steps)
        if self.network is not None:
            self._network_tick()
            return
        sens = self.sensors
        if sens.position_noise > 0:
            p = p + self.noise_rng.normal(0.0, sens.position_noise, p.shape)
        if sens.velocity_noise > 0:
            v = v + self.noise_rng.normal(0.0, sens.velocity_noise, v.shape)
        with np.errstate(all="ignore"):
            u, ds = self.law_rates(p, v, self.s)
            self.s = self.s + (self.k_guid * self.dt) * ds
        self._set_command(u)

    def _set_command(self, u: np.ndarray) -> None:
        """The new guidance output (n, m); a first-order law's feed-forward is the desired
        velocity's rate over the last guidance period (zero at the first tick; an agent that
        holds its command on the network feeds nothing forward)."""
        if self.law.order == 1 and self._feedforward:
            self._accel_ff = (u - self.command) / (self.k_guid * self.dt) if self._guided else np.zeros_like(u)
        self._guided = True
        self.command = u

    def _network_tick(self) -> None:
        """Each agent whose clock fires acts on its own view; the others hold their commands."""
        assert self.network is not None and self.view_rates is not None
        view = self.network.tick(self.steps // self.k_guid, self.p_true, self.v_true)
        fired = self.network.fired
        if fired.any():
            with np.errstate(all="ignore"):
                u, ds = self.view_rates(view, self.s)
            command = self.command.copy()  # a new array: the compiled ticks' bound command is replaced, not edited
            command[fired] = u[fired]
            self._set_command(command)
            if ds.shape[0]:
                own = fired[self._tails]
                self._ds_held[own] = ds[own]
        if self.s.shape[0]:
            self.s = self.s + (self.k_guid * self.dt) * self._ds_held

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
            command = self.command
            for kernel, pre, post in self._fast_calls:
                kernel(*pre, command, *post)
            self._ticks += 1
            return
        m = self.m
        ctrl_by_kind: dict[str, np.ndarray] = {}
        slow: list[np.ndarray] = []
        for group, rows, fast, est, est_data in zip(self.groups, self._rows, self._fast, self._estimators,
                                                    self._est_data, strict=True):
            agents = group.agents
            if fast is not None and est is None:
                ft, kind_agents = fast
                tick(ft, self.world.data, kind_agents, self.command, self.accel_desired, self.a_meas, self.quat,
                     self.saturated, self._sq_err, self._max_err, self._sat_count)
                continue
            slow.append(agents)
            kind = group.world_kind.name
            st = self.world.read_state(kind)
            sub = _subset(st, rows) if len(rows) != st.position.shape[0] else st
            self.a_meas[agents] = sub.acceleration[:, :m]
            self.quat[agents] = sub.quat if hasattr(sub, "quat") else yaw_quat(sub.yaw)
            if est is not None:
                sub = est.estimate(sub, self.steps)
            if fast is not None and est_data is not None:
                # the compiled tick on the estimate; its statistics (of what it read) are discarded
                # for those of the true acceleration, below, as on the numpy path
                ft, kind_agents = fast
                est_data.fill(sub)
                a_read, q_read, sq, mx, sat = self._scratch
                tick(ft, est_data, kind_agents, self.command, self.accel_desired, a_read, q_read, self.saturated,
                     sq, mx, sat)
                continue
            cmd = self.command[agents]
            tracker = group.tracker
            if self.law.order == 1:
                a_des = tracker.desired_accel(cmd, sub, self._accel_ff[agents] if self._feedforward else None)
                out = tracker.tracker.command(a_des, sub)
            else:
                a_des = cmd
                out = tracker.command(a_des, sub)
            self.accel_desired[agents] = a_des[:, :m]
            self.saturated[agents] = out.saturated
            if kind not in ctrl_by_kind:
                ctrl_by_kind[kind] = self.world.ctrl_array(kind)[self.world.index[kind].ctrl].copy()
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
        k_t, k_g = self.k_track, self.k_guid
        model, data = self.world.model, self.world.data
        physics = self.world.physics
        fresh = False  # p_true, v_true already read at the current step
        stepped = False
        while self.steps < step:
            nxt = min(step, (self.steps // k_t + 1) * k_t)
            # World.step without its kinematics refresh (mj_step recomputes it from qpos; nothing
            # between ticks reads xpos): refreshed once below, so that xpos matches at the samples.
            # With multirotors the compiled rotors step the physics (their wrench before each step)
            physics(nxt - self.steps)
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
        whole, part = divmod(step, self._twin_stride)  # a part only at a last sample off the tracking grid
        self.twin.advance_to(whole)
        self._twin_state = self.twin.state() if part == 0 else self.twin.state_after(part * self.dt)
        d = self.p_true - self._twin_state[0]
        self._gap = np.sqrt(np.add.reduce(d * d, axis=1))  # np.linalg.norm(d, axis=1), without its overhead
        gap = float(self._gap.max(initial=0.0))
        self.max_gap = max(self.max_gap, gap)

    # --- what the loop reads -----------------------------------------------------------------

    def state(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        return self.p_true, self.v_true, self.s

    def extras(self) -> dict[str, FloatArray]:
        sensed = {} if self.network is None else self.network.recorded(self.p_true)
        return {
            **sensed,
            "accel_desired": self.accel_desired,
            "accel_tracked": self.a_meas,
            "ideal_p": self._twin_state[0],
            "ideal_v": self._twin_state[1],
            "gap": self._gap,  # computed by advance_to from the same p_true and twin
            "quat": self.quat,
            "saturated": self.saturated.astype(float),
        }

    def fault(self) -> str | None:
        """Why the physics can no longer be trusted: MuJoCo resets the state on a bad qpos/qvel/qacc."""
        for name, w in self._reset_warnings:
            if w.number:
                return f"MuJoCo reported {name} (the simulation state was reset) {w.number} time(s)"
        return None

    def summary(self) -> dict[str, object]:
        p, v, s = self._twin_state
        ideal = state_block(self.law.formation, self.steps * self.dt, p, v, self.law.mu_hat(s))
        ticks = max(self._ticks, 1)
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
            "vehicles": [{"vehicle": g.spec.vehicle, "tracker": g.tracker_entry.name,
                          "agents": (g.agents + 1).tolist()} for g in self.groups],
            "mujoco_warnings": self.world.warnings(),
            **self._own_state_summary(),
            **({} if self.network is None else {"network": self.network.summary()}),
        }

    def _own_state_summary(self) -> dict[str, object]:
        """``own_state``: per agent (null on the truth) the estimate's errors, with the fix count."""
        if all(e is None for e in self._estimators):
            return {}
        out: dict[str, Any] = {}
        fixes = 0
        for group, est in zip(self.groups, self._estimators, strict=True):
            if est is None:
                continue
            fixes += est.fixes
            for key, val in est.summary().items():
                if isinstance(val, np.ndarray):
                    full = out.setdefault(key, np.full((self.n, *val.shape[1:]), np.nan))
                    full[group.agents] = val
                else:
                    out[key] = val
        out["fixes"] = fixes
        return {"own_state": out}


def _subset(state: Any, rows: np.ndarray) -> Any:
    return dataclasses.replace(
        state, **{f.name: (None if getattr(state, f.name) is None else getattr(state, f.name)[rows])
                  for f in dataclasses.fields(state)}
    )
