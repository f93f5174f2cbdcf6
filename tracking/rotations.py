"""Vectorised rotation helpers (quaternions are wxyz, MuJoCo's convention).

Every function takes stacks over agents: a leading axis of length n, no Python loop.
"""

from __future__ import annotations

import numpy as np

from tracking.base import FloatArray


def quat_to_rotmat(quat: FloatArray) -> FloatArray:
    """Rotation matrices (n, 3, 3) from unit quaternions (n, 4) wxyz; R maps body to world."""
    q = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    r = np.empty((q.shape[0], 3, 3))
    r[:, 0, 0] = 1.0 - 2.0 * (y * y + z * z)
    r[:, 0, 1] = 2.0 * (x * y - w * z)
    r[:, 0, 2] = 2.0 * (x * z + w * y)
    r[:, 1, 0] = 2.0 * (x * y + w * z)
    r[:, 1, 1] = 1.0 - 2.0 * (x * x + z * z)
    r[:, 1, 2] = 2.0 * (y * z - w * x)
    r[:, 2, 0] = 2.0 * (x * z - w * y)
    r[:, 2, 1] = 2.0 * (y * z + w * x)
    r[:, 2, 2] = 1.0 - 2.0 * (x * x + y * y)
    return r


def yaw_quat(yaw: FloatArray) -> FloatArray:
    """Quaternions (n, 4) wxyz of rotations by yaw (n,) rad about world z."""
    half = 0.5 * np.asarray(yaw, dtype=np.float64)
    q = np.zeros((half.shape[0], 4))
    q[:, 0] = np.cos(half)
    q[:, 3] = np.sin(half)
    return q


def yaw_of(rot: FloatArray) -> FloatArray:
    """Heading (n,) rad of the body x axis projected on the world xy plane, from R (n, 3, 3)."""
    result: FloatArray = np.arctan2(rot[:, 1, 0], rot[:, 0, 0])
    return result


def wrap_angle(angle: FloatArray) -> FloatArray:
    """Angles wrapped to [-pi, pi)."""
    result: FloatArray = (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi
    return result


def vee(skew: FloatArray) -> FloatArray:
    """Vectors (n, 3) of skew-symmetric matrices (n, 3, 3)."""
    return np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=1)


def planar_rotation(yaw: FloatArray) -> FloatArray:
    """2-D rotations (n, 2, 2) world-from-body for headings yaw (n,) rad."""
    c, s = np.cos(yaw), np.sin(yaw)
    r = np.empty((np.shape(yaw)[0], 2, 2))
    r[:, 0, 0] = c
    r[:, 0, 1] = -s
    r[:, 1, 0] = s
    r[:, 1, 1] = c
    return r


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise cross products of (n, 3) arrays (a faster np.cross for small stacks)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out
