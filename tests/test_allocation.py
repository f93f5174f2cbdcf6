"""The prioritised allocation for N rotors against linear programs (scipy's HiGHS) on random layouts.

Properties, for every request: thrusts within their bounds; an attainable request delivered
exactly; otherwise the collective clipped to the zero-moment range and kept, the roll/pitch moment
the largest share of the request along its own direction that any allocation with that
collective reaches (yaw free), and the yaw moment the attainable value closest to the request
given both; and for N > 4 the least-norm thrusts that realise it. The compiled allocation follows
the numpy one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog, minimize

from testbed.jit import HAVE_NUMBA
from testbed.plants.vehicles.multirotor_ticks import allocate_one
from tracking import QuadrotorParams
from tracking.allocation import Allocator
from tracking.multirotor import MultirotorParams, ideal_rotor_layout


def layout(n: int, seed: int, tilt: float = 0.0, offset: float = 0.0) -> MultirotorParams:
    """A random N-rotor vehicle: hubs on a perturbed circle, alternating spins, axes tilted up to
    ``tilt`` rad, centre of mass off by up to ``offset`` m, unequal rotor limits."""
    rng = np.random.default_rng(seed)
    pos, spin = ideal_rotor_layout(n, 0.2, first_angle=rng.uniform(0, math.pi))
    pos[:, :2] *= rng.uniform(0.8, 1.2, (n, 1))
    pos[:, 2] = rng.uniform(-0.02, 0.02, n)
    axis = np.zeros((n, 3))
    axis[:, 2] = 1.0
    axis[:, :2] = rng.uniform(-1, 1, (n, 2)) * math.tan(tilt)
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    kf = rng.uniform(4e-6, 7e-6, n)
    return MultirotorParams(
        mass=1.5, inertia=np.diag([0.02, 0.02, 0.04]), com=np.array([*rng.uniform(-offset, offset, 2), 0.0]),
        rotor_position=pos, rotor_axis=axis, rotor_spin=spin, thrust_coefficient=kf,
        torque_coefficient=kf * rng.uniform(0.015, 0.03, n), speed_min=rng.uniform(0, 200, n),
        speed_max=rng.uniform(1000, 1300, n), time_constant=np.full(n, 0.03))


VEHICLES = {
    "quad-x": QuadrotorParams().multirotor(),
    "quad-random": layout(4, 1, offset=0.01),
    "hexa": layout(6, 2),
    "hexa-tilted-offset": layout(6, 3, tilt=0.15, offset=0.015),
    "octo": layout(8, 4, tilt=0.1),
}
ALLOCATORS = {k: v.allocator() for k, v in VEHICLES.items()}


def lp_feasible_scale(al: Allocator, f: float, m_rp: np.ndarray) -> float:
    """max s in [0, 1]: B_(f, Mx, My) t = (f, s m_rp), lo <= t <= hi (yaw free)."""
    n = al.n_rotors
    a_eq = np.zeros((3, n + 1))
    a_eq[:, :n] = al.matrix[:3]
    a_eq[1:3, n] = -m_rp
    c = np.zeros(n + 1)
    c[n] = -1.0
    r = linprog(c, A_eq=a_eq, b_eq=[f, 0.0, 0.0], bounds=[*zip(al.lower, al.upper, strict=True), (0.0, 1.0)],
                method="highs")
    assert r.status == 0, r.message
    return float(r.x[n])


def lp_yaw_range(al: Allocator, w3: np.ndarray) -> tuple[float, float]:
    bounds = list(zip(al.lower, al.upper, strict=True))
    lo = linprog(al.matrix[3], A_eq=al.matrix[:3], b_eq=w3, bounds=bounds, method="highs")
    hi = linprog(-al.matrix[3], A_eq=al.matrix[:3], b_eq=w3, bounds=bounds, method="highs")
    assert lo.status == 0 and hi.status == 0
    return float(lo.fun), float(-hi.fun)


def request(al: Allocator, draw: tuple[float, float, float, float]) -> np.ndarray:
    top = al.collective_range[1]
    return np.array([draw[0] * 1.3 * top, draw[1] * 3.0, draw[2] * 3.0, draw[3] * 0.6])


unit = st.floats(-1.0, 1.0)
draws = st.tuples(st.floats(-0.1, 1.0), unit, unit, unit)


@pytest.mark.parametrize("name", list(VEHICLES))
@settings(max_examples=60, deadline=None)
@given(draw=draws)
def test_allocation_priorities_are_lexicographically_optimal(name: str, draw: tuple[float, ...]) -> None:
    al = ALLOCATORS[name]
    w = request(al, draw) * (0.05 if draw[0] > 0.9 else 1.0)  # some small requests: attainable ones
    t, sat = al.allocate(w[None, :])
    t, sat = t[0], bool(sat[0])
    scale = 1.0 + np.abs(w).max()
    assert np.all(t >= al.lower - 1e-12) and np.all(t <= al.upper + 1e-12)
    got = al.matrix @ t
    exact = bool(al.attainable(w[None, :])[0])
    assert sat == (not exact)
    if exact:
        np.testing.assert_allclose(got, w, atol=1e-9 * scale)
        return
    f_lo, f_hi = al.collective_range
    f = min(max(w[0], f_lo), f_hi)
    assert got[0] == pytest.approx(f, abs=1e-9 * scale)  # the collective first, kept
    m_rp = w[1:3]
    if np.linalg.norm(m_rp) > 1e-9:
        s = float(got[1:3] @ m_rp / (m_rp @ m_rp))
        np.testing.assert_allclose(got[1:3], s * m_rp, atol=1e-8 * scale)  # along its own direction
        assert s == pytest.approx(lp_feasible_scale(al, f, m_rp), abs=1e-7)  # as large as any allocation
    y_lo, y_hi = lp_yaw_range(al, got[:3])
    assert got[3] == pytest.approx(min(max(w[3], y_lo), y_hi), abs=1e-7 * scale)  # yaw: the closest left


@pytest.mark.parametrize("name", ["hexa", "hexa-tilted-offset", "octo"])
@settings(max_examples=15, deadline=None)
@given(draw=draws)
def test_allocation_of_many_rotors_has_the_least_norm(name: str, draw: tuple[float, ...]) -> None:
    al = ALLOCATORS[name]
    t, _ = al.allocate(request(al, draw)[None, :])
    w = al.matrix @ t[0]
    cons = {"type": "eq", "fun": lambda x: al.matrix @ x - w}
    ref = minimize(lambda x: x @ x, t[0], jac=lambda x: 2 * x, constraints=[cons],
                   bounds=list(zip(al.lower, al.upper, strict=True)), method="SLSQP", options={"ftol": 1e-14})
    assert t[0] @ t[0] <= ref.fun * (1 + 1e-6) + 1e-9


def test_a_quadrotor_keeps_roll_and_pitch_where_yaw_would_cut_them() -> None:
    """The case the old mixer got wrong: roll and yaw together attainable, roll alone not with yaw 0."""
    p = QuadrotorParams()
    al = ALLOCATORS["quad-x"]
    rng = np.random.default_rng(0)
    cut = 0
    for _ in range(2000):
        w = np.array([rng.uniform(0, 4 * p.max_rotor_thrust), *rng.normal(0, 0.6, 2), rng.normal(0, 0.15)])
        if not al.attainable(w[None, :])[0]:
            continue
        t, sat = al.allocate(w[None, :])
        assert not sat[0]
        np.testing.assert_allclose(al.matrix @ t[0], w, atol=1e-9)
        cut += 1
    assert cut > 300  # many attainable requests, every one delivered in full


@pytest.mark.skipif(not HAVE_NUMBA, reason="needs numba")
@pytest.mark.parametrize("name", ["quad-x", "quad-random"])
def test_compiled_allocation_follows_the_numpy_one(name: str) -> None:
    al = ALLOCATORS[name]
    rng = np.random.default_rng(7)
    for _ in range(200):
        w = request(al, tuple(rng.uniform(-1, 1, 4)))
        t_ref, sat_ref = al.allocate(w[None, :])
        t, sat = allocate_one(al, w)
        assert sat == bool(sat_ref[0])
        np.testing.assert_allclose(t, t_ref[0], rtol=0, atol=1e-9)


def test_a_layout_that_cannot_hover_or_yaw_is_refused() -> None:
    p = QuadrotorParams().multirotor()
    flat = MultirotorParams(**{**p.__dict__, "torque_coefficient": np.zeros(4)})
    with pytest.raises(ValueError, match="rank"):
        flat.allocator()
