"""Desired shapes: positions in the shape's own (body) frame plus a default sensing graph.

Every function returns a :class:`Shape`: ``points`` (n, m) in the frame they are given in, and
``graph``, the default edges (tail, head) when a scenario does not give its own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from guidance.graph import FloatArray, Graph

# The paper's incidence matrices, verbatim (rows agents, columns edges).
PAPER_TETRAHEDRON_B = np.array(
    [
        [-1, 0, -1, 1, 0, 0],
        [1, 1, 0, 0, 0, 1],
        [0, -1, 1, 0, 1, 0],
        [0, 0, 0, -1, -1, -1],
    ],
    dtype=float,
)
PAPER_HEXAGON_B = np.array(
    [
        [1, 0, 1, 0, 0, 0, 0, 0, 0],
        [-1, 1, 0, 0, 0, 1, 0, 0, 0],
        [0, -1, -1, 1, 1, 0, 0, 0, 0],
        [0, 0, 0, -1, 0, 0, 1, 1, 0],
        [0, 0, 0, 0, -1, -1, -1, 0, 1],
        [0, 0, 0, 0, 0, 0, 0, -1, -1],
    ],
    dtype=float,
)
# eq. (Bt): the acyclic triangle of the star proposition (agent 2 estimates two edges).
PAPER_TRIANGLE_ACYCLIC_B = np.array([[-1, 0, -1], [1, 1, 0], [0, -1, 1]], dtype=float)
PAPER_TRIANGLE_CYCLIC_B = np.array([[1, 0, -1], [-1, 1, 0], [0, -1, 1]], dtype=float)


@dataclass(frozen=True, eq=False)
class Shape:
    """Desired positions ``points`` (n, m) and a default sensing ``graph``."""

    points: FloatArray
    graph: Graph

    @property
    def n(self) -> int:
        return int(self.points.shape[0])

    @property
    def dimension(self) -> int:
        return int(self.points.shape[1])

    def centred(self) -> FloatArray:
        """Points in the body frame: the given frame moved to the centroid."""
        out: FloatArray = self.points - self.points.mean(axis=0)
        return out


def regular_polygon(sides: int, side: float) -> Shape:
    """A regular polygon (counter-clockwise from +x) triangulated by a zig-zag strip of diagonals.

    Boundary edges (i, i+1) plus n-3 diagonals: 2n-3 edges, minimally rigid.
    """
    if sides < 3:
        raise ValueError("a polygon needs at least 3 sides")
    radius = side / (2 * np.sin(np.pi / sides))
    ang = 2 * np.pi * np.arange(sides) / sides
    pts = np.stack([radius * np.cos(ang), radius * np.sin(ang)], axis=1)
    edges = [(i, (i + 1) % sides) for i in range(sides)]
    # zig-zag strip: (2, n), (3, n), (3, n-1), ... in 1-based numbering; n-3 diagonals
    diagonals: list[tuple[int, int]] = []
    a, b, advance_a = 1, sides - 1, True
    while len(diagonals) < sides - 3:
        diagonals.append((a, b))
        if advance_a:
            a += 1
        else:
            b -= 1
        advance_a = not advance_a
    return Shape(pts, Graph.from_edges(edges + diagonals, sides))


def triangle(side: float) -> Shape:
    """Equilateral triangle, counter-clockwise, edges (1,2), (2,3), (3,1): the cyclic case."""
    return Shape(regular_polygon(3, side).points, Graph.from_incidence(PAPER_TRIANGLE_CYCLIC_B))


def square(side: float, *, diagonal: bool = True) -> Shape:
    """Square counter-clockwise from the origin; with ``diagonal`` the edge (1, 3) makes it rigid."""
    pts = side * np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    edges = [(0, 1), (1, 2), (2, 3), (3, 0)] + ([(0, 2)] if diagonal else [])
    return Shape(pts, Graph.from_edges(edges, 4))


def tetrahedron(side: float) -> Shape:
    """Regular tetrahedron: base 1-2-3 in the xy-plane (counter-clockwise seen from +z, centred on
    the z axis), agent 4 on +z above the base centroid; edges as in the paper's eq. (Bex1)."""
    r = side / np.sqrt(3.0)
    ang = np.deg2rad([90.0, 210.0, 330.0])
    base = np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros(3)], axis=1)
    top = np.array([[0.0, 0.0, side * np.sqrt(2.0 / 3.0)]])
    return Shape(np.vstack([base, top]), Graph.from_incidence(PAPER_TETRAHEDRON_B))


def paper_hexagon(side: float) -> Shape:
    """The regular hexagon of the paper's Fig. (estiHex): agent 1 at -x, 6 at +x, 2 and 5 below,
    3 and 4 above; edges of its printed 6 x 9 incidence matrix."""
    h = side * np.sqrt(3.0) / 2
    pts = np.array(
        [[-side, 0.0], [-side / 2, -h], [-side / 2, h], [side / 2, h], [side / 2, -h], [side, 0.0]]
    )
    return Shape(pts, Graph.from_incidence(PAPER_HEXAGON_B))


def points(values: ArrayLike, graph: Graph | None = None) -> Shape:
    """Explicit points (n, m); without a graph, the shape has no default edges."""
    pts = np.asarray(values, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError(f"points must be an (n, 2) or (n, 3) array, got shape {pts.shape}")
    if graph is None:
        graph = Graph(pts.shape[0], np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp))
    return Shape(pts, graph)


def coincident_pairs(pts: FloatArray, *, tol: float = 1e-9) -> list[tuple[int, int]]:
    """Pairs of agents (0-based) closer than ``tol`` times the shape's size."""
    diff = pts[:, None, :] - pts[None, :, :]
    dist = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
    scale = max(float(dist.max()), 1e-300)
    i, j = np.nonzero(np.triu(dist <= tol * scale, k=1))
    return [(int(a), int(b)) for a, b in zip(i, j, strict=True)]
