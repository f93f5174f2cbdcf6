"""A sweep file loaded and expanded into its runs: parameters, overrides, the definition's hash."""

from __future__ import annotations

import copy
import difflib
import hashlib
import itertools
import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import ValidationError

from testbed.config.catalog import find_scenario, find_sweep
from testbed.config.messages import line_of, validation_errors
from testbed.config.overrides import apply_override, plain_number
from testbed.config.paths import format_path, parse_path
from testbed.config.schema import Scenario
from testbed.config.yaml_io import read_yaml
from testbed.errors import InputError
from testbed.fields import StrictModel
from testbed.studies.spec import (
    FACTOR_NAME,
    FIXED_COLUMNS,
    FORMAT,
    MAX_RUNS,
    ChoiceDraw,
    Draw,
    LogUniformDraw,
    RandIntDraw,
    SweepSpec,
    UniformDraw,
    figure_metrics,
    parse_metric,
)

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
        for m in figure_metrics(self.spec):
            if m != "success" and m not in out:
                out.append(m)
        return [m for m in out if m not in FIXED_COLUMNS]

    @property
    def columns(self) -> list[str]:
        return ["index", *self.params, *FIXED_COLUMNS, *self.metrics]

    def where(self, *loc: str | int) -> dict[str, Any]:
        return {"file": str(self.file), "field": format_path(loc), "line": line_of(self.lines, loc)}


def load_sweep(path: str | Path) -> Sweep:
    """Read, validate and expand a sweep file or shipped sweep (``sweeps/mismatch-region``); raises
    InputError with file, field and line."""
    file = find_sweep(str(path))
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
    base_data, _ = read_yaml(base)  # a readable YAML file (its problems are reported against it)
    if not isinstance(base_data, dict):
        raise InputError(f"the base scenario {base} holds a {type(base_data).__name__}, not a mapping of scenario "
                         "fields (name, formation, guidance, ...)", file=str(file), field="base",
                         line=line_of(lines, ("base",)))
    name = spec.name or re.sub(r"[^A-Za-z0-9_.\-]", "-", file.stem)
    sweep = Sweep(spec, file, lines, base, base.read_text(encoding="utf-8"), name, [], [], [])
    _check_keys(sweep)
    sweep.runs = expand(sweep)
    sweep.hash = definition_hash(sweep)
    return sweep


DRAWS: dict[str, type[StrictModel]] = {"uniform": UniformDraw, "loguniform": LogUniformDraw, "choice": ChoiceDraw,
                                  "randint": RandIntDraw}
_VARY_FORMS = ("a list of values (a grid) or a draw: {uniform: [ low, high ]}, {loguniform: [ low, high ]}, "
               "{choice: [ a, b, ... ]} or {randint: [ low, high ]}")


def _check_vary(vary: Any, file: str, lines: Mapping[tuple[str | int, ...], int]) -> None:
    """Each vary entry on its own, for messages that name the entry (pydantic's union errors do not)."""
    if not isinstance(vary, dict):
        return  # missing or not a mapping: the model says so
    for key, value in vary.items():
        where: dict[str, Any] = {"file": file, "field": f"vary.{key}", "line": line_of(lines, ("vary", key))}
        if isinstance(value, list):
            if not value:
                raise InputError("an empty list: give at least one value", **where)
            continue
        if not isinstance(value, dict):
            hint = " (a fixed value goes in set)" if value is not None else ""
            raise InputError(f"expected {_VARY_FORMS}; got {show_value(value)}{hint}", **where)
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
                             line=line_of(lines, ("vary", key, kind))) from None


def show_value(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _resolve_base(ref: str, file: Path, lines: Mapping[tuple[str | int, ...], int]) -> Path:
    local = (file.parent / ref)
    for candidate in (local, local.with_name(local.name + ".yaml")):
        if candidate.is_file():
            return candidate
    try:
        return find_scenario(ref)
    except InputError as exc:
        raise InputError(f"{exc.message}; base is a path relative to the sweep file or a shipped scenario name",
                         file=str(file), field="base", line=line_of(lines, ("base",))) from None


def _path_of(key: str, sweep: Sweep, *loc: str | int) -> list[str | int]:
    try:
        return parse_path(key)
    except ValueError:
        raise InputError(f"{key!r} is not a dotted scenario path such as guidance.c1 or formation.mismatch[0]",
                         **sweep.where(*loc)) from None


def _scenario_key_problem(path: list[str | int]) -> str | None:
    head = path[0]
    if isinstance(head, str) and head in Scenario.model_fields:
        return None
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
            if not FACTOR_NAME.match(key) or key in Scenario.model_fields:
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
    for i, m in enumerate(figure_metrics(spec)):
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
    grid = {k: v for k, v in spec.vary.items() if isinstance(v, list)}
    drawn = {k: v for k, v in spec.vary.items() if not isinstance(v, list)}
    grid_keys, draw_keys = list(grid), list(drawn)
    size = math.prod(len(v) for v in grid.values()) * (spec.samples or 1)
    if size > MAX_RUNS:
        raise ValueError(f"the sweep has {size} runs; at most {MAX_RUNS} are supported")
    draws: dict[str, list[Any]] = {}
    for k in draw_keys:
        i = keys.index(k)
        draws[k] = draw(drawn[k], spec.samples or 1, np.random.default_rng([spec.seed, i]))
    rows = []
    for point in itertools.product(*grid.values()):
        for s in range(spec.samples or 1):
            values = dict(zip(grid_keys, point, strict=True))
            values.update({k: draws[k][s] for k in draw_keys})
            rows.append({k: copy.deepcopy(values[k]) for k in keys})
    return rows


def yaml_value(value: Any) -> str:
    """A value as YAML text that reads back equal (floats exactly), for ``KEY=VALUE`` overrides."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        plain = repr(value)  # most values of a sweep: no YAML emitter needed
        number = plain_number(plain)
        if number is not None and type(number) is type(value) and number == value:
            return plain
    text = yaml.safe_dump(value, default_flow_style=True, width=1 << 30, allow_unicode=True)
    if text.endswith("\n...\n"):
        text = text[: -len("\n...\n")]
    text = text.strip()
    if yaml.safe_load(text) != value:  # pragma: no cover - PyYAML's representer round-trips plain data
        raise ValueError(f"cannot write {value!r} as YAML")
    return text


def _memo_yaml(value: Any, texts: dict[str, str]) -> str:
    """yaml_value, once per distinct value (JSON tells 1, 1.0 and true apart; YAML sorts keys too)."""
    if not isinstance(value, list | dict):
        return yaml_value(value)
    key = json.dumps(value, sort_keys=True)
    if key not in texts:
        texts[key] = yaml_value(value)
    return texts[key]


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
    texts: dict[str, str] = {}
    for index, params in enumerate(rows):
        overrides: list[str] = []
        data = base_data
        for key, value in [*spec.set.items(), *((k, v) for k, v in params.items() if k not in factors)]:
            path = parse_path(key)
            where = ("set", key) if key in spec.set else ("vary", key)
            try:
                data = _apply(data, path, value, key)
            except InputError as exc:
                raise InputError(f"run {index} ({describe_params(params)}): {exc.message}", **sweep.where(*where)) \
                    from None
            overrides.append(f"{key}={_memo_yaml(value, texts)}")
        for target, factor in spec.scale.items():
            path = parse_path(target)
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
            overrides.append(f"{target}={_memo_yaml(value, texts)}")
        runs.append(RunSpec(index, params, tuple(overrides)))
    return runs


def describe_params(params: Mapping[str, Any]) -> str:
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
