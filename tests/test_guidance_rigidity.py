"""Rigidity: a catalogue of frameworks in the manner of PyRigi, random minimally rigid constructions
(Henneberg in 2D, tetrahedral insertion in 3D) and the rigidity matrix as the edge function's
Jacobian / 2."""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from guidance import shapes
from guidance.graph import Graph
from guidance.rigidity import (
    check_rigidity,
    full_rank,
    henneberg_2d,
    is_infinitesimally_rigid,
    is_minimally_rigid,
    rigidity_matrix,
    tetrahedral_insertion,
    trivial_motions,
)
from tests import reference as ref


@dataclass(frozen=True)
class Case:
    points: np.ndarray
    edges: list[tuple[int, int]]
    rank: int
    infinitesimally_rigid: bool
    minimally_rigid: bool


def _complete(n: int) -> list[tuple[int, int]]:
    return [(i, j) for i in range(n) for j in range(i + 1, n)]


def _polygon(n: int, radius: float = 1.0, phase: float = 0.0) -> np.ndarray:
    a = phase + 2 * np.pi * np.arange(n) / n
    return np.stack([radius * np.cos(a), radius * np.sin(a)], axis=1)


_SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
_SQUARE_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0)]
_OCTAHEDRON = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
_OCTAHEDRON_EDGES = [(i, j) for i, j in _complete(6) if j != i + 1 or i % 2 == 1]  # all but antipodes
_K33 = [(i, j) for i in range(3) for j in range(3, 6)]
_GENERIC_6 = np.array([[0.0, 0.0], [3.1, 0.4], [1.2, 2.7], [4.4, 3.3], [-0.8, 3.9], [2.5, -2.2]])
_TET = np.array([[0.0, 0, 0], [1, 0, 0], [0.3, 0.9, 0], [0.4, 0.3, 0.8]])

CATALOGUE: dict[str, Case] = {
    # 2D
    "edge": Case(np.array([[0.0, 0.0], [2.0, 1.0]]), [(0, 1)], 1, True, True),
    "square without diagonal (flexible)": Case(_SQUARE, _SQUARE_EDGES, 4, False, False),
    "square with diagonal": Case(_SQUARE, [*_SQUARE_EDGES, (0, 2)], 5, True, True),
    "triangle": Case(_polygon(3), _complete(3), 3, True, True),
    "collinear triangle": Case(np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]]), _complete(3), 2, False, False),
    "two triangles sharing a vertex": Case(
        np.array([[0.0, 0.0], [1.0, 0.2], [0.4, 1.0], [2.0, -0.5], [2.1, 0.9]]),
        [(0, 1), (1, 2), (2, 0), (1, 3), (3, 4), (4, 1)],
        6,
        False,
        False,
    ),
    "K4 in 2D (rigid, not minimal)": Case(
        _SQUARE + np.array([[0, 0], [0, 0], [0.3, 0], [0, 0]]), _complete(4), 5, True, False
    ),
    "hexagon ring (flexible)": Case(_polygon(6), [(i, (i + 1) % 6) for i in range(6)], 6, False, False),
    "K33 generic": Case(_GENERIC_6, _K33, 9, True, True),
    "K33 on a conic (Bolker-Roth)": Case(_polygon(6, 2.0, 0.1), _K33, 8, False, False),
    "two disjoint triangles": Case(
        np.array([[0.0, 0], [1, 0], [0, 1], [5, 5], [6, 5], [5, 6]]),
        [(0, 1), (1, 2), (2, 0), (3, 4), (4, 5), (5, 3)],
        6,
        False,
        False,
    ),
    # 3D
    "tetrahedron": Case(_TET, _complete(4), 6, True, True),
    "triangle in 3D": Case(_TET[:3], _complete(3), 3, True, True),
    "coplanar K4 in 3D": Case(_TET * [1, 1, 0], _complete(4), 5, False, False),
    "octahedron": Case(_OCTAHEDRON, _OCTAHEDRON_EDGES, 12, True, True),
    "octahedron minus an edge": Case(_OCTAHEDRON, _OCTAHEDRON_EDGES[1:], 11, False, False),
    "irregular octahedron": Case(
        _OCTAHEDRON * [1.3, 0.8, 1.1] + np.array([[0.1, 0.2, 0], [0, 0.1, 0.2], [0.2, 0, 0.1]] * 2),
        _OCTAHEDRON_EDGES,
        12,
        True,
        True,
    ),
    "triangular bipyramid": Case(
        np.vstack([np.hstack([_polygon(3), np.zeros((3, 1))]), [[0.1, 0.0, 1.0], [0.0, 0.1, -1.2]]]),
        [*_complete(3), (0, 3), (1, 3), (2, 3), (0, 4), (1, 4), (2, 4)],
        9,
        True,
        True,
    ),
    "K5 in 3D (rigid, not minimal)": Case(np.vstack([_TET, [[0.7, 0.5, -0.6]]]), _complete(5), 9, True, False),
    "two tetrahedra hinged on an edge": Case(
        np.vstack([_TET, [[0.6, -0.8, 0.3], [0.2, -0.5, -0.7]]]),
        [*_complete(4), (0, 4), (1, 4), (0, 5), (1, 5), (4, 5)],
        11,
        False,
        False,
    ),
}


@pytest.mark.parametrize("name", list(CATALOGUE))
def test_catalogue(name: str) -> None:
    case = CATALOGUE[name]
    g = Graph.from_edges(case.edges, len(case.points))
    report = check_rigidity(case.points, g)
    n, m = case.points.shape
    assert report.required_rank == full_rank(n, m)
    assert report.rank == case.rank
    # the rank of the paper's D_zᵀ B̄ᵀ computed independently
    assert np.linalg.matrix_rank(ref.rigidity_matrix(g.B, case.points), tol=1e-9) == case.rank
    assert report.num_edges == len(case.edges)
    assert report.infinitesimally_rigid is case.infinitesimally_rigid
    assert report.minimally_rigid is case.minimally_rigid
    assert is_infinitesimally_rigid(case.points, g) is case.infinitesimally_rigid
    assert is_minimally_rigid(case.points, g) is case.minimally_rigid


def test_disconnected_rigid_pieces_are_not_rigid() -> None:
    """Two far-apart edges in 2D with n = 2 pieces: each piece is rigid, the whole is not."""
    p = np.array([[0.0, 0], [1, 0], [5, 5], [6, 5]])
    report = check_rigidity(p, Graph.from_edges([(0, 1), (2, 3)], 4))
    assert report.rank == 2 and not report.connected and not report.infinitesimally_rigid


def test_no_edges() -> None:
    assert check_rigidity(np.zeros((1, 2)), Graph.from_edges([], 1)).infinitesimally_rigid
    report = check_rigidity(np.eye(3)[:, :2], Graph.from_edges([], 3))
    assert report.rank == 0 and not report.infinitesimally_rigid


@pytest.mark.parametrize(
    ("n", "m", "expected"),
    [(1, 2, 0), (2, 2, 1), (3, 2, 3), (7, 2, 11), (1, 3, 0), (2, 3, 1), (3, 3, 3), (4, 3, 6), (9, 3, 21)],
)
def test_full_rank(n: int, m: int, expected: int) -> None:
    assert full_rank(n, m) == expected
    assert trivial_motions(n, m) == n * m - expected


@pytest.mark.parametrize("sides", range(3, 13))
def test_regular_polygons_are_minimally_rigid(sides: int) -> None:
    s = shapes.regular_polygon(sides, 4.0)
    report = check_rigidity(s.points, s.graph)
    assert report.minimally_rigid
    assert s.graph.num_edges == 2 * sides - 3 == report.rank
    np.testing.assert_allclose(np.linalg.norm(s.points[1:] - s.points[:-1], axis=1), 4.0)
    assert _laman(sides, s.graph.edges)


def test_paper_shapes_are_minimally_rigid() -> None:
    for s in (shapes.paper_hexagon(50), shapes.tetrahedron(70), shapes.tetrahedron(25), shapes.triangle(3.0)):
        assert check_rigidity(s.points, s.graph).minimally_rigid
    hexagon = shapes.paper_hexagon(50)
    assert check_rigidity(hexagon.points, hexagon.graph.reversed()).minimally_rigid
    tet = shapes.tetrahedron(70)
    np.testing.assert_allclose(np.linalg.norm(ref.z_of(tet.graph.B, tet.points).reshape(-1, 3), axis=1), 70)
    # edges 1-2, 2-3, 1-3, 3-4, 3-5, 2-5, 4-5, 4-6, 5-6 of the regular hexagon of side 50
    r3 = 50 * np.sqrt(3)
    np.testing.assert_allclose(
        np.linalg.norm(ref.z_of(hexagon.graph.B, hexagon.points).reshape(-1, 2), axis=1),
        [50, r3, 50, 50, 100, 50, r3, 50, 50],
    )
    flexible = shapes.square(2.0, diagonal=False)
    assert not check_rigidity(flexible.points, flexible.graph).infinitesimally_rigid
    assert check_rigidity(shapes.square(2.0).points, shapes.square(2.0).graph).minimally_rigid


# --- random constructions ----------------------------------------------------------------------


def _laman(n: int, edges: list[tuple[int, int]]) -> bool:
    """Laman's count: every subset of k ≥ 2 agents spans at most 2k - 3 edges (exhaustive)."""
    for k in range(2, n + 1):
        for subset in itertools.combinations(range(n), k):
            s = set(subset)
            if sum(1 for a, b in edges if a in s and b in s) > 2 * k - 3:
                return False
    return True


def _generic_rank(graph: Graph, m: int, seed: int) -> int:
    """Rank of R at random positions: rigidity of a graph is generic."""
    p = np.random.default_rng(seed).normal(size=(graph.n, m))
    return int(np.linalg.matrix_rank(ref.rigidity_matrix(graph.B, p), tol=1e-8))


@pytest.mark.parametrize("n", [2, 3, 5, 8, 20, 60])
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("split", [0.0, 0.3, 1.0])
def test_henneberg_2d(n: int, seed: int, split: float) -> None:
    p, g = henneberg_2d(n, np.random.default_rng(seed), side=3.0, split_probability=split)
    assert p.shape == (n, 2) and g.n == n
    assert g.num_edges == 2 * n - 3
    report = check_rigidity(p, g)
    assert report.minimally_rigid and report.rank == 2 * n - 3
    assert np.linalg.matrix_rank(ref.rigidity_matrix(g.B, p), tol=1e-9) == 2 * n - 3
    assert _generic_rank(g, 2, seed + 100) == 2 * n - 3
    if n <= 8:
        assert _laman(n, g.edges)
    if split == 0.0:
        # vertex additions only: agent j > 1 joins exactly two earlier, adjacent agents
        undirected = {frozenset(e) for e in g.edges}
        for j in range(2, n):
            earlier = [a for a, b in g.edges if b == j and a < j] + [b for a, b in g.edges if a == j and b < j]
            assert len(earlier) == 2 and frozenset(earlier) in undirected
    # the construction places agents about `side` apart: no two coincide
    dist = np.linalg.norm(p[:, None] - p[None], axis=2) + np.eye(n) * 1e9
    assert dist.min() > 1e-3


@pytest.mark.parametrize("n", [4, 5, 7, 12, 40])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tetrahedral_insertion(n: int, seed: int) -> None:
    p, g = tetrahedral_insertion(n, np.random.default_rng(seed), side=2.0)
    assert p.shape == (n, 3) and g.n == n
    assert g.num_edges == 3 * n - 6
    report = check_rigidity(p, g)
    assert report.minimally_rigid and report.rank == 3 * n - 6
    assert _generic_rank(g, 3, seed + 100) == 3 * n - 6
    undirected = {frozenset(e) for e in g.edges}
    # the base is a regular tetrahedron of the given side
    for a, b in _complete(4):
        assert frozenset((a, b)) in undirected
        assert np.linalg.norm(p[a] - p[b]) == pytest.approx(2.0, rel=1e-12)
    # every later agent caps a face: three earlier neighbours, pairwise adjacent (a new tetrahedron)
    for j in range(4, n):
        nbrs = sorted({a for a, b in g.edges if b == j and a < j} | {b for a, b in g.edges if a == j and b < j})
        assert len(nbrs) == 3
        assert all(frozenset(pair) in undirected for pair in itertools.combinations(nbrs, 2))
        # and lies off the plane of that face
        a, b, c = p[nbrs]
        normal = np.cross(b - a, c - a)
        assert abs(np.dot(p[j] - a, normal)) / np.linalg.norm(normal) > 0.1


def test_constructions_reject_too_few_agents() -> None:
    with pytest.raises(ValueError):
        henneberg_2d(1, np.random.default_rng(0))
    with pytest.raises(ValueError):
        tetrahedral_insertion(3, np.random.default_rng(0))


# --- the rigidity matrix -----------------------------------------------------------------------


@st.composite
def frameworks(draw: st.DrawFn) -> tuple[np.ndarray, Graph]:
    m = draw(st.sampled_from([2, 3]))
    n = draw(st.integers(2, 8))
    pairs = _complete(n)
    chosen = draw(st.lists(st.sampled_from(pairs), min_size=1, max_size=len(pairs), unique=True))
    flips = draw(st.lists(st.booleans(), min_size=len(chosen), max_size=len(chosen)))
    edges = [(j, i) if f else (i, j) for (i, j), f in zip(chosen, flips, strict=True)]
    seed = draw(st.integers(0, 2**32 - 1))
    scale = draw(st.floats(0.1, 100.0))
    p = np.random.default_rng(seed).normal(size=(n, m)) * scale
    return p, Graph.from_edges(edges, n)


@settings(max_examples=30, deadline=None)
@given(frameworks())
def test_rigidity_matrix_is_half_the_edge_function_jacobian(framework: tuple[np.ndarray, Graph]) -> None:
    p, g = framework
    n, m = p.shape
    R = rigidity_matrix(p, g)
    assert R.shape == (g.num_edges, n * m)
    np.testing.assert_allclose(R, ref.rigidity_matrix(g.B, p), rtol=0, atol=1e-12 * np.abs(p).max())
    # central differences are exact for the quadratic f up to rounding
    h = 1e-3 * max(1.0, float(np.abs(p).max()))
    x = p.ravel()
    J = np.empty((g.num_edges, n * m))
    for j in range(n * m):
        dx = np.zeros(n * m)
        dx[j] = h
        J[:, j] = (ref.edge_function(g.edges, x + dx, m) - ref.edge_function(g.edges, x - dx, m)) / (2 * h)
    np.testing.assert_allclose(J / 2, R, rtol=0, atol=1e-7 * max(1.0, float(np.abs(p).max())))


@settings(max_examples=30, deadline=None)
@given(frameworks(), st.integers(0, 2**32 - 1))
def test_rigid_motions_are_in_the_kernel(framework: tuple[np.ndarray, Graph], seed: int) -> None:
    """R(z) δp = 0 for every infinitesimal translation and rotation δp_i = t + W p_i (W skew)."""
    p, g = framework
    n, m = p.shape
    rng = np.random.default_rng(seed)
    t = rng.normal(size=m)
    W = rng.normal(size=(m, m))
    W = W - W.T
    dp = t + p @ W.T
    R = rigidity_matrix(p, g)
    assert np.abs(R @ dp.ravel()).max() <= 1e-10 * max(1.0, float(np.abs(p).max()) ** 2)
    # and the rank never exceeds n·m minus the rigid motions
    assert check_rigidity(p, g).rank <= full_rank(n, m)


@pytest.mark.parametrize(("m", "n"), [(2, 400), (3, 260)])
def test_rank_of_large_frameworks(m: int, n: int) -> None:
    """Above a few hundred coordinates the rank comes from a sparse eigen-solver: it must agree with
    a dense SVD, for a minimally rigid framework and for the same one with an edge removed."""
    rng = np.random.default_rng(n)
    p, g = henneberg_2d(n, rng) if m == 2 else tetrahedral_insertion(n, rng)
    required = full_rank(n, m)
    report = check_rigidity(p, g)
    assert report.rank == required and report.minimally_rigid
    dense = np.linalg.svd(ref.rigidity_matrix(g.B, p), compute_uv=False)
    assert int(np.sum(dense > 1e-9 * dense[0])) == required
    k = int(rng.integers(g.num_edges))
    fewer = Graph.from_edges([e for j, e in enumerate(g.edges) if j != k], n)
    flexible = check_rigidity(p, fewer)
    assert flexible.rank == required - 1 and not flexible.infinitesimally_rigid
    if m == 2:
        # a degree-2 agent moved onto the line through its two neighbours: a rank drop at these
        # positions only, which the sparse path must see
        j = next(j for j in range(n) if len(_neighbours(g, j)) == 2)
        a, b = _neighbours(g, j)
        q = p.copy()
        q[j] = q[a] + 0.37 * (q[b] - q[a])
        assert check_rigidity(q, g).rank == required - 1


def _neighbours(g: Graph, j: int) -> list[int]:
    return [b for a, b in g.edges if a == j] + [a for a, b in g.edges if b == j]
