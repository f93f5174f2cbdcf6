"""What the tracking controllers exchange: vehicle states, outputs, the ``Tracker`` protocol.

All arrays are stacked over the agents of one vehicle kind (leading axis n). Units are SI
(m, s, kg, N); the world frame has z up; quaternions are wxyz, world-from-body.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, TypeVar

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

GRAVITY = 9.81  # m/s^2, MuJoCo's default |gravity|


@dataclass(frozen=True)
class RigidBodyState:
    """Measured state of n flying vehicles (point masses or rigid bodies).

    position: (n, 3) world, m. velocity: (n, 3) world, m/s.
    quat: (n, 4) wxyz, world-from-body (identity for point masses).
    angular_velocity: (n, 3) body frame, rad/s (zero for point masses).
    acceleration: (n, 3) world, m/s^2, measured (accelerometer a = R f + g, or qacc).
    actuator_force: (n, nu) measured actuator outputs, N (thrusts after the actuator lag).
    angular_acceleration: (n, 3) body frame, rad/s^2, measured, or None if not available.
    """

    position: FloatArray
    velocity: FloatArray
    quat: FloatArray
    angular_velocity: FloatArray
    acceleration: FloatArray
    actuator_force: FloatArray
    angular_acceleration: FloatArray | None = None

    @property
    def n(self) -> int:
        """Number of agents."""
        return int(self.position.shape[0])


@dataclass(frozen=True)
class PlanarState:
    """Measured state of n surface vessels moving in the world xy plane.

    position: (n, 2) world, m. yaw: (n,) heading of body x from world x, rad.
    body_velocity: (n, 3) [u, v, r]: surge, sway (m/s, body frame) and yaw rate (rad/s).
    acceleration: (n, 2) world, m/s^2, measured.
    actuator_force: (n, nu) measured thrust outputs, N and N m.
    """

    position: FloatArray
    yaw: FloatArray
    body_velocity: FloatArray
    acceleration: FloatArray
    actuator_force: FloatArray

    @property
    def n(self) -> int:
        """Number of agents."""
        return int(self.position.shape[0])

    @property
    def velocity(self) -> FloatArray:
        """World-frame velocity (n, 2), m/s."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        u, v = self.body_velocity[:, 0], self.body_velocity[:, 1]
        return np.stack([c * u - s * v, s * u + c * v], axis=1)


@dataclass(frozen=True)
class TrackerOutput:
    """Actuator commands for n agents.

    ctrl: (n, nu) actuator controls in the vehicle's actuator order (N, N m).
    saturated: (n,) True where a limit (thrust, tilt, rotor, moment) was hit at this tick.
    """

    ctrl: FloatArray
    saturated: BoolArray


State = RigidBodyState | PlanarState
StateT_contra = TypeVar("StateT_contra", bound=RigidBodyState | PlanarState, contravariant=True)


class Tracker(Protocol[StateT_contra]):
    """A vectorised tracking controller for all agents of one vehicle kind."""

    @property
    def nu(self) -> int:
        """Actuators per agent (columns of ``ctrl``)."""
        ...

    @property
    def dim(self) -> int:
        """Dimension of the desired acceleration: 3 for flying vehicles, 2 for vessels."""
        ...

    def command(
        self, desired_accel: FloatArray, state: StateT_contra, desired_yaw: FloatArray | None = None
    ) -> TrackerOutput:
        """Actuator commands for desired accelerations (n, dim), world frame, m/s^2.

        desired_yaw: (n,) rad, or None for the controller's default heading behaviour.
        """
        ...


def as_agents(value: float | FloatArray | tuple[float, ...], n: int, width: int | None = None) -> FloatArray:
    """Broadcast a scalar, a per-component tuple or a per-agent array to (n,) or (n, width)."""
    arr = np.asarray(value, dtype=np.float64)
    shape = (n,) if width is None else (n, width)
    return np.broadcast_to(arr, shape).astype(np.float64, copy=False)
