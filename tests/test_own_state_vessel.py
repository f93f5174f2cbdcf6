"""Own-state estimation on surface vessels: a planar filter (x, y) with the yaw-rate gyro.

The errors of a vessel's estimate against the simulator's truth match the filter's own covariance,
the learnt accelerometer bias is within the filter's predicted spread of the true one, no vertical
axis is estimated, and a vessel group on a perfect estimate sails as the same group on the truth
(on the numpy tracking path beside compiled groups on the truth)."""

from __future__ import annotations

import numpy as np
import pytest

import testbed
from tracking.own_state import FixParams, Imu, ImuParams, process_noise, transition
from tracking.vessel import VesselGains

SCENARIO = "vehicles/triangle-vessels-own-state"
PERFECT = {"source": "estimate", "imu": {"bias_prior": 1e-6}, "fixes": {"rate": 100, "noise": 1e-6}}


def _expected_squared_errors(T: float, every: int, ticks: int, imu: ImuParams, fixes: FixParams,
                             bias: float) -> np.ndarray:
    """E[error²] of (position, velocity) on one axis (2,), averaged over the run's ticks as the plant
    samples them (a fix at ticks 0, every, 2 every, ...; the prediction before it). The gains are
    the filter's (from its own P); the error covariance C is propagated with them from the true
    start: the filter starts on the true position and velocity, its bias estimate 0 against a
    constant true ``bias`` (no walk), so the transient follows this bias, not the prior's spread."""
    F, G = transition(T)
    Q = process_noise(T, imu)
    Q_true = imu.accel_noise**2 * np.outer(G, G)
    R = fixes.noise**2
    H = np.array([1.0, 0.0, 0.0])
    P = np.diag([R, 0.0, imu.bias_prior**2])
    C = np.diag([0.0, 0.0, bias**2])
    total = np.zeros(2)
    for k in range(ticks):
        if k:
            P = F @ P @ F.T + Q
            C = F @ C @ F.T + Q_true
        if k % every == 0:
            K = P[:, 0] / (P[0, 0] + R)
            P = P - np.outer(K, P[0, :])
            A = np.eye(3) - np.outer(K, H)
            C = A @ C @ A.T + R * np.outer(K, K)
        total += np.diag(C)[:2]
    out: np.ndarray = total / ticks
    return out


def test_vessel_imu_reads_the_horizontal_accelerometer_and_the_yaw_gyro() -> None:
    params = ImuParams(accel_bias=(0.1, -0.2, 0.7), gyro_bias=(0.5, 0.6, 0.003))
    imu = Imu(4, params, 0, np.random.default_rng(0), accel_axes=(0, 1), gyro_axes=(2,))
    a, w = imu.read(np.ones((4, 2)), np.full((4, 1), 0.2))
    np.testing.assert_allclose(a, np.tile([1.1, 0.8], (4, 1)))
    np.testing.assert_allclose(w, np.full((4, 1), 0.203))


def test_vessel_estimate_is_consistent_and_learns_the_bias() -> None:
    """No IMU delay (the one thing the filter does not model): the mean squared errors of position
    and velocity per axis over 20 s equal the filter's mean variances, and each vessel's learnt
    bias is within 4 of the filter's final standard deviations of the true one."""
    s = testbed.run(SCENARIO, overrides={"plant.own_state.imu.delay": 0.0}).summary
    own = s["own_state"]
    T, every, ticks = 0.01, 10, s["tracking"]["ticks"]  # tracking at 100 Hz, fixes at 10 Hz
    imu, fixes = ImuParams(accel_noise=0.02, accel_bias_walk=1e-3, bias_prior=0.2), FixParams(0.1, 0.02)
    var_p, var_v = sum(_expected_squared_errors(T, every, ticks, imu, fixes, b) for b in (0.05, -0.03))
    msq_p = np.mean(np.square(own["position_rms_error"]))  # the norm is over x and y: the sum of the two axes
    msq_v = np.mean(np.square(own["velocity_rms_error"]))
    assert msq_p == pytest.approx(var_p, rel=0.3)
    assert msq_v == pytest.approx(var_v, rel=0.3)
    assert np.sqrt(var_p / 2) < 0.02  # fusing the IMU beats the fixes' own 2 cm per axis
    assert own["fixes"] == ticks // every + 1
    bias = np.array(own["bias"], dtype=float)  # null (NaN) where no axis is estimated
    assert np.isnan(bias[:, 2]).all()  # a vessel has no z: no vertical bias is estimated
    np.testing.assert_allclose(np.linalg.norm(bias[:, :2] - [0.05, -0.03], axis=1), own["bias_error"])
    assert max(own["bias_error"]) < 4 * np.array(own["bias_std"]).min()
    assert max(own["bias_error"]) < 0.01  # below a fifth of the bias itself, from a prior of 0.2


@pytest.mark.parametrize(("vehicle", "tracker"),
                         [("vessel", "fully-actuated"), ("vessel-underactuated", "underactuated")])
def test_vessel_on_a_perfect_estimate_sails_as_on_the_truth(vehicle: str, tracker: str) -> None:
    """No noise, bias or delay, and a fix at every tick: the estimate stays on the hull's state,
    and the run (the estimating group on the numpy path) ends where the truth's (compiled) does.
    Both headings turn (the fully actuated hull faces its velocity), so the body velocity the
    trackers see is the estimate turned by a changing heading."""
    plant = {"vehicle": vehicle, "tracker": tracker, **({"heading": "velocity"} if vehicle == "vessel" else {})}
    base = {"sim.duration": 3.0, "world.current": [0.0, 0.0], "plant": plant}
    est = testbed.run(SCENARIO, overrides={**base, "plant": {**plant, "own_state": PERFECT}}).summary
    truth = testbed.run(SCENARIO, overrides=base).summary
    assert "own_state" not in truth
    assert max(est["own_state"]["max_position_error"]) < 1e-4
    # the IMU holds the tick's acceleration over the period while the thrusters lag: a few 1e-4 m/s
    assert max(est["own_state"]["velocity_rms_error"]) < 1e-3
    gap = np.abs(np.subtract(est["final"]["positions"], truth["final"]["positions"])).max()
    assert gap < 2e-4  # m, after 3 s of sailing at up to 0.1 m/s (a body velocity turned the wrong way: 0.5-9 mm)


def test_mixed_fleet_vessels_on_estimate_quadrotors_on_truth() -> None:
    """The own_state block names the estimating vessels only; the quadrotors (compiled, on the
    truth) and the vessels end where the all-truth fleet does."""
    vessels = {"vehicle": "vessel", "tracker": "fully-actuated", "agents": [1, 3, 5]}
    quads = {"vehicle": "quadrotor", "tracker": "geometric", "agents": [2, 4, 6], "altitude": 3.0}
    over = {"sim.duration": 1.0}
    est = testbed.run("vehicles/mixed-fleet", overrides={
        **over, "plant": [{**vessels, "own_state": {**PERFECT, "fixes": {"rate": 250, "noise": 1e-6}}}, quads]}
    ).summary
    truth = testbed.run("vehicles/mixed-fleet", overrides=over).summary
    own = est["own_state"]
    assert [x is None for x in own["position_rms_error"]] == [False, True, False, True, False, True]
    assert max(own["max_position_error"][0::2]) < 1e-4
    gap = np.abs(np.subtract(est["final"]["positions"], truth["final"]["positions"])).max()
    assert gap < 1e-4


def test_gyro_bias_turns_the_held_heading_by_the_closed_form_offset() -> None:
    """A yaw-rate gyro biased by b: at rest (true r = 0) the fully actuated tracker's yaw moment
    I (-k e - c b) + N_r b + N_|r|r |b| b (its nominal model and heading gains) must vanish, so the
    held heading settles off by e = (N_r b + N_|r|r |b| b - I c b) / (I k)."""
    b = 0.03
    own = {"source": "estimate", "imu": {"gyro_bias": [0.0, 0.0, b], "bias_prior": 1e-6},
           "fixes": {"rate": 100, "noise": 1e-6}}
    run = testbed.run(SCENARIO, overrides={"sim.duration": 10.0, "world.current": [0.0, 0.0],
                                           "plant.own_state": own})
    assert run.samples is not None
    q = run.samples.extras["quat"][-1]  # (n, 4) wxyz of a yaw: (cos psi/2, 0, 0, sin psi/2)
    yaw = 2 * np.arctan2(q[:, 3], q[:, 0])
    g = VesselGains()
    e = (g.linear_damping[2] * b + g.quadratic_damping[2] * b * b - g.inertia_z * g.damping * b) / (
        g.inertia_z * g.stiffness)
    np.testing.assert_allclose(yaw, e, rtol=0.02)  # the start heading is 0
