"""Hydrodynamics and thrusters of every vessel in a world, per physics step, in compiled code.

The vessels' hydrodynamic forces depend on the velocity at every physics step, so they are
computed, with the thrusters' lag, in the same compiled loop as the rotors
(:mod:`testbed.plants.vehicles.rotors`): before each ``mj_step`` this kernel advances each
thruster's thrust (first-order lag, exact for a held command, within its range), evaluates
CyberShip II's full model (:func:`tracking.cybership.body_acceleration`, its reference) at the
current state and current, and writes into ``xfrc_applied`` the world force and yaw moment that
give MuJoCo's bare hull (rigid mass and yaw inertia on slide x, slide y, hinge yaw, the centre of
mass on the hinge axis, no MuJoCo damping or fluid) exactly that acceleration.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from testbed.jit import HAVE_NUMBA
from tracking.cybership import CyberShipParams, ThrusterLayout

if HAVE_NUMBA:
    import numba

HULL_FLOATS = 33  # see hull_arrays


@dataclass(frozen=True, eq=False)
class HullAgent:
    """One vessel of a world: root body id, qpos/qvel address of its slide x joint (y and yaw follow),
    its truth model, its thrusters, and MuJoCo's planar mass (kg) and yaw inertia (kg m^2)."""

    body: int
    qpos: int
    qvel: int
    params: CyberShipParams
    layout: ThrusterLayout
    mj_mass: float
    mj_inertia: float


def hull_arrays(hulls: Sequence[HullAgent], dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(ints (h, 3), floats (h, HULL_FLOATS), thrusters (T, 7), first (h + 1,)) for the kernel.

    floats: M^-1 row-major (9), m, x_g, added_mass (5), surge (3), sway (6), yaw (6) damping,
    MuJoCo mass, MuJoCo yaw inertia. thrusters: x, y, direction x, y, low, high, lag factor."""
    ints = np.array([[h.body, h.qpos, h.qvel] for h in hulls], dtype=np.int64).reshape(len(hulls), 3)
    rows = []
    thr = []
    for h in hulls:
        p = h.params
        rows.append([*np.linalg.inv(p.mass_matrix()).ravel(), p.mass, p.x_g, *p.added_mass, *p.surge_damping,
                     *p.sway_damping, *p.yaw_damping, h.mj_mass, h.mj_inertia])
        alpha = 1.0 - math.exp(-dt / p.time_constant)
        lay = h.layout
        for k in range(lay.n):
            thr.append([lay.position[k, 0], lay.position[k, 1], lay.direction[k, 0], lay.direction[k, 1],
                        lay.low[k], lay.high[k], alpha])
    floats = np.array(rows, dtype=np.float64).reshape(len(hulls), HULL_FLOATS)
    first = np.concatenate([[0], np.cumsum([h.layout.n for h in hulls])]).astype(np.int64)
    return ints, floats, np.array(thr, dtype=np.float64).reshape(len(thr), 7), first


def hull_wrench_py(qpos: np.ndarray, qvel: np.ndarray, xfrc: np.ndarray, current: np.ndarray, hi: np.ndarray,
                   hf: np.ndarray, thr: np.ndarray, first: np.ndarray, command: np.ndarray, thrust: np.ndarray,
                   advance: float) -> None:
    """Advance the thrusts (``advance`` 1: one step; 0: keep them) and write every hull's wrench."""
    for a in range(hi.shape[0]):
        body, qa, va = hi[a, 0], hi[a, 1], hi[a, 2]
        f = hf[a]
        psi = qpos[qa + 2]
        c = math.cos(psi)
        s = math.sin(psi)
        vx, vy, r = qvel[va], qvel[va + 1], qvel[va + 2]
        u = c * vx + s * vy
        v = -s * vx + c * vy
        uc = c * current[0] + s * current[1]
        vc = -s * current[0] + c * current[1]
        ur = u - uc
        vr = v - vc
        tx = 0.0
        ty = 0.0
        tn = 0.0
        for k in range(first[a], first[a + 1]):
            t = thr[k]
            cmd = min(max(command[k], t[4]), t[5])
            val = thrust[k] + advance * t[6] * (cmd - thrust[k])
            thrust[k] = val
            fx = val * t[2]
            fy = val * t[3]
            tx += fx
            ty += fy
            tn += t[0] * fy - t[1] * fx
        m, xg = f[9], f[10]
        xu, yv, yr, nv = f[11], f[12], f[13], f[14]  # N_rdot enters through M^-1 only
        aur, avr, ar = abs(ur), abs(vr), abs(r)
        d11 = -f[16] - f[17] * aur - f[18] * ur * ur
        d22 = -f[19] - f[20] * avr - f[21] * ar
        d23 = -f[22] - f[23] * avr - f[24] * ar
        d32 = -f[25] - f[26] * avr - f[27] * ar
        d33 = -f[28] - f[29] * avr - f[30] * ar
        cc = yv * vr + 0.5 * (nv + yr) * r
        # nu_c' = (r v_c, -r u_c, 0); M_A nu_c' with M_A = -[[xu,0,0],[0,yv,yr],[0,nv,nr]]
        ncx = r * vc
        ncy = -r * uc
        rx = tx - (-m * v * r - m * xg * r * r) - cc * r - d11 * ur - xu * ncx
        ry = ty - m * u * r + xu * ur * r - (d22 * vr + d23 * r) - yv * ncy
        rn = tn - m * xg * u * r + cc * ur - xu * ur * vr - (d32 * vr + d33 * r) - nv * ncy
        du = f[0] * rx + f[1] * ry + f[2] * rn
        dv = f[3] * rx + f[4] * ry + f[5] * rn
        dr = f[6] * rx + f[7] * ry + f[8] * rn
        # world acceleration of CO: R (nu_xy' + r S nu_xy), S (u, v) = (-v, u)
        bx = du - r * v
        by = dv + r * u
        xfrc[body, 0] = f[31] * (c * bx - s * by)
        xfrc[body, 1] = f[31] * (s * bx + c * by)
        xfrc[body, 2] = 0.0
        xfrc[body, 3] = 0.0
        xfrc[body, 4] = 0.0
        xfrc[body, 5] = f[32] * dr


if HAVE_NUMBA:
    hull_wrench: Any = numba.njit(cache=True)(hull_wrench_py)
else:  # pragma: no cover - numba is a dependency; kept importable without it
    hull_wrench = hull_wrench_py
