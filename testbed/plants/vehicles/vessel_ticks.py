"""Compiled tracking tick for vessels (numba): the trackers of :mod:`tracking.vessel` and the
thrust allocation of :mod:`tracking.thrusters`, for all vessels of a kind in one call.

The kernel reads each vessel's state from MuJoCo's qpos/qvel/qacc, inverts the tracker's nominal
model (fully actuated, heading held or facing the velocity; or underactuated, astern to brake),
allocates the generalised force to the thrusters with the free-set pseudo-inverses of
:func:`tracking.thrusters.free_set_inverses` and writes the thrust commands into the hull
kernel's command array. The numpy trackers are the reference (tests/test_vessels.py checks that
both give the same commands). Used when a group covers a whole vessel kind under second-order
guidance and the tracker's type is a built-in one.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

import tracking as tr
from testbed.jit import HAVE_NUMBA
from testbed.plants.vehicles.world import World
from tracking.thrusters import free_set_inverses, null_vector

if HAVE_NUMBA:
    import numba

FULLY_ACTUATED, UNDERACTUATED = 0, 1


@dataclass(frozen=True, eq=False)
class VesselTick:
    """A vessel tracker flattened for the kernel, bound to one world's index arrays.

    fparams: mass, inertia_z, linear (3), quadratic (3) damping, stiffness, damping, heading by
    velocity (0/1), min_speed, lookahead, range low (3), range high (3). hold: (n,) rad.
    inverses: (2^T, T, rows); nullv: (T,) B's unit null vector (or zeros); matrix: (rows, T);
    low, high: (T,); rows: (rows,) of X, Y, N."""

    mode: int
    qpos: np.ndarray
    qvel: np.ndarray
    ctrl: np.ndarray
    commands: np.ndarray
    fparams: np.ndarray
    hold: np.ndarray
    inverses: np.ndarray
    nullv: np.ndarray
    matrix: np.ndarray
    low: np.ndarray
    high: np.ndarray
    rows: np.ndarray

    @property
    def kernel(self) -> Callable[..., None]:
        return vessel_kernel

    def arguments(self, data: Any) -> tuple[Any, ...]:
        return (self.mode, data.qpos, data.qvel, data.qacc, self.commands, self.qpos, self.qvel, self.ctrl,
                self.fparams, self.hold, self.inverses, self.nullv, self.matrix, self.low, self.high, self.rows)


def make_vessel_tick(tracker: Any, world: World, kind: str) -> VesselTick | None:
    """The compiled form of a built-in vessel tracker for all agents of ``kind``, or None."""
    if not HAVE_NUMBA or type(tracker) not in (tr.FullyActuatedVessel, tr.UnderactuatedVessel):
        return None
    ix = world.index[kind]
    if ix.commands is None:
        return None
    p, g, lay = tracker.params, tracker.gains, tracker.layout
    under = type(tracker) is tr.UnderactuatedVessel
    by_velocity = 0.0 if under else float(tracker.heading == "velocity")
    lookahead = tracker.lookahead if under else 0.0
    lo, hi = tracker.range
    fparams = np.array([p.mass, p.inertia_z, *p.linear_damping, *p.quadratic_damping, g.stiffness, g.damping,
                        by_velocity, tracker.min_speed, lookahead, *lo, *hi], dtype=np.float64)
    n = ix.agents.shape[0]
    hold = np.zeros(n) if under else tr.base.as_agents(tracker.hold_yaw, n).copy()
    rows = np.array(lay.rows, dtype=np.int64)
    return VesselTick(UNDERACTUATED if under else FULLY_ACTUATED, ix.qpos.astype(np.int64),
                      ix.qvel.astype(np.int64), ix.ctrl.astype(np.int64), ix.commands, fparams, hold,
                      free_set_inverses(lay), null_vector(lay), np.ascontiguousarray(lay.matrix[rows]), lay.low.copy(),
                      lay.high.copy(), rows)


def _wrap(x: float) -> float:
    """tracking.rotations.wrap_angle: to [-pi, pi)."""
    return x - 2.0 * math.pi * math.floor((x + math.pi) / (2.0 * math.pi))


def _exact(want: np.ndarray, inverses: np.ndarray, nullv: np.ndarray, lo: np.ndarray, hi: np.ndarray,
           f: np.ndarray) -> bool:
    """tracking.thrusters.exact for one request: the least-norm thrusts within bounds into f; attainable?"""
    t = f.shape[0]
    full = (1 << t) - 1
    lam_lo = -np.inf
    lam_hi = np.inf
    ok = True
    for k in range(t):
        f0 = 0.0
        for j in range(want.shape[0]):
            f0 += inverses[full, k, j] * want[j]
        f[k] = f0
        if abs(nullv[k]) > 1e-12:
            a = (lo[k] - f0) / nullv[k]
            c = (hi[k] - f0) / nullv[k]
            lam_lo = max(lam_lo, min(a, c))
            lam_hi = min(lam_hi, max(a, c))
        elif f0 < lo[k] - 1e-12 or f0 > hi[k] + 1e-12:
            ok = False
    if not ok or lam_lo > lam_hi + 1e-12:
        return False
    lam = min(max(0.0, lam_lo), lam_hi)
    for k in range(t):
        f[k] = min(max(f[k] + lam * nullv[k], lo[k]), hi[k])
    return True


def _allocate(want: np.ndarray, inverses: np.ndarray, nullv: np.ndarray, b: np.ndarray, lo: np.ndarray,
              hi: np.ndarray, f: np.ndarray, free: np.ndarray, trial: np.ndarray) -> bool:
    """tracking.thrusters.allocate for one request ``want`` (rows,): thrusts into f (T,); cut?"""
    t = f.shape[0]
    nr = want.shape[0]
    if _exact_k(want, inverses, nullv, lo, hi, f):
        return False
    for k in range(t):
        f[k] = 0.0
        free[k] = True
    for _ in range(t + 1):
        mask = 0
        for k in range(t):
            if free[k]:
                mask += 1 << k
        any_out = False
        for k in range(t):
            val = f[k]
            if free[k]:
                val = 0.0
                for j in range(nr):
                    rest = want[j]
                    for q in range(t):
                        if not free[q]:
                            rest -= b[j, q] * f[q]
                    val += inverses[mask, k, j] * rest
                if val < lo[k] - 1e-12 or val > hi[k] + 1e-12:
                    any_out = True
            trial[k] = val
        if not any_out:
            for k in range(t):
                f[k] = trial[k]
            break
        for k in range(t):
            if free[k] and (trial[k] < lo[k] - 1e-12 or trial[k] > hi[k] + 1e-12):
                f[k] = min(max(trial[k], lo[k]), hi[k])
                free[k] = False
    err = 0.0
    scale = 0.0
    for k in range(t):
        f[k] = min(max(f[k], lo[k]), hi[k])
    for j in range(nr):
        s = 0.0
        for k in range(t):
            s += b[j, k] * f[k]
        err = max(err, abs(s - want[j]))
        scale = max(scale, abs(want[j]))
    return err > 1e-9 * (1.0 + scale)


def _tick(mode, qpos_all, qvel_all, qacc_all, commands, iq, iv, ic, fp, hold, inverses, nullv,  # type: ignore[no-untyped-def]
          b, lo, hi, rows, gidx, a_des, out_a_des, out_a, out_quat, out_sat, sq_err, max_err, sat_count):
    n = iq.shape[0]
    t = lo.shape[0]
    f = np.empty(t)
    free = np.empty(t, dtype=np.bool_)
    trial = np.empty(t)
    tau = np.empty(3)
    want = np.empty(rows.shape[0])
    mass, iz = fp[0], fp[1]
    for i in range(n):
        g = gidx[i]
        psi = qpos_all[iq[i, 2]]
        vx, vy, r = qvel_all[iv[i, 0]], qvel_all[iv[i, 1]], qvel_all[iv[i, 2]]
        c, s = math.cos(psi), math.sin(psi)
        u = c * vx + s * vy
        v = -s * vx + c * vy
        ax, ay = a_des[g, 0], a_des[g, 1]
        out_a_des[g, 0] = ax
        out_a_des[g, 1] = ay
        out_a[g, 0] = qacc_all[iv[i, 0]]
        out_a[g, 1] = qacc_all[iv[i, 1]]
        out_quat[g, 0] = math.cos(0.5 * psi)
        out_quat[g, 1] = 0.0
        out_quat[g, 2] = 0.0
        out_quat[g, 3] = math.sin(0.5 * psi)
        cut = False
        if mode == FULLY_ACTUATED:
            fx = mass * (c * ax + s * ay) + fp[2] * u + fp[5] * abs(u) * u
            fy = mass * (-s * ax + c * ay) + fp[3] * v + fp[6] * abs(v) * v
            lx = fp[16] if fx > 0.0 else -fp[13]
            ly = fp[17] if fy > 0.0 else -fp[14]
            scale = 1.0
            if abs(fx) > lx:
                scale = min(scale, lx / abs(fx))
            if abs(fy) > ly:
                scale = min(scale, ly / abs(fy))
            cut = scale < 1.0
            tau[0] = fx * scale
            tau[1] = fy * scale
            heading = hold[i]
            if fp[10] != 0.0:
                heading = math.atan2(vy, vx) if math.sqrt(vx * vx + vy * vy) > fp[11] else psi
        else:
            aimx = vx + fp[12] * ax
            aimy = vy + fp[12] * ay
            along = c * ax + s * ay
            if c * aimx + s * aimy < 0.0 and along < 0.0 and u > fp[11]:
                aimx, aimy = -aimx, -aimy
            heading = math.atan2(aimy, aimx) if math.sqrt(aimx * aimx + aimy * aimy) > fp[11] else psi
            surge = mass * along + fp[2] * u + fp[5] * abs(u) * u
            sc = min(max(surge, fp[13]), fp[16])
            cut = sc != surge
            tau[0] = sc
            tau[1] = 0.0
        r_dot = -fp[8] * _wrap_k(psi - heading) - fp[9] * r
        moment = iz * r_dot + fp[4] * r + fp[7] * abs(r) * r
        mc = min(max(moment, fp[15]), fp[18])
        cut = cut or mc != moment
        tau[2] = mc
        for j in range(rows.shape[0]):
            want[j] = tau[rows[j]]
        if _allocate_k(want, inverses, nullv, b, lo, hi, f, free, trial):
            cut = True
        for k in range(t):
            commands[ic[i, k]] = f[k]
        out_sat[g] = cut
        e2 = 0.0
        for d in range(2):
            diff = out_a[g, d] - a_des[g, d]
            e2 += diff * diff
        sq_err[g] += e2
        max_err[g] = max(max_err[g], math.sqrt(e2))
        if cut:
            sat_count[g] += 1.0


if HAVE_NUMBA:
    _wrap_k: Any = numba.njit(cache=True, inline="always")(_wrap)
    _exact_k: Any = numba.njit(cache=True)(_exact)
    _allocate_k: Any = numba.njit(cache=True)(_allocate)
    vessel_kernel: Callable[..., None] = numba.njit(cache=True)(_tick)
else:  # pragma: no cover - numba is a dependency; kept importable without it
    _wrap_k = _wrap
    _exact_k = _exact
    _allocate_k = _allocate
    vessel_kernel = _tick
