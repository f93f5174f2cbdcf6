"""The formation in its own frame, agent labels beside the agents, and the wind: world extras of a
recording that the writer adds per block (vectorised over samples, no loop per agent or edge).

The formation's own frame has its origin at the agents' centroid and the rotation that best fits
the desired shape onto the agents (Kabsch/Procrustes, no reflection). In it the desired shape is
fixed, so the shape and its distortion stay visible however far and fast the formation travels.
"""

from __future__ import annotations

import numpy as np

from guidance.graph import FloatArray
from testbed.config.schema import WindSpec
from testbed.metrics.shape import rigid_fit


def best_fit(shape: FloatArray, p: FloatArray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The proper rigid motion that best maps the desired shape (n, m) onto positions p (K, n, m).

    Returns (R (K, m, m), c (K, m), ok (K,)): p_i ≈ (s_i - s̄) R + c for the finite samples ``ok``
    (rows are points, so R acts on the right); NaN where a sample is not finite.
    """
    K, _, m = p.shape
    R = np.full((K, m, m), np.nan)
    c = np.full((K, m), np.nan)
    ok: np.ndarray = np.asarray(np.isfinite(p).all(axis=(1, 2)))
    if not ok.any():
        return R, c, ok
    q = p[ok]
    rot, _, qc = rigid_fit(np.broadcast_to(shape, q.shape), q)
    R[ok] = rot  # maps shape coordinates (rows) to the positions' frame
    c[ok] = qc[:, 0]
    return R, c, ok


def best_fit_shape(shape: FloatArray, p: FloatArray) -> FloatArray:
    """The desired shape (n, m) moved onto positions p (K, n, m) by the best proper rigid motion."""
    R, c, _ = best_fit(shape, p)
    s0 = shape - shape.mean(axis=0)
    out: FloatArray = np.matmul(s0[None], R) + c[:, None, :]
    return out


def in_formation_frame(shape: FloatArray, p: FloatArray) -> FloatArray:
    """Positions p (K, n, m) in the formation's own frame: (p_i - c) Rᵀ, with R and c of :func:`best_fit`.

    An undistorted formation gives the centred desired shape at every sample, whatever its motion.
    """
    R, c, _ = best_fit(shape, p)
    out: FloatArray = np.matmul(p - c[:, None, :], np.swapaxes(R, 1, 2))
    return out


def wind_at(wind: WindSpec, t: FloatArray) -> np.ndarray:
    """The wind velocity (K, 3) m/s, world frame, at times t (K,) s: the steady wind plus active gusts."""
    t = np.asarray(t, dtype=np.float64)
    w = np.broadcast_to(np.asarray(wind.velocity, dtype=np.float64), (t.size, 3)).copy()
    for g in wind.gusts:  # a handful of gusts per scenario, not a per-sample loop
        on = (t >= g.start) & (t < g.start + g.duration)
        w[on] += np.asarray(g.velocity, dtype=np.float64)
    return w


def has_wind(wind: WindSpec) -> bool:
    return bool(np.any(np.asarray(wind.velocity) != 0.0)) or any(np.any(np.asarray(g.velocity) != 0.0)
                                                                 for g in wind.gusts)


def label_offset(m: int, scale: float) -> np.ndarray:
    """Where an agent's label sits relative to the agent (3,): beside it, so it does not cover it
    (up in 3D, towards +y in a planar formation seen from above), 25 % of the largest desired distance."""
    off = np.zeros(3, dtype=np.float32)
    off[2 if m == 3 else 1] = 0.25 * scale
    return off
