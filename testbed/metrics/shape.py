"""The gap between two formations in shape: what is left once the best rigid motion is removed.

For a moving formation the position gap to the ideal twin mostly measures drift along the path (a
twin a few metres ahead holds the same shape); the shape gap aligns the twin onto the vehicles by
the proper rotation and translation that minimise the squared distances (Kabsch), and measures
what no rigid motion explains: the distortion.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from guidance.graph import FloatArray


def rigid_fit(q: FloatArray, p: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The proper rigid motion (rotation, no reflection, and translation) that minimises
    sum_i ||(q_i - q̄) R + p̄ - p_i||² for q, p (..., n, m), vectorised over the leading axes
    (Kabsch). Returns (R (..., m, m) acting on row vectors, q̄ (..., 1, m), p̄ (..., 1, m))."""
    qc = q.mean(axis=-2, keepdims=True)
    pc = p.mean(axis=-2, keepdims=True)
    h = np.matmul(np.swapaxes(q - qc, -1, -2), p - pc)  # (..., m, m) cross-covariance
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(np.matmul(u, vt)))
    d = np.where(d == 0, 1.0, d)
    vt[..., -1, :] *= d[..., None]
    rot: FloatArray = np.matmul(u, vt)
    return rot, qc, pc


def align(q: FloatArray, p: FloatArray) -> FloatArray:
    """q (..., n, m) moved onto p (..., n, m) by the proper rigid motion of :func:`rigid_fit`."""
    rot, qc, pc = rigid_fit(q, p)
    aligned: FloatArray = np.matmul(q - qc, rot) + pc
    return aligned


def shape_gap(p: FloatArray, q: FloatArray) -> FloatArray:
    """Per-agent distances (..., n) m between p and q (..., n, m) after q is aligned onto p."""
    r: FloatArray = np.linalg.norm(p - align(q, p), axis=-1)
    return r


def twin_gaps(p: FloatArray, q: FloatArray) -> dict[str, Any]:
    """The final gaps between vehicles p and their twin q (n, m), m: ``final_gap_to_ideal`` (max over
    agents of ||p_i - q_i||), ``shape_gap_to_ideal`` (the same after the rigid motion is removed)
    and ``shape_gap_rms``; None where a state is not finite (a diverged run)."""
    if not (np.isfinite(p).all() and np.isfinite(q).all()):
        return {"final_gap_to_ideal": None, "shape_gap_to_ideal": None, "shape_gap_rms": None}
    s = shape_gap(p, q)
    return {
        "final_gap_to_ideal": float(np.linalg.norm(p - q, axis=1).max(initial=0.0)),
        "shape_gap_to_ideal": float(s.max(initial=0.0)),
        "shape_gap_rms": float(np.sqrt(np.mean(s * s))) if s.size else 0.0,
    }
