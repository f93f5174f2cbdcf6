"""Rigidity of frameworks and random minimally rigid constructions.

Free functions in the manner of PyRigi: a framework is a graph plus positions (n, m), m = 2 or 3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from guidance.graph import FloatArray, Graph, relative_positions


def rigidity_matrix(p: FloatArray, graph: Graph) -> FloatArray:
    """R(z) = D_zᵀ B̄ᵀ (E, n·m): row k holds z_kᵀ at the tail's block and -z_kᵀ at the head's."""
    n, m = p.shape
    z = relative_positions(p, graph)
    E = graph.num_edges
    R = np.zeros((E, n, m))
    rows = np.arange(E)
    R[rows, graph.tails] = z
    R[rows, graph.heads] = -z
    return R.reshape(E, n * m)


def trivial_motions(n: int, m: int) -> int:
    """Dimension of the rigid-body motions of n points in R^m in general position."""
    if n <= m:
        return n * m - n * (n - 1) // 2
    return m * (m + 1) // 2


def full_rank(n: int, m: int) -> int:
    """Rank of the rigidity matrix of an infinitesimally rigid framework: 2n-3 (2D), 3n-6 (3D)."""
    return n * m - trivial_motions(n, m)


@dataclass(frozen=True)
class RigidityReport:
    """What a rigidity check found; ``rank`` against ``required_rank``."""

    rank: int
    required_rank: int
    num_edges: int
    connected: bool

    @property
    def infinitesimally_rigid(self) -> bool:
        return self.connected and self.rank == self.required_rank

    @property
    def minimally_rigid(self) -> bool:
        return self.infinitesimally_rigid and self.num_edges == self.required_rank


# Above this many coordinates the rank comes from a sparse eigen-solver instead of a dense SVD
# (a dense SVD of a 3000-coordinate rigidity matrix takes tens of seconds; the sparse path < 1 s).
_DENSE_RANK_LIMIT = 600


def check_rigidity(p: FloatArray, graph: Graph, *, rtol: float = 1e-9) -> RigidityReport:
    """Rank of R(z) at positions p (n, m); the tolerance is relative to the largest singular value."""
    n, m = p.shape
    if graph.num_edges == 0:
        return RigidityReport(0, full_rank(n, m), 0, n <= 1)
    if n * m > _DENSE_RANK_LIMIT:
        rank = _sparse_rank(p, graph, rtol)
    else:
        s = np.linalg.svd(rigidity_matrix(p, graph), compute_uv=False)
        rank = int(np.sum(s > rtol * s[0])) if s.size and s[0] > 0 else 0
    return RigidityReport(rank, full_rank(n, m), graph.num_edges, graph.is_connected())


def sparse_rigidity_matrix(p: FloatArray, graph: Graph) -> scipy.sparse.csr_array:
    """R(z) as a sparse (E, n·m) matrix: 2m non-zeros per row."""
    n, m = p.shape
    E = graph.num_edges
    z = relative_positions(p, graph)
    rows = np.repeat(np.arange(E), 2 * m)
    cols = np.concatenate([graph.tails[:, None] * m + np.arange(m), graph.heads[:, None] * m + np.arange(m)], axis=1)
    vals = np.concatenate([z, -z], axis=1)
    return scipy.sparse.csr_array((vals.ravel(), (rows, cols.ravel())), shape=(E, n * m))


def _sparse_rank(p: FloatArray, graph: Graph, rtol: float) -> int:
    """n·m minus the dimension of ker R, counted from the smallest eigenvalues of RᵀR.

    Shift-invert around a slightly negative shift (RᵀR is singular: its kernel holds at least the
    rigid motions). Eigenvalues of RᵀR are squared singular values, hence the squared tolerance,
    floored at what the eigen-solver resolves.
    """
    n, m = p.shape
    R = sparse_rigidity_matrix(p, graph)
    A = (R.T @ R).tocsc()
    lam_max = float(abs(A).sum(axis=1).max())  # Gershgorin: an upper bound of the largest eigenvalue
    dof = trivial_motions(n, m)
    k = min(dof + 8, n * m - 2)
    vals = scipy.sparse.linalg.eigsh(A, k=k, sigma=-1e-8 * lam_max, which="LM", return_eigenvectors=False)
    tol = max(rtol**2, 1e-13) * lam_max
    null = int(np.sum(vals < tol))
    return int(n * m) - null


def is_infinitesimally_rigid(p: FloatArray, graph: Graph) -> bool:
    return check_rigidity(p, graph).infinitesimally_rigid


def is_minimally_rigid(p: FloatArray, graph: Graph) -> bool:
    return check_rigidity(p, graph).minimally_rigid


def henneberg_2d(
    n: int, rng: np.random.Generator, *, side: float = 1.0, split_probability: float = 0.3
) -> tuple[FloatArray, Graph]:
    """A random minimally rigid 2D framework of n ≥ 2 agents by Henneberg moves.

    Vertex addition (type I) joins a new agent to both ends of a random edge, placed near the apex
    of a triangle on that edge; edge splitting (type II, with ``split_probability``) removes an
    edge (a, b) and joins the new agent to a, b and a third agent c. Distances are about ``side``.
    """
    if n < 2:
        raise ValueError("a framework needs at least 2 agents")
    pts = [np.zeros(2), np.array([side, 0.0])]
    edges: list[tuple[int, int]] = [(0, 1)]
    while len(pts) < n:
        new = len(pts)
        placed = np.array(pts)
        # several candidate moves; keep the one farthest from every agent (well-conditioned)
        best: tuple[float, list[tuple[int, int]], list[tuple[int, int]], FloatArray] | None = None
        for _ in range(12):
            a, b = edges[int(rng.integers(len(edges)))]
            pa, pb = pts[a], pts[b]
            mid, d = (pa + pb) / 2, pb - pa
            normal = np.array([-d[1], d[0]]) / max(np.linalg.norm(d), 1e-12)
            others = [c for c in range(new) if c not in (a, b)]
            if others and rng.random() < split_probability:
                c = others[int(rng.integers(len(others)))]
                sign = 1.0 if np.dot(pts[c] - mid, normal) >= 0 else -1.0
                pos = mid + sign * normal * side * rng.uniform(0.3, 0.6) + rng.normal(0, 0.05 * side, 2)
                remove, add = [(a, b)], [(a, new), (b, new), (c, new)]
            else:
                sign = rng.choice((-1.0, 1.0))
                pos = mid + sign * normal * side * rng.uniform(0.8, 1.0) + rng.normal(0, 0.03 * side, 2)
                remove, add = [], [(a, new), (b, new)]
            clearance = float(np.min(np.linalg.norm(placed - pos, axis=1)))
            if best is None or clearance > best[0]:
                best = (clearance, remove, add, pos)
            if clearance >= 0.6 * side:
                break
        assert best is not None
        _, remove, add, pos = best
        for e in remove:
            edges.remove(e)
        edges += add
        pts.append(pos)
    p = np.array(pts)
    graph = Graph.from_edges(edges, n)
    if not is_minimally_rigid(p, graph):  # a non-generic draw: vanishingly rare, try again
        return henneberg_2d(n, rng, side=side, split_probability=split_probability)
    return p, graph


def tetrahedral_insertion(n: int, rng: np.random.Generator, *, side: float = 1.0) -> tuple[FloatArray, Graph]:
    """A random minimally rigid 3D framework of n ≥ 4 agents: each new agent caps a face.

    Starts from a regular tetrahedron; each new agent joins the three agents of a random boundary
    face, placed outside that face so that it forms another tetrahedron (the paper's insertion).
    """
    if n < 4:
        raise ValueError("a 3D minimally rigid framework by insertion needs at least 4 agents")
    base = _regular_tetrahedron(side)
    pts = list(base)
    edges: list[tuple[int, int]] = [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)]
    # boundary faces with the agent opposite each (to know which side is outside)
    faces: list[tuple[int, int, int, int]] = [(0, 1, 2, 3), (0, 1, 3, 2), (1, 2, 3, 0), (0, 2, 3, 1)]
    height = side * np.sqrt(2.0 / 3.0)
    placed = np.empty((n, 3))
    placed[:4] = base
    while len(pts) < n:
        new = len(pts)
        # Capping a face in a concave part of the solid can land near an earlier agent: try a few
        # faces and keep the placement farthest from everyone (well-conditioned frameworks).
        best: tuple[float, int, FloatArray] | None = None
        for _ in range(12):
            fi = int(rng.integers(len(faces)))
            a, b, c, opposite = faces[fi]
            centre = (pts[a] + pts[b] + pts[c]) / 3
            normal = np.cross(pts[b] - pts[a], pts[c] - pts[a])
            normal /= np.linalg.norm(normal)
            if np.dot(pts[opposite] - centre, normal) > 0:
                normal = -normal
            pos = centre + normal * height * rng.uniform(0.8, 1.0) + rng.normal(0, 0.03 * side, 3)
            clearance = float(np.min(np.linalg.norm(placed[:new] - pos, axis=1)))
            if best is None or clearance > best[0]:
                best = (clearance, fi, pos)
            if clearance >= 0.7 * side:
                break
        assert best is not None
        _, fi, pos = best
        a, b, c, _ = faces.pop(fi)
        pts.append(pos)
        placed[new] = pos
        edges += [(a, new), (b, new), (c, new)]
        faces += [(a, b, new, c), (b, c, new, a), (a, c, new, b)]
    p = np.array(pts)
    graph = Graph.from_edges(edges, n)
    if not is_minimally_rigid(p, graph):
        return tetrahedral_insertion(n, rng, side=side)
    return p, graph


def _regular_tetrahedron(side: float) -> FloatArray:
    r = side / np.sqrt(3.0)
    ang = np.array([90.0, 210.0, 330.0]) * np.pi / 180
    base = np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros(3)], axis=1)
    top = np.array([[0.0, 0.0, side * np.sqrt(2.0 / 3.0)]])
    return np.vstack([base, top])
