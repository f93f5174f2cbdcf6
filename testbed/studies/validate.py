"""Every run of a sweep validated (schema and assembly) before any runs."""

from __future__ import annotations

import copy
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from testbed.assemble.build import build
from testbed.assemble.built import Built
from testbed.assemble.expectations import NETWORK_BLOCK
from testbed.assemble.formation import FormationCache
from testbed.config.load import validate
from testbed.config.overrides import apply_override, parse_override
from testbed.config.paths import parse_path
from testbed.config.yaml_io import read_yaml
from testbed.errors import InputError, InputErrors
from testbed.metrics.skeleton import FREE, LATER, NULLABLE, check_metric, ideal_plant_blocks, summary_skeleton
from testbed.studies.expand import RunSpec, Sweep, describe_params
from testbed.studies.spec import parse_metric

# --- checking every run before any runs ----------------------------------------------------------


def validate_runs(sweep: Sweep, *, cached: bool = True) -> None:
    """Build every run's scenario (schema, rigidity, law data, vehicles, metrics); the first problem
    is raised naming the sweep field it comes from and the run's parameters."""
    checked_metrics: set[tuple[str, str, str]] = set()
    for run, built in assembled_runs(sweep, cached=cached):
        scn = built.scenario
        plant = "ideal" if scn.plant == "ideal" else "vehicle"
        key = (scn.guidance.law, plant, json.dumps(scn.formation.model_dump(mode="json"), sort_keys=True))
        if key in checked_metrics:
            continue
        checked_metrics.add(key)
        _check_metrics(sweep, run, built)


def assembled_runs(sweep: Sweep, *, cached: bool = True) -> Iterator[tuple[RunSpec, Built]]:
    """Each run validated and assembled as a whole, in index order; a problem is raised naming the
    run, the sweep field and the value.

    ``cached``: each distinct override is parsed once, the base is not copied (overrides copy what
    they change; the schema copies what it keeps) and each distinct framework (shape, graph,
    dimension) is built and its rigidity analysed once. ``cached=False`` validates each run as
    ``testbed run`` would: the reference the cached path is tested against.
    """
    base_data, base_lines = read_yaml(sweep.base)
    formations = FormationCache() if cached else None
    parsed: dict[str, tuple[list[str | int], Any]] = {}
    for run in sweep.runs:
        try:
            if formations is None:
                scn = validate(copy.deepcopy(base_data), str(sweep.base), base_lines, run.overrides)
            else:
                scn = validate(_overridden(base_data, run.overrides, parsed), str(sweep.base), base_lines)
            built = build(scn, str(sweep.base), formations)
        except InputError as exc:
            raise _run_problem(sweep, run, exc) from None
        yield run, built


def _overridden(base: Any, overrides: tuple[str, ...], parsed: dict[str, tuple[list[str | int], Any]]) -> Any:
    """The base with a run's overrides applied, without changing the base or the parsed values (the
    schema copies what it keeps)."""
    data = base
    for text in overrides:
        if text not in parsed:
            parsed[text] = parse_override(text)
        path, value = parsed[text]
        data = apply_override(data, path, value, label=text.partition("=")[0])
    return data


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
    return InputError(f"run {run.index} of {len(sweep.runs)} ({describe_params(run.params)}) is invalid: {inner} "
                      f"(base {_short(sweep.base)})", **sweep.where(*loc))


def _short(p: Path) -> str:
    try:
        return str(p.resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(p)


def _check_metrics(sweep: Sweep, run: RunSpec, built: Built) -> None:
    scn = built.scenario
    if scn.plant == "ideal":
        ideal = ideal_plant_blocks()
        if built.links is not None:
            ideal["network"] = NETWORK_BLOCK
        blocks: dict[str, Any] | None = ideal
    else:
        blocks = None  # a vehicle plant's blocks are its own: any name goes
    skeleton = summary_skeleton(scn, built.formation, built.law, built.p0, built.v0, built.analysis, built.file,
                                blocks)
    for text in sweep.metrics:
        _, path = parse_metric(text)
        problem = _metric_problem(skeleton, path, scn.guidance.law, FREE, LATER)
        if problem:
            loc: tuple[str | int, ...] = (("metrics", sweep.spec.metrics.index(text)) if text in sweep.spec.metrics
                                          else ("figure", "metric"))
            raise InputError(f"{problem} (run {run.index}: {describe_params(run.params)})", **sweep.where(*loc))
    for i, cond in enumerate(sweep.spec.conditions):
        kind = next(c for c in ("equals", "near", "below", "above") if getattr(cond, c) is not None)
        problem = check_metric(skeleton, cond.metric, kind, scn.guidance.law)
        if problem and cond.metric not in ("status", "passed"):
            loc = ("success", "metric") if not isinstance(sweep.spec.success, list) else ("success", i, "metric")
            raise InputError(f"{problem} (run {run.index}: {describe_params(run.params)})", **sweep.where(*loc))


def _metric_problem(skeleton: dict[str, Any], path: str, law: str, free: Any, later: Any) -> str | None:
    """Why a tabulated metric cannot exist in the summary; lists, blocks and nulls are fine here."""
    cur: Any = skeleton
    for part in parse_path(path):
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
            if "" in cur or part in NULLABLE:
                return None
            return check_metric(skeleton, path, "below", law) or f"'{part}' does not exist"
        cur = cur[part]
    return None
