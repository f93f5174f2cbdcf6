"""The compiled tracking tick of rigid-body multirotors (numba), and its prioritised allocation.

One call per tracking tick reads every agent of the kind out of MuJoCo's arrays and the rotors'
measured thrusts, runs :class:`tracking.GeometricController` or :class:`tracking.QuadrotorINDI`
(thrust vector with drag feed-forward, tilt and collective limits, desired attitude, filtered
desired-rate feed-forward, SO(3) moments) and :class:`tracking.allocation.Allocator` (exact
priorities from the zonotope's facets), and writes the rotors' thrust commands. Four rotors only
(B^-1 w*); vehicles with more rotors run the numpy tracker, whose least-norm thrusts need a
bounded least squares. The numpy classes are the reference (tests/test_fast_tracking.py). The desired
attitude and the filtered desired rate of each agent are kept in ``state`` between ticks.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

import tracking as tr
from testbed.jit import HAVE_NUMBA
from testbed.plants.vehicles.rotors import quat_rot
from tracking.allocation import Allocator
from tracking.quadrotor import COLLECTIVE_MIN_COS, GeometricController

if HAVE_NUMBA:
    import numba

GEOMETRIC, INDI = 0, 1
STATE_WIDTH = 16  # R_d of the last tick (9, row-major), filtered desired rate (3) and angular
# acceleration (3), initialised flag


@dataclass(frozen=True, eq=False)
class MultirotorTick:
    """A multirotor tracker flattened for the kernel, bound to one world's arrays."""

    mode: int
    qpos: np.ndarray  # (n, 7)
    qvel: np.ndarray  # (n, 6)
    ctrl: np.ndarray  # (n, N) into commands / forces
    commands: np.ndarray  # (R,) the rotors' thrust commands
    forces: np.ndarray  # (R,) measured rotor thrusts
    sens_quat: np.ndarray  # (n, 4) IMU orientation, or (n, 0): use qpos
    sens_acc: np.ndarray  # (n, 3) accelerometer, or (n, 0): use qacc
    gravity: np.ndarray  # (3,)
    fparams: np.ndarray  # see make_multirotor_tick
    inertia: np.ndarray  # (3, 3)
    alloc: tuple[np.ndarray, ...]  # B, pinv, lo, hi, centre, normals3, support3, normals4, support4
    drag: np.ndarray  # (2, 3): quadratic coefficients, rotor drag per unit rotor speed (k_d, k_d, k_z)
    kf: np.ndarray  # (N,) thrust coefficients
    wind: np.ndarray  # (3,)
    state: np.ndarray  # (n, STATE_WIDTH)

    @property
    def kernel(self) -> Callable[..., None]:
        return multirotor_kernel

    def arguments(self, data: Any) -> tuple[Any, ...]:
        """The kernel's arguments before the agents' numbers and the command."""
        return (self.mode, data.qpos, data.qvel, data.qacc, data.sensordata, self.forces, self.commands, self.qpos,
                self.qvel, self.ctrl, self.sens_quat, self.sens_acc, self.gravity, self.fparams, self.inertia,
                *self.alloc, self.drag, self.kf, self.wind, self.state)


def make_multirotor_tick(tracker: Any, world: Any, kind: str) -> MultirotorTick | None:
    """The compiled form of a geometric (or translational INDI) tracker of ``kind``'s agents, or None."""
    if not HAVE_NUMBA or type(tracker) not in (tr.GeometricController, tr.QuadrotorINDI):
        return None
    if type(tracker) is tr.QuadrotorINDI and tracker.angular:
        return None
    if np.ndim(tracker.hold_yaw) != 0 or world.index[kind].commands is None:
        return None
    if tracker.vehicle.n_rotors != 4:  # more rotors: the bounded least squares of the numpy tracker
        return None
    ix = world.index[kind]
    t: GeometricController = tracker
    g = t.gains
    al = t.allocator
    mode = GEOMETRIC if type(tracker) is tr.GeometricController else INDI
    drag_ff = 1.0 if mode == GEOMETRIC and t.drag_feedforward else 0.0
    period = t.period if t.period is not None else 1.0
    beta = period / (t.rate_filter + period)
    fparams = np.array([t.vehicle.mass, t.vehicle.gravity, t.max_collective, g.max_tilt, drag_ff, float(t.hold_yaw),
                        *g.k_attitude, *g.k_rate, 1.0 if t.feeds_rate else 0.0, period, beta,
                        *al.collective_range, g.rate_limit, g.accel_limit], dtype=np.float64)
    sensors = ix.sensors
    empty = np.zeros((ix.agents.shape[0], 0), dtype=np.int64)
    quat = sensors["imu_quat"].astype(np.int64) if "imu_quat" in sensors else empty
    acc = sensors["imu_acc"].astype(np.int64) if "imu_acc" in sensors else empty
    kd, kz = t.vehicle.rotor_drag
    alloc = tuple(np.ascontiguousarray(a, dtype=np.float64) for a in
                  (al.matrix, al.pinv, al.lower, al.upper, al.centre, al.normals3, al.support3, al.normals4,
                   al.support4))
    return MultirotorTick(mode, ix.qpos.astype(np.int64), ix.qvel.astype(np.int64), ix.ctrl.astype(np.int64),
                          world.ctrl_array(kind), world.force_array(kind), quat, acc,
                          np.asarray(world.gravity, dtype=np.float64), fparams,
                          np.ascontiguousarray(t.inertia, dtype=np.float64), alloc,
                          np.ascontiguousarray(np.stack([t.drag_quadratic, np.array([kd, kd, kz])])),
                          np.ascontiguousarray(t.vehicle.thrust_coefficient, dtype=np.float64),
                          np.asarray(t.wind, dtype=np.float64),
                          np.zeros((ix.agents.shape[0], STATE_WIDTH)))


def limit_thrust(f: np.ndarray, max_thrust: float, max_tilt: float) -> bool:
    """tracking.point_mass.limit_thrust_vector for one vector f (3,), in place; saturated?"""
    fz0 = f[2]
    fz = min(max(fz0, 0.0), max_thrust)
    h = math.sqrt(f[0] * f[0] + f[1] * f[1])
    h_max = min(math.tan(max_tilt) * fz, math.sqrt(max(max_thrust * max_thrust - fz * fz, 0.0)))
    scale = h_max / max(h, 1e-300) if h > h_max else 1.0
    f[0] *= scale
    f[1] *= scale
    f[2] = fz
    return (fz != fz0) or (scale < 1.0)


def accumulate(g: int, out_a: np.ndarray, a_des: np.ndarray, out_sat: np.ndarray, sq_err: np.ndarray,
               max_err: np.ndarray, sat_count: np.ndarray) -> None:
    """Agent g's tracking statistics: squared and largest error of the acceleration, saturated ticks."""
    e2 = 0.0
    for d in range(3):
        diff = out_a[g, d] - a_des[g, d]
        e2 += diff * diff
    sq_err[g] += e2
    max_err[g] = max(max_err[g], math.sqrt(e2))
    if out_sat[g]:
        sat_count[g] += 1.0


def _allocate(w: np.ndarray, b: np.ndarray, pinv: np.ndarray, lo: np.ndarray, hi: np.ndarray, c: np.ndarray,
              n3: np.ndarray, h3: np.ndarray, n4: np.ndarray, h4: np.ndarray, f_lo: float, f_hi: float,
              t: np.ndarray, work: np.ndarray) -> bool:
    """tracking.allocation.Allocator.allocate for one wrench w (4,): thrusts into t (N,); saturated?
    ``work`` (3, N) scratch."""
    nr = t.shape[0]
    big = 0.0
    for k in range(4):
        big = max(big, abs(w[k]))
    tol = 1e-12 * (1.0 + big)
    exact = True
    for p in range(n4.shape[0]):
        s = 0.0
        for k in range(4):
            s += n4[p, k] * (w[k] - c[k])
        if abs(s) - h4[p] * (1.0 + 1e-12) > tol:
            exact = False
            break
    if not exact:
        f = min(max(w[0], f_lo), f_hi)
        smax = np.inf
        for p in range(n3.shape[0]):
            a = n3[p, 0] * (f - c[0]) - n3[p, 1] * c[1] - n3[p, 2] * c[2]
            d = n3[p, 1] * w[1] + n3[p, 2] * w[2]
            if d > 0:
                smax = min(smax, (h3[p] - a) / d)
            elif d < 0:
                smax = min(smax, (-h3[p] - a) / d)
        s = min(max(smax, 0.0), 1.0)
        mx, my = s * w[1], s * w[2]
        y_hi = np.inf
        y_lo = -np.inf
        for p in range(n4.shape[0]):
            a = n4[p, 0] * (f - c[0]) + n4[p, 1] * (mx - c[1]) + n4[p, 2] * (my - c[2]) - n4[p, 3] * c[3]
            bb = n4[p, 3]
            if bb > 0:
                y_hi = min(y_hi, (h4[p] - a) / bb)
                y_lo = max(y_lo, (-h4[p] - a) / bb)
            elif bb < 0:
                y_hi = min(y_hi, (-h4[p] - a) / bb)
                y_lo = max(y_lo, (h4[p] - a) / bb)
        y = min(max(w[3], y_lo), y_hi) if y_hi >= y_lo else 0.5 * (y_lo + y_hi)
        w[0], w[1], w[2], w[3] = f, mx, my, y
    for j in range(nr):  # four rotors: B^-1 w*
        v = 0.0
        for k in range(4):
            v += pinv[j, k] * w[k]
        t[j] = v
    for j in range(nr):
        t[j] = min(max(t[j], lo[j]), hi[j])
    return not exact


def _tick(mode: int, qpos_all: np.ndarray, qvel_all: np.ndarray, qacc_all: np.ndarray, sens_all: np.ndarray,
          force_all: np.ndarray, ctrl_all: np.ndarray, iq: np.ndarray, iv: np.ndarray, ic: np.ndarray,
          isq: np.ndarray, isa: np.ndarray, grav: np.ndarray, fp: np.ndarray, inertia: np.ndarray, b: np.ndarray,
          pinv: np.ndarray, lo: np.ndarray, hi: np.ndarray, c: np.ndarray, n3: np.ndarray, h3: np.ndarray,
          n4: np.ndarray, h4: np.ndarray, drag: np.ndarray, kf: np.ndarray, wind: np.ndarray, state: np.ndarray,
          gidx: np.ndarray,
          a_des: np.ndarray, out_a_des: np.ndarray, out_a: np.ndarray, out_quat: np.ndarray, out_sat: np.ndarray,
          sq_err: np.ndarray, max_err: np.ndarray, sat_count: np.ndarray) -> None:
    n = iq.shape[0]
    nr = ic.shape[1]
    f = np.empty(3)
    r = np.empty((3, 3))
    rs = np.empty((3, 3))
    rd = np.empty((3, 3))
    wrench = np.empty(4)
    thrusts = np.empty(nr)
    work = np.empty((3, nr))
    wd = np.empty(3)
    ad = np.empty(3)
    m_, g_ = fp[0], fp[1]
    for i in range(n):
        g = gidx[i]
        for d in range(3):
            out_a_des[g, d] = a_des[g, d]
        for d in range(4):
            out_quat[g, d] = qpos_all[iq[i, 3 + d]]
        vx, vy, vz = qvel_all[iv[i, 0]], qvel_all[iv[i, 1]], qvel_all[iv[i, 2]]
        if isa.shape[1] == 3:
            quat_rot(sens_all[isq[i, 0]], sens_all[isq[i, 1]], sens_all[isq[i, 2]], sens_all[isq[i, 3]], rs)
            for d in range(3):
                acc = grav[d]
                for k in range(3):
                    acc += rs[d, k] * sens_all[isa[i, k]]
                out_a[g, d] = acc
        else:
            for d in range(3):
                out_a[g, d] = qacc_all[iv[i, d]]
        quat_rot(out_quat[g, 0], out_quat[g, 1], out_quat[g, 2], out_quat[g, 3], r)
        wx, wy, wz = qvel_all[iv[i, 3]], qvel_all[iv[i, 4]], qvel_all[iv[i, 5]]
        # thrust vector
        if mode == GEOMETRIC:
            for d in range(3):
                f[d] = m_ * a_des[g, d]
            f[2] += m_ * g_
            if fp[4] != 0.0:
                ux, uy, uz = vx - wind[0], vy - wind[1], vz - wind[2]
                bx = r[0, 0] * ux + r[1, 0] * uy + r[2, 0] * uz
                by = r[0, 1] * ux + r[1, 1] * uy + r[2, 1] * uz
                bz = r[0, 2] * ux + r[1, 2] * uy + r[2, 2] * uz
                sp = math.sqrt(bx * bx + by * by + bz * bz)
                wsum = 0.0  # the rotor drag at the measured rotor speeds
                for j in range(nr):
                    wsum += math.sqrt(max(force_all[ic[i, j]], 0.0) / kf[j])
                dx = -sp * drag[0, 0] * bx - wsum * drag[1, 0] * bx
                dy = -sp * drag[0, 1] * by - wsum * drag[1, 1] * by
                dz = -sp * drag[0, 2] * bz - wsum * drag[1, 2] * bz
                for d in range(3):
                    f[d] -= r[d, 0] * dx + r[d, 1] * dy + r[d, 2] * dz
        else:
            f_meas = 0.0
            for j in range(nr):
                f_meas += force_all[ic[i, j]] * b[0, j]
            for d in range(3):
                f[d] = f_meas * r[d, 2] + m_ * (a_des[g, d] - out_a[g, d])
        sat = limit_thrust(f, fp[2], fp[3])
        # desired attitude: b3 along f, b1 towards the held yaw
        nf = max(math.sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]), 1e-9)
        b3x, b3y, b3z = f[0] / nf, f[1] / nf, f[2] / nf
        c1x, c1y = math.cos(fp[5]), math.sin(fp[5])
        b2x, b2y, b2z = b3y * 0.0 - b3z * c1y, b3z * c1x - b3x * 0.0, b3x * c1y - b3y * c1x
        nb2 = max(math.sqrt(b2x * b2x + b2y * b2y + b2z * b2z), 1e-9)
        b2x, b2y, b2z = b2x / nb2, b2y / nb2, b2z / nb2
        b1x, b1y, b1z = b2y * b3z - b2z * b3y, b2z * b3x - b2x * b3z, b2x * b3y - b2y * b3x
        rd[0, 0], rd[1, 0], rd[2, 0] = b1x, b1y, b1z
        rd[0, 1], rd[1, 1], rd[2, 1] = b2x, b2y, b2z
        rd[0, 2], rd[1, 2], rd[2, 2] = b3x, b3y, b3z
        # desired rate (desired frame): low-passed vee(skew(R_prev^T R_d)) / period
        st = state[i]
        rtx = rty = rtz = 0.0
        atx = aty = atz = 0.0
        if fp[12] != 0.0:
            if st[15] == 0.0:
                for k in range(9, 15):
                    st[k] = 0.0
                st[15] = 1.0
            else:
                m01 = m10 = m02 = m20 = m12 = m21 = 0.0
                for k in range(3):
                    m01 += st[3 * k] * rd[k, 1]
                    m10 += st[3 * k + 1] * rd[k, 0]
                    m02 += st[3 * k] * rd[k, 2]
                    m20 += st[3 * k + 2] * rd[k, 0]
                    m12 += st[3 * k + 1] * rd[k, 2]
                    m21 += st[3 * k + 2] * rd[k, 1]
                beta, per = fp[14], fp[13]
                raw_x = 0.5 * (m21 - m12) / per
                raw_y = 0.5 * (m02 - m20) / per
                raw_z = 0.5 * (m10 - m01) / per
                nx = st[9] + beta * (raw_x - st[9])
                ny = st[10] + beta * (raw_y - st[10])
                nz = st[11] + beta * (raw_z - st[11])
                st[12] += beta * ((nx - st[9]) / per - st[12])
                st[13] += beta * ((ny - st[10]) / per - st[13])
                st[14] += beta * ((nz - st[11]) / per - st[14])
                st[9], st[10], st[11] = nx, ny, nz
            for k in range(3):
                for j in range(3):
                    st[3 * k + j] = rd[k, j]
            lim, alim = fp[17], fp[18]
            rtx, rty, rtz = min(max(st[9], -lim), lim), min(max(st[10], -lim), lim), min(max(st[11], -lim), lim)
            atx, aty, atz = (min(max(st[12], -alim), alim), min(max(st[13], -alim), alim),
                             min(max(st[14], -alim), alim))
        # e_R = vee(Rd^T R - R^T Rd) / 2; the desired rate in the body frame: R^T R_d W_d
        m01 = m10 = m02 = m20 = m12 = m21 = 0.0
        for k in range(3):
            m01 += rd[k, 0] * r[k, 1]
            m10 += rd[k, 1] * r[k, 0]
            m02 += rd[k, 0] * r[k, 2]
            m20 += rd[k, 2] * r[k, 0]
            m12 += rd[k, 1] * r[k, 2]
            m21 += rd[k, 2] * r[k, 1]
        ex = 0.5 * (m21 - m12)
        ey = 0.5 * (m02 - m20)
        ez = 0.5 * (m10 - m01)
        for a in range(3):
            wd[a] = 0.0
            ad[a] = 0.0
        if fp[12] != 0.0:
            for a in range(3):
                acc = 0.0
                acc2 = 0.0
                for k in range(3):
                    acc += r[k, a] * (rd[k, 0] * rtx + rd[k, 1] * rty + rd[k, 2] * rtz)
                    acc2 += r[k, a] * (rd[k, 0] * atx + rd[k, 1] * aty + rd[k, 2] * atz)
                wd[a] = acc
                ad[a] = acc2
        jwx = inertia[0, 0] * wx + inertia[0, 1] * wy + inertia[0, 2] * wz
        jwy = inertia[1, 0] * wx + inertia[1, 1] * wy + inertia[1, 2] * wz
        jwz = inertia[2, 0] * wx + inertia[2, 1] * wy + inertia[2, 2] * wz
        cx = wy * wd[2] - wz * wd[1] - ad[0]
        cy = wz * wd[0] - wx * wd[2] - ad[1]
        cz = wx * wd[1] - wy * wd[0] - ad[2]
        wrench[1] = (-fp[6] * ex - fp[9] * (wx - wd[0]) + (wy * jwz - wz * jwy)
                     - (inertia[0, 0] * cx + inertia[0, 1] * cy + inertia[0, 2] * cz))
        wrench[2] = (-fp[7] * ey - fp[10] * (wy - wd[1]) + (wz * jwx - wx * jwz)
                     - (inertia[1, 0] * cx + inertia[1, 1] * cy + inertia[1, 2] * cz))
        wrench[3] = (-fp[8] * ez - fp[11] * (wz - wd[2]) + (wx * jwy - wy * jwx)
                     - (inertia[2, 0] * cx + inertia[2, 1] * cy + inertia[2, 2] * cz))
        if r[2, 2] >= COLLECTIVE_MIN_COS:
            coll = f[2] / r[2, 2]
        else:
            coll = f[0] * r[0, 2] + f[1] * r[1, 2] + f[2] * r[2, 2]
        wrench[0] = min(max(coll, 0.0), fp[2])
        mix_sat = _allocate_k(wrench, b, pinv, lo, hi, c, n3, h3, n4, h4, fp[15], fp[16], thrusts, work)
        for j in range(nr):
            ctrl_all[ic[i, j]] = thrusts[j]
        out_sat[g] = sat or mix_sat
        accumulate(g, out_a, a_des, out_sat, sq_err, max_err, sat_count)


_allocate_k: Any = _allocate
multirotor_kernel: Callable[..., None] = _tick
if HAVE_NUMBA:  # the kernel's callees by these names, compiled
    limit_thrust = numba.njit(cache=True, inline="always")(limit_thrust)
    accumulate = numba.njit(cache=True, inline="always")(accumulate)
    _allocate_k = numba.njit(cache=True)(_allocate)
    multirotor_kernel = numba.njit(cache=True)(_tick)


def allocate_one(allocator: Allocator, wrench: np.ndarray) -> tuple[np.ndarray, bool]:
    """The compiled allocation of one wrench (4,) (for tests against the numpy reference)."""
    al = allocator
    t = np.empty(al.n_rotors)
    w = np.array(wrench, dtype=np.float64)
    sat = _allocate_k(w, al.matrix, al.pinv, al.lower, al.upper, al.centre, al.normals3, al.support3, al.normals4,
                      al.support4, al.collective_range[0], al.collective_range[1], t, np.empty((3, al.n_rotors)))
    return t, bool(sat)
