"""Graphs: incidence matrices from edges and verbatim, S1/S2, relative positions, errors, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from guidance import shapes
from guidance.graph import (
    D_z,
    Graph,
    GraphError,
    distance_errors,
    kron_m,
    relative_positions,
    squared_errors,
)
from tests import reference as ref

PAPER_MATRICES = {
    "tetrahedron": shapes.PAPER_TETRAHEDRON_B,
    "hexagon": shapes.PAPER_HEXAGON_B,
    "triangle-acyclic": shapes.PAPER_TRIANGLE_ACYCLIC_B,
    "triangle-cyclic": shapes.PAPER_TRIANGLE_CYCLIC_B,
}


@st.composite
def simple_graphs(draw: st.DrawFn) -> tuple[int, list[tuple[int, int]]]:
    """A random simple graph: n agents, distinct unordered pairs, each with a random direction."""
    n = draw(st.integers(2, 9))
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    chosen = draw(st.lists(st.sampled_from(pairs), min_size=1, max_size=len(pairs), unique=True))
    flips = draw(st.lists(st.booleans(), min_size=len(chosen), max_size=len(chosen)))
    return n, [(j, i) if f else (i, j) for (i, j), f in zip(chosen, flips, strict=True)]


@settings(max_examples=30, deadline=None)
@given(simple_graphs())
def test_incidence_from_edges_matches_definition(graph_data: tuple[int, list[tuple[int, int]]]) -> None:
    n, edges = graph_data
    g = Graph.from_edges(edges, n)
    B = ref.incidence(n, edges)
    np.testing.assert_array_equal(g.B, B)
    # every column: exactly one +1 (tail) and one -1 (head), so columns sum to 0
    np.testing.assert_array_equal(g.B.sum(axis=0), np.zeros(len(edges)))
    # verbatim round trip
    g2 = Graph.from_incidence(B)
    assert g2.n == n and g2.edges == edges
    np.testing.assert_array_equal(g2.B, g.B)
    # 1-based user numbering gives the same graph
    g3 = Graph.from_edges([(t + 1, h + 1) for t, h in edges], n, base=1)
    np.testing.assert_array_equal(g3.B, g.B)
    assert g.edge_names() == [f"{t + 1}-{h + 1}" for t, h in edges]


@settings(max_examples=30, deadline=None)
@given(simple_graphs())
def test_s1_s2_split(graph_data: tuple[int, list[tuple[int, int]]]) -> None:
    n, edges = graph_data
    g = Graph.from_edges(edges, n)
    S1, S2 = ref.split_incidence(ref.incidence(n, edges))
    np.testing.assert_array_equal(g.S1, S1)
    np.testing.assert_array_equal(g.S2, S2)
    np.testing.assert_array_equal(g.S1 + g.S2, g.B)
    # S1 marks the tails (the estimating agents), S2 the heads with -1
    for k, (t, h) in enumerate(edges):
        assert g.S1[t, k] == 1 and g.S1[:, k].sum() == 1
        assert g.S2[h, k] == -1 and g.S2[:, k].sum() == -1


@settings(max_examples=30, deadline=None)
@given(simple_graphs(), st.integers(2, 3), st.integers(0, 2**32 - 1))
def test_relative_positions_errors_and_kron(graph_data: tuple[int, list[tuple[int, int]]], m: int, seed: int) -> None:
    n, edges = graph_data
    rng = np.random.default_rng(seed)
    g = Graph.from_edges(edges, n)
    p = rng.normal(size=(n, m)) * 10
    d = rng.uniform(0.5, 5, len(edges))
    z = relative_positions(p, g)
    # z = B̄ᵀ p with the dense Kronecker product
    np.testing.assert_allclose(z.ravel(), ref.z_of(g.B, p), rtol=0, atol=1e-12)
    for k, (t, h) in enumerate(edges):
        np.testing.assert_array_equal(z[k], p[t] - p[h])
    np.testing.assert_allclose(squared_errors(z, d**2), ref.errors(z.ravel(), d**2, m), atol=1e-10)
    np.testing.assert_allclose(distance_errors(z, d), np.linalg.norm(z, axis=1) - d, atol=1e-12)
    np.testing.assert_array_equal(kron_m(g.B, m), ref.bar(g.B, m))
    np.testing.assert_array_equal(D_z(z), ref.D(z.ravel(), m))


@pytest.mark.parametrize("name", list(PAPER_MATRICES))
def test_paper_matrices_verbatim(name: str) -> None:
    B = PAPER_MATRICES[name]
    g = Graph.from_incidence(B)
    np.testing.assert_array_equal(g.B, B)
    for k, (t, h) in enumerate(g.edges):
        assert B[t, k] == 1 and B[h, k] == -1
    np.testing.assert_array_equal(Graph.from_edges(g.edges, g.n).B, B)
    assert g.is_connected()


def test_paper_matrices_edges_spelled_out() -> None:
    """The paper's matrices read column by column (1-based tail-head as printed)."""
    assert Graph.from_incidence(shapes.PAPER_TETRAHEDRON_B).edge_names() == ["2-1", "2-3", "3-1", "1-4", "3-4", "2-4"]
    assert Graph.from_incidence(shapes.PAPER_HEXAGON_B).edge_names() == [
        "1-2", "2-3", "1-3", "3-4", "3-5", "2-5", "4-5", "4-6", "5-6",
    ]  # fmt: skip
    # Fig. (estiHex) draws the arrows 1/2, 2/3, 1/3, 3/4, 3/5, 2/5, 4/5, 4/6, 5/6: same edges
    acyclic = Graph.from_incidence(shapes.PAPER_TRIANGLE_ACYCLIC_B)
    assert acyclic.edge_names() == ["2-1", "2-3", "3-1"]
    np.testing.assert_array_equal(acyclic.S1, [[0, 0, 0], [1, 1, 0], [0, 0, 1]])  # eq. (Bt)
    np.testing.assert_array_equal(Graph.from_incidence(shapes.PAPER_TRIANGLE_CYCLIC_B).S1, np.eye(3))


def test_reversed_negates_incidence_and_swaps_estimators() -> None:
    g = Graph.from_incidence(shapes.PAPER_HEXAGON_B)
    r = g.reversed()
    np.testing.assert_array_equal(r.B, -g.B)
    np.testing.assert_array_equal(r.S1, -g.S2)
    np.testing.assert_array_equal(r.reversed().B, g.B)


def test_degrees_and_connectivity() -> None:
    g = Graph.from_incidence(shapes.PAPER_HEXAGON_B)
    np.testing.assert_array_equal(g.degrees(), np.abs(g.B).sum(axis=1))
    np.testing.assert_array_equal(g.degrees(), [2, 3, 4, 3, 4, 2])
    two_parts = Graph.from_edges([(0, 1), (2, 3)], 4)
    assert not two_parts.is_connected()
    assert Graph.from_edges([(0, 1), (2, 3), (1, 2)], 4).is_connected()
    isolated = Graph.from_edges([(0, 1)], 3)
    assert not isolated.is_connected()


def test_incidence_is_read_only() -> None:
    g = Graph.from_edges([(0, 1), (1, 2)], 3)
    with pytest.raises(ValueError):
        g.B[0, 0] = 5.0
    with pytest.raises(ValueError):
        g.tails[0] = 2


# --- bad input ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("matrix", "index"),
    [
        ([[1, 0], [-1, 2], [0, -2]], (1, 1)),
        ([[1, 0.5], [-1, 0], [0, -0.5]], (0, 1)),
        ([[1, 0], [-1, 1], [0, float("nan")]], (2, 1)),
    ],
)
def test_bad_entries(matrix: list[list[float]], index: tuple[int, int]) -> None:
    with pytest.raises(GraphError) as info:
        Graph.from_incidence(matrix)
    assert info.value.field == "incidence"
    assert info.value.index == index


@pytest.mark.parametrize(
    ("matrix", "column"),
    [
        ([[1, 1], [-1, 1], [0, -1]], 1),  # two tails
        ([[1, -1], [-1, -1], [0, 1]], 1),  # two heads
        ([[1, 0], [-1, 0], [0, 0]], 1),  # empty column
        ([[1, 1], [0, -1], [0, 0]], 0),  # a tail without a head
        ([[0, 1], [-1, -1], [0, 0]], 0),  # a head without a tail
        ([[1, 1, 1], [-1, 0, -1], [0, -1, 1]], 2),  # two +1 in the last column
    ],
)
def test_bad_columns(matrix: list[list[float]], column: int) -> None:
    with pytest.raises(GraphError) as info:
        Graph.from_incidence(matrix)
    assert info.value.field == "incidence"
    assert info.value.index == (column,)


def test_incidence_must_be_a_matrix() -> None:
    with pytest.raises(GraphError) as info:
        Graph.from_incidence([1, -1, 0])
    assert info.value.field == "incidence"


def test_self_loop() -> None:
    with pytest.raises(GraphError) as info:
        Graph.from_edges([(0, 1), (1, 2), (2, 2)], 3)
    assert info.value.field == "edges"
    assert info.value.index == (2,)
    with pytest.raises(GraphError) as info:
        Graph(3, np.array([1]), np.array([1]))
    assert info.value.index == (0,)


@pytest.mark.parametrize(
    ("edges", "second"),
    [
        ([(0, 1), (1, 2), (0, 1)], 2),  # same direction
        ([(0, 1), (1, 2), (2, 3), (2, 1)], 3),  # opposite direction is the same undirected edge
        ([(3, 0), (0, 1), (1, 2), (0, 3)], 3),
    ],
)
def test_duplicate_edges(edges: list[tuple[int, int]], second: int) -> None:
    with pytest.raises(GraphError) as info:
        Graph.from_edges(edges, 4)
    assert info.value.field == "edges"
    assert info.value.index == (second,)


def test_duplicate_columns_in_incidence() -> None:
    B = [[1, 0, 1], [-1, 1, -1], [0, -1, 0]]
    with pytest.raises(GraphError) as info:
        Graph.from_incidence(B)
    assert info.value.field == "edges"
    assert info.value.index == (2,)


@pytest.mark.parametrize(
    ("edges", "n", "bad"),
    [
        ([(0, 1), (1, 3)], 3, 1),
        ([(0, 1), (-1, 2)], 3, 1),
        ([(5, 0)], 3, 0),
    ],
)
def test_out_of_range_agents(edges: list[tuple[int, int]], n: int, bad: int) -> None:
    with pytest.raises(GraphError) as info:
        Graph.from_edges(edges, n)
    assert info.value.field == "edges"
    assert info.value.index == (bad,)


def test_out_of_range_with_one_based_numbering() -> None:
    # 1-based user lists: agent 0 does not exist, agent n does
    Graph.from_edges([(1, 2), (2, 3)], 3, base=1)
    with pytest.raises(GraphError) as info:
        Graph.from_edges([(1, 2), (0, 3)], 3, base=1)
    assert info.value.index == (1,)
    with pytest.raises(GraphError) as info:
        Graph.from_edges([(1, 2), (2, 4)], 3, base=1)
    assert info.value.index == (1,)


def test_graph_error_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="itself"):
        Graph.from_edges([(1, 1)], 2)
