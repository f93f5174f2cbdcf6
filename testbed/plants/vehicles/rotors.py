"""Per-step wrenches of every body in a world (multirotors' rotors, vessels' hulls), in compiled code.

MuJoCo's site-transmission actuators cost O(nv) each (their Jacobians), so a world of n rotor
vehicles stepped through actuators costs O(n^2) per step. Here the rotors are not MuJoCo actuators:
before every ``mj_step`` a numba kernel advances each rotor's speed (first-order motor lag,
exact for a held command, within its speed limits), computes each body's wrench from its current
qpos/qvel (thrust, reaction torque, rotor H-force drag, fuselage drag, ground effect and downwash
when enabled: :mod:`tracking.multirotor`) and writes it, world frame at the body's centre of mass,
into ``data.xfrc_applied``. The loop over physics steps runs inside the same compiled function,
calling MuJoCo's C ``mj_step`` through its address (ctypes), so no Python runs per step and the
cost stays linear in n.

Commands are per-rotor thrust commands (N), converted to speed commands sqrt(f / k_f); the
measured thrusts (k_f w^2 with the ground-effect factor) are what a vehicle's ``actuator_force``
reports.

Vessels take the same path: the same compiled loop calls the hull kernel
(:mod:`testbed.plants.vehicles.hulls`: thruster lag, CyberShip II's hydrodynamics, currents) for
every vessel before each step, so a mixed fleet of rotors and hulls runs in one loop.
"""

from __future__ import annotations

import ctypes
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from testbed.jit import HAVE_NUMBA
from testbed.plants.vehicles.hulls import HullAgent, hull_arrays, hull_wrench, hull_wrench_py
from tracking.multirotor import GROUND_EFFECT_MIN_HEIGHT, JET_SPREADING_RATE, MultirotorParams

if HAVE_NUMBA:
    import numba
    from llvmlite import ir  # type: ignore[import-untyped]
    from numba.extending import intrinsic


def _mj_step_address() -> int | None:
    """The address of MuJoCo's C mj_step(const mjModel*, mjData*) in the library the bindings loaded."""
    folder = Path(mujoco.__file__).parent
    for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll"):
        for lib in sorted(folder.glob(pattern)):
            try:
                fn = ctypes.CDLL(str(lib)).mj_step
            except (OSError, AttributeError):
                continue
            return int(ctypes.cast(fn, ctypes.c_void_p).value or 0) or None
    return None


MJ_STEP = _mj_step_address() if HAVE_NUMBA else None

if HAVE_NUMBA:

    @intrinsic
    def _call_step(typingctx, fn, model, data):  # type: ignore[no-untyped-def]
        """Call the C function at address ``fn`` with the two pointers (int64 addresses): mj_step.
        The addresses are arguments, so the compiled code caches across processes."""
        sig = numba.types.void(numba.types.int64, numba.types.int64, numba.types.int64)

        def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
            ptr = ir.IntType(8).as_pointer()
            fnty = ir.FunctionType(ir.VoidType(), [ptr, ptr])
            f = builder.inttoptr(args[0], fnty.as_pointer())
            builder.call(f, [builder.inttoptr(args[1], ptr), builder.inttoptr(args[2], ptr)])
            return context.get_dummy_value()

        return sig, codegen


@dataclass(frozen=True, eq=False)
class RotorAgent:
    """One multirotor of a world: root body id, qpos/qvel addresses of its free joint, its params
    and its root body's centre of mass in the body frame (where xfrc_applied acts)."""

    body: int
    qpos: int
    qvel: int
    params: MultirotorParams
    body_com: np.ndarray


class RotorBank:
    """The rotors of all multirotors of a world, flattened (R rotors in all), and the thrusters of
    all its vessels (hulls, T thrusters in all).

    command: (R,) thrust commands, N (what trackers write). speed: (R,) rad/s. thrust: (R,) N,
    measured at the last step. ``first``: (n + 1,) each agent's first rotor. hull_command,
    hull_thrust: (T,) the thrusters' commands and thrusts, N. current: (2,) world m/s, the water's.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, agents: Sequence[RotorAgent],
                 density: float, hulls: Sequence[HullAgent] = (), current: Sequence[float] = (0.0, 0.0)) -> None:
        self.model, self.data = model, data
        n = len(agents)
        counts = [a.params.n_rotors for a in agents]
        self.first = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        r = int(self.first[-1])
        dt = float(model.opt.timestep)
        self.agent_int = np.array([[a.body, a.qpos, a.qvel, int(a.params.ground_effect), int(a.params.downwash)]
                                   for a in agents], dtype=np.int64).reshape(n, 5)
        # per agent: body com (3), fuselage drag (3), rotor radius, n rotors
        self.agent_float = np.array([[*a.body_com, *a.params.fuselage_drag, a.params.rotor_radius,
                                      float(a.params.n_rotors)] for a in agents], dtype=np.float64).reshape(n, 8)
        # per rotor: position (3), axis (3), k_f, s k_m, w_min, w_max, alpha, k_d, k_z
        rows = []
        for a in agents:
            p = a.params
            alpha = 1.0 - np.exp(-dt / p.time_constant)
            for i in range(p.n_rotors):
                rows.append([*p.rotor_position[i], *p.rotor_axis[i], p.thrust_coefficient[i],
                             p.rotor_spin[i] * p.torque_coefficient[i], p.speed_min[i], p.speed_max[i], alpha[i],
                             p.rotor_drag[0], p.rotor_drag[1]])
        self.rotor = np.array(rows, dtype=np.float64).reshape(r, 13)
        self.command = np.zeros(r)
        self.speed = np.zeros(r)
        self.thrust = np.zeros(r)
        self.air = np.zeros((n, 3))  # per agent: downwash velocity of the others, world
        self.density = float(density)
        self.downwash = bool(self.agent_int[:, 4].any()) if n else False
        self.agents = tuple(agents)
        self.hulls = tuple(hulls)
        self.hull_int, self.hull_float, self.thruster, self.hull_first = hull_arrays(self.hulls, dt)
        self.hull_command = np.zeros(self.thruster.shape[0])
        self.hull_thrust = np.zeros(self.thruster.shape[0])
        self.current = np.asarray(current, dtype=np.float64).reshape(2).copy()
        self._initial: tuple[np.ndarray, np.ndarray] | None = None
        self._step: Callable[[int], None] = self._bind()

    def _bind(self) -> Callable[[int], None]:
        d, m = self.data, self.model
        args = (d.qpos, d.qvel, d.xfrc_applied, m.opt.wind, self.agent_int, self.agent_float, self.first,
                self.rotor, self.command, self.speed, self.thrust, self.air, self.density, self.downwash,
                self.current, self.hull_int, self.hull_float, self.thruster, self.hull_first, self.hull_command,
                self.hull_thrust)
        if HAVE_NUMBA and MJ_STEP is not None:
            fn, maddr, daddr = MJ_STEP, m._address, d._address

            def step(nstep: int) -> None:
                _advance(fn, maddr, daddr, nstep, *args)
            return step
        # no compiled stepping (numba or the library missing): the same kernel, mj_step from Python
        wrench = _wrench if HAVE_NUMBA else _wrench_py
        hull = hull_wrench if HAVE_NUMBA else hull_wrench_py
        rotor_args, hull_args = args[:14], (d.qpos, d.qvel, d.xfrc_applied, *args[14:])

        def step_slow(nstep: int) -> None:
            for _ in range(nstep):
                wrench(*rotor_args)
                hull(*hull_args, 1.0)
                mujoco.mj_step(m, d)
        return step_slow

    def set_hover(self, speeds: np.ndarray, commands: np.ndarray) -> None:
        """Initial rotor speeds (R,) rad/s and thrust commands (R,) N; the wrench is written for them
        (keep them for ``reset``)."""
        self.speed[:] = speeds
        self.command[:] = commands
        self._initial = (self.speed.copy(), self.command.copy())
        self.refresh()

    def reset(self) -> None:
        if self._initial is not None:
            self.speed[:], self.command[:] = self._initial
        self.hull_command[:] = 0.0
        self.hull_thrust[:] = 0.0
        self.refresh()

    def refresh(self) -> None:
        """Write the wrench of the current speeds (no speed update) into xfrc_applied."""
        d, m = self.data, self.model
        fn = _wrench if HAVE_NUMBA else _wrench_py
        fn(d.qpos, d.qvel, d.xfrc_applied, m.opt.wind, self.agent_int, self.agent_float, self.first, self.rotor,
           self.command, self.speed, self.thrust, self.air, self.density, self.downwash, 0.0)
        hull = hull_wrench if HAVE_NUMBA else hull_wrench_py
        hull(d.qpos, d.qvel, d.xfrc_applied, self.current, self.hull_int, self.hull_float, self.thruster,
             self.hull_first, self.hull_command, self.hull_thrust, 0.0)

    def step(self, nstep: int) -> None:
        """``nstep`` physics steps, each: rotor speeds, wrenches, mj_step."""
        self._step(nstep)


def quat_rot(q0: float, q1: float, q2: float, q3: float, r: np.ndarray) -> None:
    """World-from-body rotation r (3, 3), in place, of the quaternion (w, x, y, z), normalised."""
    nrm = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    w, x, y, z = q0 / nrm, q1 / nrm, q2 / nrm, q3 / nrm
    r[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    r[0, 1] = 2.0 * (x * y - w * z)
    r[0, 2] = 2.0 * (x * z + w * y)
    r[1, 0] = 2.0 * (x * y + w * z)
    r[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    r[1, 2] = 2.0 * (y * z - w * x)
    r[2, 0] = 2.0 * (x * z - w * y)
    r[2, 1] = 2.0 * (y * z + w * x)
    r[2, 2] = 1.0 - 2.0 * (x * x + y * y)


def _downwash(qpos: np.ndarray, ai: np.ndarray, af: np.ndarray, first: np.ndarray, thrust: np.ndarray,
              air: np.ndarray, density: float) -> None:
    """air[i] = the sum of the wakes of every other downwash-enabled agent at agent i (world m/s);
    O(n^2), only when some agent enables it (tracking.multirotor.downwash_speed)."""
    n = ai.shape[0]
    r = np.empty((3, 3))
    for i in range(n):
        air[i, 0] = 0.0
        air[i, 1] = 0.0
        air[i, 2] = 0.0
    for j in range(n):
        if ai[j, 4] == 0:
            continue
        radius = af[j, 6]
        nr = af[j, 7]
        area = nr * math.pi * radius * radius
        if area <= 0.0 or density <= 0.0:
            continue
        t = 0.0
        for k in range(first[j], first[j + 1]):
            t += thrust[k]
        v_h = math.sqrt(max(t, 0.0) / (2.0 * density * area))
        r_e = math.sqrt(nr) * radius
        qa = ai[j, 1]
        _quat_rot_k(qpos[qa + 3], qpos[qa + 4], qpos[qa + 5], qpos[qa + 6], r)
        for i in range(n):
            if i == j:
                continue
            qb = ai[i, 1]
            dx = qpos[qb] - qpos[qa]
            dy = qpos[qb + 1] - qpos[qa + 1]
            dz = qpos[qb + 2] - qpos[qa + 2]
            along = -(dx * r[0, 2] + dy * r[1, 2] + dz * r[2, 2])  # distance below j's rotor plane
            if along <= 0.0:
                continue
            ox = dx + along * r[0, 2]
            oy = dy + along * r[1, 2]
            oz = dz + along * r[2, 2]
            b = r_e + JET_SPREADING_RATE * along
            off2 = (ox * ox + oy * oy + oz * oz) / (b * b)
            speed = 2.0 * v_h * (r_e / b) * math.exp(-math.log(2.0) * off2)
            air[i, 0] -= speed * r[0, 2]
            air[i, 1] -= speed * r[1, 2]
            air[i, 2] -= speed * r[2, 2]


def _wrench_py(qpos: np.ndarray, qvel: np.ndarray, xfrc: np.ndarray, wind: np.ndarray, ai: np.ndarray,
               af: np.ndarray, first: np.ndarray, rot_p: np.ndarray, command: np.ndarray, speed: np.ndarray,
               thrust: np.ndarray, air: np.ndarray, density: float, downwash: bool, advance: float = 1.0) -> None:
    """Advance the rotor speeds (``advance`` 1: one step; 0: keep them) and write every body's wrench."""
    n = ai.shape[0]
    r = np.empty((3, 3))
    if downwash:
        _downwash_k(qpos, ai, af, first, thrust, air, density)
    for a in range(n):
        body, qa, va, ground = ai[a, 0], ai[a, 1], ai[a, 2], ai[a, 3]
        _quat_rot_k(qpos[qa + 3], qpos[qa + 4], qpos[qa + 5], qpos[qa + 6], r)
        # air-relative velocity of the body origin, body frame
        ux = qvel[va] - wind[0] - air[a, 0]
        uy = qvel[va + 1] - wind[1] - air[a, 1]
        uz = qvel[va + 2] - wind[2] - air[a, 2]
        bx = r[0, 0] * ux + r[1, 0] * uy + r[2, 0] * uz
        by = r[0, 1] * ux + r[1, 1] * uy + r[2, 1] * uz
        bz = r[0, 2] * ux + r[1, 2] * uy + r[2, 2] * uz
        wx, wy, wz = qvel[va + 3], qvel[va + 4], qvel[va + 5]
        cx, cy, cz = af[a, 0], af[a, 1], af[a, 2]
        fx = 0.0
        fy = 0.0
        fz = 0.0
        mx = 0.0
        my = 0.0
        mz = 0.0
        radius = af[a, 6]
        for k in range(first[a], first[a + 1]):
            p = rot_p[k]
            kf, km, wmin, wmax, alpha, kd, kz = p[6], p[7], p[8], p[9], p[10], p[11], p[12]
            cmd = math.sqrt(max(command[k], 0.0) / kf)
            cmd = min(max(cmd, wmin), wmax)
            w = speed[k] + advance * alpha * (cmd - speed[k])
            speed[k] = w
            px, py, pz, ax, ay, az = p[0], p[1], p[2], p[3], p[4], p[5]
            t = kf * w * w
            if ground != 0 and radius > 0.0:
                h = qpos[qa + 2] + r[2, 0] * px + r[2, 1] * py + r[2, 2] * pz
                h = max(h, GROUND_EFFECT_MIN_HEIGHT * radius)
                q = radius / (4.0 * h)
                t = t / (1.0 - q * q)
            thrust[k] = t
            # hub air velocity u = u0 + w x p
            hx = bx + wy * pz - wz * py
            hy = by + wz * px - wx * pz
            hz = bz + wx * py - wy * px
            axial = hx * ax + hy * ay + hz * az
            gx = t * ax - w * (kd * (hx - axial * ax) + kz * axial * ax)
            gy = t * ay - w * (kd * (hy - axial * ay) + kz * axial * ay)
            gz = t * az - w * (kd * (hz - axial * az) + kz * axial * az)
            fx += gx
            fy += gy
            fz += gz
            lx, ly, lz = px - cx, py - cy, pz - cz
            tq = km * w * w
            mx += ly * gz - lz * gy + tq * ax
            my += lz * gx - lx * gz + tq * ay
            mz += lx * gy - ly * gx + tq * az
        # fuselage drag at the centre of mass: u_c = u0 + w x c
        vx = bx + wy * cz - wz * cy
        vy = by + wz * cx - wx * cz
        vz = bz + wx * cy - wy * cx
        nv = math.sqrt(vx * vx + vy * vy + vz * vz)
        fx -= nv * af[a, 3] * vx
        fy -= nv * af[a, 4] * vy
        fz -= nv * af[a, 5] * vz
        for d in range(3):
            xfrc[body, d] = r[d, 0] * fx + r[d, 1] * fy + r[d, 2] * fz
            xfrc[body, 3 + d] = r[d, 0] * mx + r[d, 1] * my + r[d, 2] * mz


def _advance_py(fn: int, maddr: int, daddr: int, nstep: int, qpos: np.ndarray, qvel: np.ndarray, xfrc: np.ndarray,
                wind: np.ndarray, ai: np.ndarray, af: np.ndarray, first: np.ndarray, rot_p: np.ndarray,
                command: np.ndarray, speed: np.ndarray, thrust: np.ndarray, air: np.ndarray, density: float,
                downwash: bool, current: np.ndarray, hi: np.ndarray, hf: np.ndarray, thr: np.ndarray,
                hfirst: np.ndarray, hcommand: np.ndarray, hthrust: np.ndarray) -> None:
    """``nstep`` physics steps, each: every rotor's and every hull's wrench, then mj_step."""
    for _ in range(nstep):
        _wrench_k(qpos, qvel, xfrc, wind, ai, af, first, rot_p, command, speed, thrust, air, density, downwash, 1.0)
        _hull_k(qpos, qvel, xfrc, current, hi, hf, thr, hfirst, hcommand, hthrust, 1.0)
        _call_step(fn, maddr, daddr)  # type: ignore[call-arg]


if HAVE_NUMBA:
    quat_rot = numba.njit(cache=True, inline="always")(quat_rot)
    _quat_rot_k: Any = quat_rot
    _downwash_k: Any = numba.njit(cache=True)(_downwash)
    _wrench: Any = numba.njit(cache=True)(_wrench_py)
    _wrench_k: Any = _wrench
    _hull_k: Any = hull_wrench
    _advance: Any = numba.njit(cache=True)(_advance_py)
else:  # pragma: no cover - numba is a dependency; kept importable without it
    _quat_rot_k = quat_rot
    _downwash_k = _downwash
    _wrench = _wrench_py
    _wrench_k = _wrench_py
    _hull_k = hull_wrench_py
    _advance = _advance_py
