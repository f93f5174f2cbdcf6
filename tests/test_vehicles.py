"""Vehicle plants (testbed.vehicles): the multi-rate loop, the ideal twin, tracking, sensors, wind,
fleets and their validation, MuJoCo warnings and the initial-acceleration warning.

Runs are short (``sim.duration`` overridden to a second or two); what they check is the physics
the README and the module docstring promise, not only that a run completes.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
import yaml

from testbed.api import plant_of
from testbed.api import run as run_scenario
from testbed.assemble.build import build
from testbed.assemble.built import Built
from testbed.cli.main import main
from testbed.config.catalog import find_scenario, shipped_names
from testbed.config.load import load_scenario
from testbed.errors import InputError

PM = "vehicles/tetra-point-mass-estimator"  # 4 point masses, dt 2 ms, tracking 500 Hz, guidance 100 Hz
QUAD = "vehicles/tetra-quadrotor-estimator"
FLEET = "vehicles/mixed-fleet"  # hexagon: vessels 1, 3, 5; quadrotors 2, 4, 6 at 3 m
GUST = "vehicles/gust-inversion"  # tetrahedron side 2 at rest in shape around (0, 0, 2)


def run(ref: str, tmp_path: Path, *overrides: str, out: str = "run") -> dict[str, Any]:
    outcome = run_scenario(ref, overrides=["expect=[]", *overrides], out=str(tmp_path / out), force=True,
                           record=False)
    return outcome.summary


def built(ref: str, *overrides: str) -> Built:
    path = find_scenario(ref)
    scn, _ = load_scenario(path, overrides)
    return build(scn, str(path))


def input_error(ref: str, *overrides: str) -> InputError:
    with pytest.raises(InputError) as info:
        built(ref, *overrides)
    return info.value


def centroid(summary_block: dict[str, Any]) -> np.ndarray:
    return np.mean(np.asarray(summary_block["positions"], dtype=float), axis=0)


# --- multi-rate loop ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("overrides", "field", "words"),
    [
        (["tracking.rate=300"], "tracking.rate", "not a whole number of physics steps"),  # 1.67 steps
        (["tracking.rate=1000"], "tracking.rate", "not a whole number of physics steps"),  # half a step
        (["tracking.rate=1e9"], "tracking.rate", "not a whole number of physics steps"),  # rounds to 0 steps
        (["guidance.rate=300"], "guidance.rate", "not a whole number of physics steps"),
        (["sim.dt=0.001", "tracking.rate=500", "guidance.rate=200"], "guidance.rate", "whole number of tracking"),
        (["tracking.rate=250", "guidance.rate=500"], "guidance.rate", "whole number of tracking"),  # faster
    ],
)
def test_rates_must_be_whole_numbers_of_steps(overrides: list[str], field: str, words: str,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    err = input_error(PM, *overrides)
    assert err.field == field
    assert words in err.message
    assert err.file == "--set" and err.line is None  # the value came from --set, not from a line of the file
    args = ["validate", PM]
    for o in overrides:
        args += ["--set", o]
    assert main(args) == 2
    assert field in capsys.readouterr().err


@pytest.mark.parametrize(
    ("overrides", "k_track", "k_guid", "ticks"),
    [
        (["sim.duration=1"], 1, 5, 1 * 500 + 1),
        (["sim.duration=1.2", "sim.dt=0.001", "tracking.rate=250", "guidance.rate=50"], 4, 20, 1.2 * 250 + 1),
        (["sim.duration=0.5", "tracking.rate=100", "guidance.rate=25"], 5, 20, 0.5 * 100 + 1),
    ],
)
def test_tracking_ticks_are_duration_times_rate_plus_one(overrides: list[str], k_track: int, k_guid: int,
                                                          ticks: float, tmp_path: Path) -> None:
    s = run(PM, tmp_path, *overrides)
    assert s["status"] == "completed"
    assert s["tracking"]["tracking_steps"] == k_track
    assert s["tracking"]["guidance_steps"] == k_guid
    assert s["tracking"]["ticks"] == round(ticks)  # t = 0 and every tracking period up to the end


@pytest.mark.parametrize("backend", ["auto", "numpy"])
def test_zero_order_hold_between_guidance_and_tracking_ticks(backend: str) -> None:
    """Guidance at 10 Hz, tracking at 250 Hz, physics at 500 Hz, advanced one physics step at a time."""
    b = built(PM, "sim.duration=1", "guidance.rate=10", "tracking.rate=250", f"tracking.backend={backend}")
    plant = plant_of(b)
    assert (plant.k_track, plant.k_guid) == (2, 50)
    law = b.law
    desired, tracked = [plant.extras()["accel_desired"].copy()], [plant.extras()["accel_tracked"].copy()]
    for k in range(1, 201):
        s_before = plant.s.copy()
        plant.advance_to(k)
        desired.append(plant.extras()["accel_desired"].copy())
        tracked.append(plant.extras()["accel_tracked"].copy())
        if k % plant.k_guid == 0:
            # the new command is the law at the state measured at this tick, with the estimators
            # before this tick's forward-Euler update
            p, v, s = plant.state()
            u, ds = law.rates(p, v, s_before)
            np.testing.assert_allclose(desired[-1], u, rtol=0, atol=1e-12)
            np.testing.assert_allclose(s, s_before + plant.k_guid * plant.dt * ds, rtol=0, atol=1e-14)
        else:
            np.testing.assert_array_equal(plant.s, s_before)  # estimators move at guidance ticks only
        if k % plant.k_track == 0:  # the tracked acceleration is what the vehicles measured at this tick
            np.testing.assert_array_equal(tracked[-1], plant.world.read_state("point-mass").acceleration)
    desired_changes = [k for k in range(1, 201) if not np.array_equal(desired[k], desired[k - 1])]
    tracked_changes = [k for k in range(1, 201) if not np.array_equal(tracked[k], tracked[k - 1])]
    assert desired_changes == [50, 100, 150, 200]  # piecewise constant between guidance ticks
    assert tracked_changes == list(range(2, 201, 2))  # measured at every tracking tick, held between


def test_guidance_measures_through_the_noisy_sensors() -> None:
    """At a guidance tick the law sees p + N(0, position_noise²), v + N(0, velocity_noise²), drawn
    from the run's generator; the physics and the twin see no noise."""
    b = built(PM, "sim.duration=1", "sensors.position_noise=0.05", "sensors.velocity_noise=0.02")
    plant = plant_of(b)
    for tick in (1, 2, 3):
        rng = copy.deepcopy(plant.noise_rng)
        s_before = plant.s.copy()
        plant.advance_to(tick * plant.k_guid)
        p, v, _ = plant.state()
        p_meas = p + rng.normal(0.0, 0.05, p.shape)
        v_meas = v + rng.normal(0.0, 0.02, v.shape)
        u, _ = b.law.rates(p_meas, v_meas, s_before)
        np.testing.assert_allclose(plant.extras()["accel_desired"], u, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(p, plant.world.positions())  # the truth is not noisy
        assert np.abs(u - b.law.rates(p, v, s_before)[0]).max() > 1e-3  # and the noise mattered


# --- the ideal twin ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("ref", "extra", "twin_dt"),
    [
        (PM, [], []),
        (PM, ["sensors.range_bias=[0.02, -0.01, 0.0, 0.01]", "sensors.position_noise=0.01"], []),
        ("vehicles/tetra-quadrotor-motion", [], []),
        # physics at 1 ms, tracking at 500 Hz: the twin steps once per tracking period (2 ms)
        (PM, ["sim.dt=0.001", "tracking.rate=500", "guidance.rate=100"], ["sim.dt=0.002"]),
    ],
)
def test_ideal_twin_is_the_ideal_plant(ref: str, extra: list[str], twin_dt: list[str], tmp_path: Path) -> None:
    """The twin (exact double integrators, same law, no sensor noise, one RK4 step per tracking
    period) ends where ``plant: ideal`` at that step does."""
    vehicles = run(ref, tmp_path, "sim.duration=1.5", *extra, out="vehicles")
    ideal = run(ref, tmp_path, "sim.duration=1.5", "plant=ideal", "sim.integrator=rk4", *extra, *twin_dt, out="ideal")
    assert ideal["plant"] == "ideal" and vehicles["plant"] != "ideal"
    twin, final = vehicles["ideal"], ideal["final"]
    assert twin["time"] == final["time"] == pytest.approx(1.5)
    for key in ("positions", "velocities"):
        np.testing.assert_allclose(twin[key], final[key], rtol=0, atol=1e-9)
    if final["mu_hat"] is not None:
        np.testing.assert_allclose(twin["mu_hat"], final["mu_hat"], rtol=0, atol=1e-9)
    # and the vehicles themselves did not follow exactly (else the comparison would say nothing)
    assert np.abs(np.asarray(vehicles["final"]["positions"]) - twin["positions"]).max() > 1e-5


# --- tracking: a second-order law is an acceleration a vehicle can follow ------------------------


def test_point_masses_follow_their_twin_and_the_gap_grows_with_the_lag(tmp_path: Path) -> None:
    gaps = {}
    for tau in (0.002, 0.01, 0.05, 0.2):
        s = run(PM, tmp_path, "sim.duration=1.5", "guidance.rate=500",
                f"plant.params={{time_constant: {tau}, drag_coefficient: 0}}", out=f"tau{tau}")
        assert s["status"] == "completed"
        gaps[tau] = s["tracking"]["max_gap_to_ideal"]
    assert gaps[0.002] < 1e-3  # m: a vehicle with a fast thrust response is the double integrator
    assert gaps[0.002] < gaps[0.01] < gaps[0.05] < gaps[0.2]
    assert gaps[0.2] > 20 * gaps[0.002]


def test_gap_to_ideal_is_the_largest_over_the_run() -> None:
    """INDI through a short gust (0.2 s to 0.7 s): the vehicles fall behind their twin while it
    blows and catch up after; the summary keeps the peak, not the last gap."""
    b = built("vehicles/gust-indi", "sim.duration=3", "wind.gusts=[{start: 0.2, duration: 0.5, velocity: [6, 0, 0]}]")
    plant = plant_of(b)
    times, gaps = [], []
    for k in range(10, 1501, 10):
        plant.advance_to(k)
        times.append(k * plant.dt)
        gaps.append(float(plant.extras()["gap"].max()))
    times_a, gaps_a = np.array(times), np.array(gaps)
    peak = int(np.argmax(gaps_a))
    assert plant.max_gap == max(gaps)
    assert plant.summary()["tracking"]["max_gap_to_ideal"] == max(gaps)
    assert 0.2 < times_a[peak] < 1.2  # the gust, not the start
    assert gaps_a[times_a < 0.2].max() < 0.2 * gaps_a[peak]
    assert gaps_a[-1] < 0.5 * gaps_a[peak]
    assert gaps_a[peak] < 0.05  # m: INDI cancels most of it


# --- sensors -----------------------------------------------------------------------------------


def bias_scenario(tmp_path: Path, law: str) -> str:
    data = {
        "name": f"range-bias-{law}",
        "dimension": 3,
        "formation": {"shape": {"tetrahedron": {"side": 2.0}}},
        "guidance": {"law": law, "c1": 2.0, "c2": 0.5},
        "initial": {"positions": {"around_shape": {"sigma": 0.2, "offset": [0, 0, 2]}}, "seed": 0},
        "sensors": {"range_bias": [0.05, -0.03, 0.02, 0.0]},
        "plant": "ideal",
        "sim": {"duration": 60.0, "dt": 0.01},
        "record": {"every": 200},
    }
    path = tmp_path / f"{law}.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def test_range_bias_drifts_the_gradient_law_and_the_estimator_removes_it(tmp_path: Path) -> None:
    """Agents that disagree about distances (a range bias each) are a mismatched formation: the
    gradient law settles into a steady rigid motion; the estimators of Theorem est learn the
    disagreement and the formation stops, with every head at its own measured distance."""
    b = np.array([0.05, -0.03, 0.02, 0.0])
    grad = run(bias_scenario(tmp_path, "gradient"), tmp_path, out="gradient")["final"]
    assert min(grad["speeds"]) > 0.02  # m/s: moving for ever
    assert grad["steady"]["speed_change"] < 1e-6 and grad["steady"]["squared_error_change"] < 1e-6
    assert grad["rigid_motion_residual"] < 1e-6 * max(grad["speeds"])  # as a rigid body
    assert grad["max_abs_distance_error"] > 0.01

    est_summary = run(bias_scenario(tmp_path, "estimator-velocity"), tmp_path, out="estimator")
    est = est_summary["final"]
    assert est["max_speed"] < 1e-5
    tails = np.array([t for t, _ in est_summary["edges"]]) - 1
    heads = np.array([h for _, h in est_summary["edges"]]) - 1
    # the head measures ||z|| + b_head = d; the tail's estimate absorbs what it sees on top
    np.testing.assert_allclose(est["distance_errors"], -b[heads], atol=1e-6)
    d = 2.0
    np.testing.assert_allclose(est["mu_hat"], (d + b[tails] - b[heads]) ** 2 - d**2, atol=1e-6)


def test_position_noise_is_seeded(tmp_path: Path) -> None:
    """Noise changes the run; the same seed repeats it exactly, another seed gives another run.
    The initial state is the exact shape (sigma 0), so the seed reaches only the sensors."""
    base = ["sim.duration=1", "initial.positions.around_shape.sigma=0"]
    noisy = [*base, "sensors.position_noise=0.01"]
    clean = run(PM, tmp_path, *base, out="clean")
    first = run(PM, tmp_path, *noisy, out="first")
    again = run(PM, tmp_path, *noisy, out="again")
    other = run(PM, tmp_path, *noisy, "initial.seed=7", out="other")

    def pos(s: dict[str, Any]) -> np.ndarray:
        return np.asarray(s["final"]["positions"])

    assert np.abs(pos(first) - pos(clean)).max() > 1e-4
    np.testing.assert_array_equal(pos(first), pos(again))
    np.testing.assert_array_equal(first["tracking"]["accel_rms_error"], again["tracking"]["accel_rms_error"])
    assert np.abs(pos(first) - pos(other)).max() > 1e-4
    # the twin measures exactly: neither noise nor its seed reaches it
    np.testing.assert_array_equal(clean["ideal"]["positions"], other["ideal"]["positions"])


# --- wind --------------------------------------------------------------------------------------


def test_steady_wind_pushes_inversion_downwind_and_indi_holds(tmp_path: Path) -> None:
    """A formation at rest in shape under a steady 5 m/s wind for 3 s. Inversion compensates only
    the drag of still air; INDI measures the acceleration and cancels the unknown force."""
    wind = np.array([4.0, -3.0, 0.0])
    start = np.array([0.0, 0.0, 2.0])
    moved = {}
    for tracker in ("inversion", "indi"):
        s = run(GUST, tmp_path, "sim.duration=3", "wind.gusts=[]", f"wind.velocity={wind.tolist()}",
                f"plant.tracker={tracker}", out=tracker)
        assert s["status"] == "completed"
        np.testing.assert_allclose(centroid(s["ideal"]), start, atol=1e-9)  # the twin feels no wind
        moved[tracker] = centroid(s["final"]) - start
    drift = moved["inversion"]
    unit = wind / np.linalg.norm(wind)
    assert drift @ unit > 0.3  # m downwind
    assert np.linalg.norm(drift - (drift @ unit) * unit) < 0.1 * (drift @ unit)  # along the wind
    assert np.linalg.norm(moved["indi"]) < 0.05
    assert np.linalg.norm(moved["indi"]) < 0.1 * (drift @ unit)


# --- fleets and their validation ----------------------------------------------------------------

FLEET_OK = "{vehicle: vessel, tracker: fully-actuated, agents: [1, 3, 5]}"


@pytest.mark.parametrize(
    ("plant", "field", "words"),
    [
        (f"[{FLEET_OK}, {{vehicle: quadrotor, agents: [2, 4], altitude: 3}}]", "plant", "agent 6 is on no vehicle"),
        (f"[{FLEET_OK}, {{vehicle: quadrotor, agents: [2, 4, 6, 3]}}]", "plant[1].agents",
         "agent 3 is already in plant group 1"),
        (f"[{FLEET_OK}, {{vehicle: quadrotor, agents: [2, 4, 6, 7]}}]", "plant[1].agents", "agent 7 does not exist"),
        (f"[{FLEET_OK}, {{vehicle: quadrotor, agents: [2, 4, 6]}}, {{vehicle: vessel, agents: []}}]",
         "plant[2].agents", "at least one agent"),
        (f"[{FLEET_OK}, {{vehicle: quadrotor}}]", "plant[1].agents", "each group lists its agents"),
        ("[{vehicle: vessel, agents: [1, 3, 5], altitude: 2}, {vehicle: quadrotor, agents: [2, 4, 6]}]",
         "plant[0].altitude", "flying vehicles"),
        (f"[{FLEET_OK}, {{vehicle: quadrotor, agents: [2, 4, 6], params: {{mas: 2}}}}]", "plant[1].params.mas",
         "did you mean 'mass'"),
        (f"[{FLEET_OK}, {{vehicle: quadrotor, agents: [2, 4, 6], params: {{inertai: [0.01, 0.01, 0.02]}}}}]",
         "plant[1].params.inertai", "did you mean 'inertia'"),
        ("[{vehicle: vessel, tracker: geometric, agents: [1, 3, 5]}, {vehicle: quadrotor, agents: [2, 4, 6]}]",
         "plant[0].tracker", "does not drive a vessel"),
        (f"[{FLEET_OK}, {{vehicle: quadrotor, agents: [2, 4, 6], params: {{mass: -1}}}}]", "plant[1].params.mass",
         "greater than 0"),
    ],
)
def test_fleet_groups_are_checked(plant: str, field: str, words: str) -> None:
    err = input_error(FLEET, f"plant={plant}")
    assert err.field == field
    assert words in err.message


@pytest.mark.parametrize(
    ("overrides", "field", "words"),
    [
        (["plant={vehicle: vessel}"], "plant.vehicle", "dimension 2"),
        (["plant=[{vehicle: point-mass, agents: [1, 2]}, {vehicle: vessel, agents: [3, 4]}]"], "plant[1].vehicle",
         "dimension 2"),
        (["plant.altitude=3"], "plant.altitude", "planar"),
        (["plant.params={mas: 2}"], "plant.params.mas", "did you mean 'mass'"),
        (["plant.params={time_constant: [1, 2]}"], "plant.params.time_constant", "valid number"),
        (["plant.tracker=geometric"], "plant.tracker", "inversion, indi"),
        (["plant={vehicle: quadrotor, tracker: indi}"], "plant.tracker", "geometric, geometric-indi"),
        (["plant={vehicle: quadrotor, gains: {max_tlt: 0.3}}"], "plant.gains.max_tlt", "did you mean 'max_tilt'"),
    ],
)
def test_vehicles_are_checked_against_the_scenario(overrides: list[str], field: str, words: str) -> None:
    err = input_error(PM, *overrides)
    assert err.field == field
    assert words in err.message


def test_fleet_errors_exit_2_from_validate(capsys: pytest.CaptureFixture[str]) -> None:
    plant = f"plant=[{FLEET_OK}, {{vehicle: quadrotor, agents: [2, 4, 6], params: {{mas: 2}}}}]"
    assert main(["validate", FLEET, "--set", plant]) == 2
    err = capsys.readouterr().err
    assert "plant[1].params.mas" in err and "did you mean 'mass'" in err and "Traceback" not in err


def test_mixed_fleet_flyers_hold_altitude_and_vessels_stay_on_the_water() -> None:
    b = built(FLEET, "sim.duration=3")
    plant = plant_of(b)
    world = plant.world
    flyers, vessels = world.agents("quadrotor"), world.agents("vessel")
    assert flyers.tolist() == [1, 3, 5] and vessels.tolist() == [0, 2, 4]
    np.testing.assert_allclose(world.positions()[flyers, 2], 3.0)  # they start at their altitude
    np.testing.assert_allclose(world.positions()[:, :2], b.p0)
    ix = world.index["quadrotor"]
    world.data.qpos[ix.qpos[:, 2]] -= 0.2  # start the quadrotors 20 cm low
    mujoco.mj_forward(world.model, world.data)
    xy0 = world.positions()[:, :2].copy()
    plant.advance_to(round(3 / plant.dt))
    p = world.positions()
    np.testing.assert_allclose(p[flyers, 2], 3.0, atol=0.03)  # back at the held altitude
    np.testing.assert_array_equal(p[vessels, 2], 0.0)
    np.testing.assert_array_equal(plant.state()[0], p[:, :2])  # the guidance sees the plane
    assert np.linalg.norm(p[:, :2] - xy0, axis=1).min() > 1e-3  # everyone moved in the plane
    assert all(v == 0 for v in world.warnings().values())
    assert plant.summary()["vehicles"] == [
        {"vehicle": "vessel", "tracker": "fully-actuated", "agents": [1, 3, 5]},
        {"vehicle": "quadrotor", "tracker": "geometric", "agents": [2, 4, 6]},
    ]


# --- MuJoCo warnings and the initial-acceleration warning ---------------------------------------

VEHICLE_SCENARIOS = [name for name in shipped_names() if load_scenario(find_scenario(name))[0].plant != "ideal"]


def test_shipped_vehicle_scenarios_run_without_mujoco_warnings(tmp_path: Path) -> None:
    assert len([name for name in VEHICLE_SCENARIOS if name.startswith("vehicles/")]) >= 10
    names = {w for w in mujoco.mjtWarning.__members__ if w != "mjNWARNING"}
    for name in VEHICLE_SCENARIOS:
        s = run(name, tmp_path, "sim.duration=0.3", out=name.replace("/", "-"))
        assert s["status"] == "completed", name
        assert set(s["mujoco_warnings"]) == names, name
        assert all(v == 0 for v in s["mujoco_warnings"].values()), (name, s["mujoco_warnings"])


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_a_mujoco_warning_is_counted_in_the_summary(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A velocity beyond MuJoCo's limit (1e10) makes it warn (and reset): the summary reports it."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT into the working directory
    s = run(PM, tmp_path, "sim.duration=0.004", "sim.max_speed=1e30",
            "initial.velocities=[[2.0e10, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]]")
    assert s["mujoco_warnings"]["mjWARN_BADQVEL"] >= 1
    assert sum(s["mujoco_warnings"].values()) == s["mujoco_warnings"]["mjWARN_BADQVEL"]
    # MuJoCo reset the state: the physics can no longer be trusted, so the run stops as diverged
    assert s["status"] == "diverged" and "mjWARN_BADQVEL" in s["failure"]["reason"]


def test_initial_acceleration_warning_names_the_agent_and_the_limit() -> None:
    assert not [w for w in built(PM).analysis["warnings"] if "initial" in w]  # a gentle start: none
    b = built(PM, "guidance.c2=200", "initial.positions.around_shape.sigma=0.5", "plant.params={max_tilt: 0.4}")
    u0, _ = b.law.rates(b.p0, b.v0, b.law.initial_state())
    h = np.linalg.norm(u0[:, :2], axis=1)
    worst = int(np.argmax(h)) + 1
    limit = 9.81 * math.tan(0.4)
    assert h.max() > limit
    horizontal = [w for w in b.analysis["warnings"] if "initial desired acceleration" in w]
    assert horizontal == [f"agent {worst}: the initial desired acceleration {h.max():.3g} m/s² exceeds what a "
                          f"point-mass sustains ({limit:.3g} m/s²); lower c1/c2 or start closer to the shape"]
    climb = [w for w in b.analysis["warnings"] if "climb" in w]
    if u0[:, 2].max() > 30.0 - 9.81:  # max_thrust / mass - g
        assert climb == [f"agent {int(np.argmax(u0[:, 2])) + 1}: initial desired climb {u0[:, 2].max():.3g} m/s² "
                         f"exceeds {30.0 - 9.81:.3g} m/s²"]
    else:
        assert climb == []


def test_quadrotor_initial_warning_uses_the_trackers_limits() -> None:
    """The tilt and collective limits of the configured gains, not the defaults."""
    b = built(QUAD, "guidance.c2=50", "plant.gains={max_tilt: 0.2, max_collective_fraction: 0.5}")
    u0, _ = b.law.rates(b.p0, b.v0, b.law.initial_state())
    h = np.linalg.norm(u0[:, :2], axis=1)
    tilt_limit = 9.81 * math.tan(0.2)
    climb_limit = 0.5 * 4 * 7.5 / 1.0 - 9.81
    assert h.max() > tilt_limit and u0[:, 2].max() > climb_limit
    warnings = b.analysis["warnings"]
    assert any(w.startswith(f"agent {int(np.argmax(h)) + 1}: ") and f"({tilt_limit:.3g} m/s²)" in w
               and "quadrotor" in w for w in warnings), warnings
    assert any(w.startswith(f"agent {int(np.argmax(u0[:, 2])) + 1}: initial desired climb")
               and w.endswith(f"exceeds {climb_limit:.3g} m/s²") for w in warnings), warnings
