"""The sweep file: its schema (base, vary, draws, scale, set, metrics, success, figure) and metrics.

See docs/sweeps.md for the contract. A sweep's ``metrics`` are summary.json paths, optionally
reduced over a list (``max(tracking.accel_rms_error)``).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from testbed.config.paths import parse_path
from testbed.config.schema import Expectation
from testbed.fields import Finite, StrictModel
from testbed.metrics.expect import MetricError, lookup

FORMAT = 1  # of sweep.json and rows.jsonl
MAX_RUNS = 100_000
FIXED_COLUMNS = ("status", "passed", "success", "wall_s", "message")
FINAL_STATUSES = ("completed", "diverged", "failed", "invalid")  # "interrupted" rows are run again
REDUCERS: dict[str, Callable[[np.ndarray], float]] = {
    "max": np.max, "min": np.min, "mean": np.mean, "median": np.median, "sum": np.sum,
    "absmax": lambda a: float(np.max(np.abs(a))), "norm": lambda a: float(np.linalg.norm(a)),
}
_REDUCED = re.compile(r"^(" + "|".join(REDUCERS) + r")\((.+)\)$")
FACTOR_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


# --- the sweep file ------------------------------------------------------------------------------


Pair = Annotated[list[Finite], Field(min_length=2, max_length=2)]


class UniformDraw(StrictModel):
    """``{uniform: [low, high]}``: a float drawn uniformly."""

    uniform: Pair

    @field_validator("uniform")
    @classmethod
    def _order(cls, v: list[float]) -> list[float]:
        if not v[1] > v[0]:
            raise ValueError(f"expected [ low, high ] with high > low, got {v}")
        return v


class LogUniformDraw(StrictModel):
    """``{loguniform: [low, high]}``: a positive float whose logarithm is uniform."""

    loguniform: Pair

    @field_validator("loguniform")
    @classmethod
    def _order(cls, v: list[float]) -> list[float]:
        if not 0 < v[0] < v[1]:
            raise ValueError(f"expected [ low, high ] with 0 < low < high, got {v}")
        return v


class ChoiceDraw(StrictModel):
    """``{choice: [a, b, ...]}``: one of the values, each equally likely."""

    choice: Annotated[list[Any], Field(min_length=1)]


class RandIntDraw(StrictModel):
    """``{randint: [low, high]}``: an integer from low to high inclusive (seeds)."""

    randint: Annotated[list[int], Field(min_length=2, max_length=2)]

    @field_validator("randint")
    @classmethod
    def _order(cls, v: list[int]) -> list[int]:
        if not v[1] >= v[0]:
            raise ValueError(f"expected [ low, high ] with high >= low, got {v}")
        return v


Draw = UniformDraw | LogUniformDraw | ChoiceDraw | RandIntDraw
VaryValue = Annotated[list[Any], Field(min_length=1)] | Draw


class FigureSpec(StrictModel):
    """What ``success.png`` shows (default: success rate against the first varied parameter)."""

    x: str | None = Field(None, description="a vary key (default the first that is not a seed)")
    y: str | None = Field(None, description="a second vary key: a heat map (default the other one when two keys "
                                             "besides seeds vary); seeds are aggregated, never an axis")
    metric: str | list[str] = Field("success", description="'success' (the rate) or metric paths, one panel each")
    statistic: Literal["median", "mean", "max", "min"] = Field("median", description="of a metric over the other "
                                                                                     "parameters")
    log_x: bool | None = Field(None, description="default: log when the values are positive and span 20x or more")
    log_y: bool | None = None
    bins: Annotated[int, Field(ge=2, le=100)] = Field(10, description="bins for a sampled (continuous) parameter")
    title: str | None = None


class SweepSpec(StrictModel):
    """A sweep file (see docs/sweeps.md)."""

    name: Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z0-9_.\-]+$")] | None = Field(
        None, description="names the output directory runs/<name> (default: the file's stem)"
    )
    description: str = ""
    base: Annotated[str, Field(min_length=1)] = Field(
        description="the scenario: a path relative to the sweep file or a shipped name such as paper/tetra-estimator"
    )
    vary: Annotated[dict[str, VaryValue], Field(min_length=1)] = Field(
        description="dotted scenario path (or a factor named in scale) -> a list of values (a grid) or a draw "
        "({uniform: [low, high]}, {loguniform: [low, high]}, {choice: [...]}, {randint: [low, high]})"
    )
    samples: Annotated[int, Field(ge=1)] | None = Field(None, description="random draws (for the draws in vary)")
    seed: Annotated[int, Field(ge=0)] = Field(0, description="seeds the random draws")
    set: dict[str, Any] = Field(default_factory=dict, description="dotted scenario path -> value, for every run")
    scale: dict[str, str] = Field(
        default_factory=dict, description="dotted scenario path of a number or vector -> the factor (a vary key) "
        "that multiplies it"
    )
    metrics: list[str] = Field(default_factory=list, description="summary.json paths to tabulate; max(...), "
                               "min(...), mean(...), median(...), sum(...), absmax(...), norm(...) reduce a list")
    success: Expectation | list[Expectation] | None = Field(
        None, description="condition(s) like expect entries, all of which must hold (default: the summary's passed)"
    )
    figure: FigureSpec = Field(default_factory=FigureSpec)

    @field_validator("metrics")
    @classmethod
    def _metric_syntax(cls, v: list[str]) -> list[str]:
        for m in v:
            parse_metric(m)
        if len(set(v)) != len(v):
            dup = next(m for m in v if v.count(m) > 1)
            raise ValueError(f"metric {dup!r} is listed twice")
        return v

    @model_validator(mode="after")
    def _draws_need_samples(self) -> SweepSpec:
        draws = [k for k, v in self.vary.items() if isinstance(v, Draw)]
        if draws and self.samples is None:
            raise ValueError(f"vary.{draws[0]} is a random draw: give samples: N (how many draws)")
        if self.samples is not None and not draws:
            raise ValueError("samples applies to random draws ({uniform: ...}, {loguniform: ...}, {choice: ...}, "
                             "{randint: ...}); every vary entry is a list (a grid)")
        return self

    @property
    def conditions(self) -> list[Expectation]:
        if self.success is None:
            return []
        return list(self.success) if isinstance(self.success, list) else [self.success]


def parse_metric(text: str) -> tuple[str | None, str]:
    """``max(tracking.accel_rms_error)`` -> ("max", "tracking.accel_rms_error"); checks the path's syntax."""
    m = _REDUCED.match(text)
    reducer, path = (m.group(1), m.group(2)) if m else (None, text)
    parse_path(path)
    return reducer, path


def metric_value(summary: Mapping[str, Any], text: str) -> Any:
    """The value of a sweep metric in a summary (None when it is absent or null)."""
    reducer, path = parse_metric(text)
    try:
        value = lookup(dict(summary), path)
    except MetricError:
        return None
    if reducer is None or value is None:
        return value
    flat = _numbers(value)
    if not flat:
        return None
    return float(REDUCERS[reducer](np.asarray(flat, dtype=float)))


def _numbers(value: Any) -> list[float]:
    if isinstance(value, bool) or value is None:
        return []
    if isinstance(value, int | float):
        return [float(value)]
    if isinstance(value, list):
        return [x for v in value for x in _numbers(v)]
    return []


def figure_metrics(spec: SweepSpec) -> list[str]:
    m = spec.figure.metric
    return [m] if isinstance(m, str) else list(m)
