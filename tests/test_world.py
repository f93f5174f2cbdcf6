"""World assembly: prefixes, collisions, index arrays, params overrides, mixed fleets."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from testbed.plants.vehicles.world import build_world, kind_of
from tracking import CyberShipParams, PointMassParams, QuadrotorParams
from tracking.cybership import steady_surge_speed
from tracking.rotations import quat_to_rotmat

MIXED = [
    ("point-mass", None),
    ("quadrotor", None),
    ("vessel", None),
    ("vessel-underactuated", None),
    ("quadrotor", None),
    ("point-mass", None),
    ("vessel", None),
]
MIXED_P0 = [[0, 0, 3], [2, 0, 3], [0, 2, 0], [3, 3, 0], [-2, 0, 3], [0, -2, 3], [-3, -3, 0]]


def test_agents_attach_with_prefixes_in_order() -> None:
    world = build_world(MIXED, MIXED_P0, medium="sea")
    model = world.model
    for i, (kind, _) in enumerate(MIXED):
        body = model.body(f"a{i}/base")
        assert world.index[kind].body[list(world.agents(kind)).index(i)] == body.id
        if world.index[kind].commands is None:  # the quadrotors' rotors are not MuJoCo actuators
            for name in kind_of(kind).actuators:
                assert model.actuator(f"a{i}/{name}").id >= 0
    assert world.kinds == ("point-mass", "quadrotor", "vessel", "vessel-underactuated")
    np.testing.assert_array_equal(world.agents("quadrotor"), [1, 4])
    np.testing.assert_array_equal(world.agents("vessel"), [2, 6])
    assert model.nu == 2 * 3  # the point masses' thrust vectors; rotors and thrusters are compiled
    assert world.rotors is not None and world.rotors.command.shape == (2 * 4,)
    np.testing.assert_array_equal(world.index["quadrotor"].ctrl, [[0, 1, 2, 3], [4, 5, 6, 7]])
    # thrusters numbered per kind in the hull bank: two 4-thruster hulls, then one with the stern pair
    assert world.rotors.hull_command.shape == (2 * 4 + 2,)
    np.testing.assert_array_equal(world.index["vessel"].ctrl, [[0, 1, 2, 3], [4, 5, 6, 7]])
    np.testing.assert_array_equal(world.index["vessel-underactuated"].ctrl, [[8, 9]])
    np.testing.assert_allclose(world.positions(), MIXED_P0)


def test_mixed_fleet_steps_quietly() -> None:
    for medium in ("air", "sea"):
        world = build_world(MIXED, MIXED_P0, medium=medium)
        world.step(2500)  # 5 s: flying agents hold hover thrust, vessels rest
        assert all(v == 0 for v in world.warnings().values())
        np.testing.assert_allclose(world.positions(), MIXED_P0, atol=1e-6)


@pytest.mark.parametrize("integrator", ["euler", "rk4", "implicit", "implicitfast"])
def test_mixed_fleet_steps_with_every_integrator(integrator: str) -> None:
    world = build_world(MIXED, MIXED_P0, medium="sea", integrator=integrator, timestep=0.001)
    assert world.timestep == 0.001
    assert int(world.model.opt.integrator) == int(getattr(mujoco.mjtIntegrator, "mjINT_" + integrator.upper()))
    world.step(1000)
    assert all(v == 0 for v in world.warnings().values())
    np.testing.assert_allclose(world.positions(), MIXED_P0, atol=1e-6)


def overlapping(collide: bool, kind: str) -> mujoco.MjData:
    world = build_world(
        [(kind, None)] * 3,
        [[0, 0, 2], [0.05, 0, 2], [0, 0.05, 2]],
        collide=collide,
        medium="air" if kind != "vessel" else "sea",
    )
    world.step(5)
    return world.data


@pytest.mark.parametrize("kind", ["point-mass", "quadrotor", "vessel"])
def test_agents_do_not_collide_unless_asked(kind: str) -> None:
    assert overlapping(False, kind).ncon == 0
    assert overlapping(True, kind).ncon > 0


def test_flying_agents_still_land_on_the_floor() -> None:
    world = build_world([("point-mass", None)], [[0, 0, 0.5]], hover_start=False)
    world.step(1500)
    assert world.data.ncon > 0
    assert world.positions()[0, 2] == pytest.approx(0.17, abs=0.01)  # collision sphere radius


def test_vessels_never_touch_the_air_floor() -> None:
    world = build_world([("vessel", None)], [[0, 0, 0]], medium="air")
    world.write_ctrl("vessel", np.array([[2.0, 2.0, 0.0, 0.0]]))
    world.step(500)
    assert world.data.ncon == 0
    assert world.read_planar_state("vessel").body_velocity[0, 0] > 0.05


def test_read_state_matches_mujoco_after_stepping() -> None:
    rng = np.random.default_rng(3)
    world = build_world(
        MIXED,
        MIXED_P0,
        medium="sea",
        initial_yaw=rng.uniform(-3, 3, len(MIXED)),
        initial_velocities=rng.normal(size=(len(MIXED), 3)) * 0.3,
    )
    for kind in world.kinds:
        nu = len(kind_of(kind).actuators)
        n = world.agents(kind).shape[0]
        if world.index[kind].commands is None:
            lo = world.model.actuator_ctrlrange[world.index[kind].ctrl, 0]
            hi = world.model.actuator_ctrlrange[world.index[kind].ctrl, 1]
        else:  # compiled rotors or thrusters: commands in newtons
            lo, hi = np.zeros((n, nu)), np.ones((n, nu))
        world.write_ctrl(kind, lo + (hi - lo) * rng.uniform(0.3, 0.7, size=(n, nu)))
    world.step(200)
    d = world.data
    for kind in world.kinds:
        ix = world.index[kind]
        s = world.read_state(kind)
        np.testing.assert_allclose(s.position, d.xpos[ix.body][:, : s.position.shape[1]], atol=1e-12)
        np.testing.assert_allclose(world.positions()[ix.agents], d.xpos[ix.body], atol=1e-12)
        if kind in ("vessel", "vessel-underactuated"):
            rot = d.xmat[ix.body].reshape(-1, 3, 3)
            np.testing.assert_allclose(np.cos(s.yaw), rot[:, 0, 0], atol=1e-12)  # type: ignore[union-attr]
            np.testing.assert_allclose(np.sin(s.yaw), rot[:, 1, 0], atol=1e-12)  # type: ignore[union-attr]
            # body velocity equals MuJoCo's body-frame velocity of the hull at the current state
            mujoco.mj_forward(world.model, d)
            for row, body in enumerate(ix.body):
                res = np.zeros(6)
                mujoco.mj_objectVelocity(world.model, d, mujoco.mjtObj.mjOBJ_BODY, int(body), res, 1)
                np.testing.assert_allclose(s.body_velocity[row], [res[3], res[4], res[2]], atol=1e-12)  # type: ignore[union-attr]
        else:
            np.testing.assert_allclose(s.quat, d.xquat[ix.body], atol=1e-12)  # type: ignore[union-attr]
            np.testing.assert_allclose(world.velocities()[ix.agents], s.velocity, atol=1e-12)


def test_quadrotor_accelerometer_acceleration_equals_qacc() -> None:
    world = build_world([("quadrotor", None)] * 2, [[0, 0, 2], [1, 0, 2]], initial_yaw=[0.4, -1.0])
    world.write_ctrl("quadrotor", np.array([[3.0, 2.0, 2.6, 2.2], [1.0, 3.0, 2.0, 2.5]]))
    world.step(100)
    s = world.read_rigid_state("quadrotor")
    ix = world.index["quadrotor"]
    # free joint: qacc[0:3] is the world linear acceleration of the body origin (the IMU site)
    np.testing.assert_allclose(s.acceleration, world.data.qacc[ix.qvel[:, :3]], atol=1e-9)
    assert np.linalg.norm(s.acceleration) > 0.5
    assert s.angular_acceleration is not None
    np.testing.assert_allclose(s.angular_acceleration, world.data.qacc[ix.qvel[:, 3:]], atol=1e-12)


def test_write_ctrl_reaches_the_right_actuators() -> None:
    world = build_world(MIXED, MIXED_P0, medium="sea")
    for kind in world.kinds:
        ix = world.index[kind]
        n, nu = ix.ctrl.shape
        values = 0.1 * (1 + np.arange(n)[:, None] * 10 + np.arange(nu)[None, :])
        world.write_ctrl(kind, values)
        for row, agent in enumerate(ix.agents):
            for col, name in enumerate(kind_of(kind).actuators):
                if ix.commands is not None:  # compiled rotors: row-major in the world's RotorBank
                    assert ix.commands[ix.ctrl[row, col]] == pytest.approx(values[row, col])
                else:
                    assert world.data.ctrl[world.model.actuator(f"a{agent}/{name}").id] == pytest.approx(
                        values[row, col])
    world.step(2000)
    # the thrust reached the actuator force (lags settled) of the same named actuators
    for kind in world.kinds:
        s = world.read_state(kind)
        np.testing.assert_allclose(s.actuator_force, world.ctrl_array(kind)[world.index[kind].ctrl], rtol=1e-6)


def test_point_mass_thrust_moves_the_agent_along_world_axes() -> None:
    world = build_world([("point-mass", None)] * 2, [[0, 0, 2], [5, 0, 2]], density=0.0)
    world.write_ctrl("point-mass", np.array([[1.0, 0.0, 9.81], [0.0, -2.0, 9.81]]))
    world.step(1000)
    s = world.read_rigid_state("point-mass")
    # lag settles in well under 2 s; acceleration = force / m exactly (no drag at density 0)
    np.testing.assert_allclose(s.acceleration, [[1.0, 0, 0], [0, -2.0, 0]], atol=1e-6)


def test_params_override_the_mjcf_defaults() -> None:
    pm = PointMassParams(
        mass=1.5, max_thrust=40.0, max_tilt=math.radians(20), time_constant=0.08, drag_coefficient=0.05
    )
    quad = QuadrotorParams(
        mass=1.4,
        inertia=(0.01, 0.012, 0.02),
        arm_length=0.2,
        max_rotor_thrust=9.0,
        yaw_torque_coefficient=0.02,
        rotor_time_constant=0.04,
        drag_coefficient=0.03,
    )
    ves = CyberShipParams(mass=18.0, inertia_z=1.2, surge_damping=(-1.0, -2.0, -4.0), stern_thrust=(-1.0, 2.5),
                          time_constant=0.2)
    world = build_world(
        [("point-mass", pm), ("quadrotor", quad), ("vessel", ves)],
        [[0, 0, 2], [1, 0, 2], [0, 3, 0]],
        medium="sea",
        density=1000.0,
    )
    m = world.model
    assert m.body_mass[m.body("a0/base").id] == pytest.approx(1.5)
    np.testing.assert_allclose(
        m.actuator("a0/thrust_x").ctrlrange, [-40 * math.sin(math.radians(20))] * 1 + [40 * math.sin(math.radians(20))]
    )
    np.testing.assert_allclose(m.actuator("a0/thrust_z").ctrlrange, [0, 40])
    assert m.actuator("a0/thrust_y").dynprm[0] == pytest.approx(0.08)
    # drag of the point mass at density 1000 equals its coefficient
    d = world.data
    d.qvel[world.index["point-mass"].qvel[0]] = [2.0, 0.0, 0.0]
    mujoco.mj_forward(m, d)
    assert d.qfrc_passive[world.index["point-mass"].qvel[0, 0]] == pytest.approx(-0.05 * 4.0, rel=1e-6)
    b = m.body("a1/base").id
    assert m.body_mass[b] == pytest.approx(1.4)
    np.testing.assert_allclose(m.body_inertia[b], [0.01, 0.012, 0.02])
    # the rotors (compiled, not actuators): hubs, reaction torque per newton, limits, motor lag
    bank = world.rotors
    assert bank is not None
    np.testing.assert_allclose(np.linalg.norm(bank.rotor[:, :2], axis=1), 0.2)
    np.testing.assert_allclose(bank.rotor[:, 7] / bank.rotor[:, 6], [-0.02, -0.02, 0.02, 0.02])
    np.testing.assert_allclose(bank.rotor[:, 6] * bank.rotor[:, 9] ** 2, 9.0)
    np.testing.assert_allclose(bank.rotor[:, 10], 1.0 - math.exp(-world.timestep / 0.04))
    v = m.body("a2/base").id
    assert m.body_mass[v] == pytest.approx(18.0) and m.body_inertia[v, 2] == pytest.approx(1.2)
    np.testing.assert_allclose(bank.thruster[:2, 4:6], [[-1.0, 2.5]] * 2)
    np.testing.assert_allclose(bank.thruster[:, 6], 1.0 - math.exp(-world.timestep / 0.2))
    # the thrusters clip their commands and the steady surge speed is the cubic surge law's
    world.write_ctrl("vessel", np.array([[3.0, 3.0, 0.0, 0.0]]))
    world.step(int(60 / world.timestep))
    np.testing.assert_allclose(world.read_planar_state("vessel").actuator_force, [[2.5, 2.5, 0, 0]], atol=1e-9)
    assert world.read_planar_state("vessel").body_velocity[0, 0] == pytest.approx(steady_surge_speed(ves, 5.0),
                                                                                 rel=1e-4)


def test_vessel_dynamics_do_not_depend_on_the_medium() -> None:
    """The same vessel in sea water, in air (mixed fleets), with viscosity, beside a fluid-dragged point mass:
    the hull kernel owns the hydrodynamics, MuJoCo's fluid model never touches the hull."""
    finals = []
    for medium, density, viscosity in (("sea", None, None), ("air", None, None), ("sea", 1000.0, 0.05)):
        world = build_world([("vessel", None), ("point-mass", None)], [[0, 0, 0], [5, 5, 2]], medium=medium,
                            density=density, viscosity=viscosity)
        world.write_ctrl("vessel", np.array([[2.0, 1.0, 1.0, 0.4]]))
        world.step(5000)
        s = world.read_planar_state("vessel")
        finals.append(np.r_[s.position[0], s.yaw, s.body_velocity[0]])
    np.testing.assert_allclose(finals[1], finals[0], atol=1e-9)
    np.testing.assert_allclose(finals[2], finals[0], atol=1e-6)  # the fluid guard's own Stokes drag


def test_wind_and_reset() -> None:
    world = build_world([("point-mass", None)], [[0, 0, 2]])
    world.set_wind([3.0, 0.0, 0.0])
    world.step(200)
    s = world.read_rigid_state("point-mass")
    assert s.acceleration[0, 0] == pytest.approx(0.02 * 9.0, rel=0.05)  # pushed downwind
    world.reset()
    assert world.time == 0.0
    np.testing.assert_allclose(world.positions(), [[0, 0, 2]])
    np.testing.assert_allclose(world.read_rigid_state("point-mass").actuator_force, [[0, 0, 9.81]])


def test_initial_yaw_and_velocity_are_applied() -> None:
    world = build_world(
        [("quadrotor", None), ("vessel", None)],
        [[0, 0, 2], [0, 3, 0]],
        initial_velocities=[[1, 0, 0], [0.3, 0.4, 0]],
        initial_yaw=[0.7, -0.5],
        medium="sea",
    )
    q = world.read_rigid_state("quadrotor")
    rot = quat_to_rotmat(q.quat)
    assert math.atan2(rot[0, 1, 0], rot[0, 0, 0]) == pytest.approx(0.7)
    np.testing.assert_allclose(q.velocity, [[1, 0, 0]])
    v = world.read_planar_state("vessel")
    assert v.yaw[0] == pytest.approx(-0.5)
    np.testing.assert_allclose(v.velocity, [[0.3, 0.4]], atol=1e-12)


def test_bad_inputs_are_refused() -> None:
    with pytest.raises(ValueError, match="unknown vehicle kind"):
        build_world([("blimp", None)], [[0, 0, 1]])
    with pytest.raises(TypeError, match="CyberShipParams"):
        build_world([("vessel", PointMassParams())], [[0, 0, 0]])
    with pytest.raises(ValueError, match="stern_thrust"):
        build_world([("vessel", CyberShipParams(stern_thrust=(3.0, -2.0)))], [[0, 0, 0]])
    with pytest.raises(ValueError, match="unknown medium"):
        build_world([("quadrotor", None)], [[0, 0, 1]], medium="space")
