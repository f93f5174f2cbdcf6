"""The compiled tracking ticks (testbed.fast_tracking) against the numpy reference trackers.

Each kernel reads MuJoCo's arrays itself; the numpy trackers read ``World.read_state``. Both must
give the same actuator commands and saturation flags on worlds whose state is far from trivial
(mixed kinds interleaved, tilted and spinning quadrotors, moving agents, measured accelerations
and actuator forces from earlier steps), including every limit of the thrust vector and of the
quadrotor mixer, and whole runs must not depend on the backend.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

import testbed.plants.vehicles.multirotor_ticks as multirotor_ticks
import testbed.plants.vehicles.ticks as fast_tracking
from testbed.api import run as run_scenario
from testbed.jit import HAVE_NUMBA
from testbed.plants.vehicles.ticks import make_fast_tracker, tick
from testbed.plants.vehicles.world import World, build_world
from tracking import (
    GeometricController,
    GeometricGains,
    PointMassINDI,
    PointMassInversion,
    PointMassParams,
    QuadrotorINDI,
    QuadrotorParams,
    limit_thrust_vector,
)
from tracking.quadrotor import desired_attitude
from tracking.rotations import quat_to_rotmat

pytestmark = pytest.mark.skipif(not HAVE_NUMBA, reason="the compiled ticks need numba")

# interleaved kinds: the rows of a kind are not the global agent numbers
KINDS = ["point-mass", "quadrotor", "point-mass", "quadrotor", "quadrotor", "point-mass", "point-mass"]
N = len(KINDS)
PM = PointMassParams(mass=1.3, max_thrust=35.0, max_tilt=0.6, time_constant=0.03, drag_coefficient=0.05)
QP = QuadrotorParams(mass=1.1, inertia=(0.009, 0.0085, 0.016), arm_length=0.2, max_rotor_thrust=8.0,
                     yaw_torque_coefficient=0.02, rotor_time_constant=0.02, drag_coefficient=0.03)
QGAINS = GeometricGains.from_bandwidth(QP, max_tilt=math.radians(30.0), max_collective_fraction=0.85)
PERIOD = 0.006  # the trackers' period (three physics steps of the stirred worlds)
WIND = (2.0, -1.0, 0.3)
SENTINEL = 7.25  # what the kernel must leave alone in rows of other kinds


def stirred_world(seed: int, tilt: float, spin: float, yaw: float | None = None, stir: float = 1.0) -> World:
    """A mixed world after a few steps of random controls: qacc, actuator_force and the IMU are
    those of a moving, tilted fleet. ``tilt`` rad bounds the quadrotors' attitude perturbation,
    ``spin`` rad/s their angular speed; headings are random, or within 0.05 rad of ``yaw``;
    ``stir`` scales how far the random controls stray from hover."""
    rng = np.random.default_rng(seed)
    agents = [(k, PM if k == "point-mass" else QP) for k in KINDS]
    p0 = rng.uniform(-4.0, 4.0, (N, 3))
    p0[:, 2] += 6.0
    v0 = rng.normal(0.0, 1.5, (N, 3))
    yaw0 = rng.uniform(-math.pi, math.pi, N) if yaw is None else yaw + rng.uniform(-0.05, 0.05, N)
    world = build_world(agents, p0, v0, initial_yaw=yaw0, wind=WIND, timestep=0.002)
    ix = world.index["quadrotor"]
    nq = ix.agents.shape[0]
    d = world.data
    # tilt each quadrotor about a random horizontal axis: q <- q_tilt ⊗ q_yaw
    for row in range(nq):
        axis = np.array([*rng.normal(size=2), 0.0])
        axis /= np.linalg.norm(axis)
        half = 0.5 * rng.uniform(0.3, 1.0) * tilt
        qt = np.array([math.cos(half), *(math.sin(half) * axis)])
        q = np.empty(4)
        mujoco.mju_mulQuat(q, qt, d.qpos[ix.qpos[row, 3:7]].copy())
        d.qpos[ix.qpos[row, 3:7]] = q
    d.qvel[ix.qvel[:, 3:6]] = rng.normal(0.0, spin, (nq, 3))
    mujoco.mj_forward(world.model, d)
    hover_pm = PM.mass * PM.gravity
    for _ in range(4):
        world.write_ctrl("point-mass", np.column_stack([rng.uniform(-6, 6, (4, 2)) * stir,
                                                        hover_pm + rng.uniform(-5, 10, 4) * stir]))
        world.write_ctrl("quadrotor", QP.hover_thrust + rng.uniform(-2.0, 2.0, (nq, 4)) * stir)
        world.step(3)
    st = world.read_state("quadrotor")
    assert np.abs(st.actuator_force - QP.hover_thrust).max() > 0.01  # the actuators moved off hover
    assert np.abs(world.read_state("point-mass").acceleration).max() > 0.01  # qacc is not zero
    return world


TRACKERS: dict[str, tuple[str, Callable[[], Any]]] = {
    "pm-inversion": ("point-mass", lambda: PointMassInversion(PM, drag_feedforward=False)),
    "pm-inversion-drag-ff": ("point-mass", lambda: PointMassInversion(PM, drag_feedforward=True)),
    "pm-inversion-drag-ff-wind": ("point-mass", lambda: PointMassInversion(PM, drag_feedforward=True, wind=WIND)),
    "pm-indi": ("point-mass", lambda: PointMassINDI(PM)),
    "quad-geometric": ("quadrotor", lambda: GeometricController(QP, QGAINS, drag_feedforward=False, hold_yaw=0.0,
                                                                 period=PERIOD)),
    "quad-geometric-drag-ff": ("quadrotor", lambda: GeometricController(QP, QGAINS, drag_feedforward=True,
                                                                         wind=WIND, hold_yaw=0.7, period=PERIOD)),
    "quad-indi": ("quadrotor", lambda: QuadrotorINDI(QP, QGAINS, hold_yaw=-1.1, period=PERIOD)),
}


def demand(case: str, rng: np.random.Generator) -> np.ndarray:
    """Desired accelerations (N, 3) for every agent, m/s²."""
    a = rng.normal(0.0, 0.5, (N, 3))
    if case == "beyond-tilt":
        a[:, :2] = rng.normal(0.0, 1.0, (N, 2))
        a[:, :2] *= 40.0 / np.linalg.norm(a[:, :2], axis=1, keepdims=True)
    elif case == "negative-thrust":
        a[:, 2] = -30.0  # below free fall: the demanded thrust points down
        a[::2, :2] = 0.0  # straight down for some: only the vertical limit acts (without feed-forward)
    elif case == "huge":
        a = rng.normal(0.0, 1.0e4, (N, 3))
    elif case == "climb":
        a[:, 2] = 60.0  # beyond the thrust: the vertical limit, then no room sideways
        a[1::2, :2] = 0.0
    return a


def run_both(world: World, kind: str, tracker: Any, a: np.ndarray) -> tuple[Any, dict[str, np.ndarray]]:
    """The numpy reference command and the kernel's outputs, on the same world state."""
    st = world.read_state(kind)
    rows = world.agents(kind)
    ref = tracker.command(a[rows], st)
    ft = make_fast_tracker(tracker, world, kind)
    assert ft is not None
    out = {
        "a_des": np.full((N, 3), SENTINEL), "a": np.full((N, 3), SENTINEL), "quat": np.full((N, 4), SENTINEL),
        "sat": np.zeros(N, dtype=bool), "sq": np.full(N, SENTINEL), "max": np.full(N, SENTINEL),
        "count": np.full(N, SENTINEL),
    }
    qpos, qvel, act = world.data.qpos.copy(), world.data.qvel.copy(), world.data.act.copy()
    tick(ft, world.data, np.ascontiguousarray(rows, dtype=np.int64), a, out["a_des"], out["a"], out["quat"],
         out["sat"], out["sq"], out["max"], out["count"])
    # the kernel writes ctrl only
    np.testing.assert_array_equal(world.data.qpos, qpos)
    np.testing.assert_array_equal(world.data.qvel, qvel)
    np.testing.assert_array_equal(world.data.act, act)
    out["ctrl"] = world.ctrl_array(kind)[world.index[kind].ctrl].copy()
    out["state"] = st  # type: ignore[assignment]
    return ref, out


def check_point_mass_limits(ctrl: np.ndarray, force: np.ndarray, p: PointMassParams) -> None:
    """Vertical first, clipped to [0, max_thrust]; horizontal scaled along its own direction."""
    fz = np.clip(force[:, 2], 0.0, p.max_thrust)
    np.testing.assert_allclose(ctrl[:, 2], fz, rtol=0, atol=1e-12)
    h = np.linalg.norm(ctrl[:, :2], axis=1)
    h_max = np.minimum(math.tan(p.max_tilt) * fz, np.sqrt(np.maximum(p.max_thrust**2 - fz**2, 0.0)))
    assert (h <= h_max * (1 + 1e-12) + 1e-12).all()
    assert (np.linalg.norm(ctrl, axis=1) <= p.max_thrust * (1 + 1e-12)).all()
    cross = ctrl[:, 0] * force[:, 1] - ctrl[:, 1] * force[:, 0]
    np.testing.assert_allclose(cross, 0.0, atol=1e-9 * (1 + np.abs(force).max()))
    assert (np.einsum("ij,ij->i", ctrl[:, :2], force[:, :2]) >= 0).all()


def quad_wrench(tracker: Any, st: Any, a: np.ndarray) -> np.ndarray:
    """The wrench [f, M] (n, 4) the geometric pipeline asks the allocation for (before priorities),
    at a first tick (no feed-forward rate yet)."""
    rot = quat_to_rotmat(st.quat)
    t = tracker.thrust_vector(a, st, rot)
    t, _ = limit_thrust_vector(t, tracker.max_collective, tracker.gains.max_tilt)
    rd = desired_attitude(t, np.full(st.n, float(tracker.hold_yaw)))
    w = np.empty((st.n, 4))
    w[:, 0] = tracker.collective(t, rot)
    zero = np.zeros((st.n, 3))
    w[:, 1:] = tracker.moments(rot, rd, st, zero, zero)
    return w


def check_allocation(rotor: np.ndarray, wrench: np.ndarray, tracker: Any) -> np.ndarray:
    """Thrusts within bounds delivering the prioritised wrench (tests/test_allocation.py proves the
    priorities optimal); returns the flag: the request was not attainable."""
    al = tracker.allocator
    tol = 1e-9
    assert (rotor >= al.lower - tol).all() and (rotor <= al.upper + tol).all()
    want, sat = al.delivered(wrench)
    np.testing.assert_allclose(rotor @ al.matrix.T, want, atol=1e-9)
    return sat


CASES = ["gentle", "beyond-tilt", "negative-thrust", "huge", "climb"]


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("name", list(TRACKERS))
def test_kernel_commands_equal_the_numpy_tracker(name: str, case: str) -> None:
    kind, make = TRACKERS[name]
    seed = 10 * list(TRACKERS).index(name) + CASES.index(case)
    tracker = make()
    if case == "huge":  # tumbling quadrotors: the mixer saturates too
        world = stirred_world(seed, tilt=1.2, spin=3.0)
    elif case == "gentle":  # near hover, heading near the held one: nothing saturates
        world = stirred_world(seed, tilt=0.05, spin=0.05, yaw=float(getattr(tracker, "hold_yaw", 0.0)), stir=0.05)
    else:
        world = stirred_world(seed, tilt=0.2, spin=0.3)
    a = demand(case, np.random.default_rng(3))
    ref, out = run_both(world, kind, tracker, a)
    rows = world.agents(kind)
    others = np.setdiff1d(np.arange(N), rows)
    st = out["state"]

    np.testing.assert_allclose(out["ctrl"], ref.ctrl, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(out["sat"][rows], ref.saturated)
    np.testing.assert_array_equal(out["a_des"][rows], a[rows])
    np.testing.assert_allclose(out["a"][rows], st.acceleration, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(out["quat"][rows], st.quat)
    for key in ("a_des", "a", "quat", "sq", "max", "count"):
        assert (out[key][others] == SENTINEL).all(), f"{key} written for agents of another kind"
    assert not out["sat"][others].any()

    if case in ("beyond-tilt", "negative-thrust", "huge", "climb"):
        assert ref.saturated.all(), "the case must drive every agent into a limit"
    if case == "gentle" and kind == "point-mass":
        assert not ref.saturated.any()

    if kind == "point-mass":
        p = tracker.params
        if isinstance(tracker, PointMassINDI):
            force = st.actuator_force + p.mass * (a[rows] - st.acceleration)
        else:
            force = p.mass * a[rows]
            force[:, 2] += p.mass * p.gravity
            if tracker.drag_feedforward:
                rel = st.velocity - tracker.wind
                force += p.drag_coefficient * np.linalg.norm(rel, axis=1, keepdims=True) * rel
        for ctrl in (ref.ctrl, out["ctrl"]):
            check_point_mass_limits(ctrl, force, p)
        if case == "negative-thrust":
            np.testing.assert_array_equal(out["ctrl"], 0.0)  # no thrust down, hence none sideways
    else:
        wrench = quad_wrench(tracker, st, a[rows])
        for ctrl in (ref.ctrl, out["ctrl"]):
            mix_sat = check_allocation(ctrl, wrench, tracker)
        if case == "negative-thrust":
            np.testing.assert_allclose(out["ctrl"].sum(axis=1), 0.0, atol=1e-12)
        if case == "huge":
            assert mix_sat.any(), "the violent case must saturate the allocation"
        if case == "gentle":
            assert not ref.saturated.any() and not mix_sat.any()


def test_kernel_accumulates_the_tracking_statistics() -> None:
    """Squared error, largest error and saturated ticks, summed over ticks on a moving world."""
    world = stirred_world(seed=11, tilt=0.3, spin=0.5)
    rng = np.random.default_rng(5)
    trackers = {"point-mass": PointMassINDI(PM), "quadrotor": GeometricController(QP, QGAINS, hold_yaw=0.3)}
    fts = {k: make_fast_tracker(t, world, k) for k, t in trackers.items()}
    sq0, mx0, cnt0 = rng.uniform(0, 1, N), rng.uniform(0, 0.2, N), rng.integers(0, 3, N).astype(float)
    sq, mx, cnt = sq0.copy(), mx0.copy(), cnt0.copy()
    want_sq, want_mx, want_cnt = sq0.copy(), mx0.copy(), cnt0.copy()
    a_des_out, a_out, quat_out, sat_out = np.zeros((N, 3)), np.zeros((N, 3)), np.zeros((N, 4)), np.zeros(N, bool)
    saturated_ticks = 0
    for k in range(12):
        a = rng.normal(0.0, 30.0 if k % 3 == 0 else 1.0, (N, 3))  # every third tick saturates
        for kind, tracker in trackers.items():
            rows = world.agents(kind)
            st = world.read_state(kind)
            ref = tracker.command(a[rows], st)
            err = np.linalg.norm(st.acceleration - a[rows], axis=1)
            want_sq[rows] += err**2
            want_mx[rows] = np.maximum(want_mx[rows], err)
            want_cnt[rows] += ref.saturated
            saturated_ticks += int(ref.saturated.sum())
            tick(fts[kind], world.data, np.ascontiguousarray(rows, dtype=np.int64), a, a_des_out, a_out, quat_out,
                 sat_out, sq, mx, cnt)
            np.testing.assert_array_equal(sat_out[rows], ref.saturated)
        world.step(2)
    assert 0 < saturated_ticks < 12 * N
    np.testing.assert_allclose(sq, want_sq, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(mx, want_mx, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(cnt, want_cnt)


@pytest.mark.parametrize("name", ["quad-geometric-drag-ff", "quad-indi"])
def test_kernel_follows_the_numpy_tracker_over_ticks(name: str) -> None:
    """The desired-rate and angular-acceleration feed-forward carry state from tick to tick: over a
    sequence of ticks (a smooth demand with steps, the world moving under the commands) the
    kernel's commands and state stay those of the numpy tracker."""
    kind, make = TRACKERS[name]
    world = stirred_world(seed=21, tilt=0.1, spin=0.2, stir=0.2)
    ref_tracker, tracker = make(), make()
    ft = make_fast_tracker(tracker, world, kind)
    assert ft is not None
    rows = world.agents(kind)
    r64 = np.ascontiguousarray(rows, dtype=np.int64)
    scratch = [np.zeros((N, 3)), np.zeros((N, 3)), np.zeros((N, 4)), np.zeros(N, bool), np.zeros(N), np.zeros(N),
               np.zeros(N)]
    rng = np.random.default_rng(4)
    phase = rng.uniform(0, 2 * math.pi, (N, 3))
    fed = 0.0
    for k in range(40):
        a = 1.5 * np.sin(2 * math.pi * 2.0 * k * PERIOD + phase)
        if k % 10 == 0:
            a += rng.normal(0, 2.0, (N, 3))
        st = world.read_state(kind)
        ref = ref_tracker.command(a[rows], st)
        tick(ft, world.data, r64, a, *scratch)
        got = world.ctrl_array(kind)[world.index[kind].ctrl]
        np.testing.assert_allclose(got, ref.ctrl, rtol=0, atol=1e-9)
        np.testing.assert_array_equal(scratch[3][rows], ref.saturated)
        assert ref_tracker._rate_d is not None and ref_tracker._accel_d is not None
        np.testing.assert_allclose(ft.state[:, 9:12], ref_tracker._rate_d, rtol=0, atol=1e-9)
        np.testing.assert_allclose(ft.state[:, 12:15], ref_tracker._accel_d, rtol=0, atol=1e-7)
        fed = max(fed, float(np.abs(ref_tracker._rate_d).max()))
        world.step(3)
    assert fed > 0.1  # the feed-forward was active


def test_only_whole_flat_trackers_compile() -> None:
    """Trackers the kernel does not implement fall back to numpy (None), never to wrong commands."""
    world = stirred_world(seed=2, tilt=0.1, spin=0.1)
    assert make_fast_tracker(QuadrotorINDI(QP, QGAINS, angular=True), world, "quadrotor") is None
    assert make_fast_tracker(GeometricController(QP, QGAINS, hold_yaw=np.zeros(3)), world, "quadrotor") is None
    ft = make_fast_tracker(PointMassInversion(PM, drag_feedforward=True, wind=WIND), world, "point-mass")
    assert ft is not None and ft.mode == fast_tracking.POINT_INVERSION
    np.testing.assert_array_equal(ft.wind, WIND)


BACKEND_RUNS = {
    "quadrotor-geometric": ("vehicles/tetra-quadrotor-estimator", []),
    "quadrotor-indi": ("vehicles/tetra-quadrotor-motion", ["plant.tracker=geometric-indi"]),
    "point-mass-inversion": ("vehicles/tetra-point-mass-estimator", []),
    "point-mass-indi-gust": ("vehicles/gust-indi", ["wind.gusts=[{start: 0.4, duration: 0.6, velocity: [6, 0, 0]}]"]),
}


@pytest.mark.parametrize("name", list(BACKEND_RUNS))
def test_a_run_does_not_depend_on_the_tracking_backend(name: str, tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    ref, extra = BACKEND_RUNS[name]
    calls = {"n": 0}
    kernels = {"point": fast_tracking.tick_kernel, "rotor": multirotor_ticks.multirotor_kernel}

    def counting(which: str) -> Callable[..., None]:
        def kernel(*args: Any) -> None:
            calls["n"] += 1
            kernels[which](*args)
        return kernel

    monkeypatch.setattr(fast_tracking, "tick_kernel", counting("point"))
    monkeypatch.setattr(multirotor_ticks, "multirotor_kernel", counting("rotor"))
    summaries, counts = {}, {}
    for backend in ("auto", "numpy"):
        calls["n"] = 0
        ov = ["sim.duration=1.2", f"tracking.backend={backend}", "expect=[]", *extra]
        summaries[backend] = run_scenario(ref, overrides=ov, out=str(tmp_path / backend), record=False).summary
        counts[backend] = calls["n"]
    auto, numpy_ = summaries["auto"], summaries["numpy"]
    ticks = auto["tracking"]["ticks"]
    assert counts["auto"] == ticks  # one compiled tick per tracking tick, the first at t = 0 (one vehicle kind)
    assert counts["numpy"] == 0
    assert auto["status"] == numpy_["status"] == "completed"
    for key in ("positions", "velocities"):
        np.testing.assert_allclose(auto["final"][key], numpy_["final"][key], rtol=0, atol=1e-9)
    if auto["final"]["mu_hat"] is not None:
        np.testing.assert_allclose(auto["final"]["mu_hat"], numpy_["final"]["mu_hat"], rtol=0, atol=1e-9)
    for key in ("accel_rms_error", "accel_max_error", "saturated_fraction", "max_gap_to_ideal"):
        np.testing.assert_allclose(auto["tracking"][key], numpy_["tracking"][key], rtol=1e-9, atol=1e-12)
    assert auto["tracking"]["ticks"] == numpy_["tracking"]["ticks"]
    assert max(auto["tracking"]["accel_rms_error"]) > 0.01  # the vehicles really did track something
