"""Tracking for surface vessels (surge u, sway v, yaw rate r) with a nominal 3-DOF Fossen model.

The trackers invert a *nominal* model from their own gains block (:class:`VesselGains`), which is
deliberately not the plant (the plant is CyberShip II's full model, :mod:`tracking.cybership`);
their generalised force is then allocated to the thrusters (:mod:`tracking.thrusters`).

Nominal model (body frame, Fossen 2011, diagonal terms only):
    M nu' + C(nu) nu + D(nu) nu = tau,   M = diag(m, m, I_z),
    C(nu) nu = [-m v r, m u r, 0],        D(nu) nu = d_lin * nu + d_quad * |nu| * nu,
with m the rigid mass plus an isotropic added mass (see models/vessel/README.md). Because M is
isotropic in surge and sway, M nu' + C(nu) nu is the body-frame image of m times the world
acceleration, so a desired world acceleration a maps to tau_xy = m R^T a + D(nu)_xy exactly.

Planar desired accelerations are (n, 2), world frame, m/s^2. Headings are rad from world x.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from tracking.base import FloatArray, PlanarState, TrackerOutput, as_agents
from tracking.cybership import CyberShipParams, ThrusterLayout, generalised_range, thruster_layout
from tracking.rotations import wrap_angle
from tracking.thrusters import allocate


@dataclass(frozen=True)
class VesselParams:
    """A vessel's nominal model (what the trackers invert). The defaults are CyberShip II's diagonal
    terms with one isotropic added mass and no cubic surge term (models/vessel/vessel.xml).

    mass: kg, rigid plus isotropic added mass. inertia_z: kg m^2, rigid plus added yaw inertia.
    linear_damping: (X_u, Y_v, N_r), N s/m, N s/m, N m s (positive = dissipative).
    quadratic_damping: (X_|u|u, Y_|v|v, N_|r|r), N s^2/m^2, N s^2/m^2, N m s^2.
    max_force: (surge N, sway N, yaw N m) symmetric thrust limits; sway is unused by the
    underactuated variant.
    """

    mass: float = field(default=29.8, metadata={"doc": "rigid plus isotropic added mass", "unit": "kg", "gt": 0})
    inertia_z: float = field(default=2.76, metadata={"doc": "rigid plus added yaw inertia", "unit": "kg m^2",
                                                     "gt": 0})
    linear_damping: tuple[float, float, float] = field(
        default=(0.72253, 0.88965, 1.9), metadata={"doc": "(X_u, Y_v, N_r)", "unit": "N s/m, N s/m, N m s",
                                                   "ge": 0})
    quadratic_damping: tuple[float, float, float] = field(
        default=(1.32742, 36.47287, 0.75), metadata={"doc": "(X_|u|u, Y_|v|v, N_|r|r)",
                                                     "unit": "N s^2/m^2, N s^2/m^2, N m s^2", "ge": 0})
    max_force: tuple[float, float, float] = field(
        default=(6.0, 3.0, 1.5), metadata={"doc": "symmetric thrust limits (surge, sway, yaw)", "unit": "N, N, N m",
                                           "ge": 0})

    def damping(self, body_velocity: FloatArray) -> FloatArray:
        """D(nu) nu (n, 3) for body velocities (n, 3) [u, v, r]: the force the water takes."""
        lin = np.asarray(self.linear_damping)
        quad = np.asarray(self.quadratic_damping)
        result: FloatArray = lin * body_velocity + quad * np.abs(body_velocity) * body_velocity
        return result

    def steady_speed(self, force: FloatArray | float, axis: int) -> FloatArray:
        """Steady speed under a constant body-frame force on ``axis`` (0 surge, 1 sway, 2 yaw)."""
        a = self.linear_damping[axis]
        b = self.quadratic_damping[axis]
        f = np.asarray(force, dtype=np.float64)
        mag = np.abs(f)
        speed = mag / a if b == 0.0 else (-a + np.sqrt(a * a + 4.0 * b * mag)) / (2.0 * b)
        result: FloatArray = np.sign(f) * speed
        return result


@dataclass(frozen=True)
class HeadingGains:
    """Heading loop r' = -stiffness wrap(psi - psi_d) - damping (r - r_d); 1/s^2 and 1/s."""

    stiffness: float = field(default=2.25, metadata={"doc": "heading stiffness", "unit": "1/s^2", "ge": 0})
    damping: float = field(default=3.0, metadata={"doc": "heading damping", "unit": "1/s", "ge": 0})


@dataclass(frozen=True)
class VesselGains(HeadingGains):
    """Heading gains and the nominal model the vessel trackers invert (not the plant's)."""

    mass: float = field(default=29.8, metadata={"doc": "nominal surge/sway mass", "unit": "kg", "gt": 0})
    inertia_z: float = field(default=2.76, metadata={"doc": "nominal yaw inertia", "unit": "kg m^2", "gt": 0})
    linear_damping: tuple[float, float, float] = field(
        default=(0.72253, 0.88965, 1.9), metadata={"doc": "nominal (X_u, Y_v, N_r), dissipative > 0",
                                                   "unit": "N s/m, N s/m, N m s", "ge": 0})
    quadratic_damping: tuple[float, float, float] = field(
        default=(1.32742, 36.47287, 0.75), metadata={"doc": "nominal (X_|u|u, Y_|v|v, N_|r|r)",
                                                     "unit": "N s^2/m^2, N s^2/m^2, N m s^2", "ge": 0})

    def nominal(self) -> VesselParams:
        """The nominal model as VesselParams (its max_force unused: the thrusters bound the trackers)."""
        return VesselParams(self.mass, self.inertia_z, self.linear_damping, self.quadratic_damping)


def _nominal(gains: HeadingGains | None) -> VesselParams:
    return gains.nominal() if isinstance(gains, VesselGains) else VesselGains().nominal()


def default_layout(fully_actuated: bool) -> ThrusterLayout:
    """The thrusters of the default CyberShip II plant."""
    return thruster_layout(CyberShipParams(), fully_actuated)


def _heading_moment(params: VesselParams, gains: HeadingGains, state: PlanarState, heading: FloatArray) -> FloatArray:
    """Yaw moment (n,), N m: I_z r'_des + D_r(r), r'_des from the heading PD."""
    r = state.body_velocity[:, 2]
    r_dot = -gains.stiffness * wrap_angle(state.yaw - heading) - gains.damping * r
    lin = params.linear_damping[2]
    quad = params.quadratic_damping[2]
    result: FloatArray = params.inertia_z * r_dot + lin * r + quad * np.abs(r) * r
    return result


class FullyActuatedVessel:
    """Model inversion for a fully actuated vessel; ctrl (n, T) thruster thrusts, N.

    tau_xy = m R(psi)^T a_des + D(nu)_xy with the nominal model; the (surge, sway) force is scaled
    (direction kept) into the generalised limits, the yaw moment clipped, and tau allocated to the
    thrusters (``layout``). Heading: desired_yaw (n,) if given, else ``heading`` mode "hold"
    (``hold_yaw``, scalar or (n,) rad) or "velocity" (face the world velocity when faster than
    ``min_speed``, else keep the current heading).
    """

    dim = 2

    def __init__(
        self,
        params: VesselParams | None = None,
        gains: HeadingGains | None = None,
        heading: Literal["hold", "velocity"] = "hold",
        hold_yaw: float | FloatArray = 0.0,
        min_speed: float = 0.05,
        layout: ThrusterLayout | None = None,
    ) -> None:
        self.layout = layout if layout is not None else default_layout(True)
        self.params = params if params is not None else _nominal(gains)
        self.gains = gains if gains is not None else HeadingGains()
        self.heading = heading
        self.hold_yaw = hold_yaw
        self.min_speed = min_speed
        self.nu = self.layout.n
        self.range = generalised_range(self.layout)  # (low (3,), high (3,)) of X, Y, N

    def _desired_heading(self, state: PlanarState, desired_yaw: FloatArray | None) -> FloatArray:
        if desired_yaw is not None:
            return as_agents(desired_yaw, state.n)
        if self.heading == "hold":
            return as_agents(self.hold_yaw, state.n)
        vel = state.velocity
        moving = np.linalg.norm(vel, axis=1) > self.min_speed
        result: FloatArray = np.where(moving, np.arctan2(vel[:, 1], vel[:, 0]), state.yaw)
        return result

    def command(
        self, desired_accel: FloatArray, state: PlanarState, desired_yaw: FloatArray | None = None
    ) -> TrackerOutput:
        """Thruster thrusts (n, T) for desired world accelerations (n, 2), m/s^2."""
        p = self.params
        a = np.asarray(desired_accel, dtype=np.float64)
        c, s = np.cos(state.yaw), np.sin(state.yaw)
        a_body = np.stack([c * a[:, 0] + s * a[:, 1], -s * a[:, 0] + c * a[:, 1]], axis=1)
        damping = p.damping(state.body_velocity)
        force = p.mass * a_body + damping[:, :2]
        lo, hi = self.range
        limits = np.where(force > 0.0, hi[:2], -lo[:2])
        with np.errstate(divide="ignore"):
            scale = np.min(np.where(np.abs(force) > limits, limits / np.abs(force), 1.0), axis=1)
        force *= scale[:, None]
        moment = _heading_moment(p, self.gains, state, self._desired_heading(state, desired_yaw))
        moment_clipped = np.clip(moment, lo[2], hi[2])
        thrust, cut = allocate(self.layout, np.column_stack([force, moment_clipped]))
        return TrackerOutput(ctrl=thrust, saturated=(scale < 1.0) | (moment_clipped != moment) | cut)


class UnderactuatedVessel:
    """Surge force and yaw moment only; ctrl (n, T) thruster thrusts (the stern pair), N.

    The heading follows the direction of (world velocity + lookahead * a_des) (lookahead in s);
    when that vector is shorter than ``min_speed`` m/s, it follows desired_yaw if given, else
    the current heading. When that direction is abaft the beam while the vessel makes headway and
    the request decelerates along the bow (a braking request), the hull keeps its line and the
    thrust reverses (the stern points at the aim) instead of turning round. Sideslip left by a
    turn (sway velocity) is not steered out: it decays with the sway damping. Surge force:
    m (a_des . b1) + D_u(u), the along-heading component of the desired acceleration with damping
    compensation; the across-heading component is left to the turn. Yaw moment: PD on the heading
    with damping compensation. Both are clipped to the generalised limits and allocated.
    """

    dim = 2

    def __init__(
        self,
        params: VesselParams | None = None,
        gains: HeadingGains | None = None,
        lookahead: float = 2.0,
        min_speed: float = 0.02,
        layout: ThrusterLayout | None = None,
    ) -> None:
        self.layout = layout if layout is not None else default_layout(False)
        self.params = params if params is not None else _nominal(gains)
        self.gains = gains if gains is not None else HeadingGains()
        self.lookahead = lookahead
        self.min_speed = min_speed
        self.nu = self.layout.n
        self.range = generalised_range(self.layout)  # (low (3,), high (3,)) of X, Y, N

    def command(
        self, desired_accel: FloatArray, state: PlanarState, desired_yaw: FloatArray | None = None
    ) -> TrackerOutput:
        """Thruster thrusts (n, T) for desired world accelerations (n, 2), m/s^2."""
        p = self.params
        a = np.asarray(desired_accel, dtype=np.float64)
        aim = state.velocity + self.lookahead * a
        c, s = np.cos(state.yaw), np.sin(state.yaw)
        along = c * a[:, 0] + s * a[:, 1]
        u = state.body_velocity[:, 0]
        astern = (c * aim[:, 0] + s * aim[:, 1] < 0.0) & (along < 0.0) & (u > self.min_speed)
        aim = np.where(astern[:, None], -aim, aim)
        fallback = state.yaw if desired_yaw is None else as_agents(desired_yaw, state.n)
        heading = np.where(np.linalg.norm(aim, axis=1) > self.min_speed, np.arctan2(aim[:, 1], aim[:, 0]), fallback)
        surge = p.mass * along + p.linear_damping[0] * u + p.quadratic_damping[0] * np.abs(u) * u
        moment = _heading_moment(p, self.gains, state, heading)
        lo, hi = self.range
        surge_clipped = np.clip(surge, lo[0], hi[0])
        moment_clipped = np.clip(moment, lo[2], hi[2])
        thrust, cut = allocate(self.layout, np.column_stack([surge_clipped, np.zeros_like(surge), moment_clipped]))
        saturated = (surge_clipped != surge) | (moment_clipped != moment) | cut
        return TrackerOutput(ctrl=thrust, saturated=saturated)
