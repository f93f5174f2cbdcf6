"""Compiled (numba) integrators for the ideal plant: whole runs of RK4 or semi-implicit steps.

The laws of :mod:`guidance.laws` are the reference; these kernels evaluate the same formulas edge
by edge in compiled loops and keep Python out of the per-step path, so a step costs a few hundred
nanoseconds for small formations and grows linearly with the number of edges for large ones.
``tests/test_kernels.py`` checks them against the numpy laws. Without numba the ideal plant uses
the numpy integrators (same results, slower).

A law is compiled only when its exact type is one of the built-in laws (:data:`KERNEL_CODES`):
a subclass, which may override ``rates``, runs on the numpy path. The kernels also update the
run's :class:`~testbed.metrics.trace.ErrorTrace` at every step (the state at the start of each
step and the last state), from the squared errors they compute anyway.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TypeAlias

import numpy as np

from guidance.graph import FloatArray, relative_positions, squared_errors
from guidance.laws import (
    FirstOrderGradientLaw,
    FirstOrderMotionLaw,
    GainEstimatorLaw,
    GradientLaw,
    Law,
    MotionLaw,
    VelocityEstimatorLaw,
)
from guidance.views import View
from testbed.jit import HAVE_NUMBA, needs_numba
from testbed.metrics.trace import update

if HAVE_NUMBA:
    import numba

GRADIENT, EST_VELOCITY, EST_GAIN, MOTION = 0, 1, 2, 3
KERNEL_CODES: dict[type, int] = {
    GradientLaw: GRADIENT, FirstOrderGradientLaw: GRADIENT, VelocityEstimatorLaw: EST_VELOCITY,
    GainEstimatorLaw: EST_GAIN, MotionLaw: MOTION, FirstOrderMotionLaw: MOTION,
}
RatesFn: TypeAlias = Callable[[FloatArray, FloatArray, FloatArray], tuple[FloatArray, FloatArray]]
NO_TRACE = np.zeros(4)  # a trace that stage 2-4 evaluations never touch (step -1)


@dataclass(frozen=True, eq=False)
class KernelLaw:
    """A law flattened into the arrays the kernels read."""

    code: int
    order: int
    tails: np.ndarray
    heads: np.ndarray
    d2_head: FloatArray
    mu: FloatArray
    c1: float
    c2: float
    kappa: float
    sign: float
    A_tail: FloatArray  # (E,) coefficient of z_k in the tail's output (motion laws), else zeros
    A_head: FloatArray  # (E,) coefficient of z_k in the head's output
    args: tuple[Any, ...] = field(init=False, repr=False)  # the kernels' law arguments, in order

    def __post_init__(self) -> None:
        # built once: a tuple of twelve attributes per call costs about a microsecond
        object.__setattr__(self, "args", (self.code, self.order, self.tails, self.heads, self.d2_head, self.mu,
                                          self.c1, self.c2, self.kappa, self.sign, self.A_tail, self.A_head))


def kernel_law(law: Law) -> KernelLaw | None:
    """The kernel form of ``law``, or None when the kernels do not cover it: a law whose exact type
    is not built in (a subclass may override ``rates``), per-end measurements (range bias), or
    motion entries on edges an agent does not sense (the full A_a)."""
    code = KERNEL_CODES.get(type(law))
    if code is None or getattr(law, "range_bias", None) is not None:
        return None
    f = law.formation
    g = f.graph
    E = g.num_edges
    zeros = np.zeros(E)
    common: dict[str, Any] = {
        "tails": np.ascontiguousarray(g.tails, dtype=np.int64), "heads": np.ascontiguousarray(g.heads, dtype=np.int64),
        "d2_head": np.ascontiguousarray(f.d2_head), "mu": np.ascontiguousarray(f.mismatch),
        "c1": float(getattr(law, "c1", 1.0)), "c2": float(getattr(law, "c2", 1.0)), "kappa": 0.0, "sign": -1.0,
        "A_tail": zeros, "A_head": zeros,
    }
    if isinstance(law, VelocityEstimatorLaw):
        common["sign"] = float(law.sign)
    if isinstance(law, GainEstimatorLaw):
        common["kappa"] = float(law.kappa)
    if isinstance(law, MotionLaw | FirstOrderMotionLaw):
        A = law.A if isinstance(law, MotionLaw) else law.A_v
        cols = np.arange(E)
        off = A.copy()
        off[g.tails, cols] = 0.0
        off[g.heads, cols] = 0.0
        if np.abs(off).max(initial=0.0) > 0:  # entries on edges an agent does not sense
            return None
        common["A_tail"] = np.ascontiguousarray(A[g.tails, cols])
        common["A_head"] = np.ascontiguousarray(A[g.heads, cols])
    return KernelLaw(code, law.order, **common)


if HAVE_NUMBA:

    @numba.njit(cache=True, inline="always")
    def _trace_update(trace, step, mx, sq):  # type: ignore[no-untyped-def]
        """testbed.metrics.trace.update, compiled: one state with max_k |e_k| = mx, ||e||² = sq."""
        trace[3] = 1.0
        if math.isfinite(sq) and sq > trace[2]:
            trace[2] = sq
        if mx < trace[0] and math.isfinite(sq):
            if trace[1] < 0.0:
                trace[1] = step
        else:
            trace[1] = -1.0

    @numba.njit(cache=True)
    def _observe(p, tails, heads, d2h, trace, step):  # type: ignore[no-untyped-def]
        """The trace's observation of the state p at ``step`` (the squared errors of p)."""
        m = p.shape[1]
        mx = 0.0
        sq = 0.0
        for k in range(tails.shape[0]):
            t = tails[k]
            h = heads[k]
            z2 = 0.0
            for d in range(m):
                zd = p[t, d] - p[h, d]
                z2 += zd * zd
            e = z2 - d2h[k]
            ae = abs(e)
            if ae > mx:
                mx = ae
            sq += e * e
        _trace_update(trace, step, mx, sq)

    @numba.njit(cache=True, fastmath=False)
    def _rates(p, v, s, k_code, k_order, tails, heads, d2h, mu, c1, c2, kappa, sign, At, Ah, out, ds, trace,  # type: ignore[no-untyped-def]
               step):
        """The law's output (n, m) into ``out`` and its state's rate into ``ds``; with ``step`` >= 0
        the trace observes the state too (the first stage of a step)."""
        n, m = p.shape
        E = tails.shape[0]
        mx = 0.0
        sq = 0.0
        for i in range(n):
            for d in range(m):
                out[i, d] = -c1 * v[i, d] if k_order == 2 else 0.0
        for k in range(E):
            t = tails[k]
            h = heads[k]
            sq_k = 0.0
            for d in range(m):
                zd = p[t, d] - p[h, d]
                sq_k += zd * zd
            e_head = sq_k - d2h[k]
            if step >= 0:
                ae = abs(e_head)
                if ae > mx:
                    mx = ae
                sq += e_head * e_head
            if k_code == EST_VELOCITY or k_code == EST_GAIN:
                e_tail = e_head + mu[k] - s[k]
            else:
                e_tail = e_head + mu[k]
            zv = 0.0
            for d in range(m):
                zd = p[t, d] - p[h, d]
                out[t, d] += -c2 * zd * e_tail + At[k] * zd
                out[h, d] += c2 * zd * e_head + Ah[k] * zd
                zv += zd * v[t, d]
            if k_code == EST_VELOCITY:
                ds[k] = sign * zv
            elif k_code == EST_GAIN:
                ds[k] = kappa * (e_head + mu[k] - s[k])
        if step >= 0:
            _trace_update(trace, step, mx, sq)

    @numba.njit(cache=True)
    def _rk4(p, v, s, dt, nsteps, step0, trace, k_code, k_order, tails, heads, d2h, mu, c1, c2, kappa, sign, At, Ah):  # type: ignore[no-untyped-def]
        n, m = p.shape
        ns = s.shape[0]
        # stage buffers, allocated once per call (a call runs many steps)
        a1, a2, a3, a4 = np.empty((n, m)), np.empty((n, m)), np.empty((n, m)), np.empty((n, m))
        r1, r2, r3, r4 = np.empty(ns), np.empty(ns), np.empty(ns), np.empty(ns)
        pt, vt, v2, v3, v4 = np.empty((n, m)), np.empty((n, m)), np.empty((n, m)), np.empty((n, m)), np.empty((n, m))
        st = np.empty(ns)
        h2 = 0.5 * dt
        h6 = dt / 6.0
        args = (k_code, k_order, tails, heads, d2h, mu, c1, c2, kappa, sign, At, Ah)
        for it in range(nsteps):
            if k_order == 2:
                _rates(p, v, s, *args, a1, r1, trace, step0 + it)
                for i in range(n):
                    for d in range(m):
                        pt[i, d] = p[i, d] + h2 * v[i, d]
                        v2[i, d] = v[i, d] + h2 * a1[i, d]
                for j in range(ns):
                    st[j] = s[j] + h2 * r1[j]
                _rates(pt, v2, st, *args, a2, r2, trace, -1)
                for i in range(n):
                    for d in range(m):
                        pt[i, d] = p[i, d] + h2 * v2[i, d]
                        v3[i, d] = v[i, d] + h2 * a2[i, d]
                for j in range(ns):
                    st[j] = s[j] + h2 * r2[j]
                _rates(pt, v3, st, *args, a3, r3, trace, -1)
                for i in range(n):
                    for d in range(m):
                        pt[i, d] = p[i, d] + dt * v3[i, d]
                        v4[i, d] = v[i, d] + dt * a3[i, d]
                for j in range(ns):
                    st[j] = s[j] + dt * r3[j]
                _rates(pt, v4, st, *args, a4, r4, trace, -1)
                for i in range(n):
                    for d in range(m):
                        p[i, d] += h6 * (v[i, d] + 2.0 * (v2[i, d] + v3[i, d]) + v4[i, d])
                        v[i, d] += h6 * (a1[i, d] + 2.0 * (a2[i, d] + a3[i, d]) + a4[i, d])
                for j in range(ns):
                    s[j] += h6 * (r1[j] + 2.0 * (r2[j] + r3[j]) + r4[j])
            else:  # single integrators: the law's output is the velocity
                _rates(p, v, s, *args, a1, r1, trace, step0 + it)
                for i in range(n):
                    for d in range(m):
                        pt[i, d] = p[i, d] + h2 * a1[i, d]
                for j in range(ns):
                    st[j] = s[j] + h2 * r1[j]
                _rates(pt, v, st, *args, a2, r2, trace, -1)
                for i in range(n):
                    for d in range(m):
                        pt[i, d] = p[i, d] + h2 * a2[i, d]
                for j in range(ns):
                    st[j] = s[j] + h2 * r2[j]
                _rates(pt, v, st, *args, a3, r3, trace, -1)
                for i in range(n):
                    for d in range(m):
                        pt[i, d] = p[i, d] + dt * a3[i, d]
                for j in range(ns):
                    st[j] = s[j] + dt * r3[j]
                _rates(pt, v, st, *args, a4, r4, trace, -1)
                for i in range(n):
                    for d in range(m):
                        p[i, d] += h6 * (a1[i, d] + 2.0 * (a2[i, d] + a3[i, d]) + a4[i, d])
                for j in range(ns):
                    s[j] += h6 * (r1[j] + 2.0 * (r2[j] + r3[j]) + r4[j])
                _rates(p, v, s, *args, vt, r1, trace, -1)  # the plant's velocity is the law's output
                for i in range(n):
                    for d in range(m):
                        v[i, d] = vt[i, d]
        _observe(p, tails, heads, d2h, trace, step0 + nsteps)

    @numba.njit(cache=True)
    def _rates_samples(p, v, s, k_code, k_order, tails, heads, d2h, mu, c1, c2, kappa, sign, At, Ah, out):  # type: ignore[no-untyped-def]
        ds = np.empty(s.shape[1])
        _NO_TRACE = np.zeros(4)
        for k in range(p.shape[0]):
            _rates(p[k], v[k], s[k], k_code, k_order, tails, heads, d2h, mu, c1, c2, kappa, sign, At, Ah, out[k], ds,
                   _NO_TRACE, -1)

    @numba.njit(cache=True)
    def _semi_implicit(p, v, s, dt, nsteps, step0, trace, k_code, k_order, tails, heads, d2h, mu, c1, c2,  # type: ignore[no-untyped-def]
                       kappa, sign, At, Ah):
        n, m = p.shape
        ns = s.shape[0]
        a = np.empty((n, m))
        r = np.empty(ns)
        args = (k_code, k_order, tails, heads, d2h, mu, c1, c2, kappa, sign, At, Ah)
        for it in range(nsteps):
            _rates(p, v, s, *args, a, r, trace, step0 + it)
            for i in range(n):
                for d in range(m):
                    if k_order == 2:
                        v[i, d] += dt * a[i, d]
                    else:
                        v[i, d] = a[i, d]
                    p[i, d] += dt * v[i, d]
            for j in range(ns):
                s[j] += dt * r[j]
        _observe(p, tails, heads, d2h, trace, step0 + nsteps)


    @numba.njit(cache=True, fastmath=False)
    def _rates_view(zt, zh, v, s, seen_t, seen_h, active, k_code, k_order, tails, heads, d2h, mu, c1, c2, kappa,  # type: ignore[no-untyped-def]
                    sign, At, Ah, out, ds):
        """``rates_view`` of the built-in laws: each end's output terms from the z it measured,
        for the agents with ``active`` (n,) set (the others' rows of ``out`` and their edges'
        ``ds`` are left as they were)."""
        n, m = v.shape
        for i in range(n):
            if active[i]:
                for d in range(m):
                    out[i, d] = -c1 * v[i, d] if k_order == 2 else 0.0
        for k in range(tails.shape[0]):
            t = tails[k]
            h = heads[k]
            if active[t]:
                st = seen_t[k]
                zt2 = 0.0
                for d in range(m):
                    zt2 += zt[k, d] * zt[k, d]
                e_tail = (zt2 - d2h[k] + mu[k]) * st
                e_used = e_tail - s[k] * st if (k_code == EST_VELOCITY or k_code == EST_GAIN) else e_tail
                zv = 0.0
                for d in range(m):
                    out[t, d] += -c2 * zt[k, d] * e_used + At[k] * zt[k, d]
                    zv += zt[k, d] * v[t, d]
                if k_code == EST_VELOCITY:
                    ds[k] = sign * zv
                elif k_code == EST_GAIN:
                    ds[k] = kappa * (e_tail - s[k]) * st
            if active[h]:
                zh2 = 0.0
                for d in range(m):
                    zh2 += zh[k, d] * zh[k, d]
                e_head = (zh2 - d2h[k]) * seen_h[k]
                for d in range(m):
                    out[h, d] += c2 * zh[k, d] * e_head + Ah[k] * zh[k, d]

    rates_kernel: Callable[..., None] = _rates
    trace_observe: Callable[..., None] = _observe
    rates_view_kernel: Callable[..., None] = _rates_view
    rates_samples_kernel: Callable[..., None] = _rates_samples
else:  # pragma: no cover - exercised only without the dependency

    rates_kernel = rates_view_kernel = trace_observe = rates_samples_kernel = needs_numba("the compiled kernels")


@dataclass(frozen=True, eq=False)
class FastRates:
    """``law.rates`` evaluated by the compiled kernel (same values); ``samples`` gives the
    outputs at K states at once, p, v (K, n, m), s (K, state_size) -> (K, n, m), in one call."""

    kernel: KernelLaw

    def __call__(self, p: FloatArray, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        return rates(self.kernel, np.ascontiguousarray(p), np.ascontiguousarray(v), np.ascontiguousarray(s))

    def samples(self, p: FloatArray, v: FloatArray, s: FloatArray) -> FloatArray:
        p, v, s = np.ascontiguousarray(p), np.ascontiguousarray(v), np.ascontiguousarray(s)
        out = np.empty_like(p)
        rates_samples_kernel(p, v, s, *self.kernel.args, out)
        return out


def fast_rates(law: Law) -> RatesFn:
    """A ``FastRates`` of the law, or ``law.rates`` itself when the kernels do not cover the law
    or numba is absent."""
    k = kernel_law(law) if HAVE_NUMBA else None
    if k is None:
        return law.rates
    return FastRates(k)


@dataclass(frozen=True, eq=False)
class ViewRates:
    """``law.rates_view`` compiled where the kernels cover the law (the same values), with
    ``truth`` the law's ``rates`` as :func:`fast_rates` gives it (for the recorded outputs)."""

    law: Any
    kernel: KernelLaw | None
    truth: RatesFn

    @staticmethod
    def of(law: Any) -> ViewRates:
        k = kernel_law(law) if HAVE_NUMBA else None
        return ViewRates(law, k, fast_rates(law))

    @property
    def backend(self) -> str:
        return "numpy" if self.kernel is None else "compiled"

    def __call__(self, view: View, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        if self.kernel is None:
            out: tuple[FloatArray, FloatArray] = self.law.rates_view(view, s)
            return out
        u = np.empty_like(view.v)
        ds = np.zeros_like(s)
        c = np.ascontiguousarray
        everyone = np.ones(u.shape[0], dtype=np.bool_)
        rates_view_kernel(c(view.z_tail), c(view.z_head), c(view.v), c(s), c(view.seen_tail), c(view.seen_head),
                          everyone, *self.kernel.args, u, ds)
        return u, ds


def output_samples(rates_fn: RatesFn, p: FloatArray, v: FloatArray, s: FloatArray) -> FloatArray:
    """The law's output (K, n, m) at K states: one compiled call where ``rates_fn`` is a
    ``FastRates``, else ``rates_fn`` (a law's ``rates``) state by state."""
    if isinstance(rates_fn, FastRates):
        return rates_fn.samples(p, v, s)
    out = np.empty_like(p)
    for k in range(p.shape[0]):
        out[k] = rates_fn(p[k], v[k], s[k])[0]
    return out


def rates(k: KernelLaw, p: FloatArray, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
    """One evaluation of the kernel law: (output (n, m), ds/dt (state_size,))."""
    out = np.empty_like(p)
    ds = np.zeros_like(s)
    rates_kernel(p, v, s, *k.args, out, ds, NO_TRACE, -1)
    return out, ds


StepKernel: TypeAlias = Callable[..., None]


def step_kernel(integrator: str) -> StepKernel:
    """The compiled integrator ``kernel(p, v, s, dt, nsteps, step0, trace, *KernelLaw.args)``:
    ``nsteps`` steps in place from step index ``step0``, observing the states into ``trace``."""
    if not HAVE_NUMBA:
        raise RuntimeError("the compiled integrators need numba")
    kernel: StepKernel = _rk4 if integrator == "rk4" else _semi_implicit
    return kernel


def rk4(k: KernelLaw, p: FloatArray, v: FloatArray, s: FloatArray, dt: float, nsteps: int,
        step0: int = 0, trace: FloatArray | None = None) -> None:
    """``nsteps`` RK4 steps in place (p, v, s contiguous float64)."""
    _rk4(p, v, s, dt, nsteps, step0, np.zeros(4) if trace is None else trace, *k.args)


def semi_implicit(k: KernelLaw, p: FloatArray, v: FloatArray, s: FloatArray, dt: float, nsteps: int,
                  step0: int = 0, trace: FloatArray | None = None) -> None:
    """``nsteps`` semi-implicit Euler steps in place."""
    _semi_implicit(p, v, s, dt, nsteps, step0, np.zeros(4) if trace is None else trace, *k.args)


class ErrorObserver:
    """Observes the squared errors of states p (n, m) into an ErrorTrace's buffer: compiled where
    numba is, numpy otherwise (the same values)."""

    def __init__(self, law: Law, trace: FloatArray):
        f = law.formation
        self.graph = f.graph
        self.tails = np.ascontiguousarray(f.graph.tails, dtype=np.int64)
        self.heads = np.ascontiguousarray(f.graph.heads, dtype=np.int64)
        self.d2 = np.ascontiguousarray(f.d2_head)
        self.trace = trace

    def __call__(self, p: FloatArray, step: int) -> None:
        if HAVE_NUMBA:
            _observe(np.ascontiguousarray(p), self.tails, self.heads, self.d2, self.trace, step)
            return
        e = squared_errors(relative_positions(p, self.graph), self.d2)
        with np.errstate(all="ignore"):
            mx = float(np.abs(e).max(initial=0.0))
            sq = float(np.dot(e, e))
        update(self.trace, step, mx, sq)

