"""A vehicle group's own-state estimate: the state its trackers see when ``own_state.source`` is
``estimate`` (tracking.own_state), and how far it is from the truth (the summary's ``own_state``).

Runs in numpy, once per tracking tick for the whole group (vectorised over its agents); a compiled
tracker tick reads its result through
:class:`testbed.plants.vehicles.estimated_data.EstimatedData`. A fix is taken at the first tracking
tick at or after its time. A flying vehicle's filter runs on the three world axes (RigidBodyState);
a surface vessel's (PlanarState) on x and y only, with the yaw-rate gyro: the hull has no heave, so
there is no z to estimate and no z fix.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from tracking.base import FloatArray, PlanarState, RigidBodyState
from tracking.own_state import FixParams, Imu, ImuParams, OwnStateFilter


@dataclass(frozen=True)
class OwnStateConfig:
    """A group's checked own-state settings: IMU and fixes, the fix period and IMU delay in steps."""

    imu: ImuParams
    fixes: FixParams
    fix_steps: int  # physics steps between fixes
    delay_ticks: int  # tracking periods of IMU latency


class GroupEstimator:
    """The filter of one group's agents, fed by their IMU and fixes at every tracking tick."""

    def __init__(self, config: OwnStateConfig, state: RigidBodyState | PlanarState, period: float,
                 rng: np.random.Generator):
        self.config = config
        n = state.n
        planar = isinstance(state, PlanarState)  # a vessel: x, y and the yaw-rate gyro
        axes = (0, 1) if planar else (0, 1, 2)
        self.imu = Imu(n, config.imu, config.delay_ticks, rng, axes, (2,) if planar else (0, 1, 2))
        self.filter = OwnStateFilter(state.position, state.velocity, period, config.imu, config.fixes,
                                     config.delay_ticks)
        self.rng = rng
        self._last_fix = -1
        self._sq_p = np.zeros(n)
        self._sq_v = np.zeros(n)
        self._max_p = np.zeros(n)
        self._ticks = 0
        self.fixes = 0
        self._true_bias = np.asarray(config.imu.accel_bias, dtype=np.float64)[list(axes)]

    def estimate(self, st: RigidBodyState | PlanarState, steps: int) -> RigidBodyState | PlanarState:
        """The state the trackers see at physics step ``steps`` (the true state ``st``, of the kind
        the estimator was made for). A vessel's estimate: position and world velocity from the
        filter (the body velocity is the estimate turned by the true heading), the yaw rate from
        the gyro."""
        if isinstance(st, PlanarState):
            a_imu, w_imu = self.imu.read(st.acceleration, st.body_velocity[:, 2:])
        else:
            a_imu, w_imu = self.imu.read(st.acceleration, st.angular_velocity)
        f = self.filter
        if self._ticks:
            f.predict(a_imu)
        due = steps // self.config.fix_steps
        if due != self._last_fix:
            self._last_fix = due
            fix = st.position + self.rng.normal(0.0, self.config.fixes.noise, st.position.shape)
            f.update(fix)
            self.fixes += 1
        dp = f.position - st.position
        dv = f.velocity - st.velocity
        ep = np.einsum("ij,ij->i", dp, dp)
        self._sq_p += ep
        self._sq_v += np.einsum("ij,ij->i", dv, dv)
        self._max_p = np.maximum(self._max_p, np.sqrt(ep))
        self._ticks += 1
        if isinstance(st, PlanarState):
            c, s = np.cos(st.yaw), np.sin(st.yaw)
            vx, vy = f.velocity[:, 0], f.velocity[:, 1]
            body = np.stack([c * vx + s * vy, -s * vx + c * vy, w_imu[:, 0]], axis=1)
            return dataclasses.replace(st, position=f.position.copy(), body_velocity=body,
                                       acceleration=a_imu - f.bias)
        return dataclasses.replace(st, position=f.position.copy(), velocity=f.velocity.copy(),
                                   acceleration=a_imu - f.bias, angular_velocity=w_imu)

    def summary(self) -> dict[str, Any]:
        """Per agent (n,) errors and final standard deviations (the same for the group's agents), the
        (n, 3) bias (a vessel's z, not estimated, is NaN), and the group's fix count."""
        ticks = max(self._ticks, 1)
        n = self._sq_p.shape[0]
        bias_err: FloatArray = np.linalg.norm(self.filter.bias - self._true_bias, axis=1)
        bias = np.full((n, 3), np.nan)
        bias[:, :self.filter.bias.shape[1]] = self.filter.bias
        return {"position_rms_error": np.sqrt(self._sq_p / ticks), "velocity_rms_error": np.sqrt(self._sq_v / ticks),
                "max_position_error": self._max_p, "bias": bias, "bias_error": bias_err,
                "fixes": self.fixes, "position_std": np.full(n, np.sqrt(self.filter.P[0, 0])),
                "bias_std": np.full(n, np.sqrt(self.filter.P[2, 2]))}
