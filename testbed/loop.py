"""The simulation loop: advance a plant, sample it into columnar blocks, hand blocks to observers.

One loop serves every plant. A plant advances to a given step index and reports its state; the
loop samples every ``record_every`` steps, checks for divergence at every sample, and passes full
blocks (columns over samples) to observers such as the recorder, so that nothing is logged row by
row and a run that stops early has already handed over everything up to its last block.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from guidance.graph import FloatArray, relative_positions, squared_errors
from guidance.laws import Law
from testbed.integrators import AdaptiveIntegrator, IntegratorName, rk4_steps, semi_implicit_steps


class Plant(Protocol):
    """What the loop needs of a plant (ideal double integrators or a MuJoCo fleet)."""

    law: Law
    dt: float
    steps: int  # physics (or integrator) steps taken

    def advance_to(self, step: int) -> None: ...

    def state(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(p (n, m), v (n, m), law state s): the guidance-frame truth."""
        ...

    def extras(self) -> dict[str, FloatArray]:
        """Per-sample arrays beyond p, v, s (e.g. tracked accelerations, attitudes, the twin)."""
        ...

    def summary(self) -> dict[str, object]:
        """Plant-specific blocks for summary.json (e.g. ``ideal``, ``tracking``)."""
        ...


class IdealPlant:
    """Exact double integrators (single integrators for first-order laws) with the law in the loop."""

    def __init__(self, law: Law, p0: FloatArray, v0: FloatArray, dt: float, integrator: IntegratorName,
                 duration: float, rtol: float = 1e-9, atol: float = 1e-9, backend: str = "auto"):
        from testbed import kernels

        self.law = law
        self.kernel = None
        if integrator != "adaptive" and backend != "numpy":
            self.kernel = kernels.kernel_law(law) if kernels.HAVE_NUMBA else None
            if backend == "compiled" and self.kernel is None:
                why = ("numba is not installed" if not kernels.HAVE_NUMBA
                       else f"law {law.name} has no compiled form here")
                raise ValueError(f"sim.backend compiled is not available: {why}")
        self.backend = "compiled" if self.kernel is not None else "numpy"
        self.law_rates = kernels.fast_rates(law) if self.kernel is not None else law.rates
        # the compiled steps, resolved once (the twin of a vehicle run calls this every guidance period)
        self._step_kernel = (None if self.kernel is None
                             else kernels._rk4 if integrator == "rk4" else kernels._semi_implicit)
        self.dt = dt
        self.integrator = integrator
        self.p = np.array(p0, dtype=np.float64)
        self.v = np.array(v0, dtype=np.float64)
        self.s = law.initial_state().astype(np.float64)
        if law.order == 1:
            self.v[...] = law.rates(self.p, self.v, self.s)[0]
        self.steps = 0
        self.solver_steps = 0
        self._adaptive = (
            AdaptiveIntegrator(law, self.p, self.v, self.s, duration * (1 + 1e-12), rtol, atol)
            if integrator == "adaptive"
            else None
        )

    def advance_to(self, step: int) -> None:
        k = step - self.steps
        if k <= 0:
            return
        if self._adaptive is not None:
            self._adaptive.advance_to(step * self.dt, self.p, self.v, self.s)
            self.solver_steps = self._adaptive.steps
        elif self._step_kernel is not None:
            self._step_kernel(self.p, self.v, self.s, self.dt, k, *self.kernel.args)
            self.solver_steps += k
        elif self.integrator == "rk4":
            rk4_steps(self.law, self.p, self.v, self.s, self.dt, k)
            self.solver_steps += k
        else:
            semi_implicit_steps(self.law, self.p, self.v, self.s, self.dt, k)
            self.solver_steps += k
        self.steps = step

    def state(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        return self.p, self.v, self.s

    def extras(self) -> dict[str, FloatArray]:
        return {}

    def summary(self) -> dict[str, object]:
        return {"integrator": self.integrator, "backend": self.backend, "solver_steps": self.solver_steps}


@dataclass
class Block:
    """Samples k = 0..K-1 as columns: t (K,), p and v (K, n, m), law output (K, n, m), etc."""

    t: FloatArray
    p: FloatArray
    v: FloatArray
    output: FloatArray  # the law's desired acceleration (or velocity, first order) at each sample
    mu_hat: FloatArray | None
    lyapunov: FloatArray
    squared_errors: FloatArray  # (K, E)
    extras: dict[str, FloatArray] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.t.shape[0])


class Observer(Protocol):
    def on_block(self, block: Block) -> None: ...


@dataclass
class Failure:
    """Why a run stopped early: at ``time``, ``agent`` (1-based, or None), what was exceeded."""

    time: float
    agent: int | None
    reason: str


@dataclass
class LoopResult:
    status: str  # "completed" | "diverged" | "interrupted"
    steps: int
    time: float
    wall_s: float
    times: FloatArray
    max_abs_e: FloatArray
    failure: Failure | None
    samples: int
    max_error_norm: float = 0.0  # max over samples of ||e(t)||
    checkpoint: tuple[float, FloatArray, FloatArray] | None = None  # (t, speeds, e) at 90% of the run


def _check(p: FloatArray, v: FloatArray, s: FloatArray, max_speed: float, t: float) -> Failure | None:
    """Why the state (p, v (n, m), s) at time t is unusable, or None: ``_check_all`` with the
    common case in four numpy reductions (this runs at every sample)."""
    # a NaN or inf anywhere makes the sum non-finite (the largest squared speed carries v's), so
    # anything unusual, also a finite sum that overflows, takes the full check
    v2 = float(np.einsum("ij,ij->i", v, v).max(initial=0.0))
    if math.isfinite(float(p.sum()) + float(s.sum()) + v2) and v2 <= max_speed * max_speed:
        return None
    return _check_all(p, v, s, max_speed, t)


def _check_all(p: FloatArray, v: FloatArray, s: FloatArray, max_speed: float, t: float) -> Failure | None:
    bad = ~(np.isfinite(p).all(axis=1) & np.isfinite(v).all(axis=1))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        return Failure(t, i + 1, f"the state of agent {i + 1} is not finite")
    if s.size and not np.isfinite(s).all():
        k = int(np.flatnonzero(~np.isfinite(s))[0])
        return Failure(t, None, f"the estimator state of edge {k + 1} is not finite")
    speeds = np.sqrt(np.einsum("ij,ij->i", v, v))
    i = int(np.argmax(speeds))
    if speeds[i] > max_speed:
        return Failure(t, i + 1, f"agent {i + 1} reached speed {speeds[i]:.6g} > sim.max_speed {max_speed:g}")
    return None


def run_loop(
    plant: Plant,
    total_steps: int,
    record_every: int,
    *,
    observers: Sequence[Observer] = (),
    block_samples: int = 256,
    max_speed: float = np.inf,
    progress: Callable[[float, int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> LoopResult:
    """Advance ``plant`` to ``total_steps``, sampling at steps 0, every, 2·every, ... and the last.

    Observers receive blocks of up to ``block_samples`` samples as soon as each block fills, and
    the last partial block before this returns, whatever the status.
    """
    law = plant.law
    formation = law.formation
    n, m = formation.n, formation.dimension
    state_size = law.state_size
    has_est = law.mu_hat(law.initial_state()) is not None
    sample_steps = list(range(0, total_steps + 1, record_every))
    if sample_steps[-1] != total_steps:
        sample_steps.append(total_steps)
    # Per sample only the state is copied and checked; what derives from it (the law's output,
    # the squared errors, the Lyapunov function) is computed per block, vectorised over samples.
    cap = block_samples
    buf_t = np.empty(cap)
    buf_p = np.empty((cap, n, m))
    buf_v = np.empty((cap, n, m))
    buf_s = np.empty((cap, state_size))
    buf_x: dict[str, FloatArray] = {}
    all_t: list[FloatArray] = []
    all_e: list[FloatArray] = []
    fill = 0
    d2 = formation.d2_head
    max_error_norm = 0.0
    checkpoint: tuple[float, FloatArray, FloatArray] | None = None
    checkpoint_step = sample_steps[min(len(sample_steps) - 1, round(0.9 * (len(sample_steps) - 1)))]
    checkpoint_at: int | None = None  # its index in the block being filled
    rates = getattr(plant, "law_rates", law.rates)  # the compiled form where the plant has one
    from testbed.kernels import output_samples  # numba loads with the kernels: only when a run starts

    def flush() -> None:
        nonlocal fill, max_error_norm, checkpoint, checkpoint_at
        if fill == 0:
            return
        t, p, v, s = buf_t[:fill].copy(), buf_p[:fill].copy(), buf_v[:fill].copy(), buf_s[:fill].copy()
        with np.errstate(all="ignore"):
            e = squared_errors(relative_positions(p, formation.graph), d2)
            u = output_samples(rates, p, v, s)
            V = law.lyapunov_samples(p, v, s)
        all_t.append(t)
        all_e.append(np.abs(e).max(axis=1, initial=0.0))
        max_error_norm = max(max_error_norm, float(np.sqrt(np.einsum("ki,ki->k", e, e)).max(initial=0.0)))
        if checkpoint_at is not None:
            vc = v[checkpoint_at]
            checkpoint = (float(t[checkpoint_at]), np.sqrt(np.einsum("ij,ij->i", vc, vc)), e[checkpoint_at].copy())
            checkpoint_at = None
        block = Block(t, p, v, u, s if has_est else None, V, e, {k: a[:fill].copy() for k, a in buf_x.items()})
        fill = 0
        for obs in observers:
            obs.on_block(block)

    status = "completed"
    failure: Failure | None = None
    plant_fault: Callable[[], str | None] | None = getattr(plant, "fault", None)  # e.g. MuJoCo's resets
    start = _time.perf_counter()
    dt = plant.dt
    try:
        for step in sample_steps:
            if should_stop is not None and should_stop():
                status = "interrupted"
                break
            with np.errstate(all="ignore"):  # one context per sample: entering one costs microseconds
                plant.advance_to(step)
            p, v, s = plant.state()
            t = step * dt
            failure = _check(p, v, s, max_speed, t)
            if failure is None and plant_fault is not None:
                reason = plant_fault()
                if reason is not None:
                    failure = Failure(t, None, reason)
            buf_t[fill] = t
            buf_p[fill] = p
            buf_v[fill] = v
            buf_s[fill] = s
            for key, arr in plant.extras().items():
                if key not in buf_x:
                    buf_x[key] = np.empty((cap, *np.shape(arr)))
                buf_x[key][fill] = arr
            if step == checkpoint_step:
                checkpoint_at = fill
            fill += 1
            if failure is not None:
                status = "diverged"
                break
            if fill == cap:
                flush()
            if progress is not None:
                progress(t, step)
    except KeyboardInterrupt:
        status = "interrupted"
    finally:
        flush()
    wall = _time.perf_counter() - start
    times = np.concatenate(all_t) if all_t else np.zeros(0)
    max_abs_e = np.concatenate(all_e) if all_e else np.zeros(0)
    return LoopResult(
        status, plant.steps, plant.steps * dt, wall, times, max_abs_e, failure, int(times.shape[0]),
        max_error_norm, checkpoint,
    )
