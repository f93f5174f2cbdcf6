"""Own-state estimation: the Kalman filter against the Riccati equation and Monte Carlo, the IMU's
delay, and the default (the truth) leaving runs unchanged."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import testbed
from tracking.own_state import FixParams, Imu, ImuParams, OwnStateFilter, process_noise, transition

T = 0.002  # s, the tracking period
IMU = ImuParams(accel_noise=0.05, accel_bias_walk=1e-3, bias_prior=0.2)
FIXES = FixParams(period=0.02, noise=0.01)
EVERY = 10  # tracking periods per fix


def _riccati_posterior(T: float, every: int, imu: ImuParams, fixes: FixParams) -> np.ndarray:
    """The steady covariance just after a fix, from the DARE of the fix-to-fix system."""
    F, _ = transition(T)
    Q = process_noise(T, imu)
    FN = np.linalg.matrix_power(F, every)
    QN = sum(np.linalg.matrix_power(F, j) @ Q @ np.linalg.matrix_power(F, j).T for j in range(every))
    H = np.array([[1.0, 0.0, 0.0]])
    prior = scipy.linalg.solve_discrete_are(FN.T, H.T, QN, np.array([[fixes.noise**2]]))
    S = float((H @ prior @ H.T)[0, 0]) + fixes.noise**2
    out: np.ndarray = prior - prior @ H.T @ H @ prior / S
    return out


def test_steady_covariance_solves_the_riccati_equation() -> None:
    f = OwnStateFilter(np.zeros((1, 3)), np.zeros((1, 3)), T, IMU, FIXES)
    for _ in range(2000):
        for _ in range(EVERY):
            f.predict(np.zeros((1, 3)))
        f.update(np.zeros((1, 3)))
    expected = _riccati_posterior(T, EVERY, IMU, FIXES)
    np.testing.assert_allclose(f.P, expected, rtol=1e-6, atol=1e-14)
    assert np.sqrt(f.P[0, 0]) < FIXES.noise  # fusing the IMU beats the fixes alone


def test_filter_errors_match_its_covariance_and_learn_the_bias() -> None:
    """Monte Carlo over 1000 agents (3000 axes): double integrators with a time-varying acceleration,
    each with its own accelerometer bias drawn from the filter's prior and walking as its model says.
    The spread of the errors in position, velocity and bias is the filter's P (the filter is
    consistent), and the bias is learnt."""
    rng = np.random.default_rng(4)
    n = 1000
    p = rng.normal(size=(n, 3))
    v = rng.normal(size=(n, 3))
    bias = rng.normal(0.0, IMU.bias_prior, (n, 3))
    f = OwnStateFilter(p.copy(), v.copy(), T, IMU, FIXES)
    steps = 3000  # 6 s
    for k in range(steps):
        if k:
            a = np.sin(0.7 * k * T + np.arange(3))[None, :] * np.ones((n, 1))
            p = p + T * v + 0.5 * T * T * a  # exact for an acceleration held over the period
            v = v + T * a
            bias = bias + rng.normal(0.0, IMU.accel_bias_walk * np.sqrt(T), (n, 3))
            f.predict(a + bias + rng.normal(0.0, IMU.accel_noise, (n, 3)))
        if k % EVERY == 0:
            f.update(p + rng.normal(0.0, FIXES.noise, (n, 3)))
    err = np.stack([f.position - p, f.velocity - v, f.bias - bias], axis=-1).reshape(-1, 3)
    emp = err.T @ err / err.shape[0]
    np.testing.assert_allclose(np.diag(emp), np.diag(f.P), rtol=0.12)
    assert np.sqrt(emp[2, 2]) < 0.05 * IMU.bias_prior  # the bias learnt to within 5% of its spread


def test_a_delayed_imu_is_fused_at_its_own_time() -> None:
    """Monte Carlo with the accelerometer 5 ticks late: the filter's state is consistent (spread =
    P) against the truth of the IMU's time t - D, and its prediction to the present removes the
    lag that ignoring the delay leaves (velocity errors several times smaller)."""
    rng = np.random.default_rng(7)
    n, k, steps = 1000, 5, 3000
    p = rng.normal(size=(n, 3))
    v = rng.normal(size=(n, 3))
    bias = rng.normal(0.0, IMU.bias_prior, (n, 3))
    fused = OwnStateFilter(p.copy(), v.copy(), T, IMU, FIXES, delay_ticks=k)
    ignored = OwnStateFilter(p.copy(), v.copy(), T, IMU, FIXES)
    past = [(p, v, bias, np.zeros((n, 3)))] * (k + 1)  # (p, v, bias, a) of the last k + 1 ticks
    for j in range(steps):
        if j:
            a = 2.0 * np.sin(3.0 * j * T + np.arange(3))[None, :] * np.ones((n, 1))
            p = p + T * v + 0.5 * T * T * a
            v = v + T * a
            bias = bias + rng.normal(0.0, IMU.accel_bias_walk * np.sqrt(T), (n, 3))
            past = [*past[1:], (p, v, bias, a)]
            _, _, b_then, a_then = past[0]
            reading = a_then + b_then + rng.normal(0.0, IMU.accel_noise, (n, 3))
            fused.predict(reading)
            ignored.predict(reading)
        if j % EVERY == 0:
            fix = p + rng.normal(0.0, FIXES.noise, (n, 3))
            fused.update(fix)
            ignored.update(fix)
    p_then, v_then, b_then, _ = past[0]
    err = np.stack([fused.x[..., 0] - p_then, fused.x[..., 1] - v_then, fused.bias - b_then], axis=-1).reshape(-1, 3)
    np.testing.assert_allclose(np.diag(err.T @ err / err.shape[0]), np.diag(fused.P), rtol=0.12)
    rms = [float(np.sqrt(np.mean((f.velocity - v) ** 2))) for f in (fused, ignored)]
    assert rms[0] < 0.3 * rms[1]


def test_imu_reads_the_value_its_delay_ago() -> None:
    imu = Imu(2, ImuParams(accel_bias=(0.1, 0.0, -0.2), delay=3 * T), 3, np.random.default_rng(0))
    readings = []
    for j in range(10):
        a, w = imu.read(np.full((2, 3), float(j)), np.full((2, 3), -float(j)))
        readings.append((a[0, 0], a[0, 2], w[1, 1]))
    got = np.array(readings)
    ages = np.maximum(np.arange(10) - 3, 0).astype(float)
    np.testing.assert_allclose(got[:, 0], ages + 0.1)
    np.testing.assert_allclose(got[:, 1], ages - 0.2)
    np.testing.assert_allclose(got[:, 2], -ages)


def test_truth_is_the_default_and_changes_nothing() -> None:
    over = {"sim.duration": 0.6}
    base = testbed.run("vehicles/tetra-point-mass-estimator", overrides=over).summary
    truth = testbed.run("vehicles/tetra-point-mass-estimator",
                        overrides={**over, "plant.own_state": {"source": "truth"}}).summary
    assert "own_state" not in base and "own_state" not in truth
    assert truth["final"] == base["final"] and truth["tracking"] == {**base["tracking"]}


def test_estimate_with_a_perfect_imu_follows_the_truth() -> None:
    """No noise, bias or delay, and fixes every tick: the estimate stays on the vehicle's state."""
    over = {"sim.duration": 0.6, "plant.own_state": {"source": "estimate", "imu": {"bias_prior": 1e-6},
                                                      "fixes": {"rate": 500, "noise": 1e-6}}}
    s = testbed.run("vehicles/tetra-point-mass-estimator", overrides=over).summary
    assert s["own_state"]["fixes"] == 301  # one per tracking tick, at steps 0, 1, ..., 300
    # the IMU holds the acceleration of the tick over the period while the thrust lags: a few 1e-5 m
    assert max(s["own_state"]["max_position_error"]) < 1e-4
    base = testbed.run("vehicles/tetra-point-mass-estimator", overrides={"sim.duration": 0.6}).summary
    assert s["final"]["max_abs_distance_error"] == pytest.approx(base["final"]["max_abs_distance_error"], rel=1e-2)


_POINT_MASSES_ESTIMATING = {"plant.own_state": {"source": "estimate",  # an IMU two tracking periods late
                                                 "imu": {"accel_bias": [0.1, 0.0, -0.1], "delay": 0.004}}}


@pytest.mark.parametrize(("scenario", "extra"), [
    ("vehicles/tetra-quadrotor-own-state", {}),
    ("vehicles/tetra-quadrotor-own-state", {"plant.tracker": "geometric-indi"}),  # reads the IMU's accelerometer
    ("vehicles/triangle-vessels-own-state", {}),
    ("vehicles/tetra-point-mass-estimator", _POINT_MASSES_ESTIMATING),
])
def test_compiled_ticks_on_the_estimate_equal_the_numpy_trackers(scenario: str, extra: dict[str, object]) -> None:
    """A group on an estimate runs its compiled tick on copies of MjData's arrays holding the
    estimate (through the IMU sensor where the kernel reads one): the numpy trackers' trajectory,
    the estimate's errors and the tracking statistics (of the true acceleration), to rounding."""
    over = {"sim.duration": 2.0, "expect": [], **extra}
    numpy_run = testbed.run(scenario, overrides={**over, "tracking.backend": "numpy"}, record=False)
    fast_run = testbed.run(scenario, overrides=over, record=False)
    assert numpy_run.samples is not None and fast_run.samples is not None
    np.testing.assert_allclose(fast_run.samples.positions, numpy_run.samples.positions, rtol=0, atol=1e-9)
    a, b = numpy_run.summary, fast_run.summary
    for key in ("position_rms_error", "bias_error"):
        np.testing.assert_allclose(b["own_state"][key], a["own_state"][key], rtol=1e-7)
    np.testing.assert_allclose(b["tracking"]["accel_rms_error"], a["tracking"]["accel_rms_error"], rtol=1e-7)
    assert b["tracking"]["ticks"] == a["tracking"]["ticks"]
