"""Thrust allocation for vessels: generalised forces (X, Y, N) -> thruster thrusts within limits.

Redistributed pseudo-inverse: the least-norm thrusts f = B+ tau (B: the layout's rows of
``ThrusterLayout.matrix``); while some free thruster leaves its range, those thrusters are fixed at
the bound they crossed and the remainder tau - B f_fixed is given to the free ones by their own
pseudo-inverse (at most T rounds). When tau is attainable with no thruster at a bound the result
is the least-norm solution of B f = tau; when no free thruster remains the request is not met
(``saturated``). This is the reference of the compiled allocation
(``testbed.plants.vehicles.vessel_ticks``), which looks the pseudo-inverses up by free set.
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
    residual = np.abs(f @ b.T - want).max(axis=1)
    saturated: BoolArray = residual > 1e-9 * (1.0 + np.abs(want).max(axis=1))
    return f, saturated
