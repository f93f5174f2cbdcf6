"""Thrust allocation for vessels: generalised forces (X, Y, N) -> thruster thrusts within limits.

B: the layout's rows of ``ThrusterLayout.matrix`` (rows x T), of full row rank, with a null space
of dimension T - rows <= 1 (both built-in layouts: 3 x 4 and 2 x 2). Every solution of B f = tau
is f0 + lam n, f0 = B+ tau (the least-norm one, orthogonal to the unit null vector n), and
|f|^2 = |f0|^2 + lam^2; the bounds make lam an interval. So the request is attainable exactly when
that interval is not empty, and then the thrusts of least norm within the bounds are f0 + lam* n,
lam* the point of the interval closest to 0: exact, no iteration.

An unattainable request gets the redistributed pseudo-inverse: the thrusters that leave their
range are fixed at the bound they crossed and the remainder tau - B f_fixed is given to the free
ones by their own pseudo-inverse (at most T rounds); it is reported ``saturated``. This is the
reference of the compiled allocation (``testbed.plants.vehicles.vessel_ticks``), which looks the
pseudo-inverses up by free set.
"""

from __future__ import annotations

import numpy as np

from tracking.base import BoolArray, FloatArray
from tracking.cybership import ThrusterLayout


def free_set_inverses(layout: ThrusterLayout) -> FloatArray:
    """pinv(B[:, free]) embedded in (T, rows) for every free set (2^T, T, rows): bit k of the
    index set means thruster k is free."""
    b = layout.matrix[list(layout.rows)]
    t = layout.n
    out = np.zeros((2**t, t, b.shape[0]))
    for mask in range(2**t):
        free = [(mask >> k) & 1 == 1 for k in range(t)]
        if any(free):
            out[mask][np.array(free)] = np.linalg.pinv(b[:, np.array(free)], rcond=1e-10)
    return out


def null_vector(layout: ThrusterLayout) -> FloatArray:
    """The unit null vector (T,) of the layout's B, or zeros when B is square."""
    b = layout.matrix[list(layout.rows)]
    if b.shape[1] - b.shape[0] > 1:
        raise ValueError(f"thrust allocation handles at most one redundant thruster, got {b.shape[1]} for "
                         f"{b.shape[0]} forces")
    if b.shape[1] == b.shape[0]:
        return np.zeros(b.shape[1])
    result: FloatArray = np.linalg.svd(b)[2][-1]
    return result


def exact(layout: ThrusterLayout, want: FloatArray) -> tuple[FloatArray, BoolArray]:
    """Least-norm thrusts (n, T) within the bounds realising want (n, rows) exactly, and which
    requests (n,) are attainable (see the module docstring); unattainable rows are meaningless."""
    b = layout.matrix[list(layout.rows)]
    nv = null_vector(layout)
    f0 = want @ np.linalg.pinv(b).T
    lo, hi = layout.low, layout.high
    redundant = np.abs(nv) > 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(redundant, (lo - f0) / np.where(redundant, nv, 1.0), -np.inf)
        c = np.where(redundant, (hi - f0) / np.where(redundant, nv, 1.0), np.inf)
    lam_lo = np.minimum(a, c).max(axis=1)
    lam_hi = np.maximum(a, c).min(axis=1)
    lam = np.clip(0.0, lam_lo, lam_hi)
    f = f0 + lam[:, None] * nv
    fixed_ok = np.all(redundant | ((f0 >= lo - 1e-12) & (f0 <= hi + 1e-12)), axis=1)
    ok: BoolArray = (lam_lo <= lam_hi + 1e-12) & fixed_ok
    return np.clip(f, lo, hi), ok


def allocate(layout: ThrusterLayout, tau: FloatArray) -> tuple[FloatArray, BoolArray]:
    """Thrusts (n, T), N, and whether the request was cut (n,), for tau (n, 3) [X N, Y N, N N m];
    only ``layout.rows`` of tau are allocated."""
    tau = np.atleast_2d(np.asarray(tau, dtype=np.float64))
    b = layout.matrix[list(layout.rows)]
    want = tau[:, list(layout.rows)]
    n, t = tau.shape[0], layout.n
    lo, hi = layout.low, layout.high
    inverses = free_set_inverses(layout)
    bits = 1 << np.arange(t)
    f = np.zeros((n, t))  # the fixed thrusters' values (free ones zero)
    free = np.ones((n, t), dtype=bool)
    for _ in range(t + 1):
        rest = want - f @ b.T
        trial = f + np.einsum("ntr,nr->nt", inverses[free @ bits], rest)
        out = free & ((trial < lo - 1e-12) | (trial > hi + 1e-12))
        if not out.any():
            f = trial
            break
        f = np.where(out, np.clip(trial, lo, hi), f)
        free &= ~out
    f = np.clip(f, lo, hi)
    best, ok = exact(layout, want)
    f = np.where(ok[:, None], best, f)
    residual = np.abs(f @ b.T - want).max(axis=1)
    saturated: BoolArray = residual > 1e-9 * (1.0 + np.abs(want).max(axis=1))
    return f, saturated
