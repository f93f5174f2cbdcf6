"""Compiled tracking ticks for point masses and rigid-body multirotors (numba).

One call per tracking tick and vehicle kind reads the agents' state straight out of MuJoCo's
``qpos``/``qvel``/``qacc``/``sensordata``/``actuator_force`` through the world's index arrays,
runs the same controller as :mod:`tracking` (model inversion or INDI for point masses; for
multirotors the geometric controller or its INDI variant, in
:mod:`testbed.plants.vehicles.multirotor_ticks`; for vessels their trackers and thrust
allocation, in :mod:`testbed.plants.vehicles.vessel_ticks`), and writes the commands. The numpy
controllers in :mod:`tracking` are the reference: ``tests/test_fast_tracking.py`` checks that
both give the same commands. Used by
:class:`testbed.plants.vehicles.plant.VehiclePlant` when numba is present and a group covers a
whole vehicle kind with second-order guidance (3-D, or 2-D for vessels); otherwise the numpy path runs. A tracker is
compiled only when its exact type is a built-in one (a subclass runs on numpy).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

import tracking as tr
from testbed.jit import HAVE_NUMBA
from testbed.plants.vehicles.multirotor_ticks import MultirotorTick, accumulate, limit_thrust, make_multirotor_tick
from testbed.plants.vehicles.vessel_ticks import VesselTick, make_vessel_tick
from testbed.plants.vehicles.world import World

if HAVE_NUMBA:
    import numba

POINT_INVERSION, POINT_INDI = 0, 1


@dataclass(frozen=True, eq=False)
class FastTracker:
    """A tracker flattened for the kernels, bound to one world's index arrays."""

    mode: int
    qpos: np.ndarray  # (n, 3) point mass, (n, 7) quadrotor
    qvel: np.ndarray  # (n, 3) or (n, 6)
    ctrl: np.ndarray  # (n, nu)
    base: np.ndarray  # (n, 3)
    sens_quat: np.ndarray  # (n, 4) or (n, 0)
    sens_acc: np.ndarray  # (n, 3) or (n, 0)
    gravity: np.ndarray  # (3,)
    fparams: np.ndarray  # float parameters, see make_fast_tracker
    mixer: np.ndarray  # (0, 0), unused
    wind: np.ndarray  # (3,) assumed wind of the drag feed-forward

    @property
    def kernel(self) -> Callable[..., None]:
        return tick_kernel

    def arguments(self, data: Any) -> tuple[Any, ...]:
        """The kernel's arguments before the agents' numbers and the command."""
        return (self.mode, data.qpos, data.qvel, data.qacc, data.sensordata, data.actuator_force, data.ctrl,
                self.qpos, self.qvel, self.ctrl, self.base, self.sens_quat, self.sens_acc, self.gravity,
                self.fparams, self.mixer, self.wind)


class AltitudeTick:
    """A compiled 3-D tick under ``tracking.AltitudeHold`` (flying agents of a planar formation):
    the held altitude's vertical acceleration joins the planar command (vectorised over the group),
    the inner kernel runs in 3-D on scratch arrays, and the planar parts come back with the same
    2-D statistics as the numpy path."""

    def __init__(self, inner: FastTracker | MultirotorTick, hold: tr.AltitudeHold, world: World, kind: str) -> None:
        ix = world.index[kind]
        n_all = world.n
        self.inner = inner
        self.z_qpos = ix.qpos[:, 2].astype(np.intp)
        self.z_qvel = ix.qvel[:, 2].astype(np.intp)
        self.z_ref = tr.base.as_agents(hold.altitude, ix.agents.shape[0]).copy()
        self.stiffness, self.damping = hold.stiffness, hold.damping
        self.a3 = np.zeros((n_all, 3))
        self.des3 = np.zeros((n_all, 3))
        self.meas3 = np.zeros((n_all, 3))
        self.scratch = (np.zeros(n_all), np.zeros(n_all), np.zeros(n_all))

    @property
    def kernel(self) -> Callable[..., None]:
        return self._call

    def arguments(self, data: Any) -> tuple[Any, ...]:
        return (data, *self.inner.arguments(data))

    def _call(self, data: Any, *args: Any) -> None:
        *inner_args, agents, command, out_a_des, out_a, out_quat, out_sat, sq_err, max_err, sat_count = args
        a3 = self.a3
        a3[agents, :2] = command[agents]
        a3[agents, 2] = (self.stiffness * (self.z_ref - data.qpos[self.z_qpos])
                         - self.damping * data.qvel[self.z_qvel])
        self.inner.kernel(*inner_args, agents, a3, self.des3, self.meas3, out_quat, out_sat, *self.scratch)
        out_a_des[agents] = self.des3[agents, :2]
        out_a[agents] = self.meas3[agents, :2]
        err = np.sqrt(np.add.reduce((out_a[agents] - out_a_des[agents]) ** 2, axis=1))
        sq_err[agents] += err * err
        max_err[agents] = np.maximum(max_err[agents], err)
        sat_count[agents] += out_sat[agents]


def make_fast_tracker(tracker: Any, world: World,
                      kind: str) -> FastTracker | MultirotorTick | VesselTick | AltitudeTick | None:
    """The compiled form of ``tracker`` for all agents of ``kind`` in ``world``, or None."""
    if not HAVE_NUMBA:
        return None
    if type(tracker) is tr.AltitudeHold:
        inner = make_fast_tracker(tracker.tracker, world, kind)
        if inner is None or isinstance(inner, (VesselTick, AltitudeTick)):
            return None
        return AltitudeTick(inner, tracker, world, kind)
    ix = world.index[kind]
    g = np.asarray(world.gravity, dtype=np.float64)
    empty = np.zeros((ix.agents.shape[0], 0), dtype=np.int64)
    if type(tracker) in (tr.PointMassInversion, tr.PointMassINDI):
        p = tracker.params
        mode = POINT_INVERSION if type(tracker) is tr.PointMassInversion else POINT_INDI
        ff = 1.0 if mode == POINT_INVERSION and tracker.drag_feedforward else 0.0
        fparams = np.array([p.mass, p.gravity, p.max_thrust, p.max_tilt, p.drag_coefficient, ff])
        wind = np.asarray(getattr(tracker, "wind", np.zeros(3)), dtype=np.float64)
        return FastTracker(mode, ix.qpos.astype(np.int64), ix.qvel.astype(np.int64), ix.ctrl.astype(np.int64),
                           ix.base.astype(np.float64), empty, empty, g, fparams, np.zeros((0, 0)), wind)
    if type(tracker) in (tr.FullyActuatedVessel, tr.UnderactuatedVessel):
        return make_vessel_tick(tracker, world, kind)
    return make_multirotor_tick(tracker, world, kind)


if HAVE_NUMBA:

    @numba.njit(cache=True, inline="always")
    def _inversion_thrust(f, a_des, g, mass, gravity, drag_ff, v, wind, c_d):  # type: ignore[no-untyped-def]
        """f = m (a_des + g e3) [- drag]: the model-inversion thrust of both vehicles, world N."""
        for d in range(3):
            f[d] = mass * a_des[g, d]
        f[2] += mass * gravity
        if drag_ff:
            _cancel_drag(f, v, wind, c_d)

    @numba.njit(cache=True, inline="always")
    def _cancel_drag(f, v, wind, c_d):  # type: ignore[no-untyped-def]
        """f += c_d |v - w| (v - w): the drag feed-forward (tracking.point_mass.quadratic_drag)."""
        rx = v[0, 0] - wind[0]
        ry = v[0, 1] - wind[1]
        rz = v[0, 2] - wind[2]
        nr = math.sqrt(rx * rx + ry * ry + rz * rz)
        f[0] += c_d * nr * rx
        f[1] += c_d * nr * ry
        f[2] += c_d * nr * rz

    @numba.njit(cache=True)
    def _tick(mode, qpos_all, qvel_all, qacc_all, sens_all, force_all, ctrl_all,  # type: ignore[no-untyped-def]
              iq, iv, ic, base, isq, isa, grav, fp, mixer, wind, gidx, a_des,
              out_a_des, out_a, out_quat, out_sat, sq_err, max_err, sat_count):
        n = iq.shape[0]
        pv = np.empty((2, 3))
        out_p = pv[0:1]
        out_v = pv[1:2]
        f = np.empty(3)
        m_ = fp[0]
        g_ = fp[1]
        for i in range(n):
            g = gidx[i]
            for d in range(3):
                out_a_des[g, d] = a_des[g, d]
            if mode <= POINT_INDI:
                for d in range(3):
                    out_p[0, d] = base[i, d] + qpos_all[iq[i, d]]
                    out_v[0, d] = qvel_all[iv[i, d]]
                    out_a[g, d] = qacc_all[iv[i, d]]
                out_quat[g, 0] = 1.0
                out_quat[g, 1] = 0.0
                out_quat[g, 2] = 0.0
                out_quat[g, 3] = 0.0
                if mode == POINT_INVERSION:
                    _inversion_thrust(f, a_des, g, m_, g_, fp[5] != 0.0, out_v, wind, fp[4])
                else:
                    for d in range(3):
                        f[d] = force_all[ic[i, d]] + m_ * (a_des[g, d] - out_a[g, d])
                out_sat[g] = limit_thrust(f, fp[2], fp[3])
                for d in range(3):
                    ctrl_all[ic[i, d]] = f[d]
                accumulate(g, out_a, a_des, out_sat, sq_err, max_err, sat_count)

    tick_kernel: Callable[..., None] = _tick  # the plants bind its arguments once


def tick(ft: FastTracker | MultirotorTick | VesselTick | AltitudeTick, data: Any, agents: np.ndarray, a_des: np.ndarray,
         out_a_des: np.ndarray,
         out_a: np.ndarray, out_quat: np.ndarray, out_sat: np.ndarray, sq_err: np.ndarray, max_err: np.ndarray,
         sat_count: np.ndarray) -> None:
    """Read the state of the kind's agents, command them and write their commands, in place.

    ``agents`` (k,) int64: the global agent of each row of the kind. a_des (N, 3) world m/s² for
    all N agents; for the kind's agents the kernel copies a_des into out_a_des, writes the measured
    acceleration (N, 3), quaternion wxyz (N, 4), saturation flag (N,), and accumulates the squared
    and largest tracking error and the saturated ticks (N,).
    """
    ft.kernel(*ft.arguments(data), agents, a_des, out_a_des, out_a, out_quat, out_sat, sq_err, max_err, sat_count)
