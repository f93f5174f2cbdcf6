"""The ``sensing`` block: what each agent measures of its neighbours, when, and in which frame.

Defaults are a perfect network (every guidance tick sees the true relative positions at once).
Each link is one agent measuring one of its edges (both ends of an edge measure it). Global
values apply to every link; ``agents`` overrides them for the links an agent measures and its
own clock (agents numbered from 1), ``edges`` for both ends of an edge (named "i-j" as in the
summary's ``edge_names``).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, field_validator

from testbed.fields import Finite, NonNegFloat, NotBool, PositiveFloat, StrictModel

Probability = Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False), NotBool]
RangeValue = Annotated[float, Field(gt=0), NotBool]  # .inf allowed: an unlimited range


class UniformLatency(StrictModel):
    uniform: Annotated[list[NonNegFloat], Field(min_length=2, max_length=2)] = Field(
        description="[low, high]: each link's latency drawn once from U(low, high) with the run's seed [s]")

    @field_validator("uniform")
    @classmethod
    def _ordered(cls, v: list[float]) -> list[float]:
        if v[1] < v[0]:
            raise ValueError(f"needs low <= high, got [{v[0]:g}, {v[1]:g}]")
        return v


Latency = NonNegFloat | UniformLatency


class LinkOverride(StrictModel):
    """What may differ on one agent's links or on one edge."""

    rate: PositiveFloat | None = Field(None, description="measurements per second, a whole number of guidance "
                                                          "ticks [Hz]")
    latency: Latency | None = Field(None, description="age of a measurement when it arrives [s]")
    dropout: Probability | None = Field(None, description="probability that a measurement is lost (the last one "
                                                          "is held) [probability, 0 <= p < 1]")
    position_noise: NonNegFloat | None = Field(None, description="std of each relative-position coordinate [m]")
    relative_velocity_noise: NonNegFloat | None = Field(
        None, description="std of each relative-velocity coordinate (laws that use them) [m/s]")
    range: RangeValue | None = Field(None, description="sensing range: a farther edge is lost [m]")


class AgentOverride(LinkOverride):
    """One agent: its links, its own sensors and its guidance clock."""

    velocity_noise: NonNegFloat | None = Field(None, description="std of its own velocity coordinates [m/s]")
    range_bias: Finite | None = Field(None, description="every distance it measures reads longer by this [m]")
    heading_error: Finite | None = Field(None, description="its compass bias [rad]")
    guidance_rate: PositiveFloat | None = Field(None, description="its guidance clock [Hz]")
    phase: NonNegFloat | None = Field(None, description="its first guidance tick [s]")


class ClockSpec(StrictModel):
    """Asynchronous agents: each agent's guidance runs on its own clock (zero-order hold between)."""

    rate: PositiveFloat | None = Field(None, description="every agent's guidance rate, a whole number of base "
                                                          "ticks [Hz] (default: every base tick)")
    phase: NonNegFloat | list[NonNegFloat] | None = Field(
        None, description="first tick of each agent (one for all, or one per agent) [s]; default 0")
    random_phase: bool = Field(False, description="draw each agent's phase uniformly over its period (seeded)")
    jitter: NonNegFloat = Field(0.0, description="each period lengthened or shortened by up to this, uniformly "
                                                 "and independently (seeded) [s]")


class SensingSpec(StrictModel):
    """Per-link sensing and the agents' clocks (see docs/sensing.md)."""

    rate: PositiveFloat | None = Field(None, description="each agent's measurements of its neighbours [Hz] "
                                                          "(default: every guidance tick)")
    latency: Latency = Field(0.0, description="age of a measurement when it arrives [s]; or {uniform: [lo, hi]} "
                                              "drawn per link")
    dropout: Probability = Field(0.0, description="probability that a measurement is lost (the last one is held, "
                                                  "its age known) [probability, 0 <= p < 1]")
    position_noise: NonNegFloat = Field(0.0, description="std of each measured relative-position coordinate [m]")
    velocity_noise: NonNegFloat = Field(0.0, description="std of each agent's own velocity coordinates [m/s]")
    relative_velocity_noise: NonNegFloat = Field(
        0.0, description="std of each measured relative-velocity coordinate, for laws that use relative "
                         "velocities [m/s]")
    range_bias: Finite | list[Finite] | None = Field(
        None, description="per agent (or one for all): every distance it measures reads longer by this [m]")
    heading_error: Finite | list[Finite] = Field(
        0.0, description="each agent's compass bias (one for all or one per agent): it sees its neighbours "
                         "rotated by this about +z [rad]")
    range: RangeValue = Field(float("inf"), description="sensing range: an edge farther than this is lost [m]")
    clock: ClockSpec = Field(default_factory=lambda: ClockSpec(),
                             description="asynchronous agents: each agent's guidance clock (rate, phase, jitter)")
    agents: dict[int, AgentOverride] = Field(default_factory=dict, description="per-agent overrides (from 1)")
    edges: dict[str, LinkOverride] = Field(default_factory=dict, description='per-edge overrides, "i-j"')
    record_agent: Annotated[int, Field(ge=1)] = Field(1, description="the agent whose measurements are recorded")
