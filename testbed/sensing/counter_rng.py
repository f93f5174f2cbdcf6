"""Counter-based random numbers of the network: a number is a pure function of (key, counter).

The value at counter c of the stream with key k is SplitMix64's output at its (c + 1)-th state,
``mix(k + (c + 1) * golden)``, so any draw can be made where and when it is needed (only for the
links due at a tick, only for delivered measurements) inside the compiled kernels, and the numpy
reference computes the very same bits, vectorised. Uniforms take the top 53 bits (the dropout
decisions are then identical on both paths). Normals come from Marsaglia and Tsang's ziggurat
(128 layers): about 99 % of them from one 32-bit draw and a multiplication (identical bits on both
paths), the rest from a short rejection loop with ``exp`` and ``log`` (the same scalar code on
both paths).

Counters: the uniform of item ``i`` (a link, an agent) of ``width`` items at base tick ``j`` is
``j * width + i``. Its m normals take their first 32-bit draws two by two from the 64 bits at
``(j * width + i) * ceil(m / 2) + d // 2`` (high half for even d, low for odd); normal number
``g = (j * width + i) * m + d`` continues its rejection loop, when it needs one, on the counters
``g * SLOT`` onwards of the stream keyed ``key ^ SALT``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from guidance.graph import FloatArray
from testbed.jit import HAVE_NUMBA, needs_numba

GOLDEN = 0x9E3779B97F4A7C15
M1 = 0xBF58476D1CE4E5B9
M2 = 0x94D049BB133111EB
TO_UNIT = 2.0 ** -53
SALT = 0x5DEECE66D2545F49  # the rejection loops' stream
SLOT = 64  # counters per normal: a normal needing more (probability below 1e-100) is 0
UInt64Array = np.ndarray


def _tables() -> tuple[np.ndarray, FloatArray, FloatArray]:
    """Marsaglia and Tsang's ziggurat tables (kn int64, wn, fn: (128,)) for 32-bit signed draws."""
    m1 = 2147483648.0
    dn = tn = 3.442619855899
    vn = 9.91256303526217e-3
    q = vn / math.exp(-0.5 * dn * dn)
    kn = np.zeros(128, dtype=np.int64)
    wn, fn = np.zeros(128), np.zeros(128)
    kn[0], kn[1] = int((dn / q) * m1), 0
    wn[0], wn[127] = q / m1, dn / m1
    fn[0], fn[127] = 1.0, math.exp(-0.5 * dn * dn)
    for i in range(126, 0, -1):
        dn = math.sqrt(-2.0 * math.log(vn / dn + math.exp(-0.5 * dn * dn)))
        kn[i + 1] = int((dn / tn) * m1)
        tn = dn
        fn[i] = math.exp(-0.5 * dn * dn)
        wn[i] = dn / m1
    return kn, wn, fn


KN, WN, FN = _tables()
ZIG_R = 3.442620


def stream_key(rng: np.random.Generator) -> int:
    """A 64-bit key drawn from ``rng`` (the run's seeded network stream)."""
    return int(rng.integers(0, 2 ** 63, dtype=np.int64)) * 2 + 1


def _scalar(jit: Callable[[Any], Any], jit_slow: Callable[[Any], Any]) -> tuple[Any, Any, Any]:
    """(bits, unit, slow normal): the scalar draws, plain Python (the reference) or compiled."""

    def bits(key: np.uint64, c: np.uint64) -> np.uint64:
        x = key + (c + np.uint64(1)) * np.uint64(GOLDEN)
        x = x ^ (x >> np.uint64(30))
        x = x * np.uint64(M1)
        x = x ^ (x >> np.uint64(27))
        x = x * np.uint64(M2)
        return x ^ (x >> np.uint64(31))

    def unit(key: np.uint64, c: np.uint64) -> float:
        return float(bits_(key, c) >> np.uint64(11)) * TO_UNIT

    def hz32(key: np.uint64, c: np.uint64) -> np.int64:
        return np.int64(bits_(key, c) >> np.uint64(32)) - np.int64(2147483648)

    def normal(key: np.uint64, g: np.uint64, hz: np.int64) -> float:
        """Normal number g whose first draw hz was rejected: the ziggurat's loop within g's slot."""
        kn, wn, fn = KN, WN, FN
        key = key ^ np.uint64(SALT)
        c = g * np.uint64(SLOT)
        end = c + np.uint64(SLOT - 2)
        iz = hz & 127
        while c < end:
            if abs(hz) < kn[iz]:
                return float(hz) * wn[iz]  # type: ignore[no-any-return]
            if iz == 0:  # the base layer: the tail beyond ZIG_R
                while c < end:
                    c += np.uint64(2)
                    x = -math.log(1.0 - unit_(key, c)) * (1.0 / ZIG_R)
                    y = -math.log(1.0 - unit_(key, c + np.uint64(1)))
                    if y + y >= x * x:
                        return ZIG_R + x if hz > 0 else -ZIG_R - x
                return 0.0
            x = float(hz) * wn[iz]
            c += np.uint64(1)
            if fn[iz] + unit_(key, c) * (fn[iz - 1] - fn[iz]) < math.exp(-0.5 * x * x):
                return float(x)
            c += np.uint64(1)
            hz = hz_(key, c)
            iz = hz & 127
        return 0.0

    bits_ = jit(bits)
    unit_ = jit(unit)
    hz_ = jit(hz32)
    return bits_, unit_, jit_slow(normal)


_, _unit_py, _normal_py = _scalar(lambda f: f, lambda f: f)


def _mix_np(x: UInt64Array) -> UInt64Array:
    x = x ^ (x >> np.uint64(30))
    x = x * np.uint64(M1)
    x = x ^ (x >> np.uint64(27))
    x = x * np.uint64(M2)
    return np.asarray(x ^ (x >> np.uint64(31)), dtype=np.uint64)


def _bits_np(key: int, counter: UInt64Array) -> UInt64Array:
    with np.errstate(over="ignore"):
        return _mix_np(np.uint64(key) + (counter.astype(np.uint64) + np.uint64(1)) * np.uint64(GOLDEN))


def uniform_at(key: int, j: int, width: int, items: np.ndarray) -> FloatArray:
    """One uniform in [0, 1) per item (len(items),) at tick ``j``."""
    c = np.uint64(j) * np.uint64(width) + items.astype(np.uint64)
    return np.asarray((_bits_np(key, c) >> np.uint64(11)).astype(np.float64) * TO_UNIT, dtype=np.float64)


def normals(key: int, j: int, width: int, items: np.ndarray, m: int) -> FloatArray:
    """Standard normals (len(items), m) of ``items`` at tick ``j`` (see the module docstring)."""
    pairs = (m + 1) // 2
    d = np.arange(m, dtype=np.uint64)
    row = np.uint64(j) * np.uint64(width) + items.astype(np.uint64)
    b = _bits_np(key, row[:, None] * np.uint64(pairs) + (d // np.uint64(2))[None, :])
    half = np.where(d % np.uint64(2) == np.uint64(0), b >> np.uint64(32), b & np.uint64(0xFFFFFFFF))
    hz = half.astype(np.int64) - 2147483648
    iz = hz & 127
    out = np.asarray(hz.astype(np.float64) * WN[iz], dtype=np.float64)
    slow = np.flatnonzero(np.abs(hz) >= KN[iz])
    if slow.shape[0]:
        g = (row[:, None] * np.uint64(m) + d[None, :]).ravel()
        flat, hzf = out.reshape(-1), hz.ravel()
        with np.errstate(over="ignore"):
            k = np.uint64(key)
            for x in slow.tolist():
                flat[x] = _normal_py(k, g[x], hzf[x])
    return out


if HAVE_NUMBA:
    import numba

    # plain compiled functions: LLVM inlines the small ones (numba's own IR inlining makes slower code)
    _bits_nb, _unit_nb, _normal_nb = _scalar(numba.njit, numba.njit)

    @numba.njit(cache=True)
    def _uniform_one(key, j, width, i):  # type: ignore[no-untyped-def]
        """The uniform of item i at tick j (as :func:`uniform_at`)."""
        return _unit_nb(key, np.uint64(j) * np.uint64(width) + np.uint64(i))

    @numba.njit(cache=True)
    def _normals_into(key, j, width, i, m, out):  # type: ignore[no-untyped-def]
        """out[:m] = the standard normals of item i at tick j (as :func:`normals`)."""
        row = np.uint64(j) * np.uint64(width) + np.uint64(i)
        pairs = np.uint64((m + 1) // 2)
        for q in range((m + 1) // 2):
            b = _bits_nb(key, row * pairs + np.uint64(q))
            for e in range(2):
                d = 2 * q + e
                if d >= m:
                    break
                half = b >> np.uint64(32) if e == 0 else b & np.uint64(0xFFFFFFFF)
                hz = np.int64(half) - np.int64(2147483648)
                iz = hz & 127
                if abs(hz) < KN[iz]:
                    out[d] = float(hz) * WN[iz]
                else:
                    out[d] = _normal_nb(key, row * np.uint64(m) + np.uint64(d), hz)

    uniform_one: Callable[..., Any] = _uniform_one
    normals_into: Callable[..., Any] = _normals_into
else:  # pragma: no cover - exercised only without the dependency

    uniform_one = normals_into = needs_numba("the compiled draws")
