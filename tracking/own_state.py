"""Own-state estimation for trackers: an IMU and position fixes fused by a linear Kalman filter.

The IMU samples at the tracking period T. Its accelerometer reads the world-frame acceleration
``delay`` s late, plus a constant bias and white noise; its gyro reads the body angular velocity
late, plus a bias and noise. Position fixes (motion capture, GNSS-like) come every
``fix_period`` s with white noise. Per agent and per world axis the filter's state is
(position, velocity, accelerometer bias):

    p+ = p + T v + T²/2 (a_imu - b),   v+ = v + T (a_imu - b),   b+ = b (+ a random walk)

with the accelerometer noise entering as an acceleration and the fix measuring p. Every agent
and axis has the same noise, so the covariance P (3, 3) and the gain are shared and the states
(n, d, 3) advance in a few vectorised operations: no loop over agents.

The IMU's delay D = k T is modelled as flight stacks do: the filter's state is that of time t - D,
the IMU's own time, so each reading integrates over the interval it measured; a fix taken at t
waits k ticks until the filter reaches t; and the estimate handed out (``position``,
``velocity``) is that state predicted forward over D with the latest reading,
p + D v + D²/2 (a_imu - b), v + D (a_imu - b). With no delay this is the plain filter. The gyro
bias is not estimated (the gyro goes to the attitude loop as it reads). A surface vessel (no heave,
roll or pitch) uses d = 2 world axes and its yaw-rate gyro only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tracking.base import FloatArray


@dataclass(frozen=True)
class ImuParams:
    """accel_noise: std per sample and axis [m/s²]; accel_bias: (3,) world [m/s²];
    accel_bias_walk: the filter's bias random walk [m/s² per sqrt(s)]; bias_prior: the filter's
    initial bias std [m/s²]; gyro_noise [rad/s] and gyro_bias (3,) body [rad/s];
    delay: a whole number of tracking periods [s]."""

    accel_noise: float = 0.0
    accel_bias: tuple[float, float, float] = (0.0, 0.0, 0.0)
    accel_bias_walk: float = 1e-3
    bias_prior: float = 0.2
    gyro_noise: float = 0.0
    gyro_bias: tuple[float, float, float] = (0.0, 0.0, 0.0)
    delay: float = 0.0


@dataclass(frozen=True)
class FixParams:
    """period: s between position fixes (a whole number of physics steps); noise: std per axis [m]."""

    period: float = 0.02
    noise: float = 0.01


def transition(T: float) -> tuple[FloatArray, FloatArray]:
    """(F (3, 3), G (3,)) of one axis over T: x+ = F x + G a_imu, x = (p, v, b)."""
    F = np.array([[1.0, T, -0.5 * T * T], [0.0, 1.0, -T], [0.0, 0.0, 1.0]])
    G = np.array([0.5 * T * T, T, 0.0])
    return F, G


def process_noise(T: float, imu: ImuParams) -> FloatArray:
    """Q (3, 3) per step: the accelerometer's noise through G, the bias walk on b."""
    _, G = transition(T)
    Q: FloatArray = imu.accel_noise**2 * np.outer(G, G)
    Q[2, 2] += imu.accel_bias_walk**2 * T
    return Q


class OwnStateFilter:
    """The Kalman filter of n agents in d world axes (see the module docstring).

    ``predict(a_imu)`` every period T with the IMU's acceleration (n, d); ``update(fix)`` with a
    position fix (n, d) taken now. ``position``, ``velocity`` (n, d): the estimate at the present
    (the state predicted over the IMU delay, ``delay_ticks`` periods); ``bias`` (n, d) and the
    state x (n, d, 3) and its covariance P are those of the IMU's time.
    """

    def __init__(self, p0: FloatArray, v0: FloatArray, T: float, imu: ImuParams, fixes: FixParams,
                 delay_ticks: int = 0):
        n, d = p0.shape
        self.T = T
        self.x = np.zeros((n, d, 3))
        self.x[..., 0] = p0
        self.x[..., 1] = v0
        self.F, self.G = transition(T)
        self.Q = process_noise(T, imu)
        self.R = fixes.noise**2
        self.P = np.diag([fixes.noise**2, 0.0, imu.bias_prior**2])
        self.k = delay_ticks
        self._waiting: list[tuple[int, FloatArray]] = []  # (ticks waited, fix) of fixes newer than x
        self._a_last = np.zeros((n, d))  # the latest reading minus the bias: the prediction's input

    @property
    def position(self) -> FloatArray:
        if self.k == 0:
            out: FloatArray = self.x[..., 0]
            return out
        D = self.k * self.T
        return np.asarray(self.x[..., 0] + D * self.x[..., 1] + (0.5 * D * D) * self._a_last, dtype=np.float64)

    @property
    def velocity(self) -> FloatArray:
        if self.k == 0:
            out: FloatArray = self.x[..., 1]
            return out
        return np.asarray(self.x[..., 1] + (self.k * self.T) * self._a_last, dtype=np.float64)

    @property
    def bias(self) -> FloatArray:
        out: FloatArray = self.x[..., 2]
        return out

    def predict(self, a_imu: FloatArray) -> None:
        self.x = self.x @ self.F.T + a_imu[..., None] * self.G
        self.P = self.F @ self.P @ self.F.T + self.Q
        if self.k:
            self._a_last = a_imu - self.x[..., 2]
            waited = [(age + 1, fix) for age, fix in self._waiting]
            self._waiting = [(age, fix) for age, fix in waited if age < self.k]
            for age, fix in waited:  # in the order they were taken
                if age >= self.k:  # the state has reached the fix's time
                    self._fuse(fix)

    def update(self, fix: FloatArray) -> None:
        """A position fix (n, d) taken now: fused at once, or when the state reaches its time."""
        if self.k:
            self._waiting.append((0, fix))
            return
        self._fuse(fix)

    def _fuse(self, fix: FloatArray) -> None:
        S = self.P[0, 0] + self.R
        K = self.P[:, 0] / S
        self.x = self.x + (fix - self.x[..., 0])[..., None] * K
        self.P = self.P - np.outer(K, self.P[0, :])


class Imu:
    """The IMU's readings of n agents: a ring of past true values gives the delay (in ticks).

    ``read(a_true, w_true)``: world acceleration (n, len(accel_axes)) and body angular velocity
    (n, len(gyro_axes)) -> the readings. The axes pick what the vehicle's state has: all three for
    a flying vehicle, (x, y) of the accelerometer and the yaw (z) gyro for a surface vessel; the
    biases are taken on those axes.
    """

    def __init__(self, n: int, imu: ImuParams, delay_ticks: int, rng: np.random.Generator,
                 accel_axes: tuple[int, ...] = (0, 1, 2), gyro_axes: tuple[int, ...] = (0, 1, 2)):
        self.params, self.rng = imu, rng
        self.k = delay_ticks
        self._acc = np.zeros((delay_ticks + 1, n, len(accel_axes)))
        self._gyro = np.zeros((delay_ticks + 1, n, len(gyro_axes)))
        self._i = 0
        self._filled = False
        self.a_bias = np.asarray(imu.accel_bias, dtype=np.float64)[list(accel_axes)]
        self.w_bias = np.asarray(imu.gyro_bias, dtype=np.float64)[list(gyro_axes)]

    def read(self, a_true: FloatArray, w_true: FloatArray) -> tuple[FloatArray, FloatArray]:
        if not self._filled:  # before the first reading ages, the IMU reads the first value
            self._acc[:] = a_true
            self._gyro[:] = w_true
            self._filled = True
        self._acc[self._i] = a_true
        self._gyro[self._i] = w_true
        self._i = (self._i + 1) % (self.k + 1)
        a = self._acc[self._i] + self.a_bias
        w = self._gyro[self._i] + self.w_bias
        p = self.params
        if p.accel_noise > 0:
            a = a + self.rng.normal(0.0, p.accel_noise, a.shape)
        if p.gyro_noise > 0:
            w = w + self.rng.normal(0.0, p.gyro_noise, w.shape)
        return a, w
