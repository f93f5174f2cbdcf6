"""``testbed sweep SWEEP.yaml``: one scenario run many times over a grid or a random sample of parameters.

A sweep file names a ``base`` scenario, what to ``vary`` (dotted scenario paths, or named factors
that ``scale`` rules multiply into vector fields), fixed overrides (``set``), the summary.json
``metrics`` to tabulate and the ``success`` condition of the figure. Every generated run is
validated (schema and build) before any runs; then the runs go to a local process pool
(``--engine local``, the default) or to Ray (``--engine ray``), each into ``DIR/runs/<index>/``.

Results: ``DIR/results.csv`` (and ``results.parquet`` with pyarrow), one row per run ordered by
index; ``DIR/success.png`` (matplotlib); ``DIR/rows.jsonl``, the journal of finished rows that
``--resume`` continues from; ``DIR/sweep.json``, the definition and its hash. A run that diverges,
raises or is invalid is a row with that status. See docs/sweeps.md for the contract.
"""

from __future__ import annotations

import argparse
import copy
import csv
import hashlib
import io
import itertools
import json
import math
import os
import re
import shutil
import signal
import sys
import tempfile
import time
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from testbed.errors import EXIT_INTERRUPTED, EXIT_INVALID_INPUT, EXIT_OK, EXIT_TERMINATED, InputError, InputErrors
from testbed.files import atomic_path, write_atomic
from testbed.metrics import MetricError, check_metric, lookup, parse_metric_path
from testbed.scenario import Expectation, Finite, Scenario, _line_of, read_yaml, validation_errors
from testbed.signals import StopOnSignal

FORMAT = 1  # of sweep.json and rows.jsonl
MAX_RUNS = 100_000
FIXED_COLUMNS = ("status", "passed", "success", "wall_s", "message")
FINAL_STATUSES = ("completed", "diverged", "failed", "invalid")  # "interrupted" rows are run again
REDUCERS: dict[str, Callable[[np.ndarray], float]] = {
    "max": np.max, "min": np.min, "mean": np.mean, "median": np.median, "sum": np.sum,
    "absmax": lambda a: float(np.max(np.abs(a))), "norm": lambda a: float(np.linalg.norm(a)),
}
_REDUCED = re.compile(r"^(" + "|".join(REDUCERS) + r")\((.+)\)$")
_FACTOR = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


# --- the sweep file ------------------------------------------------------------------------------


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Pair = Annotated[list[Finite], Field(min_length=2, max_length=2)]


class UniformDraw(_Model):
    """``{uniform: [low, high]}``: a float drawn uniformly."""

    uniform: Pair

    @field_validator("uniform")
    @classmethod
    def _order(cls, v: list[float]) -> list[float]:
        if not v[1] > v[0]:
            raise ValueError(f"expected [ low, high ] with high > low, got {v}")
        return v


class LogUniformDraw(_Model):
    """``{loguniform: [low, high]}``: a positive float whose logarithm is uniform."""

    loguniform: Pair

    @field_validator("loguniform")
    @classmethod
    def _order(cls, v: list[float]) -> list[float]:
        if not 0 < v[0] < v[1]:
            raise ValueError(f"expected [ low, high ] with 0 < low < high, got {v}")
        return v


class ChoiceDraw(_Model):
    """``{choice: [a, b, ...]}``: one of the values, each equally likely."""

    choice: Annotated[list[Any], Field(min_length=1)]


class RandIntDraw(_Model):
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


class FigureSpec(_Model):
    """What ``success.png`` shows (default: success rate against the first varied parameter)."""

    x: str | None = Field(None, description="a vary key (default the first)")
    y: str | None = Field(None, description="a second vary key: a heat map (default the second when vary has two)")
    metric: str | list[str] = Field("success", description="'success' (the rate) or metric paths, one panel each")
    statistic: Literal["median", "mean", "max", "min"] = Field("median", description="of a metric over the other "
                                                                                     "parameters")
    log_x: bool | None = Field(None, description="default: log when the values are positive and span 20x or more")
    log_y: bool | None = None
    bins: Annotated[int, Field(ge=2, le=100)] = Field(10, description="bins for a sampled (continuous) parameter")
    title: str | None = None


class SweepSpec(_Model):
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
    figure: FigureSpec = FigureSpec()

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
    parse_metric_path(path)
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


# --- the runs of a sweep -------------------------------------------------------------------------


@dataclass(frozen=True)
class RunSpec:
    index: int
    params: dict[str, Any]  # vary key -> value
    overrides: tuple[str, ...]  # KEY=VALUE strings for run_scenario, in order: set, vary, scale


@dataclass
class Sweep:
    spec: SweepSpec
    file: Path
    lines: dict[tuple[str | int, ...], int]
    base: Path
    base_text: str
    name: str
    runs: list[RunSpec]
    factors: list[str]  # vary keys that are scale factors (not scenario paths)
    sampled: list[str]  # vary keys drawn at random
    hash: str = ""

    @property
    def params(self) -> list[str]:
        return list(self.spec.vary)

    @property
    def metrics(self) -> list[str]:
        out = list(self.spec.metrics)
        for m in _figure_metrics(self.spec):
            if m != "success" and m not in out:
                out.append(m)
        return [m for m in out if m not in FIXED_COLUMNS]

    @property
    def columns(self) -> list[str]:
        return ["index", *self.params, *FIXED_COLUMNS, *self.metrics]

    def where(self, *loc: str | int) -> dict[str, Any]:
        return {"file": str(self.file), "field": _dotted(loc), "line": _line_of(self.lines, loc)}


def _figure_metrics(spec: SweepSpec) -> list[str]:
    m = spec.figure.metric
    return [m] if isinstance(m, str) else list(m)


def _dotted(loc: Sequence[str | int]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else ("." if out else "") + str(part)
    return out


def load_sweep(path: str | Path) -> Sweep:
    """Read, validate and expand a sweep file (raises InputError with file, field and line)."""
    file = Path(path)
    data, lines = read_yaml(file)
    if not isinstance(data, dict):
        raise InputError(f"expected a mapping of sweep fields (base, vary, metrics, ...), got {type(data).__name__}",
                         file=str(file))
    _check_vary(data.get("vary"), str(file), lines)
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as exc:
        raise validation_errors(exc, str(file), lines, SweepSpec) from None
    base = _resolve_base(spec.base, file, lines)
    read_yaml(base)  # a readable YAML file (its problems are reported against it)
    name = spec.name or re.sub(r"[^A-Za-z0-9_.\-]", "-", file.stem)
    sweep = Sweep(spec, file, lines, base, base.read_text(encoding="utf-8"), name, [], [], [])
    _check_keys(sweep)
    sweep.runs = expand(sweep)
    sweep.hash = definition_hash(sweep)
    return sweep


DRAWS: dict[str, type[_Model]] = {"uniform": UniformDraw, "loguniform": LogUniformDraw, "choice": ChoiceDraw,
                                  "randint": RandIntDraw}
_VARY_FORMS = ("a list of values (a grid) or a draw: {uniform: [ low, high ]}, {loguniform: [ low, high ]}, "
               "{choice: [ a, b, ... ]} or {randint: [ low, high ]}")


def _check_vary(vary: Any, file: str, lines: Mapping[tuple[str | int, ...], int]) -> None:
    """Each vary entry on its own, for messages that name the entry (pydantic's union errors do not)."""
    if not isinstance(vary, dict):
        return  # missing or not a mapping: the model says so
    import difflib

    for key, value in vary.items():
        where = {"file": file, "field": f"vary.{key}", "line": _line_of(lines, ("vary", key))}
        if isinstance(value, list):
            if not value:
                raise InputError("an empty list: give at least one value", **where)
            continue
        if not isinstance(value, dict):
            hint = " (a fixed value goes in set)" if value is not None else ""
            raise InputError(f"expected {_VARY_FORMS}; got {_show(value)}{hint}", **where)
        if len(value) != 1 or next(iter(value)) not in DRAWS:
            unknown = [k for k in value if k not in DRAWS]
            close = difflib.get_close_matches(str(unknown[0]), list(DRAWS), n=1) if unknown else []
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            what = f"unknown draw '{unknown[0]}'{hint}" if unknown else "give one draw"
            raise InputError(f"{what}; expected {_VARY_FORMS}", **where)
        kind = next(iter(value))
        try:
            DRAWS[kind].model_validate(value)
        except ValidationError as exc:
            err = exc.errors(include_url=False)[0]
            msg = str(err["msg"]).removeprefix("Value error, ")
            if err["type"] in ("too_short", "too_long", "list_type"):
                msg = "expected [ a, b, ... ] with at least one value" if kind == "choice" else \
                    "expected two numbers [ low, high ]"
            raise InputError(msg, file=file, field=f"vary.{key}.{kind}",
                             line=_line_of(lines, ("vary", key, kind))) from None


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _resolve_base(ref: str, file: Path, lines: Mapping[tuple[str | int, ...], int]) -> Path:
    from testbed.run import find_scenario

    local = (file.parent / ref)
    for candidate in (local, local.with_name(local.name + ".yaml")):
        if candidate.is_file():
            return candidate
    try:
        return find_scenario(ref)
    except InputError as exc:
        raise InputError(f"{exc.message}; base is a path relative to the sweep file or a shipped scenario name",
                         file=str(file), field="base", line=_line_of(lines, ("base",))) from None


def _path_of(key: str, sweep: Sweep, *loc: str | int) -> list[str | int]:
    try:
        return parse_metric_path(key)
    except ValueError:
        raise InputError(f"{key!r} is not a dotted scenario path such as guidance.c1 or formation.mismatch[0]",
                         **sweep.where(*loc)) from None


def _scenario_key_problem(path: list[str | int]) -> str | None:
    head = path[0]
    if isinstance(head, str) and head in Scenario.model_fields:
        return None
    import difflib

    close = difflib.get_close_matches(str(head), list(Scenario.model_fields), n=1, cutoff=0.6)
    return f"'{head}' is not a scenario field" + (f" (did you mean '{close[0]}'?)" if close else "")


def _check_keys(sweep: Sweep) -> None:
    spec = sweep.spec
    factors = set(spec.scale.values())
    for key in factors:
        if key not in spec.vary:
            target = next(t for t, f in spec.scale.items() if f == key)
            raise InputError(f"the factor '{key}' is not a vary key; add vary: {{{key}: [ values ]}}",
                             **sweep.where("scale", target))
    for key in spec.scale:
        problem = _scenario_key_problem(_path_of(key, sweep, "scale", key))
        if problem:
            raise InputError(problem, **sweep.where("scale", key))
    for key, value in spec.vary.items():
        if key in factors:
            if not _FACTOR.match(key) or key in Scenario.model_fields:
                raise InputError(f"a factor is a plain name (letters, digits, _) that is not a scenario field; "
                                 f"got '{key}'", **sweep.where("vary", key))
            for v in _listed(value):
                if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                    raise InputError(f"a scale factor is a number, got {v!r}", **sweep.where("vary", key))
            continue
        path = _path_of(key, sweep, "vary", key)
        problem = _scenario_key_problem(path)
        if problem:
            hint = "; a named factor must be used by a scale rule" if len(path) == 1 else ""
            raise InputError(problem + hint, **sweep.where("vary", key))
        if key in spec.set:
            raise InputError(f"'{key}' is both varied and set; keep one", **sweep.where("set", key))
        if key in FIXED_COLUMNS or key == "index" or key in spec.metrics:
            raise InputError(f"'{key}' would collide with a column of the results", **sweep.where("vary", key))
    for key in spec.set:
        problem = _scenario_key_problem(_path_of(key, sweep, "set", key))
        if problem:
            raise InputError(problem, **sweep.where("set", key))
    fig = spec.figure
    for axis in ("x", "y"):
        v = getattr(fig, axis)
        if v is not None and v not in spec.vary:
            raise InputError(f"figure.{axis} must be a vary key ({', '.join(spec.vary)}); got '{v}'",
                             **sweep.where("figure", axis))
    if fig.x is not None and fig.x == fig.y:
        raise InputError("figure.x and figure.y are the same parameter", **sweep.where("figure", "y"))
    for i, m in enumerate(_figure_metrics(spec)):
        if m != "success":
            try:
                parse_metric(m)
            except ValueError as exc:
                loc = ("figure", "metric") if isinstance(fig.metric, str) else ("figure", "metric", i)
                raise InputError(str(exc), **sweep.where(*loc)) from None


def _listed(value: Any) -> list[Any]:
    if isinstance(value, list):
        return value
    if isinstance(value, ChoiceDraw):
        return value.choice
    if isinstance(value, UniformDraw):
        return value.uniform
    if isinstance(value, LogUniformDraw):
        return value.loguniform
    if isinstance(value, RandIntDraw):
        return value.randint
    return []


def draw(spec: Draw, n: int, rng: np.random.Generator) -> list[Any]:
    if isinstance(spec, UniformDraw):
        return [float(x) for x in rng.uniform(spec.uniform[0], spec.uniform[1], n)]
    if isinstance(spec, LogUniformDraw):
        lo, hi = math.log(spec.loguniform[0]), math.log(spec.loguniform[1])
        return [float(math.exp(x)) for x in rng.uniform(lo, hi, n)]
    if isinstance(spec, RandIntDraw):
        return [int(x) for x in rng.integers(spec.randint[0], spec.randint[1] + 1, n)]
    return [copy.deepcopy(spec.choice[int(i)]) for i in rng.integers(0, len(spec.choice), n)]


def parameter_rows(spec: SweepSpec) -> list[dict[str, Any]]:
    """The parameters of every run, in index order.

    The lists of ``vary`` form a grid (cartesian product, the first key slowest). With draws, each
    grid point is run with ``samples`` draws; draw k is the same at every grid point (common random
    numbers: the grid's comparison is paired), and draws of key i come from the generator seeded by
    ``[seed, i]``, so they do not depend on the other keys.
    """
    keys = list(spec.vary)
    grid_keys = [k for k in keys if isinstance(spec.vary[k], list)]
    draw_keys = [k for k in keys if not isinstance(spec.vary[k], list)]
    size = math.prod(len(spec.vary[k]) for k in grid_keys) * (spec.samples or 1)
    if size > MAX_RUNS:
        raise ValueError(f"the sweep has {size} runs; at most {MAX_RUNS} are supported")
    draws: dict[str, list[Any]] = {}
    for k in draw_keys:
        i = keys.index(k)
        draws[k] = draw(spec.vary[k], spec.samples or 1, np.random.default_rng([spec.seed, i]))
    rows = []
    for point in itertools.product(*(spec.vary[k] for k in grid_keys)):
        for s in range(spec.samples or 1):
            values = dict(zip(grid_keys, point, strict=True))
            values.update({k: draws[k][s] for k in draw_keys})
            rows.append({k: copy.deepcopy(values[k]) for k in keys})
    return rows


def yaml_value(value: Any) -> str:
    """A value as YAML text that reads back equal (floats exactly), for ``KEY=VALUE`` overrides."""
    text = yaml.safe_dump(value, default_flow_style=True, width=1 << 30, allow_unicode=True)
    if text.endswith("\n...\n"):
        text = text[: -len("\n...\n")]
    text = text.strip()
    if yaml.safe_load(text) != value:  # pragma: no cover - PyYAML's representer round-trips plain data
        raise ValueError(f"cannot write {value!r} as YAML")
    return text


def _get(data: Any, path: list[str | int]) -> Any:
    cur = data
    for part in path:
        if isinstance(part, int):
            if not isinstance(cur, list) or not -len(cur) <= part < len(cur):
                return None
            cur = cur[part]
        else:
            if not isinstance(cur, dict) or part not in cur:
                return None
            cur = cur[part]
    return cur


def _scaled(value: Any, factor: float) -> Any:
    if isinstance(value, bool) or isinstance(value, str) or value is None or isinstance(value, dict):
        raise TypeError
    if isinstance(value, list):
        return [_scaled(v, factor) for v in value]
    return float(value) * float(factor)


def _apply(data: Any, path: list[str | int], value: Any, label: str) -> Any:
    from testbed.scenario import apply_override

    return apply_override(data, path, value, label=label)


def expand(sweep: Sweep) -> list[RunSpec]:
    """The runs of the sweep: their parameters and the overrides of the base scenario."""
    spec = sweep.spec
    try:
        rows = parameter_rows(spec)
    except ValueError as exc:
        raise InputError(str(exc), **sweep.where("vary")) from None
    factors = set(spec.scale.values())
    sweep.factors = [k for k in spec.vary if k in factors]
    sweep.sampled = [k for k in spec.vary if not isinstance(spec.vary[k], list)]
    base_data, _ = read_yaml(sweep.base)
    runs = []
    for index, params in enumerate(rows):
        overrides: list[str] = []
        data = base_data
        for key, value in [*spec.set.items(), *((k, v) for k, v in params.items() if k not in factors)]:
            path = parse_metric_path(key)
            where = ("set", key) if key in spec.set else ("vary", key)
            try:
                data = _apply(data, path, value, key)
            except InputError as exc:
                raise InputError(f"run {index} ({_describe_params(params)}): {exc.message}", **sweep.where(*where)) \
                    from None
            overrides.append(f"{key}={yaml_value(value)}")
        for target, factor in spec.scale.items():
            path = parse_metric_path(target)
            current = _get(data, path)
            if current is None:
                raise InputError(f"the base scenario has no {target} to scale (give it in the base or in set)",
                                 **sweep.where("scale", target))
            try:
                value = _scaled(current, params[factor])
            except TypeError:
                raise InputError(f"{target} is not a number or a list of numbers, so it cannot be scaled",
                                 **sweep.where("scale", target)) from None
            data = _apply(data, path, value, target)
            overrides.append(f"{target}={yaml_value(value)}")
        runs.append(RunSpec(index, params, tuple(overrides)))
    return runs


def _describe_params(params: Mapping[str, Any]) -> str:
    return ", ".join(f"{k}={format_value(v)}" for k, v in params.items())


def format_value(v: Any) -> str:
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list | dict):
        return json.dumps(v, separators=(",", ":"))
    return str(v)


def definition_hash(sweep: Sweep) -> str:
    """Changes when anything that determines the table changes: the sweep, the base, the runs."""
    payload = {
        "format": FORMAT,
        "definition": sweep.spec.model_dump(mode="json"),
        "base_text": sweep.base_text,
        "runs": [[r.index, list(r.overrides)] for r in sweep.runs],
    }
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()


# --- checking every run before any runs ----------------------------------------------------------


def validate_runs(sweep: Sweep) -> None:
    """Build every run's scenario (schema, rigidity, law data, vehicles, metrics); the first problem
    is raised naming the sweep field it comes from and the run's parameters."""
    from testbed.build import build
    from testbed.scenario import scenario_from_data

    base_data, base_lines = read_yaml(sweep.base)
    checked_metrics: set[tuple[str, str, str]] = set()
    for run in sweep.runs:
        try:
            scn = scenario_from_data(copy.deepcopy(base_data), str(sweep.base), base_lines, run.overrides)
            built = build(scn, str(sweep.base))
        except InputError as exc:
            raise _run_problem(sweep, run, exc) from None
        plant = "ideal" if scn.plant == "ideal" else "vehicle"
        key = (scn.guidance.law, plant, json.dumps(scn.formation.model_dump(mode="json"), sort_keys=True))
        if key in checked_metrics:
            continue
        checked_metrics.add(key)
        _check_metrics(sweep, run, built)


def _run_problem(sweep: Sweep, run: RunSpec, exc: InputError) -> InputError:
    errors = exc.errors if isinstance(exc, InputErrors) else [exc]
    first = errors[0]
    loc: tuple[str | int, ...] = ("base",)
    f = first.field or ""
    for group in ("vary", "set", "scale"):
        for key in getattr(sweep.spec, group):
            target = key
            if group == "vary" and key in sweep.factors:
                target = next(t for t, fac in sweep.spec.scale.items() if fac == key)
            if f == target or f.startswith((target + ".", target + "[")) or target.startswith((f + ".", f + "[")):
                loc = (group, key)
                break
        if loc != ("base",):
            break
    inner = "; ".join(f"{e.field}: {e.message}" if e.field else e.message for e in errors)
    return InputError(f"run {run.index} of {len(sweep.runs)} ({_describe_params(run.params)}) is invalid: {inner} "
                      f"(base {_short(sweep.base)})", **sweep.where(*loc))


def _short(p: Path) -> str:
    try:
        return str(p.resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(p)


def _check_metrics(sweep: Sweep, run: RunSpec, built: Any) -> None:
    from testbed.metrics import FREE, LATER, ideal_plant_blocks, summary_skeleton

    scn = built.scenario
    if scn.plant == "ideal":
        blocks: dict[str, Any] | None = ideal_plant_blocks()
    else:
        blocks = None  # a vehicle plant's blocks are its own: any name goes
    skeleton = summary_skeleton(built, blocks)
    for text in sweep.metrics:
        _, path = parse_metric(text)
        problem = _metric_problem(skeleton, path, scn.guidance.law, FREE, LATER)
        if problem:
            loc = ("metrics", sweep.spec.metrics.index(text)) if text in sweep.spec.metrics else ("figure", "metric")
            raise InputError(f"{problem} (run {run.index}: {_describe_params(run.params)})", **sweep.where(*loc))
    for i, cond in enumerate(sweep.spec.conditions):
        kind = next(c for c in ("equals", "near", "below", "above") if getattr(cond, c) is not None)
        problem = check_metric(skeleton, cond.metric, kind, scn.guidance.law)
        if problem and cond.metric not in ("status", "passed"):
            loc = ("success", "metric") if not isinstance(sweep.spec.success, list) else ("success", i, "metric")
            raise InputError(f"{problem} (run {run.index}: {_describe_params(run.params)})", **sweep.where(*loc))


def _metric_problem(skeleton: dict[str, Any], path: str, law: str, free: Any, later: Any) -> str | None:
    """Why a tabulated metric cannot exist in the summary; lists, blocks and nulls are fine here."""
    from testbed.metrics import _NULL_UNLESS  # the keys that are null (or absent) for some laws

    cur: Any = skeleton
    for part in parse_metric_path(path):
        if cur is free or cur is later or cur is None:
            return None
        if isinstance(part, int):
            if not isinstance(cur, list) or not -len(cur) <= part < len(cur):
                return check_metric(skeleton, path, "below", law) or f"{path} cannot be indexed"
            cur = cur[part]
            continue
        if not isinstance(cur, dict):
            return check_metric(skeleton, path, "below", law) or f"{path} does not exist"
        if part not in cur:
            if "" in cur or part in _NULL_UNLESS:
                return None
            return check_metric(skeleton, path, "below", law) or f"'{part}' does not exist"
        cur = cur[part]
    return None


# --- one run (in a worker process, a Ray task or in process) -------------------------------------

_STOP_EVENT: Any = None
_TERMINATED = False


def _init_worker(event: Any, log: str | None = None) -> None:
    """Pool workers: Ctrl-C is the parent's to handle; SIGTERM or the parent's event stop the run.
    What a worker prints (native libraries included) goes to ``log`` rather than over the progress."""
    global _STOP_EVENT
    _STOP_EVENT = event
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if log is not None:
        fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        os.close(fd)

    def _term(signum: int, frame: FrameType | None) -> None:
        global _TERMINATED
        _TERMINATED = True

    signal.signal(signal.SIGTERM, _term)


def _worker_should_stop() -> bool:
    return _TERMINATED or (_STOP_EVENT is not None and _STOP_EVENT.is_set())


def make_task(sweep: Sweep, run: RunSpec, out_dir: Path, record: bool) -> dict[str, Any]:
    return {
        "index": run.index,
        "base": str(sweep.base.resolve()),
        "base_text": sweep.base_text,
        "overrides": list(run.overrides),
        "out": str((out_dir / "runs" / str(run.index)).resolve()),
        "sweep_out": str(out_dir.resolve()),
        "record": record,
        "metrics": sweep.metrics,
        "success": [c.model_dump(mode="json", exclude_none=True) for c in sweep.spec.conditions],
        "return_summary": False,
    }


def execute(task: dict[str, Any], should_stop: Callable[[], bool] | None = None) -> dict[str, Any]:
    """Run one task; never raises for a run's own failure: the row carries the status."""
    from testbed.run import run_scenario

    start = time.perf_counter()
    row: dict[str, Any] = {"index": task["index"]}
    summary: dict[str, Any] | None = None
    message = None
    base, tmp = task["base"], None
    out = task["out"]
    if not Path(base).is_file() or not Path(task["sweep_out"]).is_dir():  # a Ray node without the driver's files
        tmp = tempfile.mkdtemp(prefix="testbed-sweep-")
        if not Path(base).is_file():
            base = str(Path(tmp) / Path(base).name)
            Path(base).write_text(task["base_text"], encoding="utf-8")
        if not Path(task["sweep_out"]).is_dir():
            out = str(Path(tmp) / "run")
    try:
        outcome = run_scenario(base, overrides=task["overrides"], out=out, force=True, record=task["record"],
                               should_stop=should_stop or _worker_should_stop)
        summary = outcome.summary
        status = summary["status"]
        if "failure" in summary:
            f = summary["failure"]
            message = f"t = {f['time']:.6g} s: {f['reason']}"
    except InputError as exc:
        status, message = "invalid", str(exc)
    except Exception as exc:
        status, message = "failed", f"{type(exc).__name__}: {exc}"
        try:
            Path(out).mkdir(parents=True, exist_ok=True)
            (Path(out) / "error.txt").write_text(traceback.format_exc(), encoding="utf-8")
        except OSError:
            pass
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    row["status"] = status
    row["passed"] = bool(summary["passed"]) if summary is not None else False
    row["success"] = _success(summary, task["success"])
    row["wall_s"] = time.perf_counter() - start
    row["message"] = message
    for m in task["metrics"]:
        row[m] = None if summary is None else _cell(metric_value(summary, m))
        if summary is not None and status == "completed" and row[m] is None:
            try:
                lookup(summary, parse_metric(m)[1])
            except MetricError as exc:  # a vehicle plant's own blocks are known only after the run
                row["message"] = (row["message"] + "; " if row["message"] else "") + f"metric {m}: {exc}"
    return {"row": row, "summary": summary if task.get("return_summary") else None}


def _success(summary: dict[str, Any] | None, conditions: list[dict[str, Any]]) -> bool:
    if summary is None:
        return False
    if not conditions:
        return bool(summary["passed"])
    from testbed.metrics import evaluate_expectations

    results = evaluate_expectations(summary, [Expectation.model_validate(c) for c in conditions])
    status_named = any(c["metric"] == "status" for c in conditions)
    return (status_named or summary["status"] == "completed") and all(r["passed"] for r in results)


def _cell(value: Any) -> Any:
    """Table cells are scalars: lists and blocks are JSON-encoded."""
    if isinstance(value, list | dict):
        return json.dumps(value, separators=(",", ":"))
    return value


# --- engines -------------------------------------------------------------------------------------


def _serial_engine(tasks: list[dict[str, Any]], stop: Callable[[], bool]) -> Iterator[dict[str, Any]]:
    for task in tasks:
        if stop():
            return
        yield execute(task, should_stop=stop)


def _pool_engine(tasks: list[dict[str, Any]], workers: int, stop: Callable[[], bool],
                 log: Path | None = None, fn: Callable[[dict[str, Any]], dict[str, Any]] | None = None,
                 ) -> Iterator[dict[str, Any]]:
    """A process pool (forkserver, else spawn) with at most ``workers`` tasks in flight.

    A worker that dies (a crash in native code, the kernel's OOM killer) breaks the pool: the tasks
    in flight then are run again one at a time in a fresh pool, so that the one that kills its
    worker is the one marked failed and the others complete. ``fn`` replaces :func:`execute`
    (a module-level function, for tests).
    """
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
    ctx = mp.get_context(method)
    if method == "forkserver":
        ctx.set_forkserver_preload(["testbed.sweep", "testbed.run"])
    event = ctx.Event()
    queue = list(tasks)
    suspects: list[dict[str, Any]] = []  # in flight when a worker died: run again alone
    while (queue or suspects) and not stop():
        solo = bool(suspects)
        limit = 1 if solo else workers
        source = suspects if solo else queue
        pool = ProcessPoolExecutor(max_workers=limit, mp_context=ctx, initializer=_init_worker,
                                   initargs=(event, None if log is None else str(log)))
        inflight: dict[Future[dict[str, Any]], dict[str, Any]] = {}
        broken = False
        try:
            while (source or inflight) and not broken:
                while source and len(inflight) < limit and not stop():
                    task = source.pop(0)
                    inflight[pool.submit(fn or execute, task)] = task
                if stop():
                    event.set()  # the runs in flight stop at their next sample
                if not inflight:
                    break
                done, _ = wait(list(inflight), timeout=0.2, return_when=FIRST_COMPLETED)
                lost = []
                for fut in sorted(done, key=lambda f: inflight[f]["index"]):
                    task = inflight.pop(fut)
                    try:
                        result = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        lost.append(task)
                        continue
                    yield result
                if broken:
                    lost += list(inflight.values())
                    inflight.clear()
                    if stop():
                        break
                    if solo:
                        for task in lost:
                            yield _crashed(task)
                    else:
                        suspects.extend(sorted(lost, key=lambda t: t["index"]))
        except BaseException:
            event.set()
            raise
        finally:
            pool.shutdown(wait=not broken, cancel_futures=True)


def _crashed(task: dict[str, Any]) -> dict[str, Any]:
    row = {"index": task["index"], "status": "failed", "passed": False, "success": False, "wall_s": None,
           "message": "the worker process died while running it (a crash in native code or out of memory)"}
    row.update({m: None for m in task["metrics"]})
    return {"row": row, "summary": None}


def _ray_engine(tasks: list[dict[str, Any]], address: str | None, workers: int | None,
                stop: Callable[[], bool]) -> Iterator[dict[str, Any]]:
    ray = import_ray()
    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers or os.cpu_count() or 1, include_dashboard=False, log_to_driver=False)
    try:
        yield from _ray_tasks(ray, tasks, workers, stop)
    finally:
        if started:
            ray.shutdown()


def _ray_tasks(ray: Any, tasks: list[dict[str, Any]], workers: int | None,
               stop: Callable[[], bool]) -> Iterator[dict[str, Any]]:
    limit = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
    remote = ray.remote(num_cpus=1, max_retries=1)(_ray_execute)
    queue = list(tasks)
    inflight: dict[Any, dict[str, Any]] = {}
    cancelled = False
    while queue or inflight:
        while queue and len(inflight) < limit and not stop():
            task = dict(queue.pop(0), return_summary=True)
            inflight[remote.remote(task)] = task
        if stop() and not cancelled:
            for ref in inflight:
                ray.cancel(ref)
            cancelled = True
        if not inflight:
            break
        done, _ = ray.wait(list(inflight), num_returns=1, timeout=0.2)
        for ref in done:
            task = inflight.pop(ref)
            try:
                yield ray.get(ref)
            except Exception as exc:
                if cancelled or type(exc).__name__ in ("TaskCancelledError",):
                    continue
                row = _crashed(task)
                row["row"]["message"] = f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
                yield row


def _ray_execute(task: dict[str, Any]) -> dict[str, Any]:
    return execute(task, should_stop=lambda: False)


def import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise InputError("--engine ray needs Ray, the optional extra 'ray': pip install 'formation-testbed[ray]' "
                         "(or pip install 'ray[default]')", file="--engine") from None
    return ray


# --- the output directory ------------------------------------------------------------------------

OWN_FILES = ("rows.jsonl", "results.csv", "results.parquet", "success.png", "sweep.json", "workers.log")


def prepare_out(sweep: Sweep, out: str | None, *, resume: bool, force: bool) -> tuple[Path, dict[int, dict[str, Any]]]:
    """The output directory and the rows already finished there (``resume``)."""
    if out is not None:
        d = Path(out)
    else:
        d = Path("runs") / sweep.name
        if not resume:
            k = 1
            while d.exists() and any(d.iterdir()):
                k += 1
                d = d.with_name(f"{sweep.name}-{k}")
    meta = d / "sweep.json"
    if resume:
        if not meta.is_file():
            if d.exists() and any(d.iterdir()):
                raise InputError("there is no sweep.json here to resume from", file=str(d))
            return _start(sweep, d), {}
        try:
            old = json.loads(meta.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise InputError(f"cannot read sweep.json: {exc}", file=str(meta)) from None
        if old.get("hash") != sweep.hash:
            raise InputError("the sweep definition (or its base scenario) changed since this directory was started, "
                             "so its rows would not belong to one table; run it into a new --out, or --force to "
                             "start over here", file=str(meta), field="hash")
        return d, read_journal(d / "rows.jsonl")
    if d.exists() and any(d.iterdir()):
        if not force:
            raise InputError("the output directory already holds files; --resume continues a sweep, --force starts "
                             "over", file=str(d))
        if not meta.is_file() and any(p.name not in (*OWN_FILES, "runs") for p in d.iterdir()):
            raise InputError("--force replaces a sweep's own files only, and this directory holds other files",
                             file=str(d))
        for name in OWN_FILES:
            (d / name).unlink(missing_ok=True)
        shutil.rmtree(d / "runs", ignore_errors=True)
    return _start(sweep, d), {}


def _start(sweep: Sweep, d: Path) -> Path:

    (d / "runs").mkdir(parents=True, exist_ok=True)
    meta = {
        "format": FORMAT,
        "name": sweep.name,
        "description": sweep.spec.description,
        "sweep_file": str(sweep.file),
        "base": str(sweep.base),
        "hash": sweep.hash,
        "total": len(sweep.runs),
        "params": sweep.params,
        "columns": sweep.columns,
        "definition": sweep.spec.model_dump(mode="json", exclude_none=True),
        "runs": [{"index": r.index, "params": r.params, "overrides": list(r.overrides)} for r in sweep.runs],
    }
    write_atomic(d / "sweep.json", json.dumps(meta, indent=1) + "\n")
    (d / "rows.jsonl").touch()
    return d


def read_journal(path: Path) -> dict[int, dict[str, Any]]:
    """Finished rows by index; a torn last line (the process died while writing it) is dropped."""
    rows: dict[int, dict[str, Any]] = {}
    if not path.is_file():
        return rows
    raw = path.read_bytes()
    if raw and not raw.endswith(b"\n"):
        cut = raw.rfind(b"\n") + 1
        with open(path, "r+b") as f:
            f.truncate(cut)
        raw = raw[:cut]
    for line in raw.decode("utf-8", errors="replace").splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(row, dict) and isinstance(row.get("index"), int) and row.get("status") in FINAL_STATUSES:
            rows[row["index"]] = row
    return rows


def table_rows(sweep: Sweep, rows: Mapping[int, Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Finished rows in index order with every column (the run's parameters from the definition)."""
    out = []
    for i in sorted(rows):
        r = rows[i]
        full = {"index": i, **{k: _cell(v) for k, v in sweep.runs[i].params.items()}}
        full.update({c: r.get(c) for c in (*FIXED_COLUMNS, *sweep.metrics)})
        out.append(full)
    return out


def _csv_text(columns: Sequence[str], rows: Sequence[Mapping[str, Any]]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_csv_cell(r.get(c)) for c in columns])
    return buf.getvalue()


def _csv_cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    return str(v)


def write_results(sweep: Sweep, d: Path, rows: Mapping[int, Mapping[str, Any]], *, parquet: bool = True) -> list[Path]:

    table = table_rows(sweep, rows)
    write_atomic(d / "results.csv", _csv_text(sweep.columns, table))
    written = [d / "results.csv"]
    if parquet and _write_parquet(sweep.columns, table, d / "results.parquet"):
        written.append(d / "results.parquet")
    return written


def _write_parquet(columns: Sequence[str], rows: Sequence[Mapping[str, Any]], path: Path) -> bool:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return False
    arrays = []
    for c in columns:
        values = [r.get(c) for r in rows]
        try:
            arrays.append(pa.array(values))
        except (pa.ArrowInvalid, pa.ArrowTypeError, TypeError, ValueError):
            arrays.append(pa.array([None if v is None else json.dumps(v) for v in values], type=pa.string()))
    table = pa.Table.from_arrays(arrays, names=list(columns))
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)
    return True


# --- running a sweep -----------------------------------------------------------------------------


@dataclass
class SweepOutcome:
    sweep: Sweep
    out_dir: Path
    rows: dict[int, dict[str, Any]]
    complete: bool
    ran: int  # runs executed by this call
    files: list[Path] = field(default_factory=list)
    figure: Path | None = None
    figure_message: str | None = None

    @property
    def table(self) -> list[dict[str, Any]]:
        return table_rows(self.sweep, self.rows)


Reporter = Callable[[dict[str, Any]], None]


def run_sweep(
    path: str | Path,
    *,
    out: str | None = None,
    engine: Literal["local", "ray"] = "local",
    address: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    force: bool = False,
    record: bool = False,
    should_stop: Callable[[], bool] | None = None,
    on_start: Callable[[Sweep, Path, int], None] | None = None,
    on_row: Reporter | None = None,
    figure: bool = True,
) -> SweepOutcome:
    """Validate, run (or continue) and tabulate a sweep; see the module docstring."""
    sweep = load_sweep(path)
    validate_runs(sweep)
    if engine == "ray":
        import_ray()
    elif engine != "local":
        raise InputError(f"unknown engine {engine!r}; expected local or ray", file="--engine")
    if address and engine != "ray":
        raise InputError("--address names a Ray cluster; use it with --engine ray", file="--address")
    if workers is not None and workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}", file="--workers")
    d, rows = prepare_out(sweep, out, resume=resume, force=force)
    stop = should_stop or (lambda: False)
    pending = [r for r in sweep.runs if r.index not in rows]
    if on_start is not None:
        on_start(sweep, d, len(rows))
    tasks = [make_task(sweep, r, d, record) for r in pending]
    n_workers = workers or os.cpu_count() or 1
    if engine == "ray":
        stream = _ray_engine(tasks, address, workers, stop)
    elif n_workers == 1 or len(tasks) <= 1:
        stream = _serial_engine(tasks, stop)
    else:
        stream = _pool_engine(tasks, min(n_workers, len(tasks)), stop, d / "workers.log")
    ran = 0
    last_write = 0.0
    journal = open(d / "rows.jsonl", "a", encoding="utf-8")
    try:
        for result in stream:
            row = result["row"]
            if row["status"] not in FINAL_STATUSES:
                continue  # interrupted: run again on --resume
            if result.get("summary") is not None:
                _write_summary(d, row["index"], result["summary"])
            journal.write(json.dumps(row, allow_nan=False, default=str) + "\n")
            journal.flush()
            os.fsync(journal.fileno())
            rows[row["index"]] = row
            ran += 1
            if on_row is not None:
                on_row(row)
            now = time.monotonic()
            if now - last_write >= 1.0:
                write_results(sweep, d, rows, parquet=False)
                last_write = now
    finally:
        closer = getattr(stream, "close", None)
        if closer is not None:
            closer()
        journal.close()
        files = write_results(sweep, d, rows)
    outcome = SweepOutcome(sweep, d, rows, complete=len(rows) == len(sweep.runs), ran=ran, files=files)
    if figure and rows:
        outcome.figure, outcome.figure_message = make_figure(sweep, outcome.table, d / "success.png")
    return outcome


def _write_summary(d: Path, index: int, summary: dict[str, Any]) -> None:

    p = d / "runs" / str(index) / "summary.json"
    if not p.is_file():
        write_atomic(p, json.dumps(summary, indent=2, allow_nan=False) + "\n")


# --- grouping and the figure ---------------------------------------------------------------------


@dataclass
class Axis:
    key: str
    labels: list[str]  # one per group
    positions: list[float]  # numeric positions (or 0..n-1 for a categorical axis)
    numeric: bool
    log: bool
    group_of: Callable[[Any], int | None]


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def make_axis(sweep: Sweep, key: str, values: Sequence[Any], log: bool | None, bins: int) -> Axis:
    """Groups of a parameter: its distinct values, or bins for a sampled continuous parameter."""
    spec = sweep.spec.vary[key]
    numeric = all(_is_number(v) for v in values)
    if not numeric:
        labels: list[str] = []
        for v in values:
            s = format_value(v)
            if s not in labels:
                labels.append(s)
        return Axis(key, labels, list(range(len(labels))), False, False,
                    lambda v: labels.index(format_value(v)) if format_value(v) in labels else None)
    xs = np.asarray(values, dtype=float)
    if log is None:
        log = bool(isinstance(spec, LogUniformDraw) or (xs.min() > 0 and xs.max() / xs.min() >= 20))
    log = bool(log and xs.min() > 0)
    distinct = sorted(set(values))
    if isinstance(spec, UniformDraw | LogUniformDraw) and len(distinct) > bins:
        lo, hi = float(xs.min()), float(xs.max())
        edges = np.geomspace(lo, hi, bins + 1) if log else np.linspace(lo, hi, bins + 1)
        centres = np.sqrt(edges[:-1] * edges[1:]) if log else (edges[:-1] + edges[1:]) / 2
        labels = [f"{a:.3g}-{b:.3g}" for a, b in itertools.pairwise(edges)]

        def group(v: Any) -> int | None:
            if not _is_number(v):
                return None
            return int(min(bins - 1, max(0, np.searchsorted(edges, float(v), side="right") - 1)))

        return Axis(key, labels, [float(c) for c in centres], True, log, group)
    index = {float(v): i for i, v in enumerate(distinct)}
    return Axis(key, [format_value(v) for v in distinct], [float(v) for v in distinct], True, log,
                lambda v: index.get(float(v)) if _is_number(v) else None)


def group_rows(axis: Axis, table: Sequence[Mapping[str, Any]]) -> list[list[Mapping[str, Any]]]:
    groups: list[list[Mapping[str, Any]]] = [[] for _ in axis.labels]
    for r in table:
        g = axis.group_of(_param(r[axis.key]))
        if g is not None:
            groups[g].append(r)
    return groups


def _param(v: Any) -> Any:
    """A table cell back to the parameter (vectors are JSON text in the table)."""
    if isinstance(v, str) and v[:1] in "[{":
        try:
            return json.loads(v)
        except json.JSONDecodeError:
            return v
    return v


def _numeric_metric(rows: Sequence[Mapping[str, Any]], metric: str) -> list[float]:
    """The metric's numbers over the completed runs (a diverged run's final state says little)."""
    return [float(r[metric]) for r in rows if r.get("status") == "completed" and _is_number(r.get(metric))]


STATISTICS: dict[str, Callable[[Sequence[float]], float]] = {
    "median": lambda a: float(np.median(a)), "mean": lambda a: float(np.mean(a)),
    "max": lambda a: float(np.max(a)), "min": lambda a: float(np.min(a)),
}


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a success rate k/n (95 % by default)."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def _figure_axes(sweep: Sweep) -> tuple[str, str | None]:
    fig = sweep.spec.figure
    x = fig.x or sweep.params[0]
    if "y" in fig.model_fields_set:
        return x, fig.y
    others = [k for k in sweep.params if k != x]
    return x, (others[0] if len(sweep.params) == 2 else None)


def make_figure(sweep: Sweep, table: Sequence[Mapping[str, Any]], path: Path) -> tuple[Path | None, str | None]:
    """``success.png``: rate (or metrics) against x, or heat maps over x and y; (None, why) if skipped."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        return None, "success.png skipped: matplotlib is not installed (the optional extra 'plot': " \
                     "pip install 'formation-testbed[plot]')"
    import matplotlib as mpl

    spec = sweep.spec.figure
    xkey, ykey = _figure_axes(sweep)
    metrics = _figure_metrics(sweep.spec)
    xaxis = make_axis(sweep, xkey, [_param(r[xkey]) for r in table], spec.log_x, spec.bins)
    yaxis = None if ykey is None else make_axis(sweep, ykey, [_param(r[ykey]) for r in table], spec.log_y, spec.bins)
    style = {"font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9, "legend.fontsize": 7, "axes.grid": True,
             "grid.alpha": 0.35, "grid.linewidth": 0.5, "savefig.bbox": "tight"}
    with mpl.rc_context(style):
        n = len(metrics)
        cols = 1 if n <= 2 else 2
        nrows = math.ceil(n / cols)
        if yaxis is None:
            fig = Figure(figsize=(6.0 if cols == 1 else 5.0 * cols, 2.9 * nrows + 0.7), layout="constrained")
            for i, metric in enumerate(metrics):
                ax = fig.add_subplot(nrows, cols, i + 1)
                _curve(ax, xaxis, table, metric, spec.statistic, log_y=spec.log_y,
                       thresholds=[c for c in sweep.spec.conditions if c.metric == metric],
                       table_conditions=sweep.spec.conditions)
        else:
            fig = Figure(figsize=(5.2 * cols, 4.0 * nrows + 0.5), layout="constrained")
            for i, metric in enumerate(metrics):
                _heatmap(fig, fig.add_subplot(nrows, cols, i + 1), xaxis, yaxis, table, metric, spec.statistic)
        done = len(table)
        title = spec.title or sweep.name
        if done < len(sweep.runs):
            title += f" ({done} of {len(sweep.runs)} runs)"
        import textwrap

        fig.suptitle("\n".join(textwrap.wrap(title, 60 * cols)), fontsize=10)
        FigureCanvasAgg(fig)
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=150, format="png")
    return path, None


def _curve(ax: Any, axis: Axis, table: Sequence[Mapping[str, Any]], metric: str, statistic: str,
           log_y: bool | None, thresholds: Sequence[Expectation] = (),
           table_conditions: Sequence[Expectation] = ()) -> None:
    groups = group_rows(axis, table)
    keep = [i for i, g in enumerate(groups) if g]
    xs = [axis.positions[i] for i in keep]
    if metric == "success":
        ks = [sum(bool(r["success"]) for r in groups[i]) for i in keep]
        ns = [len(groups[i]) for i in keep]
        rates = [k / n for k, n in zip(ks, ns, strict=True)]
        lo_hi = [wilson(k, n) for k, n in zip(ks, ns, strict=True)]
        ax.fill_between(xs, [a for a, _ in lo_hi], [b for _, b in lo_hi], color="tab:blue", alpha=0.18, lw=0,
                        label="95 % interval (Wilson)")
        ax.plot(xs, rates, "o-", color="tab:blue", ms=4, label="success rate")
        bad = [sum(r["status"] != "completed" for r in groups[i]) / len(groups[i]) for i in keep]
        if any(bad):
            ax.plot(xs, bad, "x--", color="tab:red", ms=4, lw=0.8, label="diverged / failed")
        ax.set_ylim(-0.03, 1.03)
        ax.set_ylabel("success rate")
        ax.set_title("success: " + _success_text(table_conditions), fontsize=8)
        ax.legend(loc="best")
    else:
        stat = STATISTICS[statistic]
        vals = [_numeric_metric(groups[i], metric) for i in keep]
        pts = [(x, v) for x, v in zip(xs, vals, strict=True) if v]
        if pts:
            px = [x for x, _ in pts]
            ax.fill_between(px, [min(v) for _, v in pts], [max(v) for _, v in pts], color="tab:green", alpha=0.18,
                            lw=0, label="min to max")
            ax.plot(px, [stat(v) for _, v in pts], "o-", color="tab:green", ms=4,
                    label=f"{statistic} (completed runs)")
            every = [float(v) for _, vs in pts for v in vs]
            for cond in thresholds:
                for word in ("below", "above"):
                    level = getattr(cond, word)
                    if level is not None:
                        ax.axhline(level, color="tab:gray", ls="--", lw=0.8, label=f"success: {word} {level:g}")
                        every.append(float(level))
            positive = min(every) > 0
            if log_y or (log_y is None and positive and max(every) / min(every) >= 100):
                ax.set_yscale("log")
            ax.legend(loc="best")
        ax.set_ylabel(_short_metric(metric))
        ax.set_title(metric, fontsize=8)
    ax.set_xlabel(axis.key)
    if axis.log:
        ax.set_xscale("log")
    if not axis.numeric:
        ax.set_xticks(axis.positions, axis.labels, rotation=30 if max(map(len, axis.labels)) > 6 else 0)
    elif len(axis.positions) <= 12 and "-" not in "".join(axis.labels[1:]):  # a short grid: tick its values
        ax.set_xticks(axis.positions, axis.labels)
        ax.minorticks_off()


def _success_text(conditions: Sequence[Expectation]) -> str:
    """``final.x < 0.01 and status completed`` (the default: the scenario's expectations pass)."""
    if not conditions:
        return "the scenario's expectations pass (summary passed)"
    parts = []
    for c in conditions:
        for word, sym in (("below", "<"), ("above", ">")):
            if getattr(c, word) is not None:
                parts.append(f"{c.metric} {sym} {getattr(c, word):g}")
        if c.near is not None:
            parts.append(f"|{c.metric} - {c.near:g}| <= {c.tol:g}")
        if c.equals is not None:
            parts.append(f"{c.metric} = {str(c.equals).lower()}")
    return " and ".join(parts)


def _heatmap(fig: Any, ax: Any, xaxis: Axis, yaxis: Axis, table: Sequence[Mapping[str, Any]], metric: str,
             statistic: str) -> None:
    from matplotlib.colors import LogNorm

    grid = np.full((len(yaxis.labels), len(xaxis.labels)), np.nan)
    counts = np.zeros_like(grid)
    cells: dict[tuple[int, int], list[Mapping[str, Any]]] = {}
    for r in table:
        gx, gy = xaxis.group_of(_param(r[xaxis.key])), yaxis.group_of(_param(r[yaxis.key]))
        if gx is not None and gy is not None:
            cells.setdefault((gy, gx), []).append(r)
    for (gy, gx), rs in cells.items():
        counts[gy, gx] = len(rs)
        if metric == "success":
            grid[gy, gx] = sum(bool(r["success"]) for r in rs) / len(rs)
        else:
            v = _numeric_metric(rs, metric)
            if v:
                grid[gy, gx] = STATISTICS[statistic](v)
    finite = grid[np.isfinite(grid)]
    norm = None
    if metric == "success":
        cmap, vmin, vmax = "RdYlGn", 0.0, 1.0
    else:
        cmap, vmin, vmax = "viridis", None, None
        if finite.size and finite.min() > 0 and finite.max() / finite.min() >= 100:
            norm = LogNorm(finite.min(), finite.max())
    im = ax.imshow(grid, origin="lower", aspect="auto", cmap=cmap, vmin=None if norm else vmin,
                   vmax=None if norm else vmax, norm=norm, interpolation="nearest")
    fig.colorbar(im, ax=ax, label="success rate" if metric == "success" else f"{statistic} of {metric}")
    if grid.size <= 400:
        for (gy, gx), _ in cells.items():
            v = grid[gy, gx]
            if np.isfinite(v):
                text = f"{v:.0%}" if metric == "success" else f"{v:.2g}"
                ax.text(gx, gy, text, ha="center", va="center", fontsize=6,
                        color="black" if metric == "success" else "white")
    for setter, axis in ((ax.set_xticks, xaxis), (ax.set_yticks, yaxis)):
        step = max(1, len(axis.labels) // 12)
        ticks = list(range(0, len(axis.labels), step))
        setter(ticks, [axis.labels[i] for i in ticks])
    ax.set_xlabel(xaxis.key)
    ax.set_ylabel(yaxis.key)
    ax.grid(False)
    ax.set_title("success rate" if metric == "success" else metric)


# --- the summary table ---------------------------------------------------------------------------


def summary_rows(sweep: Sweep, table: Sequence[Mapping[str, Any]]) -> tuple[Axis, list[dict[str, Any]]]:
    """Per group of the first parameter: runs, successes, rate, statuses and medians of the metrics."""
    key = sweep.params[0]
    log = sweep.spec.figure.log_x if sweep.spec.figure.x in (None, key) else None
    axis = make_axis(sweep, key, [_param(r[key]) for r in table], log, sweep.spec.figure.bins)
    out = []
    for label, rows in zip(axis.labels, group_rows(axis, table), strict=True):
        if not rows:
            continue
        k = sum(bool(r["success"]) for r in rows)
        item: dict[str, Any] = {"value": label, "runs": len(rows), "success": k, "rate": k / len(rows)}
        item["diverged"] = sum(r["status"] == "diverged" for r in rows)
        item["failed"] = sum(r["status"] in ("failed", "invalid") for r in rows)
        for m in sweep.metrics:
            vals = _numeric_metric(rows, m)
            item[m] = float(np.median(vals)) if vals else None
        out.append(item)
    return axis, out


def _short_metric(m: str) -> str:
    """``final.max_abs_squared_error`` -> ``max_abs_squared_error``; ``max(tracking.x)`` -> ``max(x)``."""
    reducer, path = parse_metric(m)
    leaf = path.rsplit(".", 1)[-1]
    return f"{reducer}({leaf})" if reducer else leaf


def print_table(outcome: SweepOutcome, console: Any) -> None:
    from rich.table import Table

    sweep = outcome.sweep
    axis, groups = summary_rows(sweep, outcome.table)
    numeric = [m for m in sweep.metrics if any(g[m] is not None for g in groups)][:4]
    caption = "metric columns: median over the completed runs" if numeric else None
    t = Table(title=f"{sweep.name}: success rate per {axis.key} ({len(outcome.rows)} of {len(sweep.runs)} runs)",
              caption=caption, box=None)
    t.add_column(axis.key, style="bold", justify="right", min_width=min(len(axis.key), 16), overflow="fold")
    for name in ("runs", "success", "rate", "diverged", "failed"):
        t.add_column(name, justify="right", min_width=len(name))
    for m in numeric:
        t.add_column(_short_metric(m), justify="right", overflow="fold")
    for g in groups:
        colour = "green" if g["rate"] >= 0.95 else "red" if g["rate"] <= 0.05 else "yellow"
        t.add_row(g["value"], str(g["runs"]), str(g["success"]), f"[{colour}]{g['rate']:.0%}[/]",
                  str(g["diverged"] or ""), str(g["failed"] or ""),
                  *("-" if g[m] is None else f"{g[m]:.3g}" for m in numeric))
    console.print(t)


# --- the command line ----------------------------------------------------------------------------




def cmd_sweep(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.text import Text

    err = Console(stderr=True, highlight=False)
    try:
        return _cmd_sweep(args, err)
    except InputError as exc:  # printed without markup: messages hold [ ... ] and extras such as [ray]
        for e in exc.errors if isinstance(exc, InputErrors) else [exc]:
            err.print(Text.assemble(("error", "bold red"), f": {e}"), soft_wrap=True)
        return EXIT_INVALID_INPUT


def _cmd_sweep(args: argparse.Namespace, err: Any) -> int:
    from rich.console import Console

    out = Console(highlight=False, width=None if sys.stdout.isatty() else 160)
    if args.dry_run:
        sweep = load_sweep(args.sweep)
        validate_runs(sweep)
        print(_csv_text(["index", *sweep.params, "overrides"],
                        [{"index": r.index, **{k: _cell(v) for k, v in r.params.items()},
                          "overrides": " ".join(r.overrides)} for r in sweep.runs]), end="")
        err.print(f"{len(sweep.runs)} runs of {sweep.base}, all valid")
        return EXIT_OK
    progress: Any = None
    task_id: Any = None
    failures = 0
    current: list[Sweep] = []
    tty = sys.stderr.isatty() and not args.quiet

    def on_start(sweep: Sweep, d: Path, done: int) -> None:
        nonlocal progress, task_id
        current.append(sweep)
        if not args.quiet:
            resumed = f", {done} done before" if done else ""
            err.print(f"sweep [bold]{sweep.name}[/]: {len(sweep.runs)} runs of {sweep.base}{resumed} -> {d}")
        if tty:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

            progress = Progress(TextColumn("[bold]runs"), BarColumn(), MofNCompleteColumn(),
                                TextColumn("{task.fields[failures]}"), TimeRemainingColumn(), console=err,
                                transient=True)
            task_id = progress.add_task("runs", total=len(sweep.runs), completed=done, failures="")
            progress.start()

    def on_row(row: dict[str, Any]) -> None:
        nonlocal failures
        if row["status"] != "completed":
            failures += 1
        if progress is not None:
            progress.update(task_id, advance=1, failures=f"[red]{failures} not completed[/]" if failures else "")
        elif not args.quiet:
            mark = "ok" if row["success"] else "--"
            extra = f": {row['message']}" if row["message"] else ""
            wall = "" if row["wall_s"] is None else f" {row['wall_s']:.2f} s"
            params = _describe_params(current[0].runs[row["index"]].params)
            err.print(f"{mark} run {row['index']} ({params}) {row['status']}{wall}{extra}", markup=False,
                      soft_wrap=True)

    with StopOnSignal() as stop:
        try:
            outcome = run_sweep(args.sweep, out=args.out, engine=args.engine, address=args.address,
                                workers=args.workers, resume=args.resume, force=args.force, record=args.record,
                                should_stop=stop, on_start=on_start, on_row=on_row)
        finally:
            if progress is not None:
                progress.stop()
    if args.quiet:
        print(outcome.out_dir)
    else:
        if outcome.rows:
            print_table(outcome, out)
        files = ", ".join(p.name for p in outcome.files)
        out.print(f"results: [bold]{outcome.out_dir}[/] ({files}" +
                  (f", {outcome.figure.name})" if outcome.figure else ")"))
        if outcome.figure_message:
            err.print(f"[yellow]{outcome.figure_message}[/]")
    if not outcome.complete:
        left = len(outcome.sweep.runs) - len(outcome.rows)
        err.print(f"interrupted: {len(outcome.rows)} rows kept, {left} runs left; continue with "
                  f"testbed sweep {args.sweep} --out {outcome.out_dir} --resume")
        return EXIT_TERMINATED if stop.signal == signal.SIGTERM else EXIT_INTERRUPTED
    return EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser("sweep", help="run a scenario over a grid or random sample of parameters (DIR/results.csv)")
    p.add_argument("sweep", help="a sweep file (YAML: base, vary, metrics, ...; see docs/sweeps.md)")
    p.add_argument("--out", help="output directory (default runs/<name>, a fresh one if it exists)")
    p.add_argument("--engine", choices=("local", "ray"), default="local",
                   help="local processes (default) or Ray (the optional extra 'ray')")
    p.add_argument("--address", help="with --engine ray: the address of an existing Ray cluster (default: local)")
    p.add_argument("--workers", type=int, help="parallel runs (default: the number of cores)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted sweep in --out, skipping "
                   "finished runs")
    p.add_argument("--force", action="store_true", help="start over in an --out that holds a sweep")
    p.add_argument("--record", action="store_true", help="keep each run's recording.rrd")
    p.add_argument("--quiet", action="store_true", help="no progress, print only the output directory")
    p.add_argument("--dry-run", action="store_true", help="validate and print the runs' parameters, run nothing")
    p.set_defaults(func=cmd_sweep)


__all__ = ["SweepSpec", "load_sweep", "parameter_rows", "register", "run_sweep", "validate_runs"]
