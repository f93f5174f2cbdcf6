"""Motion parameters (mu, mu_tilde): the matrices A_v, A_a, A of Section V and their design.

Shapes: n agents, E edges, m = 2 or 3. ``A``-type matrices are (n, E): agent i's acceleration or
velocity is Σ_k A[i, k] z_k. Motion parameters are per edge: ``mu`` at the tail, ``mu_tilde`` at
the head (eq. A). Body-frame quantities are in the frame the desired shape's points are given in,
moved to their centroid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from guidance.graph import FloatArray, Graph, relative_positions


@dataclass(frozen=True, eq=False)
class MotionParameters:
    """Per-edge motion parameters: ``mu`` (E,) at the tails, ``mu_tilde`` (E,) at the heads (1/s)."""

    mu: FloatArray
    mu_tilde: FloatArray

    def stacked(self) -> FloatArray:
        return np.concatenate([self.mu, self.mu_tilde])


def motion_matrix(graph: Graph, params: MotionParameters) -> FloatArray:
    """A(mu, mu_tilde) (n, E) of eq. (A): mu_k at the tail's row, mu_tilde_k at the head's."""
    A = np.zeros((graph.n, graph.num_edges))
    cols = np.arange(graph.num_edges)
    A[graph.tails, cols] = params.mu
    A[graph.heads, cols] = params.mu_tilde
    return A


def T_matrix(z_star: FloatArray, graph: Graph) -> FloatArray:
    """T(z*) = [S̄1 D_z*, |S̄2| D_z*] (n·m, 2E) so that (A_v z*) stacked = T [mu; mu_tilde].

    Uses |S2| (the heads enter with +mu_tilde), as docs/paper.md, slip 3 resolves.
    """
    E, m = z_star.shape
    T = np.zeros((graph.n, m, 2 * E))
    cols = np.arange(E)
    T[graph.tails, :, cols] = z_star
    T[graph.heads, :, E + cols] = z_star
    return T.reshape(graph.n * m, 2 * E)


def rigid_velocity_field(
    body_points: FloatArray, velocity: FloatArray, angular_velocity: FloatArray | float
) -> FloatArray:
    """Velocities (n, m) of points (n, m) of a rigid body: v_c + ω × r (2D: ω a scalar about +z)."""
    r = body_points - body_points.mean(axis=0)
    v = np.asarray(velocity, dtype=float)
    if body_points.shape[1] == 2:
        w = float(np.asarray(angular_velocity))
        out: FloatArray = v + w * np.stack([-r[:, 1], r[:, 0]], axis=1)
        return out
    moved: FloatArray = v + np.cross(np.asarray(angular_velocity, dtype=float), r)
    return moved


def design_motion(
    shape_points: FloatArray,
    graph: Graph,
    velocity: FloatArray,
    angular_velocity: FloatArray | float,
    *,
    rtol: float = 1e-9,
) -> MotionParameters:
    """Least-norm (mu, mu_tilde) such that A_v z* equals the rigid-body field v_c + ω × (p_i - p_c).

    ``velocity`` (m,) and ``angular_velocity`` ((3,) in 3D, a scalar in 2D) are in the body frame
    of the desired shape. Raises ValueError if the field cannot be produced (a degenerate shape).
    """
    z_star = relative_positions(shape_points, graph)
    T = T_matrix(z_star, graph)
    target = rigid_velocity_field(shape_points, velocity, angular_velocity).ravel()
    x, *_ = np.linalg.lstsq(T, target, rcond=None)
    residual = float(np.linalg.norm(T @ x - target))
    if residual > rtol * max(1.0, float(np.linalg.norm(target))):
        raise ValueError(f"the desired motion cannot be produced by this graph and shape (residual {residual:.3g})")
    E = graph.num_edges
    sol: FloatArray = np.asarray(x, dtype=np.float64)
    return MotionParameters(sol[:E], sol[E:])


def velocity_matrix(graph: Graph, params: MotionParameters) -> FloatArray:
    """A_v (n, E): the steady velocities are v* = Ā_v z* (eq. Av)."""
    return motion_matrix(graph, params)


def acceleration_matrix(graph: Graph, A_v: FloatArray) -> FloatArray:
    """A_a = A_v Bᵀ A_v (n, E): a* = Ā_a z*. In general dense: not distributed (docs/paper.md, slip 4)."""
    return A_v @ graph.B.T @ A_v


def distributed_acceleration_matrix(
    graph: Graph, A_a: FloatArray, shape_points: FloatArray, *, tol: float = 1e-9
) -> tuple[FloatArray, bool]:
    """An A_s (n, E) supported on each agent's own edges that replaces A_a.

    First tries the exact equivalent: rows of A_s - A_a in the cycle space ker(B), so that
    A_s Bᵀ = A_a Bᵀ and the dynamics are identical (exists for complete graphs). Otherwise returns
    per agent the least-norm coefficients on its own edges that reproduce (A_a z*)_i at the desired
    shape, which gives the same steady motion. Returns (A_s, exact).
    """
    n = A_a.shape[0]
    B = graph.B
    incident = B != 0  # (n, E)
    A_s = np.zeros_like(A_a)
    exact = True
    for i in range(n):  # setup only, once per run
        # (A_s[i] - A_a[i]) in ker(B) with A_s[i] on the agent's own edges k: B[:, k] c = B A_a[i]ᵀ,
        # n equations in deg(i) unknowns (a star's incidence columns are independent: c is unique).
        # Equivalent to cancelling A_a[i]'s other entries with cycle-space vectors, and O(n deg)
        # per agent instead of a least-squares problem the size of the cycle space.
        ks = np.flatnonzero(incident[i])
        rhs = B @ A_a[i]
        coef, *_ = np.linalg.lstsq(B[:, ks], rhs, rcond=None)
        if np.abs(B[:, ks] @ coef - rhs).max(initial=0.0) > tol * max(1.0, np.abs(A_a[i]).max()):
            exact = False
            break
        A_s[i, ks] = coef
    if exact:
        return A_s, True
    z_star = relative_positions(shape_points, graph)
    target = A_a @ z_star  # (n, m)
    A_s = np.zeros_like(A_a)
    for i in range(n):
        ks = np.flatnonzero(incident[i])
        coef, *_ = np.linalg.lstsq(z_star[ks].T, target[i], rcond=None)
        A_s[i, ks] = coef
    return A_s, False


def control_matrix(A_v: FloatArray, A_a: FloatArray, c1: float) -> FloatArray:
    """A = c1 A_v + A_a (eq. A, second definition), used in u = -c1 v - c2 B̄ D_z e + Ā z."""
    return c1 * A_v + A_a


def predicted_velocities(A_v: FloatArray, shape_points: FloatArray, graph: Graph) -> FloatArray:
    """Steady velocities v* = Ā_v z* (n, m) at the desired shape, in its body frame."""
    return A_v @ relative_positions(shape_points, graph)


def predicted_speeds(A_v: FloatArray, shape_points: FloatArray, graph: Graph) -> FloatArray:
    """Steady speeds ||v*_i|| (n,) of every agent."""
    speeds: FloatArray = np.linalg.norm(predicted_velocities(A_v, shape_points, graph), axis=1)
    return speeds


def _orth(M: FloatArray, rtol: float = 1e-9) -> FloatArray:
    if M.size == 0:
        return M
    u, s, _ = np.linalg.svd(M, full_matrices=False)
    if s.size == 0 or s[0] == 0:
        return np.zeros((M.shape[0], 0))
    return u[:, s > rtol * s[0]]


def translation_space(shape_points: FloatArray, graph: Graph) -> FloatArray:
    """Orthonormal basis (2E, d) of Û = P_{Ker T⊥}(Ker B̄ᵀT) (eq. U): pure translations."""
    m = shape_points.shape[1]
    z_star = relative_positions(shape_points, graph)
    T = T_matrix(z_star, graph)
    Bbar_T = np.kron(graph.B.T, np.eye(m))
    K = scipy.linalg.null_space(Bbar_T @ T)
    row_space = _orth(T.T)
    return _orth(row_space @ (row_space.T @ K))


def rotation_space(shape_points: FloatArray, graph: Graph) -> FloatArray:
    """Orthonormal basis (2E, d) of Ŵ = P_{Û⊥}(Ker D_z*ᵀ B̄ᵀ T) (eq. W): rotations (and no more)."""
    m = shape_points.shape[1]
    z_star = relative_positions(shape_points, graph)
    T = T_matrix(z_star, graph)
    E = graph.num_edges
    Bbar_T = np.kron(graph.B.T, np.eye(m))
    Dz_T = np.zeros((E, E * m))
    Dz_T[np.repeat(np.arange(E), m), np.arange(E * m)] = z_star.ravel()
    K = scipy.linalg.null_space(Dz_T @ Bbar_T @ T)
    # only the parts that move the agents: project on the row space of T first
    row_space = _orth(T.T)
    K = _orth(row_space @ (row_space.T @ K))
    U = translation_space(shape_points, graph)
    return _orth(K - U @ (U.T @ K))


def distance_from_space(x: FloatArray, basis: FloatArray) -> float:
    """||x - P x|| for an orthonormal basis (k, d): 0 when x lies in the space."""
    return float(np.linalg.norm(x - basis @ (basis.T @ x)))
