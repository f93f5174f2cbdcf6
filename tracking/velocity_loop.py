"""Wrappers that feed the acceleration trackers from other guidance outputs.

``VelocityLoop``: first-order guidance outputs desired velocities; a = k_v (v_des - v) [+ a_ff]
(optionally norm-limited) goes to the wrapped tracker.
``AltitudeHold``: planar (n, 2) desired accelerations for flying vehicles; the vertical
component holds an altitude with a PD loop, so air and sea vehicles share a planar formation.
"""

from __future__ import annotations

from typing import Generic

import numpy as np

from tracking.base import FloatArray, RigidBodyState, StateT_contra, Tracker, TrackerOutput, as_agents


class VelocityLoop(Generic[StateT_contra]):
    """Velocity tracking through an acceleration tracker.

    gain: k_v, 1/s, scalar or (dim,). max_accel: m/s^2 bound on |a| (direction kept), or None.
    command(desired_velocity (n, dim) world m/s, state, desired_yaw, accel_feedforward (n, dim)).
    """

    def __init__(
        self,
        tracker: Tracker[StateT_contra],
        gain: float | tuple[float, ...] = 1.0,
        max_accel: float | None = None,
    ) -> None:
        self.tracker: Tracker[StateT_contra] = tracker
        self.gain = np.asarray(gain, dtype=np.float64)
        self.max_accel = max_accel

    @property
    def nu(self) -> int:
        """Actuators per agent of the wrapped tracker."""
        return self.tracker.nu

    @property
    def dim(self) -> int:
        """Dimension of the desired velocity (that of the wrapped tracker)."""
        return self.tracker.dim

    def desired_accel(
        self, desired_velocity: FloatArray, state: StateT_contra, accel_feedforward: FloatArray | None = None
    ) -> FloatArray:
        """a = k_v (v_des - v) + a_ff, norm-limited; (n, dim) world m/s^2."""
        vel = state.velocity[:, : self.dim]
        a = self.gain * (np.asarray(desired_velocity, dtype=np.float64) - vel)
        if accel_feedforward is not None:
            a = a + accel_feedforward
        if self.max_accel is not None:
            norm = np.linalg.norm(a, axis=1, keepdims=True)
            a = a * np.minimum(1.0, self.max_accel / np.maximum(norm, 1e-300))
        result: FloatArray = a
        return result

    def command(
        self,
        desired_velocity: FloatArray,
        state: StateT_contra,
        desired_yaw: FloatArray | None = None,
        accel_feedforward: FloatArray | None = None,
    ) -> TrackerOutput:
        """Actuator commands (n, nu) tracking desired velocities (n, dim), world m/s."""
        return self.tracker.command(self.desired_accel(desired_velocity, state, accel_feedforward), state, desired_yaw)


class AltitudeHold:
    """Planar acceleration tracking for flying vehicles at a held altitude.

    a_z = stiffness (altitude - z) - damping v_z (1/s^2, 1/s); altitude: m, scalar or (n,).
    command(desired_accel (n, 2) world m/s^2, state, desired_yaw) -> the wrapped 3-D tracker.
    """

    dim = 2

    def __init__(
        self,
        tracker: Tracker[RigidBodyState],
        altitude: float | FloatArray,
        stiffness: float = 4.0,
        damping: float = 4.0,
    ) -> None:
        self.tracker = tracker
        self.altitude = altitude
        self.stiffness = stiffness
        self.damping = damping

    @property
    def nu(self) -> int:
        """Actuators per agent of the wrapped tracker."""
        return self.tracker.nu

    def command(
        self, desired_accel: FloatArray, state: RigidBodyState, desired_yaw: FloatArray | None = None
    ) -> TrackerOutput:
        """Actuator commands for planar desired accelerations (n, 2) plus altitude hold."""
        n = state.n
        a = np.empty((n, 3))
        a[:, :2] = desired_accel
        z_ref = as_agents(self.altitude, n)
        a[:, 2] = self.stiffness * (z_ref - state.position[:, 2]) - self.damping * state.velocity[:, 2]
        return self.tracker.command(a, state, desired_yaw)
