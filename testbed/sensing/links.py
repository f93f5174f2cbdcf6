"""The ``sensing`` block resolved into per-link and per-agent arrays, checked against the formation.

Link l < E is the tail of edge l measuring it, link E + l its head. Times are counted in base
ticks: the period at which the network is sampled (``sim.dt`` on the ideal plant, the guidance
period on vehicles). Every random draw (latencies, phases) comes from the generator passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from guidance.graph import FloatArray, Graph
from testbed.config.messages import line_of
from testbed.config.schema import Scenario
from testbed.config.sensing import LinkOverride, SensingSpec, UniformLatency
from testbed.config.yaml_io import read_yaml
from testbed.errors import InputError, collected

IntArray = np.ndarray


@dataclass(frozen=True, eq=False)
class Links:
    """Per-link (2E,) and per-agent (n,) sensing, in base ticks of ``tick`` s.

    measurer, edge: (2E,) the measuring agent and the edge of each link. period: (2E,) base ticks
    between measurements. delay (2E,) int and delay_frac (2E,) in [0, 1): the latency in base
    ticks, delay + delay_frac. dropout, noise (m), range (m), relative_velocity_noise (m/s): (2E,).
    velocity_noise (m/s), bias (m), heading (rad): (n,). clock_period, phase (n,) base ticks;
    jitter: base ticks (uniform integer in [-jitter, jitter] per period).
    """

    tick: float
    measurer: IntArray
    edge: IntArray
    period: IntArray
    delay: IntArray
    delay_frac: FloatArray
    dropout: FloatArray
    noise: FloatArray
    range: FloatArray
    relative_velocity_noise: FloatArray
    velocity_noise: FloatArray
    bias: FloatArray
    heading: FloatArray
    clock_period: IntArray
    phase: IntArray
    jitter: int
    record_agent: int


SENSING_STREAM = 11  # the network's random draws: their own stream of the run's seed


def sensing_rng(scn: Scenario) -> np.random.Generator:
    """The generator of the network (latencies, phases, dropouts, noise), independent of the others
    (so a perfect network draws nothing and changes no other stream)."""
    return np.random.default_rng(np.random.SeedSequence(scn.initial.seed, spawn_key=(SENSING_STREAM,)))


# what the link fields are called in the spec, and what a perfect network has
_PERFECT: dict[str, Any] = {"rate": None, "latency": 0.0, "dropout": 0.0, "position_noise": 0.0,
                            "relative_velocity_noise": 0.0, "velocity_noise": 0.0, "heading_error": 0.0,
                            "range": math.inf}


def is_perfect(spec: SensingSpec) -> bool:
    """No delay, loss, noise, heading error, range or clock: the law sees the truth at every tick
    (a range bias alone is the law's own measurement, as it always was)."""
    if any(getattr(spec, k) != v for k, v in _PERFECT.items()):
        return False
    if spec.agents or spec.edges:
        return False
    c = spec.clock
    return c.rate is None and c.phase is None and not c.random_phase and c.jitter == 0


def _ticks(period: float, tick: float, what: str, field: str, dt: float) -> int:
    k_phys = period / dt
    if abs(k_phys - round(k_phys)) > 1e-6 * max(1.0, k_phys) or round(k_phys) < 1:
        raise InputError(f"the {what} period {period:g} s is not a whole number of physics steps "
                         f"(sim.dt {dt:g} s gives {k_phys:.6g})", field=field)
    k = period / tick
    if abs(k - round(k)) > 1e-6 * max(1.0, k) or round(k) < 1:
        raise InputError(f"the {what} period {period:g} s is not a whole number of guidance periods "
                         f"({tick:g} s)", field=field)
    return round(k)


def split_ticks(x: FloatArray, tol: float = 1e-9) -> tuple[IntArray, FloatArray]:
    """Latencies x (k,) in ticks as whole ticks (int64) and a fraction in [0, 1): within ``tol``
    of a whole number the fraction is 0 (0.1 s is 50 ticks of 2 ms, not 49.999...)."""
    whole = np.floor(x + tol)
    frac = x - whole
    frac[frac < tol] = 0.0
    return whole.astype(np.int64), frac


def _latency(value: float | UniformLatency, count: int, rng: np.random.Generator) -> FloatArray:
    if isinstance(value, UniformLatency):
        lo, hi = value.uniform
        return rng.uniform(lo, hi, count)
    return np.full(count, float(value))


def _per_agent(value: float | list[float] | None, n: int, field: str, default: float = 0.0) -> FloatArray:
    if value is None:
        return np.full(n, default)
    if isinstance(value, list):
        if len(value) != n:
            raise InputError(f"needs one value per agent ({n}), got {len(value)}", field=field)
        return np.asarray(value, dtype=np.float64)
    return np.full(n, float(value))


def _located(errors: list[InputError], file: str) -> list[InputError]:
    """Lines of override keys (integers and "i-j" names, which dotted paths cannot spell)."""
    if not Path(file).is_file():
        return errors
    try:
        _, lines = read_yaml(Path(file))
    except InputError:
        return errors
    for e in errors:
        if e.field and e.line is None:
            e.line = line_of(lines, e.field.split("."))
            e.file = file
    return errors


def resolve(scn: Scenario, graph: Graph, tick: float, rng: np.random.Generator, file: str = "<scenario>") -> Links:
    """The scenario's sensing as arrays; InputError for overrides of agents or edges that do not
    exist and for rates that are not whole numbers of physics steps and base ticks."""
    try:
        return _resolve(scn.sensing, graph, tick, scn.sim.dt, rng)
    except InputError as exc:
        raise collected(_located([exc], file)) from None


def _resolve(spec: SensingSpec, graph: Graph, tick: float, dt: float, rng: np.random.Generator) -> Links:
    n, E = graph.n, graph.num_edges
    tails, heads = np.asarray(graph.tails), np.asarray(graph.heads)
    measurer = np.concatenate([tails, heads]).astype(np.int64)
    edge = np.concatenate([np.arange(E), np.arange(E)]).astype(np.int64)
    errors: list[InputError] = []
    for a in spec.agents:
        if not 1 <= a <= n:
            errors.append(InputError(f"there is no agent {a}: agents are numbered 1 to {n}",
                                     field=f"sensing.agents.{a}"))
    names = graph.edge_names()
    for name in spec.edges:
        if name not in names:
            errors.append(InputError(f"there is no edge {name!r}: the edges are {', '.join(names)}",
                                     field=f"sensing.edges.{name}"))
    if not 1 <= spec.record_agent <= n:
        errors.append(InputError(f"there is no agent {spec.record_agent}: agents are numbered 1 to {n}",
                                 field="sensing.record_agent"))
    if errors:
        raise collected(errors)

    def rate_ticks(rate: float | None, field: str) -> int:
        return 1 if rate is None else _ticks(1.0 / rate, tick, "sensing", field, dt)

    period = np.full(2 * E, rate_ticks(spec.rate, "sensing.rate"), dtype=np.int64)
    latency = _latency(spec.latency, 2 * E, rng)
    dropout = np.full(2 * E, spec.dropout)
    noise = np.full(2 * E, spec.position_noise)
    rel_noise = np.full(2 * E, spec.relative_velocity_noise)
    rng_range = np.full(2 * E, spec.range)

    def apply(o: LinkOverride, rows: np.ndarray, where: str) -> None:
        if o.rate is not None:
            period[rows] = rate_ticks(o.rate, f"{where}.rate")
        if o.latency is not None:
            latency[rows] = _latency(o.latency, int(rows.sum()), rng)
        if o.dropout is not None:
            dropout[rows] = o.dropout
        if o.position_noise is not None:
            noise[rows] = o.position_noise
        if o.relative_velocity_noise is not None:
            rel_noise[rows] = o.relative_velocity_noise
        if o.range is not None:
            rng_range[rows] = o.range

    for a, agent in sorted(spec.agents.items()):
        apply(agent, measurer == a - 1, f"sensing.agents.{a}")
    for name, link in sorted(spec.edges.items()):
        apply(link, edge == names.index(name), f"sensing.edges.{name}")
    vel_noise = np.full(n, spec.velocity_noise)
    bias = _per_agent(spec.range_bias, n, "sensing.range_bias")
    heading = _per_agent(spec.heading_error, n, "sensing.heading_error")
    c = spec.clock
    clock_period = np.full(n, rate_ticks(c.rate, "sensing.clock.rate"), dtype=np.int64)
    phase_s = _per_agent(c.phase, n, "sensing.clock.phase")
    for a, o in spec.agents.items():
        i = a - 1
        if o.velocity_noise is not None:
            vel_noise[i] = o.velocity_noise
        if o.range_bias is not None:
            bias[i] = o.range_bias
        if o.heading_error is not None:
            heading[i] = o.heading_error
        if o.guidance_rate is not None:
            clock_period[i] = rate_ticks(o.guidance_rate, f"sensing.agents.{a}.guidance_rate")
        if o.phase is not None:
            phase_s[i] = o.phase
    phase = np.rint(phase_s / tick).astype(np.int64)
    if c.random_phase:
        phase = phase + rng.integers(0, clock_period)
    delay, frac = split_ticks(latency / tick)
    return Links(tick=tick, measurer=measurer, edge=edge, period=period, delay=delay, delay_frac=frac,
                 dropout=dropout, noise=noise, range=rng_range,
                 relative_velocity_noise=rel_noise, velocity_noise=vel_noise, bias=bias, heading=heading,
                 clock_period=clock_period, phase=phase,
                 jitter=round(c.jitter / tick), record_agent=spec.record_agent - 1)
