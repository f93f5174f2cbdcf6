"""The vessel truth model: CyberShip II's full 3-DOF Fossen model and its thrusters (numpy reference).

Body frame at the origin CO (x forward, y left, z up; the planar convention of the testbed),
nu = (u, v, r), tau = (X, Y, N). With a constant irrotational current V_c (world, m/s),
nu_c = R(psi)^T V_c, nu_r = nu - nu_c and nu_c' = (r v_c, -r u_c, 0):

    M nu' = tau - C_RB(nu) nu - C_A(nu_r) nu_r - D(nu_r) nu_r + M_A nu_c'

    M_RB = [[m, 0, 0], [0, m, m x_g], [0, m x_g, I_z]]
    M_A  = -[[X_udot, 0, 0], [0, Y_vdot, Y_rdot], [0, N_vdot, N_rdot]],  M = M_RB + M_A
    C_RB(nu) nu = (-m v r - m x_g r^2, m u r, m x_g u r)
    C_A(nu) nu  = (c r, -X_udot u r, -c u + X_udot u v),  c = Y_vdot v + (N_vdot + Y_rdot) r / 2
    (its yaw row holds the Munk moment (X_udot - Y_vdot) u v)
    D(nu) nu = (d11 u, d22 v + d23 r, d32 v + d33 r),
      d11 = -X_u - X_|u|u |u| - X_uuu u^2
      d22 = -Y_v - Y_|v|v |v| - Y_|r|v |r|,  d23 = -Y_r - Y_|v|r |v| - Y_|r|r |r|
      d32 = -N_v - N_|v|v |v| - N_|r|v |r|,  d33 = -N_r - N_|v|r |v| - N_|r|r |r|

Coefficients carry the signs of the identified hydrodynamic derivatives (Skjetne, Smogeli & Fossen
2004); see models/vessel/README.md. The compiled plant (testbed.plants.vehicles.rotors) applies the
same equations per physics step; :func:`body_acceleration` is its reference.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tracking.base import FloatArray

STERN_Y = 0.1  # m, lateral offset of each stern propeller
STERN_X = -0.55  # m
BOW_TUNNEL_X = 0.45  # m
STERN_TUNNEL_X = -0.4  # m


@dataclass(frozen=True)
class CyberShipParams:
    """CyberShip II as identified (the plant's truth), and its thrusters.

    mass, inertia_z: rigid body (kg, kg m^2); x_g: centre of gravity ahead of CO (m).
    added_mass: (X_udot, Y_vdot, Y_rdot, N_vdot, N_rdot) (kg, kg, kg m, kg m, kg m^2).
    surge_damping: (X_u, X_|u|u, X_uuu). sway_damping: (Y_v, Y_|v|v, Y_|r|v, Y_r, Y_|v|r, Y_|r|r).
    yaw_damping: (N_v, N_|v|v, N_|r|v, N_r, N_|v|r, N_|r|r). SI units of force (moment) per the
    velocity powers. Thrusters: the stern pair along body x at (STERN_X, +-STERN_Y), thrust in
    ``stern_thrust`` (min, max) N each; the fully actuated hull also has bow and stern tunnel
    thrusters along body y at BOW_TUNNEL_X, STERN_TUNNEL_X, in ``tunnel_thrust`` N each. Every
    thruster follows its command with a first-order lag ``time_constant`` (s).
    """

    mass: float = field(default=23.8, metadata={"doc": "rigid-body mass", "unit": "kg", "gt": 0})
    inertia_z: float = field(default=1.76, metadata={"doc": "rigid-body yaw inertia about CO", "unit": "kg m^2",
                                                     "gt": 0})
    x_g: float = field(default=0.046, metadata={"doc": "centre of gravity ahead of CO", "unit": "m"})
    added_mass: tuple[float, float, float, float, float] = field(
        default=(-2.0, -10.0, 0.0, 0.0, -1.0), metadata={"doc": "(X_udot, Y_vdot, Y_rdot, N_vdot, N_rdot)",
                                                         "unit": "kg, kg, kg m, kg m, kg m^2"})
    surge_damping: tuple[float, float, float] = field(
        default=(-0.72253, -1.32742, -5.86643), metadata={"doc": "(X_u, X_|u|u, X_uuu)", "unit": "SI"})
    sway_damping: tuple[float, float, float, float, float, float] = field(
        default=(-0.88965, -36.47287, -0.805, -7.25, -0.845, -3.45),
        metadata={"doc": "(Y_v, Y_|v|v, Y_|r|v, Y_r, Y_|v|r, Y_|r|r)", "unit": "SI"})
    yaw_damping: tuple[float, float, float, float, float, float] = field(
        default=(0.0313, 3.95645, 0.13, -1.9, 0.08, -0.75),
        metadata={"doc": "(N_v, N_|v|v, N_|r|v, N_r, N_|v|r, N_|r|r)", "unit": "SI"})
    stern_thrust: tuple[float, float] = field(
        default=(-2.0, 3.0), metadata={"doc": "thrust range of each stern propeller (min, max)", "unit": "N"})
    tunnel_thrust: tuple[float, float] = field(
        default=(-1.5, 1.5), metadata={"doc": "thrust range of each tunnel thruster (min, max)", "unit": "N"})
    time_constant: float = field(default=0.1, metadata={"doc": "thruster lag", "unit": "s", "gt": 0})

    def mass_matrix(self) -> FloatArray:
        """M = M_RB + M_A (3, 3)."""
        xu, yv, yr, nv, nr = self.added_mass
        m, mx = self.mass, self.mass * self.x_g
        return np.array([[m - xu, 0.0, 0.0], [0.0, m - yv, mx - yr], [0.0, mx - nv, self.inertia_z - nr]])

    def check(self) -> None:
        """Raise ValueError naming the field if the model cannot be simulated."""
        for name in ("stern_thrust", "tunnel_thrust"):
            lo, hi = getattr(self, name)
            if not lo < hi:
                raise ValueError(f"{name}: (min, max) needs min < max, got ({lo}, {hi})")
        if np.any(np.linalg.eigvalsh(0.5 * (self.mass_matrix() + self.mass_matrix().T)) <= 0.0):
            raise ValueError(f"added_mass: M = M_RB + M_A must be positive definite, got {self.mass_matrix()}")


@dataclass(frozen=True)
class ThrusterLayout:
    """Thrusters in the body frame: position (T, 2) m, unit direction (T, 2), limits (T,) N.

    ``rows``: the generalised forces (0 X, 1 Y, 2 N) the layout is allocated for (an
    underactuated layout has fewer rows than 3). ``matrix`` (3, T): tau = matrix @ f.
    """

    position: FloatArray
    direction: FloatArray
    low: FloatArray
    high: FloatArray
    rows: tuple[int, ...]

    @property
    def matrix(self) -> FloatArray:
        p, d = self.position, self.direction
        result: FloatArray = np.stack([d[:, 0], d[:, 1], p[:, 0] * d[:, 1] - p[:, 1] * d[:, 0]])
        return result

    @property
    def n(self) -> int:
        return int(self.position.shape[0])


def thruster_layout(params: CyberShipParams, fully_actuated: bool) -> ThrusterLayout:
    """The stern pair (port, starboard), and for the fully actuated hull the bow and stern tunnels."""
    pos = [[STERN_X, STERN_Y], [STERN_X, -STERN_Y]]
    direction = [[1.0, 0.0], [1.0, 0.0]]
    low = [params.stern_thrust[0]] * 2
    high = [params.stern_thrust[1]] * 2
    if fully_actuated:
        pos += [[BOW_TUNNEL_X, 0.0], [STERN_TUNNEL_X, 0.0]]
        direction += [[0.0, 1.0], [0.0, 1.0]]
        low += [params.tunnel_thrust[0]] * 2
        high += [params.tunnel_thrust[1]] * 2
    return ThrusterLayout(np.array(pos), np.array(direction), np.array(low), np.array(high),
                          (0, 1, 2) if fully_actuated else (0, 2))


def generalised_range(layout: ThrusterLayout) -> tuple[FloatArray, FloatArray]:
    """The lowest and highest X, Y, N (3,) each (3,) alone can reach, N and N m."""
    b = layout.matrix
    hi: FloatArray = np.where(b > 0, b * layout.high, b * layout.low).sum(axis=1)
    lo: FloatArray = np.where(b > 0, b * layout.low, b * layout.high).sum(axis=1)
    return lo, hi


def body_acceleration(params: CyberShipParams, nu: FloatArray, tau: FloatArray,
                      current_body: FloatArray | None = None) -> FloatArray:
    """nu' (n, 3) of the truth model for body velocities nu (n, 3), generalised forces tau (n, 3)
    and the current in the body frame (n, 2) m/s (None: still water)."""
    nu = np.atleast_2d(np.asarray(nu, dtype=np.float64))
    tau = np.atleast_2d(np.asarray(tau, dtype=np.float64))
    nc = np.zeros((nu.shape[0], 2)) if current_body is None else np.atleast_2d(current_body)
    u, v, r = nu[:, 0], nu[:, 1], nu[:, 2]
    ur, vr = u - nc[:, 0], v - nc[:, 1]
    m, xg = params.mass, params.x_g
    xu, yv, yr, nv, _nr = params.added_mass
    x_u, x_uu, x_uuu = params.surge_damping
    y_v, y_vv, y_rv, y_r, y_vr, y_rr = params.sway_damping
    n_v, n_vv, n_rv, n_r, n_vr, n_rr = params.yaw_damping
    rigid = np.stack([-m * v * r - m * xg * r * r, m * u * r, m * xg * u * r], axis=1)
    c = yv * vr + 0.5 * (nv + yr) * r
    added = np.stack([c * r, -xu * ur * r, -c * ur + xu * ur * vr], axis=1)
    d11 = -x_u - x_uu * np.abs(ur) - x_uuu * ur * ur
    d22 = -y_v - y_vv * np.abs(vr) - y_rv * np.abs(r)
    d23 = -y_r - y_vr * np.abs(vr) - y_rr * np.abs(r)
    d32 = -n_v - n_vv * np.abs(vr) - n_rv * np.abs(r)
    d33 = -n_r - n_vr * np.abs(vr) - n_rr * np.abs(r)
    damping = np.stack([d11 * ur, d22 * vr + d23 * r, d32 * vr + d33 * r], axis=1)
    ma = -np.array([[xu, 0.0, 0.0], [0.0, yv, yr], [0.0, nv, _nr]])
    nc_dot = np.stack([r * nc[:, 1], -r * nc[:, 0], np.zeros_like(r)], axis=1)
    rhs = tau - rigid - added - damping + nc_dot @ ma.T
    result: FloatArray = np.linalg.solve(params.mass_matrix(), rhs.T).T
    return result


def steady_surge_speed(params: CyberShipParams, force: float) -> float:
    """Straight-line speed (m/s) under a surge force ``force`` >= 0 N in still water: the root of
    -X_u u - X_|u|u u^2 - X_uuu u^3 = force."""
    x_u, x_uu, x_uuu = params.surge_damping
    roots = np.roots([-x_uuu, -x_uu, -x_u, -force])
    real = roots[np.abs(roots.imag) < 1e-9].real
    return float(real[real >= 0.0].min())
