"""Step and sine responses of a tracker on its MuJoCo vehicle (tests and the models' READMEs).

Multirotors: one vehicle hovering 20 m up; vessels: one hull at rest (planar states: the first two
components of the desired and measured accelerations); the tracker runs every ``period`` s on the measured state (the
compiled rotors step the physics at ``dt``); the desired acceleration is a step or a sine along
world x. The response is the measured world acceleration (the IMU's, or qacc).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from testbed.plants.vehicles.world import World, build_world


def vehicle_world(kind: Any, params: Any, dt: float) -> World:
    return build_world([(kind, params)], [[0.0, 0.0, 20.0]], timestep=dt)


def respond(world: World, kind: str, tracker: Any, accel: Any, duration: float, period: float,
            dt: float, hold: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(t (K,), desired (K, 3), measured (K, 3), positions (K, 3)) at each tracking tick; accel(t) -> (3,),
    sampled every ``hold`` s (a guidance period; None: every tick) and held in between."""
    k = round(period / dt)
    ticks = round(duration / period)
    every = 1 if hold is None else round(hold / period)
    t = np.arange(ticks) * period
    des = np.zeros((ticks, 3))
    meas = np.zeros((ticks, 3))
    pos = np.zeros((ticks, 3))
    for i in range(ticks):
        st = world.read_state(kind)
        dim = st.acceleration.shape[1]
        des[i] = accel(t[i - i % every])
        meas[i, :dim] = st.acceleration[0]
        pos[i, :dim] = st.position[0]
        out = tracker.command(des[i][None, :dim], st)
        world.write_ctrl(kind, out.ctrl)
        world.step(k)
    return t, des, meas, pos


def sine_response(world_factory: Any, kind: str, tracker_factory: Any, frequency: float, amplitude: float = 1.0,
                  period: float = 0.002, dt: float = 0.002, cycles: int = 4, axis: int = 0,
                  hold: float | None = None) -> tuple[float, float]:
    """(gain, phase deg) of the measured x acceleration against a sine of ``frequency`` Hz (the last
    two cycles, fitted by least squares at the frequency)."""
    duration = cycles / frequency
    world = world_factory()
    t, _, meas, _ = respond(world, kind, tracker_factory(), lambda s: amplitude * math.sin(
        2 * math.pi * frequency * s) * np.eye(3)[axis], duration, period, dt, hold)
    keep = t >= (cycles - 2) / frequency
    basis = np.column_stack([np.sin(2 * math.pi * frequency * t[keep]), np.cos(2 * math.pi * frequency * t[keep])])
    (a, b), *_ = np.linalg.lstsq(basis, meas[keep, axis], rcond=None)
    # the measured acceleration is that of the step before each tick: half a physics step late
    return math.hypot(a, b) / amplitude, math.degrees(math.atan2(b, a))


def bandwidth(world_factory: Any, kind: str, tracker_factory: Any, period: float = 0.002, dt: float = 0.002,
              low: float = 0.2, high: float = 20.0, amplitude: float = 1.0, axis: int = 0) -> float:
    """The -3 dB frequency (Hz) of the acceleration response along ``axis``, by bisection on log frequency."""
    def gain(f: float) -> float:
        return sine_response(world_factory, kind, tracker_factory, f, amplitude, period=period, dt=dt, axis=axis)[0]
    lo, hi = math.log(low), math.log(high)
    target = 1.0 / math.sqrt(2.0)
    for _ in range(14):
        mid = 0.5 * (lo + hi)
        if gain(math.exp(mid)) >= target:
            lo = mid
        else:
            hi = mid
    return math.exp(0.5 * (lo + hi))


def step_response(world_factory: Any, kind: str, tracker_factory: Any, size: float = 1.0, duration: float = 2.0,
                  period: float = 0.002, dt: float = 0.002, hold: float | None = None,
                  axis: int = 0) -> dict[str, float]:
    """Rise time (10-90 %, s), overshoot (fraction), 2 % settling time (s) of the x acceleration
    for a step of ``size`` m/s² at t = 0.1 s, and the largest altitude change (m)."""
    world = world_factory()
    t, _, meas, pos = respond(world, kind, tracker_factory(), lambda s: (size if s >= 0.1 else 0.0) * np.eye(3)[axis],
                              duration, period, dt, hold)
    after = t >= 0.1
    y = meas[after, axis] / size
    ta = t[after] - 0.1
    final = float(np.mean(y[-max(1, len(y) // 10):]))
    rise10 = float(ta[np.argmax(y >= 0.1 * final)])
    rise90 = float(ta[np.argmax(y >= 0.9 * final)])
    outside = np.flatnonzero(np.abs(y - final) > 0.02 * abs(final))
    settle = float(ta[outside[-1]]) if outside.size else 0.0
    early = t <= 1.1
    return {"rise": rise90 - rise10, "overshoot": max(float(y.max()) / final - 1.0, 0.0), "settling": settle,
            "final": final, "sag": float(20.0 - pos[early, 2].min())}
