"""Sensing graphs: incidence matrices, S1/S2, relative positions and distance errors.

Conventions follow the paper's Preliminaries. Agents are indexed from 0 in arrays. The incidence
matrix ``B`` has shape (n, E): ``B[i, k] = +1`` if agent i is the tail of edge k, ``-1`` if it is
the head. The relative position of edge k is ``z_k = p_tail - p_head`` (so ``z = B̄ᵀ p``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
IndexArray = NDArray[np.intp]


class GraphError(ValueError):
    """An incidence matrix or edge list that does not describe a simple graph.

    ``field`` names the offending part (``"incidence"``, ``"edges"``) and ``index`` the row or
    column (0-based) where it is known, so callers can point at the input.
    """

    def __init__(self, message: str, *, field: str, index: tuple[int, ...] | None = None):
        super().__init__(message)
        self.field = field
        self.index = index


@dataclass(frozen=True, eq=False)
class Graph:
    """An ordered edge set over ``n`` agents.

    ``tails[k]`` and ``heads[k]`` are the 0-based agents of edge k (arrays of shape (E,)).
    """

    n: int
    tails: IndexArray
    heads: IndexArray
    _incidence: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        tails = np.asarray(self.tails, dtype=np.intp).copy()
        heads = np.asarray(self.heads, dtype=np.intp).copy()
        tails.setflags(write=False)
        heads.setflags(write=False)
        object.__setattr__(self, "tails", tails)
        object.__setattr__(self, "heads", heads)
        _check_edges(self.n, tails, heads)
        object.__setattr__(self, "_incidence", _incidence(self.n, tails, heads))

    @property
    def num_edges(self) -> int:
        return int(self.tails.shape[0])

    @property
    def B(self) -> FloatArray:
        """Incidence matrix (n, E), +1 at the tail, -1 at the head. Read-only."""
        return self._incidence

    @property
    def S1(self) -> FloatArray:
        """B with its -1 entries set to 0 (n, E): the tails, i.e. the estimating agents."""
        return np.clip(self._incidence, 0.0, None)

    @property
    def S2(self) -> FloatArray:
        """S2 = B - S1 (n, E): -1 at the heads."""
        return np.clip(self._incidence, None, 0.0)

    @property
    def edges(self) -> list[tuple[int, int]]:
        """Edges as 0-based (tail, head) pairs."""
        return [(int(t), int(h)) for t, h in zip(self.tails, self.heads, strict=True)]

    def edge_names(self) -> list[str]:
        """User-facing edge names "i-j" (tail-head, agents numbered from 1)."""
        return [f"{t + 1}-{h + 1}" for t, h in self.edges]

    def degrees(self) -> IndexArray:
        return np.bincount(np.concatenate([self.tails, self.heads]), minlength=self.n)

    def reversed(self) -> Graph:
        """The same graph with every edge reversed (the other end of each edge estimates)."""
        return Graph(self.n, self.heads, self.tails)

    def is_connected(self) -> bool:
        if self.n == 0:
            return False
        adjacency: list[list[int]] = [[] for _ in range(self.n)]
        for t, h in self.edges:
            adjacency[t].append(h)
            adjacency[h].append(t)
        seen = {0}
        stack = [0]
        while stack:
            for j in adjacency[stack.pop()]:
                if j not in seen:
                    seen.add(j)
                    stack.append(j)
        return len(seen) == self.n

    @staticmethod
    def from_edges(edges: Sequence[Sequence[int]], n: int | None = None, *, base: int = 0) -> Graph:
        """Graph from (tail, head) pairs numbered from ``base`` (1 for user-facing lists)."""
        arr = np.asarray(edges, dtype=np.intp).reshape(-1, 2) - base
        if n is None:
            n = int(arr.max()) + 1 if arr.size else 0
        return Graph(n, arr[:, 0], arr[:, 1])

    @staticmethod
    def from_incidence(B: ArrayLike) -> Graph:
        """Graph from an incidence matrix given verbatim (rows agents, columns edges)."""
        mat = np.asarray(B, dtype=np.float64)
        if mat.ndim != 2:
            raise GraphError(f"incidence must be a 2-D matrix, got {mat.ndim} dimensions", field="incidence")
        bad = ~np.isin(mat, (-1.0, 0.0, 1.0))
        if bad.any():
            i, k = (int(x) for x in np.argwhere(bad)[0])
            raise GraphError(
                f"incidence entries must be -1, 0 or +1; row {i + 1}, column {k + 1} is {mat[i, k]:g}",
                field="incidence",
                index=(i, k),
            )
        tails = np.full(mat.shape[1], -1, dtype=np.intp)
        heads = np.full(mat.shape[1], -1, dtype=np.intp)
        for k in range(mat.shape[1]):
            plus = np.flatnonzero(mat[:, k] == 1.0)
            minus = np.flatnonzero(mat[:, k] == -1.0)
            if plus.size != 1 or minus.size != 1:
                raise GraphError(
                    f"incidence column {k + 1} must hold exactly one +1 (tail) and one -1 (head); "
                    f"it has {plus.size} and {minus.size}",
                    field="incidence",
                    index=(k,),
                )
            tails[k], heads[k] = plus[0], minus[0]
        return Graph(mat.shape[0], tails, heads)


def _check_edges(n: int, tails: IndexArray, heads: IndexArray) -> None:
    if tails.shape != heads.shape or tails.ndim != 1:
        raise GraphError("tails and heads must be 1-D arrays of one length", field="edges")
    for k, (t, h) in enumerate(zip(tails, heads, strict=True)):
        if not (0 <= t < n and 0 <= h < n):
            raise GraphError(
                f"edge {k + 1} ({t + 1}, {h + 1}) names an agent outside 1..{n}", field="edges", index=(k,)
            )
        if t == h:
            raise GraphError(f"edge {k + 1} joins agent {t + 1} to itself", field="edges", index=(k,))
    key = np.minimum(tails, heads) * max(n, 1) + np.maximum(tails, heads)
    _, first, counts = np.unique(key, return_index=True, return_counts=True)
    if (counts > 1).any():
        dup_key = key[first[counts > 1][0]]
        ks = np.flatnonzero(key == dup_key)
        raise GraphError(
            f"edges {ks[0] + 1} and {ks[1] + 1} join the same agents "
            f"({tails[ks[0]] + 1}, {heads[ks[0]] + 1})",
            field="edges",
            index=(int(ks[1]),),
        )


def _incidence(n: int, tails: IndexArray, heads: IndexArray) -> FloatArray:
    B = np.zeros((n, tails.shape[0]))
    cols = np.arange(tails.shape[0])
    B[tails, cols] = 1.0
    B[heads, cols] = -1.0
    B.setflags(write=False)
    return B


def relative_positions(p: FloatArray, graph: Graph) -> FloatArray:
    """z (..., E, m): z_k = p_tail - p_head for positions p (..., n, m) (leading axes: samples)."""
    z: FloatArray = p[..., graph.tails, :] - p[..., graph.heads, :]
    return z


def squared_errors(z: FloatArray, d2: FloatArray) -> FloatArray:
    """e (..., E): e_k = ||z_k||² - d_k² (units²) for z (..., E, m)."""
    e: FloatArray = np.einsum("...ij,...ij->...i", z, z) - d2
    return e


def distance_errors(z: FloatArray, d: FloatArray) -> FloatArray:
    """||z_k|| - d_k (E,) in length units."""
    out: FloatArray = np.sqrt(np.einsum("ij,ij->i", z, z)) - d
    return out


def kron_m(A: FloatArray, m: int) -> FloatArray:
    """Ā = A ⊗ I_m, the paper's bar notation."""
    out: FloatArray = np.kron(A, np.eye(m)).astype(np.float64, copy=False)
    return out


def D_z(z: FloatArray) -> FloatArray:
    """The paper's block-diagonal D_z (E·m, E) for z (E, m)."""
    E, m = z.shape
    out = np.zeros((E * m, E))
    out[np.arange(E * m), np.repeat(np.arange(E), m)] = z.ravel()
    return out
