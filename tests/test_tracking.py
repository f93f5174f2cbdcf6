"""Tracking controllers: pure-maths properties, then closed loops on the MuJoCo vehicles."""

from __future__ import annotations

import math
from collections.abc import Callable

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import curve_fit

from testbed.plants.vehicles.world import World, build_world
from tracking import (
    AltitudeHold,
    CyberShipParams,
    FullyActuatedVessel,
    GeometricController,
    PlanarState,
    PointMassINDI,
    PointMassInversion,
    PointMassParams,
    QuadrotorINDI,
    QuadrotorParams,
    RigidBodyState,
    TrackerOutput,
    UnderactuatedVessel,
    VelocityLoop,
    VesselParams,
    allocation_matrix,
    limit_thrust_vector,
    mix,
    mixer_matrix,
)
from tracking.quadrotor import desired_attitude
from tracking.rotations import quat_to_rotmat, wrap_angle, yaw_of

DT = 0.002

# --------------------------------------------------------------------------- pure maths


@given(
    arm=st.floats(0.05, 1.0),
    k=st.floats(0.001, 0.1),
)
def test_mixer_is_the_exact_inverse_of_the_allocation(arm: float, k: float) -> None:
    p = QuadrotorParams(arm_length=arm, yaw_torque_coefficient=k)
    a, b = allocation_matrix(p), mixer_matrix(p)
    np.testing.assert_allclose(a @ b, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(b @ a, np.eye(4), atol=1e-12)


def test_allocation_signs_match_the_rotor_layout() -> None:
    a = allocation_matrix(QuadrotorParams())
    # more thrust on the left rotors (1, 2: +y) rolls right-side-down: +M_x
    assert a[1] @ np.array([0, 1, 1, 0]) > 0
    # more thrust on the rear rotors (1, 3: -x) pitches nose-down: +M_y
    assert a[2] @ np.array([0, 1, 0, 1]) > 0
    # the CW rotors (2, 3) yaw the body counter-clockwise: +M_z
    assert a[3] @ np.array([0, 0, 1, 1]) > 0


def test_mix_is_exact_when_feasible() -> None:
    p = QuadrotorParams()
    wrench = np.array([[9.81, 0.1, -0.05, 0.02], [12.0, -0.2, 0.3, -0.03]])
    thrust, sat = mix(wrench, p)
    np.testing.assert_allclose(thrust @ allocation_matrix(p).T, wrench, atol=1e-12)
    assert not sat.any()


def test_mix_gives_up_yaw_before_roll_pitch() -> None:
    p = QuadrotorParams()
    wrench = np.array([[9.81, 0.3, 0.0, 0.5]])  # roll feasible, yaw far too large
    thrust, sat = mix(wrench, p)
    out = thrust[0] @ allocation_matrix(p).T
    assert sat[0]
    assert out[0] == pytest.approx(9.81)
    assert out[1] == pytest.approx(0.3)
    assert 0.0 < out[3] < 0.5


@settings(max_examples=300, deadline=None)
@given(
    f=st.tuples(st.floats(-50, 50), st.floats(-50, 50), st.floats(-20, 60)),
    tilt=st.floats(0.05, 1.2),
)
def test_limit_thrust_vector_properties(f: tuple[float, float, float], tilt: float) -> None:
    fmax = 30.0
    force = np.array([f])
    out, sat = limit_thrust_vector(force, fmax, tilt)
    o = out[0]
    assert np.linalg.norm(o) <= fmax * (1 + 1e-12)
    assert o[2] >= 0.0
    assert np.hypot(o[0], o[1]) <= math.tan(tilt) * o[2] + 1e-9
    # vertical first: kept whenever it is within [0, fmax]
    assert o[2] == pytest.approx(min(max(f[2], 0.0), fmax))
    # horizontal direction kept
    h_in, h_out = np.array(f[:2]), o[:2]
    assert abs(h_in[0] * h_out[1] - h_in[1] * h_out[0]) < 1e-9 * max(1.0, float(np.linalg.norm(h_in)) ** 2)
    assert h_in @ h_out >= 0.0
    assert sat[0] == (not np.allclose(o, f, rtol=0, atol=0))


def test_quat_to_rotmat_matches_mujoco() -> None:
    rng = np.random.default_rng(0)
    q = rng.normal(size=(20, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    r = quat_to_rotmat(q)
    for i in range(20):
        expected = np.zeros(9)
        mujoco.mju_quat2Mat(expected, q[i])
        np.testing.assert_allclose(r[i], expected.reshape(3, 3), atol=1e-12)


def test_desired_attitude_is_a_rotation_along_the_thrust_with_the_heading() -> None:
    thrust = np.array([[1.0, -2.0, 9.0], [0.0, 0.0, 5.0], [-3.0, 0.5, 4.0]])
    yaw = np.array([0.3, -2.0, 3.0])
    rd = desired_attitude(thrust, yaw)
    for i in range(3):
        np.testing.assert_allclose(rd[i].T @ rd[i], np.eye(3), atol=1e-12)
        assert np.linalg.det(rd[i]) == pytest.approx(1.0)
        np.testing.assert_allclose(rd[i][:, 2], thrust[i] / np.linalg.norm(thrust[i]), atol=1e-12)
    np.testing.assert_allclose(wrap_angle(yaw_of(rd) - yaw), 0.0, atol=0.2)  # exact for level thrust
    assert yaw_of(rd)[1] == pytest.approx(-2.0)


def _rigid(n: int, nu: int, velocity: np.ndarray | None = None) -> RigidBodyState:
    quat = np.zeros((n, 4))
    quat[:, 0] = 1.0
    return RigidBodyState(
        position=np.zeros((n, 3)),
        velocity=np.zeros((n, 3)) if velocity is None else velocity,
        quat=quat,
        angular_velocity=np.zeros((n, 3)),
        acceleration=np.zeros((n, 3)),
        actuator_force=np.zeros((n, nu)),
    )


def test_controllers_are_vectorised_over_agents() -> None:
    """n agents at once give exactly the rows of n single-agent calls."""
    rng = np.random.default_rng(1)
    n = 6
    vel = rng.normal(size=(n, 3))
    quat = rng.normal(size=(n, 4)) * [1, 0.2, 0.2, 0.5]
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    base = _rigid(n, 4, vel)
    state = RigidBodyState(
        position=base.position,
        velocity=vel,
        quat=quat,
        angular_velocity=rng.normal(size=(n, 3)),
        acceleration=rng.normal(size=(n, 3)),
        actuator_force=rng.uniform(0, 7, size=(n, 4)),
    )
    a_des = rng.normal(size=(n, 3)) * 3
    yaw = rng.uniform(-3, 3, size=n)
    for ctl in (GeometricController(drag_feedforward=True), QuadrotorINDI()):
        full = ctl.command(a_des, state, yaw)
        for i in range(n):
            one = RigidBodyState(
                *(
                    getattr(state, f)[i : i + 1]
                    for f in ("position", "velocity", "quat", "angular_velocity", "acceleration", "actuator_force")
                )
            )
            row = ctl.command(a_des[i : i + 1], one, yaw[i : i + 1])
            np.testing.assert_allclose(full.ctrl[i], row.ctrl[0], atol=1e-12)
            assert full.saturated[i] == row.saturated[0]
    planar = PlanarState(
        position=rng.normal(size=(n, 2)),
        yaw=yaw,
        body_velocity=rng.normal(size=(n, 3)) * 0.3,
        acceleration=np.zeros((n, 2)),
        actuator_force=np.zeros((n, 3)),
    )
    for vctl in (FullyActuatedVessel(heading="velocity"), UnderactuatedVessel()):
        full = vctl.command(a_des[:, :2] * 0.05, planar)
        for i in range(n):
            one_p = PlanarState(
                *(
                    getattr(planar, f)[i : i + 1]
                    for f in ("position", "yaw", "body_velocity", "acceleration", "actuator_force")
                )
            )
            np.testing.assert_allclose(full.ctrl[i], vctl.command(a_des[i : i + 1, :2] * 0.05, one_p).ctrl[0])


# --------------------------------------------------------------------------- closed loops


def run_loop(
    world: World,
    kind: str,
    control: Callable[[float, RigidBodyState | PlanarState], TrackerOutput],
    duration: float,
    every: int = 1,
) -> dict[str, np.ndarray]:
    """Tracker every ``every`` physics steps; logs the accelerations MuJoCo computed for each step."""
    times, accels, sats, positions = [], [], [], []
    for _ in range(round(duration / (DT * every))):
        state = world.read_state(kind)
        out = control(world.time, state)
        world.write_ctrl(kind, out.ctrl)
        world.step(every)
        after = world.read_state(kind)
        times.append(world.time - DT)  # the acceleration belongs to the start of the last step
        accels.append(after.acceleration.copy())
        sats.append(out.saturated.copy())
        positions.append(after.position.copy())
    assert all(v == 0 for v in world.warnings().values())
    return {"t": np.array(times), "a": np.array(accels), "sat": np.array(sats), "p": np.array(positions)}


def settle_time(t: np.ndarray, err: np.ndarray, tol: float) -> float:
    """First time after which err stays below tol."""
    bad = np.nonzero(err >= tol)[0]
    return float(t[bad[-1] + 1]) if bad.size else float(t[0])


def test_point_mass_reaches_a_commanded_acceleration_with_the_lag_time_constant() -> None:
    p = PointMassParams()
    world = build_world([("point-mass", None)], [[0, 0, 2]])
    ctl = PointMassInversion(drag_feedforward=False)
    a_des = np.array([[1.0, -0.5, 0.2]])
    log = run_loop(world, "point-mass", lambda t, s: ctl.command(a_des, s), 0.4)
    t, a = log["t"], log["a"][:, 0, :]
    # drag (at most c_d v^2 / m = 0.02 * 0.3^2 ~ 2e-3) is the only departure from a pure lag
    response = a / a_des[0]
    (tau,), _ = curve_fit(lambda tt, tau: 1 - np.exp(-tt / tau), t, response[:, 0], p0=[0.05])
    # Euler integration of the filter at h = 2 ms gives the discrete time constant h / ln(1/(1-h/tau))
    discrete = DT / math.log(1.0 / (1.0 - DT / p.time_constant))
    assert tau == pytest.approx(discrete, rel=0.02)
    assert tau == pytest.approx(p.time_constant, rel=0.03)
    np.testing.assert_allclose(response, (1 - np.exp(-t / p.time_constant))[:, None] * [1, 1, 1], atol=0.03)


def test_point_mass_tilt_limit_holds_and_altitude_is_kept() -> None:
    p = PointMassParams()
    world = build_world([("point-mass", None)], [[0, 0, 2]])
    ctl = PointMassInversion()
    a_des = np.array([[25.0, 10.0, 0.0]])  # far beyond tan(30 deg) g
    log = run_loop(world, "point-mass", lambda t, s: ctl.command(a_des, s), 1.0)
    state = world.read_rigid_state("point-mass")
    f = state.actuator_force[0]
    assert math.atan2(math.hypot(f[0], f[1]), f[2]) <= p.max_tilt + 1e-9
    assert log["sat"].all()
    assert abs(state.position[0, 2] - 2.0) < 0.01  # vertical first: altitude holds
    # the horizontal thrust is the largest allowed, g tan(30 deg) per kg; drag takes its share
    assert np.hypot(f[0], f[1]) == pytest.approx(p.mass * p.gravity * math.tan(p.max_tilt), rel=1e-3)
    v = state.velocity[0]
    a_h = log["a"][-1, 0, :2]
    expected = (f[:2] - p.drag_coefficient * np.linalg.norm(v) * v[:2]) / p.mass
    np.testing.assert_allclose(a_h, expected, rtol=0.02)
    sine = (f[0] * a_des[0, 1] - f[1] * a_des[0, 0]) / (np.hypot(f[0], f[1]) * np.linalg.norm(a_des))
    assert abs(sine) < 1e-5  # horizontal direction kept


def position_hold(kp: float, kd: float, target: np.ndarray) -> Callable[[RigidBodyState], np.ndarray]:
    def accel(s: RigidBodyState) -> np.ndarray:
        result: np.ndarray = -kp * (s.position - target) - kd * s.velocity
        return result

    return accel


@pytest.mark.parametrize("kind", ["point-mass", "quadrotor"])
def test_indi_rejects_a_constant_wind_where_inversion_keeps_an_offset(kind: str) -> None:
    """Position hold (a_des = -kp e - kd v) in a 4 m/s wind the inversion does not know."""
    wind = (4.0, 0.0, 0.0)
    target = np.array([[0.0, 0.0, 2.0]])
    hold = position_hold(4.0, 4.0, target)
    offsets = {}
    inversion = PointMassInversion() if kind == "point-mass" else GeometricController(drag_feedforward=True,
                                                                                     period=DT)
    indi = PointMassINDI() if kind == "point-mass" else QuadrotorINDI(period=DT)
    for name, ctl in (("inversion", inversion), ("indi", indi)):
        world = build_world([(kind, None)], target, wind=wind)
        run_loop(world, kind, lambda t, s, c=ctl: c.command(hold(s), s), 6.0)  # type: ignore[misc]
        offsets[name] = float(world.read_rigid_state(kind).position[0, 0])
    # N, at rest in the wind: quadratic (fuselage) and, for the rotors, linear (H-force at hover speeds)
    drag = 0.02 * wind[0] ** 2
    if kind == "quadrotor":
        drag += inversion.drag_linear[0] * wind[0]
    assert offsets["inversion"] == pytest.approx(drag / 4.0, rel=0.1)  # steady error = drag / (m kp)
    assert abs(offsets["indi"]) < 0.05 * offsets["inversion"]


@pytest.mark.parametrize("controller", ["geometric", "indi"])
def test_quadrotor_tracks_a_horizontal_acceleration_step_within_half_a_second(controller: str) -> None:
    world = build_world([("quadrotor", None)], [[0, 0, 2]])
    ctl = GeometricController(period=DT) if controller == "geometric" else QuadrotorINDI(period=DT)
    a_des = np.array([[1.0, 0.0, 0.0]])
    log = run_loop(world, "quadrotor", lambda t, s: ctl.command(a_des, s), 1.5)
    err = np.linalg.norm(log["a"][:, 0, :] - a_des, axis=1)
    assert settle_time(log["t"], err, 0.05) < 0.5
    assert np.max(err[log["t"] > 0.5]) < 0.05
    assert not log["sat"].any()
    # yaw is held at 0 and altitude is kept
    state = world.read_rigid_state("quadrotor")
    assert abs(yaw_of(quat_to_rotmat(state.quat))[0]) < 1e-3
    assert abs(state.position[0, 2] - 2.0) < 0.02


def test_quadrotor_recovers_hover_from_a_tilted_attitude() -> None:
    world = build_world([("quadrotor", None)], [[0, 0, 3]])
    roll, pitch, yaw = math.radians(50), math.radians(-30), 0.8
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, [roll, pitch, yaw], "xyz")
    world.data.qpos[world.index["quadrotor"].qpos[0, 3:7]] = quat
    mujoco.mj_forward(world.model, world.data)
    ctl = GeometricController(hold_yaw=0.0)
    hold = position_hold(2.0, 3.0, np.array([[0.0, 0.0, 3.0]]))
    run_loop(world, "quadrotor", lambda t, s: ctl.command(hold(s), s), 4.0)
    state = world.read_rigid_state("quadrotor")
    rot = quat_to_rotmat(state.quat)
    assert rot[0, 2, 2] > math.cos(math.radians(0.5))  # level
    assert abs(yaw_of(rot)[0]) < 0.01
    assert np.linalg.norm(state.angular_velocity) < 0.01
    assert np.linalg.norm(state.position[0] - [0, 0, 3]) < 0.1


def test_quadrotor_saturated_command_keeps_the_tilt_and_altitude() -> None:
    world = build_world([("quadrotor", None)], [[0, 0, 3]])
    ctl = GeometricController(period=DT)
    a_des = np.array([[40.0, -20.0, 0.0]])
    log = run_loop(world, "quadrotor", lambda t, s: ctl.command(a_des, s), 1.0)
    state = world.read_rigid_state("quadrotor")
    rot = quat_to_rotmat(state.quat)
    tilt = math.acos(rot[0, 2, 2])
    assert tilt == pytest.approx(ctl.gains.max_tilt, abs=math.radians(1.0))
    assert log["sat"][-1].all()
    # the collective keeps the vertical force through the tilt-up; what is lost comes from the
    # motor lag while the collective rises (about 0.2 m/s² for 0.3 s), integrated without any
    # position feedback (this is acceleration tracking alone)
    assert abs(state.position[0, 2] - 3.0) < 0.08
    a_h = log["a"][-1, 0, :2]
    cross = a_h[0] * a_des[0, 1] - a_h[1] * a_des[0, 0]
    assert abs(cross) < 0.02 * np.linalg.norm(a_h) * np.linalg.norm(a_des[0, :2])


def test_altitude_hold_flies_a_planar_command() -> None:
    world = build_world([("quadrotor", None), ("point-mass", None)], [[0, 0, 2], [1, 0, 2]])
    quad = AltitudeHold(GeometricController(), altitude=2.5)
    pm = AltitudeHold(PointMassInversion(), altitude=2.5)
    a2 = np.array([[0.5, 0.2]])
    for _ in range(1500):
        world.write_ctrl("quadrotor", quad.command(a2, world.read_rigid_state("quadrotor")).ctrl)
        world.write_ctrl("point-mass", pm.command(a2, world.read_rigid_state("point-mass")).ctrl)
        world.step()
    for kind in ("quadrotor", "point-mass"):
        s = world.read_rigid_state(kind)
        assert s.position[0, 2] == pytest.approx(2.5, abs=0.02)
        np.testing.assert_allclose(s.acceleration[0, :2], a2[0], atol=0.06)


def test_velocity_loop_point_mass_converges_at_its_gain() -> None:
    world = build_world([("point-mass", None)], [[0, 0, 2]])
    loop = VelocityLoop(PointMassINDI(), gain=2.0)
    v_des = np.array([[1.0, -0.5, 0.0]])
    log = run_loop(world, "point-mass", lambda t, s: loop.command(v_des, s), 3.0)
    v = world.read_rigid_state("point-mass").velocity
    np.testing.assert_allclose(v, v_des, atol=0.01)
    assert not log["sat"].any()


# A plant equal to the trackers' default nominal model: CyberShip II's diagonal terms, one isotropic
# added mass, no cubic surge, no couplings, x_g = 0, thrusters without lag; the trackers invert it exactly.
NOMINAL_PLANT = CyberShipParams(
    x_g=0.0, added_mass=(-6.0, -6.0, 0.0, 0.0, -1.0), surge_damping=(-0.72253, -1.32742, 0.0),
    sway_damping=(-0.88965, -36.47287, 0.0, 0.0, 0.0, 0.0), yaw_damping=(0.0, 0.0, 0.0, -1.9, 0.0, -0.75),
    time_constant=1e-9)


def vessel_world(kind: str, yaw: float = 0.0) -> World:
    return build_world([(kind, NOMINAL_PLANT)], [[0, 0, 0]], medium="sea", initial_yaw=[yaw])


def test_fully_actuated_vessel_tracks_a_world_frame_acceleration() -> None:
    world = vessel_world("vessel", yaw=0.5)
    ctl = FullyActuatedVessel(hold_yaw=0.5)
    a_des = np.array([[0.06, 0.02]])
    log = run_loop(world, "vessel", lambda t, s: ctl.command(a_des, s), 4.0)
    err = np.linalg.norm(log["a"][:, 0, :] - a_des, axis=1)
    assert np.max(err) < 1e-9
    assert not log["sat"].any()
    s = world.read_planar_state("vessel")
    assert s.yaw[0] == pytest.approx(0.5, abs=1e-9)
    np.testing.assert_allclose(s.velocity[0], a_des[0] * 4.0, rtol=1e-3)


def test_fully_actuated_vessel_tracks_a_body_frame_acceleration_while_turning() -> None:
    world = vessel_world("vessel")
    ctl = FullyActuatedVessel()
    a_body = np.array([0.05, 0.03])
    errors = []
    for k in range(2500):
        s = world.read_planar_state("vessel")
        c, sn = math.cos(s.yaw[0]), math.sin(s.yaw[0])
        a_world = np.array([[c * a_body[0] - sn * a_body[1], sn * a_body[0] + c * a_body[1]]])
        out = ctl.command(a_world, s, desired_yaw=np.array([0.2 * k * DT]))  # heading ramp
        world.write_ctrl("vessel", out.ctrl)
        world.step()
        a = world.read_planar_state("vessel").acceleration[0]
        errors.append(np.linalg.norm([c * a[0] + sn * a[1] - a_body[0], -sn * a[0] + c * a[1] - a_body[1]]))
        assert not out.saturated[0]
    assert max(errors) < 1e-9
    assert world.read_planar_state("vessel").yaw[0] > 0.5


def test_underactuated_vessel_follows_a_desired_velocity_direction() -> None:
    world = vessel_world("vessel-underactuated")
    loop = VelocityLoop(UnderactuatedVessel(), gain=0.5)
    v_des = np.array([[-0.3, 0.4]])  # 0.5 m/s towards 127 deg, starting at heading 0
    run_loop(world, "vessel-underactuated", lambda t, s: loop.command(v_des, s), 40.0, every=5)
    s = world.read_planar_state("vessel-underactuated")
    direction = math.atan2(v_des[0, 1], v_des[0, 0])
    assert abs(wrap_angle(np.array(s.yaw[0] - direction))) < math.radians(1.0)
    v = s.velocity[0]
    assert abs(wrap_angle(np.array(math.atan2(v[1], v[0]) - direction))) < math.radians(3.0)
    assert np.linalg.norm(v) == pytest.approx(0.5, rel=0.03)


def test_vessel_velocity_loop_holds_speed_against_damping() -> None:
    """The damping compensation makes the closed loop reach the desired speed, not fall short."""
    p = VesselParams()
    world = vessel_world("vessel")
    loop = VelocityLoop(FullyActuatedVessel(heading="velocity"), gain=0.5)
    v_des = np.array([[1.2, 0.0]])
    run_loop(world, "vessel", lambda t, s: loop.command(v_des, s), 30.0, every=5)
    s = world.read_planar_state("vessel")
    assert s.body_velocity[0, 0] == pytest.approx(1.2, rel=1e-3)
    surge = float(s.actuator_force[0, :2].sum())  # the stern pair
    assert surge == pytest.approx(float(p.damping(np.array([[1.2, 0.0, 0.0]]))[0, 0]), rel=1e-3)
