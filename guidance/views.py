"""Each agent's view of its edges: what a law is evaluated from when the network is not perfect.

A distributed law needs, for each agent i, only the relative positions of its own edges as i
measures them and i's own velocity (and, for a law that declares ``uses_relative_velocity``, the
relative velocities of its edges). :class:`View` holds exactly that, edge by edge and end by end:
the tail and the head of edge k measure the same z_k = p_tail - p_head (m) each in their own way
(delayed, held, noisy, biased, in a rotated frame). A law's ``rates_view(view, s)`` (see
:class:`guidance.laws.PerAgentLaw`) evaluates agent i's output from the rows of ``view`` that i
owns; ``rates(p, v, s)`` is the same law on a perfect network, ``rates_view(perfect_view(p, v), s)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse

from guidance.graph import FloatArray, Graph


@dataclass(frozen=True, eq=False)
class View:
    """What every agent knows at one evaluation.

    z_tail (E, m): z_k as the tail of edge k measures it, world axes as the tail believes them (m).
    z_head (E, m): the same edge as its head measures it. v (n, m): each agent's own velocity (m/s).
    seen_tail, seen_head (E,): 1.0 where that end has a measurement of edge k, 0.0 where the edge
    is lost to it (out of sensing range, or nothing received yet); a lost edge drops out of that
    agent's terms (its z rows are zero).
    zdot_tail, zdot_head (E, m): ż_k = v_tail - v_head as each end measured it with the same
    measurement as its z (the same latency, dropout and heading; zero where the edge is lost) (m/s);
    None unless the law declares ``uses_relative_velocity``.
    """

    z_tail: FloatArray
    z_head: FloatArray
    v: FloatArray
    seen_tail: FloatArray
    seen_head: FloatArray
    zdot_tail: FloatArray | None = None
    zdot_head: FloatArray | None = None


def perfect_view(p: FloatArray, v: FloatArray, graph: Graph, relative_velocity: bool = False) -> View:
    """The view of a perfect network: every agent measures the true z = Bᵀ p and its true velocity
    (and, with ``relative_velocity``, the true ż = Bᵀ v)."""
    p, v = np.asarray(p), np.asarray(v)
    z = p[graph.tails] - p[graph.heads]
    ones = np.ones(graph.num_edges)
    if not relative_velocity:
        return View(z, z, v, ones, ones)
    zdot = v[graph.tails] - v[graph.heads]
    return View(z, z, v, ones, ones, zdot, zdot)


def uses_relative_velocity(law: object) -> bool:
    """Whether a law's ``rates_view`` reads ``View.zdot_tail`` and ``zdot_head``: the law declares
    it with ``uses_relative_velocity = True`` (default False: the network then keeps no velocity
    history and measures none)."""
    declared = getattr(law, "uses_relative_velocity", False)
    if not isinstance(declared, bool):
        raise TypeError(f"uses_relative_velocity is True or False, got {declared!r}")
    return declared


# Above this many matrix entries, sparse products beat dense ones (measured: bench/).
DENSE_LIMIT = 4096


def matrix_op(M: FloatArray) -> FloatArray | scipy.sparse.csr_array:
    """M as the faster operand of its products: dense while small, CSR above DENSE_LIMIT entries."""
    if M.size <= DENSE_LIMIT:
        return np.ascontiguousarray(M)
    return scipy.sparse.csr_array(M)


Op = FloatArray | scipy.sparse.csr_array


@dataclass(frozen=True, eq=False)
class MotionParts:
    """Ā z split by who measures: the tails' entries act on z as the tail measures it, the heads'
    on z as the head does. ``whole`` is the single product used when every agent measures the
    same z (a perfect network without range bias)."""

    whole: Op | None
    tail: Op | None
    head: Op | None


def motion_parts(graph: Graph, A: FloatArray, split: bool, strict: bool = True) -> MotionParts:
    """Ā (n, E) as one product, or split by who measures (``split``). A matrix with entries on
    edges an agent does not sense cannot be split: ValueError, or with ``strict`` False parts
    that raise when used."""
    if not split:
        return MotionParts(matrix_op(A), None, None)
    at_tail = np.where(graph.S1 > 0, A, 0.0)
    at_head = np.where(graph.S2 < 0, A, 0.0)
    if np.any(A - at_tail - at_head != 0):
        if not strict:
            return MotionParts(None, None, None)
        raise ValueError("a range bias needs a distributed motion matrix (entries only on each agent's own edges)")
    return MotionParts(None, matrix_op(at_tail), matrix_op(at_head))


def per_sample(op: Op, z: FloatArray) -> FloatArray:
    """op @ z[k] for every sample k: op (n, E) dense or CSR, z (K, E, m) -> (K, n, m), one product."""
    K, E, m = z.shape
    flat = op @ np.ascontiguousarray(z.transpose(1, 0, 2)).reshape(E, K * m)
    out: FloatArray = np.asarray(flat).reshape(-1, K, m).transpose(1, 0, 2)
    return out


def motion_term(parts: MotionParts, z_t: FloatArray, z_h: FloatArray) -> FloatArray:
    if parts.whole is not None:
        whole: FloatArray = parts.whole @ z_t
        return whole
    if parts.tail is None or parts.head is None:
        raise ValueError("per-agent views need a distributed motion matrix (entries only on each agent's own edges)")
    out: FloatArray = parts.tail @ z_t + parts.head @ z_h
    return out
