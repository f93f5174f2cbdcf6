"""Vessels: CyberShip II's truth model in the compiled hull kernel, thrusters, allocation, trackers."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from response import sine_response, step_response
from scipy.integrate import solve_ivp
from scipy.optimize import linprog

import tracking as tr
from testbed.api import run as run_scenario
from testbed.plants.vehicles.hulls import hull_wrench_py
from testbed.plants.vehicles.vessel_ticks import make_vessel_tick
from testbed.plants.vehicles.world import World, build_world
from tracking.cybership import body_acceleration, steady_surge_speed, thruster_layout
from tracking.thrusters import allocate

TRUTH = tr.CyberShipParams()


def hull_world(kind: str = "vessel", n: int = 1, current: tuple[float, float] = (0.0, 0.0), dt: float = 0.002,
               yaw: float = 0.0) -> World:
    return build_world([(kind, None)] * n, [[3.0 * i, 0.0, 0.0] for i in range(n)], medium="sea", timestep=dt,
                       initial_yaw=[yaw] * n, current=current)


def test_hull_kernel_applies_the_truth_model() -> None:
    """The wrench the kernel writes gives MuJoCo's hull the acceleration of the numpy reference."""
    rng = np.random.default_rng(0)
    world = hull_world(n=5, current=(0.2, -0.1))
    ix, bank, d = world.index["vessel"], world.rotors, world.data
    assert bank is not None
    d.qpos[ix.qpos[:, 2]] = rng.uniform(-3, 3, 5)
    d.qvel[ix.qvel] = rng.normal(size=(5, 3)) * [0.5, 0.2, 0.4]
    bank.hull_thrust[:] = rng.uniform(-1.5, 1.5, bank.hull_thrust.shape)
    hull_wrench_py(d.qpos, d.qvel, d.xfrc_applied, bank.current, bank.hull_int, bank.hull_float, bank.thruster,
                   bank.hull_first, bank.hull_command, bank.hull_thrust, 0.0)
    mujoco.mj_forward(world.model, d)
    s = world.read_planar_state("vessel")
    c, sn = np.cos(s.yaw), np.sin(s.yaw)
    current_body = np.stack([c * 0.2 - sn * 0.1, -sn * 0.2 - c * 0.1], axis=1)
    tau = s.actuator_force @ thruster_layout(TRUTH, True).matrix.T
    nu_dot = body_acceleration(TRUTH, s.body_velocity, tau, current_body)
    u, v, r = s.body_velocity.T
    ax_b, ay_b = nu_dot[:, 0] - r * v, nu_dot[:, 1] + r * u
    np.testing.assert_allclose(s.acceleration, np.stack([c * ax_b - sn * ay_b, sn * ax_b + c * ay_b], axis=1),
                               atol=1e-12)
    np.testing.assert_allclose(d.qacc[ix.qvel[:, 2]], nu_dot[:, 2], atol=1e-12)


def test_top_speed_is_the_cubic_surge_root() -> None:
    world = hull_world(dt=0.01)
    world.write_ctrl("vessel", np.array([[3.0, 3.0, 0.0, 0.0]]))
    world.step(6000)
    u = world.read_planar_state("vessel").body_velocity[0, 0]
    assert u == pytest.approx(steady_surge_speed(TRUTH, 6.0), rel=1e-6)
    assert u == pytest.approx(0.90, abs=0.005)  # X_uuu: about 0.9 m/s at 6 N (1.87 without it)


def test_a_manoeuvre_matches_an_integration_of_the_fossen_equations() -> None:
    """Thrust commands with lag, surge + sway + yaw, in a current: MuJoCo + kernel against scipy."""
    cmd = np.array([2.5, 1.0, 0.8, -0.6])
    lay = thruster_layout(TRUTH, True)
    current = np.array([0.1, 0.05])

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        psi, nu, f = x[2], x[3:6], x[6:]
        c, s = math.cos(psi), math.sin(psi)
        nc = np.array([[c * current[0] + s * current[1], -s * current[0] + c * current[1]]])
        nu_dot = body_acceleration(TRUTH, nu[None], (lay.matrix @ f)[None], nc)[0]
        return np.r_[c * nu[0] - s * nu[1], s * nu[0] + c * nu[1], nu[2], nu_dot, (cmd - f) / TRUTH.time_constant]

    ref = solve_ivp(rhs, (0.0, 20.0), np.zeros(10), rtol=1e-10, atol=1e-12).y[:, -1]
    errors = []
    for dt in (0.002, 0.001):
        world = hull_world(dt=dt, current=(0.1, 0.05))
        world.write_ctrl("vessel", cmd[None])
        world.step(round(20.0 / dt))
        s = world.read_planar_state("vessel")
        errors.append(float(np.linalg.norm(s.position[0] - ref[:2])))
    assert errors[0] < 5e-3
    assert errors[1] == pytest.approx(errors[0] / 2, rel=0.2)  # first order in the timestep


def test_an_unpowered_hull_drifts_with_the_current() -> None:
    world = hull_world(current=(0.3, -0.2), dt=0.02, yaw=0.7)
    world.step(30000)  # 600 s: the sway damping's time constant is about 38 s at low speed
    s = world.read_planar_state("vessel")
    np.testing.assert_allclose(s.velocity[0], [0.3, -0.2], atol=1e-6)
    assert abs(s.body_velocity[0, 2]) < 1e-6


def test_munk_moment_turns_a_hull_moving_obliquely_broadside() -> None:
    """At r = 0 the yaw row is (Y_vdot - X_udot) u v - d32 v: the Munk moment, which turns a hull
    drifting to port (u, v > 0) to starboard, away from its velocity (destabilising)."""
    u, v = 0.5, 0.05
    nu_dot = body_acceleration(TRUTH, np.array([[u, v, 0.0]]), np.zeros((1, 3)))[0]
    xu, yv = TRUTH.added_mass[:2]
    y_v, y_vv = TRUTH.sway_damping[:2]
    n_v, n_vv = TRUTH.yaw_damping[:2]
    x_u, x_uu, x_uuu = TRUTH.surge_damping
    rhs = np.array([(x_u + x_uu * u + x_uuu * u * u) * u, (y_v + y_vv * v) * v,
                    (yv - xu) * u * v + (n_v + n_vv * v) * v])
    np.testing.assert_allclose(nu_dot, np.linalg.solve(TRUTH.mass_matrix(), rhs), rtol=1e-12)
    assert (yv - xu) * u * v < 0.0 and nu_dot[2] < 0.0


@pytest.mark.parametrize("fully", [True, False], ids=["four", "stern-pair"])
def test_allocation_is_least_norm_when_feasible_and_within_limits(fully: bool) -> None:
    lay = thruster_layout(TRUTH, fully)
    rows = list(lay.rows)
    b = lay.matrix[rows]
    rng = np.random.default_rng(1)
    tau = np.zeros((200, 3))
    tau[:, rows] = rng.uniform(-1, 1, (200, len(rows))) * np.array([6.0, 3.0, 1.8])[rows]
    f, cut = allocate(lay, tau)
    assert np.all(f >= lay.low - 1e-12) and np.all(f <= lay.high + 1e-12)
    pinv = tau[:, rows] @ np.linalg.pinv(b).T
    inside = np.all((pinv >= lay.low) & (pinv <= lay.high), axis=1)
    np.testing.assert_allclose(f[inside], pinv[inside], atol=1e-12)  # the least-norm thrusts
    assert not cut[inside].any()
    met = np.abs(f @ b.T - tau[:, rows]).max(axis=1) < 1e-9
    np.testing.assert_array_equal(met, ~cut)
    for i in np.flatnonzero(cut)[:40]:  # a cut request is not attainable at all
        lp = linprog(np.zeros(lay.n), A_eq=b, b_eq=tau[i, rows], bounds=list(zip(lay.low, lay.high, strict=True)))
        assert lp.status == 2, f"request {tau[i]} was attainable ({lp.x}) but cut to {f[i]}"


@pytest.mark.parametrize("kind", ["vessel", "vessel-underactuated"])
@pytest.mark.parametrize("heading", ["hold", "velocity"])
def test_compiled_tick_equals_the_numpy_trackers(kind: str, heading: str) -> None:
    rng = np.random.default_rng(2)
    n = 64
    world = hull_world(kind, n=n)
    ix, d = world.index[kind], world.data
    yaw = rng.uniform(-3, 3, n)
    d.qpos[ix.qpos[:, 2]] = yaw
    u, v = rng.uniform(0.0, 0.5, n), rng.normal(size=n) * 0.03
    d.qvel[ix.qvel] = np.stack([np.cos(yaw) * u - np.sin(yaw) * v, np.sin(yaw) * u + np.cos(yaw) * v,
                                rng.normal(size=n) * 0.1], axis=1)
    gains = tr.VesselGains(mass=27.0, linear_damping=(0.8, 1.0, 2.0))
    lay = thruster_layout(TRUTH, kind == "vessel")
    tracker = (tr.FullyActuatedVessel(gains.nominal(), gains, heading=heading, hold_yaw=yaw + rng.normal(size=n) * 0.1,
                                      layout=lay)
               if kind == "vessel" else tr.UnderactuatedVessel(gains.nominal(), gains, layout=lay))
    ft = make_vessel_tick(tracker, world, kind)
    assert ft is not None
    a_des = rng.normal(size=(n, 2)) * 0.15
    out = [np.zeros((n, 2)), np.zeros((n, 2)), np.zeros((n, 4)), np.zeros(n, dtype=bool), np.zeros(n),
           np.zeros(n), np.zeros(n)]
    ft.kernel(*ft.arguments(d), np.arange(n, dtype=np.int64), a_des, *out)
    ref = tracker.command(a_des, world.read_planar_state(kind))
    np.testing.assert_allclose(world.ctrl_array(kind)[ix.ctrl], ref.ctrl, atol=1e-10)
    np.testing.assert_array_equal(out[3], ref.saturated)
    assert 0 < ref.saturated.sum() < n  # both branches exercised


def test_underactuated_brakes_astern_instead_of_turning() -> None:
    """A braking request (-0.3 m/s^2 along the motion) reverses the thrust and keeps the heading."""
    world = build_world([("vessel-underactuated", None)], [[0, 0, 0]], [[0.5, 0, 0]], medium="sea", timestep=0.01)
    tracker = tr.UnderactuatedVessel(layout=thruster_layout(TRUTH, False))
    speeds = []
    for _ in range(150):  # 1.5 s
        s = world.read_planar_state("vessel-underactuated")
        v = s.velocity[0]
        a = -0.3 * v / max(np.linalg.norm(v), 1e-9)
        out = tracker.command(a[None], s)
        world.write_ctrl("vessel-underactuated", out.ctrl)
        world.step()
        speeds.append(float(s.body_velocity[0, 0]))
    s = world.read_planar_state("vessel-underactuated")
    assert abs(s.yaw[0]) < math.radians(2.0)
    assert np.all(s.actuator_force[0] < 0.0)  # both stern propellers astern
    assert speeds[-1] < 0.5 - 0.2  # decelerating (thrust lag and damping help)


# axis (0 surge / x, 1 sway / y): (bandwidth Hz, gain and phase deg at 0.2 Hz, step rise ms, step final gain),
# measured with tests/response.py on a hull at rest heading along x, tracking at 100 Hz, dt 0.01 s, 0.05 m/s^2
VESSEL_RESPONSES = {
    ("vessel", 0): (2.06, 1.143, -7.4, 200, 1.135),
    ("vessel", 1): (1.24, 0.888, -6.3, 180, 0.844),
    ("vessel-underactuated", 0): (2.03, 1.141, -7.3, 200, 1.135),
}


@pytest.mark.parametrize(("kind", "axis"), list(VESSEL_RESPONSES))
def test_vessel_responses_are_the_documented_ones(kind: str, axis: int) -> None:
    """The nominal model's surge mass is 15 % above CyberShip II's M11 and its sway mass 12 % below M22,
    so the low-frequency gains are about 1.15 and 0.88; the thruster lag (0.1 s) sets the bandwidth."""
    bw, g, ph, rise, final = VESSEL_RESPONSES[(kind, axis)]
    lay = thruster_layout(TRUTH, kind == "vessel")

    def world() -> World:
        return build_world([(kind, None)], [[0, 0, 0]], medium="sea", timestep=0.01)

    def make() -> object:
        return tr.FullyActuatedVessel(layout=lay) if kind == "vessel" else tr.UnderactuatedVessel(layout=lay)

    opts = {"period": 0.01, "dt": 0.01, "axis": axis}
    gain, phase = sine_response(world, kind, make, 0.2, 0.05, **opts)
    assert gain == pytest.approx(g, abs=0.02) and phase == pytest.approx(ph, abs=1.5)
    assert sine_response(world, kind, make, 0.8 * bw, 0.05, **opts)[0] > 1 / math.sqrt(2)
    assert sine_response(world, kind, make, 1.25 * bw, 0.05, **opts)[0] < 1 / math.sqrt(2)
    s = step_response(world, kind, make, size=0.05, duration=3.0, **opts)
    assert s["rise"] * 1000 == pytest.approx(rise, abs=20)
    assert s["final"] == pytest.approx(final, abs=0.02)


@pytest.mark.parametrize("name", ["vehicles/triangle-vessels-est2", "vehicles/mixed-fleet"])
def test_a_vessel_run_does_not_depend_on_the_tracking_backend(name: str, tmp_path: Path) -> None:
    """The compiled vessel tick (and, in the mixed fleet, the quadrotors' compiled tick under their
    altitude hold) give the numpy trackers' run."""
    summaries = {}
    for backend in ("auto", "numpy"):
        ov = ["sim.duration=3.0", f"tracking.backend={backend}", "expect=[]"]
        summaries[backend] = run_scenario(name, overrides=ov, out=str(tmp_path / backend), record=False).summary
    auto, numpy_ = summaries["auto"], summaries["numpy"]
    assert auto["status"] == numpy_["status"] == "completed"
    for key in ("positions", "velocities"):
        np.testing.assert_allclose(auto["final"][key], numpy_["final"][key], rtol=0, atol=1e-9)
    for key in ("accel_rms_error", "accel_max_error", "saturated_fraction", "max_gap_to_ideal"):
        np.testing.assert_allclose(auto["tracking"][key], numpy_["tracking"][key], rtol=1e-9, atol=1e-12)
    assert max(auto["tracking"]["accel_rms_error"]) > 1e-3
