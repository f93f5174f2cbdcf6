"""The simulation loop: advance a plant, sample it into columnar blocks, hand blocks to observers.

One loop serves every plant. A plant advances to a given step index and reports its state; the
loop samples every ``record_every`` steps, checks for divergence at every sample, and passes full
blocks (columns over samples) to observers such as the recorder, so that nothing is logged row by
row and a run that stops early has already handed over everything up to its last block.

What the run's metrics need comes from the plant's full-rate error trace and from the state at
the checkpoint step (90 % of the run), never from the samples: ``record.every`` changes what is
recorded, not what is measured.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from guidance.graph import FloatArray, relative_positions, squared_errors
from testbed.plants.base import Plant
from testbed.plants.ideal.kernels import output_samples


@dataclass
class Block:
    """Samples k = 0..K-1 as columns: t (K,) s, p and v (K, n, m), the law's output (K, n, m)
    (desired acceleration, or velocity for first-order laws), mu_hat (K, E) or None, the Lyapunov
    function (K,), squared errors (K, E) m², and the plant's extras (K, ...)."""

    t: FloatArray
    p: FloatArray
    v: FloatArray
    output: FloatArray
    mu_hat: FloatArray | None
    lyapunov: FloatArray
    squared_errors: FloatArray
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
class Checkpoint:
    """The state at 90 % of the run: time (s), speeds (n,) m/s, squared errors (E,) m²."""

    time: float
    speeds: FloatArray
    squared_errors: FloatArray


@dataclass
class LoopResult:
    status: str  # "completed" | "diverged" | "interrupted"
    steps: int
    time: float
    wall_s: float
    failure: Failure | None
    samples: int
    checkpoint: Checkpoint | None = None


def check_state(p: FloatArray, v: FloatArray, s: FloatArray, max_speed: float, t: float) -> Failure | None:
    """Why the state (p, v (n, m), s) at time t is unusable, or None: :func:`check_state_fully`
    with the common case in four numpy reductions (this runs at every sample)."""
    # a NaN or inf anywhere makes the sum non-finite (the largest squared speed carries v's), so
    # anything unusual, also a finite sum that overflows, takes the full check
    v2 = float(np.einsum("ij,ij->i", v, v).max(initial=0.0))
    if math.isfinite(float(p.sum()) + float(s.sum()) + v2) and v2 <= max_speed * max_speed:
        return None
    return check_state_fully(p, v, s, max_speed, t)


def check_state_fully(p: FloatArray, v: FloatArray, s: FloatArray, max_speed: float, t: float) -> Failure | None:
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


def schedule(total_steps: int, record_every: int) -> Iterator[tuple[int, bool]]:
    """(step, recorded) in order: the samples 0, every, 2 every, ... and the last, and the
    checkpoint at 90 % of the run (recorded only when it is also a sample)."""
    check = checkpoint_step(total_steps)
    pending = True
    steps = range(0, total_steps + 1, record_every)
    last = [total_steps] if total_steps % record_every else []
    for step in _chain(steps, last):
        if pending and check < step:
            yield check, False
        pending = pending and check > step
        yield step, True


def _chain(steps: range, last: list[int]) -> Iterator[int]:
    yield from steps
    yield from last


def checkpoint_step(total_steps: int) -> int:
    return round(0.9 * total_steps)


class _Buffers:
    """The block being filled: states copied per sample, what derives from them per block."""

    def __init__(self, plant: Plant, cap: int):
        law = plant.law
        n, m = law.formation.n, law.formation.dimension
        self.plant, self.cap, self.fill = plant, cap, 0
        self.t = np.empty(cap)
        self.p = np.empty((cap, n, m))
        self.v = np.empty((cap, n, m))
        self.s = np.empty((cap, law.state_size))
        self.x: dict[str, FloatArray] = {}

    def add(self, t: float, p: FloatArray, v: FloatArray, s: FloatArray, extras: dict[str, FloatArray]) -> None:
        i = self.fill
        self.t[i], self.p[i], self.v[i], self.s[i] = t, p, v, s
        for key, arr in extras.items():
            if key not in self.x:
                self.x[key] = np.empty((self.cap, *np.shape(arr)))
            self.x[key][i] = arr
        self.fill += 1

    def block(self) -> Block:
        k = self.fill
        law = self.plant.law
        f = law.formation
        t, p, v, s = self.t[:k].copy(), self.p[:k].copy(), self.v[:k].copy(), self.s[:k].copy()
        with np.errstate(all="ignore"):
            e = squared_errors(relative_positions(p, f.graph), f.d2_head)
            u = output_samples(self.plant.law_rates, p, v, s)
            V = law.lyapunov_samples(p, v, s)
        self.fill = 0
        extras = {key: a[:k].copy() for key, a in self.x.items()}
        return Block(t, p, v, u, s if law.has_estimator else None, V, e, extras)


class _Pacer:
    """Advances a plant in pieces of about :data:`PIECE_S` of wall time, polling the stop flag
    between them, so that a signal is honoured within a second however far apart the samples
    are (``sim.duration: 1e12``). Pieces change nothing: a plant advanced to a step in two calls
    is where one call takes it."""

    PIECE_S = 0.2

    def __init__(self) -> None:
        self.piece = 4096  # steps; doubled or halved to keep a piece near PIECE_S

    def advance(self, plant: Plant, step: int, should_stop: Callable[[], bool] | None) -> bool:
        """Advance to ``step``; False when ``should_stop`` said so first (the plant then stands
        at an earlier step, with everything before it computed)."""
        while step - plant.steps > self.piece and should_stop is not None:
            start = _time.perf_counter()
            plant.advance_to(plant.steps + self.piece)
            took = _time.perf_counter() - start
            if took < self.PIECE_S / 4:
                self.piece *= 2
            elif took > self.PIECE_S * 2 and self.piece > 1:
                self.piece //= 2
            if should_stop():
                return False
        plant.advance_to(step)
        return True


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
    buf = _Buffers(plant, block_samples)
    pacer = _Pacer()
    samples = 0

    def flush() -> None:
        if buf.fill == 0:
            return
        block = buf.block()
        for obs in observers:
            obs.on_block(block)

    status = "completed"
    failure: Failure | None = None
    checkpoint: Checkpoint | None = None
    check_at = checkpoint_step(total_steps)
    f = plant.law.formation
    start = _time.perf_counter()
    dt = plant.dt
    try:
        for step, recorded in schedule(total_steps, record_every):
            if should_stop is not None and should_stop():
                status = "interrupted"
                break
            with np.errstate(all="ignore"):  # one context per sample: entering one costs microseconds
                if not pacer.advance(plant, step, should_stop):
                    status = "interrupted"
                    break
            p, v, s = plant.state()
            t = step * dt
            failure = check_state(p, v, s, max_speed, t)
            if failure is None:
                reason = plant.fault()
                if reason is not None:
                    failure = Failure(t, None, reason)
            if step == check_at and failure is None:
                with np.errstate(all="ignore"):
                    checkpoint = Checkpoint(t, np.sqrt(np.einsum("ij,ij->i", v, v)),
                                            squared_errors(relative_positions(p, f.graph), f.d2_head))
            if recorded or failure is not None:
                buf.add(t, p, v, s, plant.extras())
                samples += 1
            if failure is not None:
                status = "diverged"
                break
            if buf.fill == buf.cap:
                flush()
            if progress is not None:
                progress(t, step)
    except KeyboardInterrupt:
        status = "interrupted"
    except FloatingPointError as exc:  # a plant that cannot go on (the adaptive solver's step underflows)
        status = "diverged"
        failure = Failure(plant.steps * dt, None, str(exc))
    finally:
        flush()
    wall = _time.perf_counter() - start
    return LoopResult(status, plant.steps, plant.steps * dt, wall, failure, samples, checkpoint)
