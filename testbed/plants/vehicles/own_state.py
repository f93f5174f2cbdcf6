"""A vehicle group's own-state estimate: the state its trackers see when ``own_state.source`` is
``estimate`` (tracking.own_state), and how far it is from the truth (the summary's ``own_state``).

Runs on the numpy tracking path, once per tracking tick for the whole group (vectorised over its
agents). A fix is taken at the first tracking tick at or after its time.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from tracking.base import FloatArray, RigidBodyState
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

    def __init__(self, config: OwnStateConfig, state: RigidBodyState, period: float, rng: np.random.Generator):
        self.config = config
        n = state.n
        self.imu = Imu(n, config.imu, config.delay_ticks, rng)
        self.filter = OwnStateFilter(state.position, state.velocity, period, config.imu, config.fixes)
        self.rng = rng
        self._last_fix = -1
        self._sq_p = np.zeros(n)
        self._sq_v = np.zeros(n)
        self._max_p = np.zeros(n)
        self._ticks = 0
        self.fixes = 0
        self._true_bias = np.asarray(config.imu.accel_bias, dtype=np.float64)

    def estimate(self, st: RigidBodyState, steps: int) -> RigidBodyState:
        """The state the trackers see at physics step ``steps`` (the true state ``st``)."""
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
        return dataclasses.replace(st, position=f.position.copy(), velocity=f.velocity.copy(),
                                   acceleration=a_imu - f.bias, angular_velocity=w_imu)

    def summary(self) -> dict[str, Any]:
        ticks = max(self._ticks, 1)
        bias_err: FloatArray = np.linalg.norm(self.filter.bias - self._true_bias, axis=1)
        return {"position_rms_error": np.sqrt(self._sq_p / ticks), "velocity_rms_error": np.sqrt(self._sq_v / ticks),
                "max_position_error": self._max_p, "bias": self.filter.bias, "bias_error": bias_err,
                "fixes": self.fixes, "position_std": float(np.sqrt(self.filter.P[0, 0])),
                "bias_std": float(np.sqrt(self.filter.P[2, 2]))}
