"""Analysis of a framework and a law: Assumption 1, Theorem est's bound, rigid-body fits."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from guidance.delay import DelayMargin, delay_margin
from guidance.graph import FloatArray, Graph, relative_positions, squared_errors

__all__ = ["Assumption1", "DelayMargin", "RigidMotion", "assumption1_matrix", "check_assumption1", "delay_margin",
           "estimator_error_bound", "formation_errors", "rigid_body_fit"]


@dataclass(frozen=True)
class Assumption1:
    """Assumption 1: F = [[-c1 I, -c2 S̄2 D_z*], [2 D_z*ᵀ B̄ᵀ, 0]] Hurwitz."""

    hurwitz: bool
    max_real_eigenvalue: float


def assumption1_matrix(shape_points: FloatArray, graph: Graph, c1: float = 1.0, c2: float = 1.0) -> FloatArray:
    """F ((n·m + E) square) at the desired shape, the linearisation of (v, e) with estimators."""
    n, m = shape_points.shape
    E = graph.num_edges
    z = relative_positions(shape_points, graph)
    # S̄2 D_z: column k is z_k at the head's block, times -1
    S2Dz = np.zeros((n, m, E))
    S2Dz[graph.heads, :, np.arange(E)] = -z
    R = np.zeros((E, n, m))
    R[np.arange(E), graph.tails] = z
    R[np.arange(E), graph.heads] = -z
    F = np.zeros((n * m + E, n * m + E))
    F[: n * m, : n * m] = -c1 * np.eye(n * m)
    F[: n * m, n * m :] = -c2 * S2Dz.reshape(n * m, E)
    F[n * m :, : n * m] = 2 * R.reshape(E, n * m)
    return F


def check_assumption1(
    shape_points: FloatArray, graph: Graph, c1: float = 1.0, c2: float = 1.0, *, margin: float = 1e-9
) -> Assumption1:
    """Whether F is Hurwitz; an eigenvalue with real part above -margin·scale counts as not."""
    F = assumption1_matrix(shape_points, graph, c1, c2)
    lam = np.linalg.eigvals(F)
    worst = float(lam.real.max())
    scale = max(1.0, float(np.abs(lam).max()))
    return Assumption1(worst < -margin * scale, worst)


def estimator_error_bound(
    mu: FloatArray, mu_hat0: FloatArray, v0: FloatArray, e0: FloatArray, c2: float = 1.0
) -> float:
    """Theorem est: a bound on ||e(t)|| for all t ≥ 0 (and so on ||e*||).

    ||e||² ≤ 2||mu - mu_hat(0)||² + (2/c2)||v(0)||² + ||e(0)||² (the paper's with c2 = 1), from
    V = ½||v||² + c2/4||e||² + c2/2||mu - mu_hat||² non-increasing.
    """
    val = 2 * float(np.sum((mu - mu_hat0) ** 2)) + 2 / c2 * float(np.sum(v0**2)) + float(np.sum(e0**2))
    return float(np.sqrt(val))


@dataclass(frozen=True)
class RigidMotion:
    """Least-squares rigid-body fit of a velocity field, world frame.

    ``centroid_velocity`` (m,), ``angular_velocity`` ((3,) in 3D, shape () in 2D; rad/s),
    ``residual``: RMS of what the fit leaves (same units as the velocities).
    """

    centroid_velocity: FloatArray
    angular_velocity: FloatArray
    residual: float


def rigid_body_fit(p: FloatArray, v: FloatArray) -> RigidMotion:
    """Fit v_i ≈ v_c + ω × (p_i - p_c) over agents; p, v (n, m). NaN for a non-finite state."""
    if not (np.isfinite(p).all() and np.isfinite(v).all()):
        m = p.shape[1]
        nan = float("nan")
        return RigidMotion(np.full(m, nan), np.asarray(nan) if m == 2 else np.full(3, nan), nan)
    r = p - p.mean(axis=0)
    vc = v.mean(axis=0)
    dv = v - vc
    if p.shape[1] == 2:
        denom = float(np.sum(r * r))
        w = float(np.sum(r[:, 0] * dv[:, 1] - r[:, 1] * dv[:, 0]) / denom) if denom > 0 else 0.0
        fit = vc + w * np.stack([-r[:, 1], r[:, 0]], axis=1)
        omega = np.asarray(w)
    else:
        inertia = np.sum(r * r) * np.eye(3) - r.T @ r
        torque = np.cross(r, dv).sum(axis=0)
        omega = np.linalg.lstsq(inertia, torque, rcond=None)[0]
        fit = vc + np.cross(omega, r)
    residual = float(np.sqrt(np.mean(np.sum((v - fit) ** 2, axis=1))))
    return RigidMotion(vc, omega, residual)


def formation_errors(p: FloatArray, graph: Graph, d2: FloatArray) -> FloatArray:
    """e (E,) at positions p (n, m) against the squared distances d2 (E,)."""
    return squared_errors(relative_positions(p, graph), d2)
