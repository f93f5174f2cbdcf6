"""What a compiled tick reads when its group's trackers use an estimated own state.

The compiled ticks (testbed.plants.vehicles.ticks, multirotor_ticks, vessel_ticks) read the state
straight from MjData's arrays. For a group on an estimate they get copies of those arrays in which
the group's entries hold the estimate instead, written through the same addresses the vehicle
kind's ``read_state`` reads (the exact inverse of it), so the kernel sees what the numpy trackers
see from ``GroupEstimator.estimate``. Outputs (ctrl, actuator forces) stay MjData's own. A tick that
reads an IMU sensor's accelerometer (a multirotor model with one) is not given an estimate: such a
group runs on the numpy trackers.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from testbed.plants.vehicles.multirotor_ticks import MultirotorTick
from testbed.plants.vehicles.ticks import AltitudeTick, FastTracker
from testbed.plants.vehicles.vessel_ticks import VesselTick
from testbed.vehicles.base import KindIndex
from tracking.base import PlanarState, RigidBodyState


class EstimatedData:
    """MjData's qpos, qvel and qacc with one group's agents replaced by their estimate
    (``fill``); ``actuator_force`` and ``ctrl`` are MjData's. ``rows`` (k,): the group's rows of
    its kind, in the estimate's order."""

    def __init__(self, data: Any, index: KindIndex, rows: np.ndarray):
        self._data = data
        self.qpos = data.qpos.copy()
        self.qvel = data.qvel.copy()
        self.qacc = data.qacc.copy()
        self.sensordata = data.sensordata  # no estimate goes through a sensor (see the module docstring)
        self.actuator_force = data.actuator_force
        self.ctrl = data.ctrl
        self._qpos = index.qpos[rows]
        self._qvel = index.qvel[rows]
        self._base = index.base[rows]
        self._free = index.qpos.shape[1] == 7  # a free joint holds the world position itself

    def fill(self, est: RigidBodyState | PlanarState) -> None:
        """This tick's arrays: MjData's, the group's entries from ``est`` (k agents)."""
        d = self._data
        np.copyto(self.qpos, d.qpos)
        np.copyto(self.qvel, d.qvel)
        np.copyto(self.qacc, d.qacc)
        iq, iv = self._qpos, self._qvel
        if isinstance(est, PlanarState):  # x, y slides and a yaw hinge; body velocity back to the world
            c, s = np.cos(est.yaw), np.sin(est.yaw)
            u, w = est.body_velocity[:, 0], est.body_velocity[:, 1]
            self.qpos[iq[:, :2]] = est.position - self._base[:, :2]
            self.qvel[iv[:, 0]] = c * u - s * w
            self.qvel[iv[:, 1]] = s * u + c * w
            self.qvel[iv[:, 2]] = est.body_velocity[:, 2]
            self.qacc[iv[:, :2]] = est.acceleration
            return
        self.qpos[iq[:, :3]] = est.position if self._free else est.position - self._base
        self.qvel[iv[:, :3]] = est.velocity
        if iv.shape[1] >= 6:
            self.qvel[iv[:, 3:6]] = est.angular_velocity
        self.qacc[iv[:, :3]] = est.acceleration


def reads_imu(ft: FastTracker | MultirotorTick | VesselTick | AltitudeTick) -> bool:
    """Whether a compiled tick reads an IMU sensor's accelerometer (then it takes no estimate)."""
    inner = ft.inner if isinstance(ft, AltitudeTick) else ft
    return isinstance(inner, (FastTracker, MultirotorTick)) and inner.sens_acc.shape[1] > 0
