"""Loading a scenario: YAML (or data) -> overrides -> schema -> cross-field checks -> Scenario.

This is the one place a scenario is validated before it is assembled; ``testbed validate``,
``testbed run``, sweeps and :func:`testbed.load` all come through :func:`validate`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from testbed.config.checks import check, resolve_models
from testbed.config.messages import line_of, validation_errors
from testbed.config.model import scenario_model
from testbed.config.overrides import apply_override, parse_override
from testbed.config.paths import format_path, parse_path
from testbed.config.schema import Scenario
from testbed.config.yaml_io import Lines, read_yaml
from testbed.errors import InputError, collected

Overrides = Iterable[str] | Mapping[str, Any]


def apply_overrides(data: Any, overrides: Overrides) -> Any:
    """``KEY=VALUE`` strings (YAML values) or a mapping {dotted path: value}, applied in order."""
    items: list[tuple[list[str | int], Any, str]] = []
    if isinstance(overrides, Mapping):
        for key, value in overrides.items():
            try:
                items.append((parse_path(key), value, key))
            except ValueError as exc:
                raise InputError(str(exc).replace("metric", "override", 1), file="--set", field=key) from None
    else:
        for text in overrides:
            path, value = parse_override(text)
            items.append((path, value, text.partition("=")[0]))
    for path, value, label in items:
        data = apply_override(data, path, value, label=label)
    return data


def validate(data: Any, file: str, lines: Lines | None = None, overrides: Overrides = ()) -> Scenario:
    """The validated scenario of ``data`` (what a YAML file holds); raises InputError(s) naming
    ``file``, the field and, where ``lines`` knows it, the line."""
    lines = lines or {}
    if not isinstance(data, dict):
        raise InputError(f"expected a mapping of scenario fields at the top level, got {type(data).__name__}",
                         file=file)
    data = apply_overrides(data, overrides)
    model = scenario_model()
    try:
        scn = model.model_validate(data)
    except ValidationError as exc:
        raise collected(_blame_overrides(validation_errors(exc, file, lines, model).errors, overrides)) from None
    problems = [*resolve_models(scn, file), *check(scn)]
    for p in problems:
        p.file = file
        if p.field and p.line is None:
            p.line = line_of(lines, parse_path(p.field))
    if problems:
        raise collected(_blame_overrides(problems, overrides))
    return scn


def _blame_overrides(errors: list[InputError], overrides: Overrides) -> list[InputError]:
    """Problems at (or below, or above) a field that ``--set`` gave name ``--set``, not a line of the file."""
    keys = list(overrides) if isinstance(overrides, Mapping) else [str(t).partition("=")[0] for t in overrides]
    given = []
    for key in keys:
        try:
            given.append(format_path(parse_path(str(key).strip())))
        except ValueError:
            continue
    for e in errors:
        f = e.field or ""
        if f and any(f == g or f.startswith((g + ".", g + "[")) or g.startswith((f + ".", f + "["))
                     for g in given):
            e.file, e.line = "--set", None
    return errors


def load_scenario(path: str | Path, overrides: Overrides = ()) -> tuple[Scenario, Lines]:
    """Read and validate a scenario file; returns the scenario and the file's line map."""
    p = Path(path)
    data, lines = read_yaml(p)
    return validate(data, str(p), lines, overrides), lines


def revalidate(scn: Scenario, file: str = "<scenario>") -> Scenario:
    """A scenario edited in Python, validated again as a whole (cross-field rules included)."""
    return validate(scn.model_dump(mode="json"), file)


def resolved_dict(scn: Scenario) -> dict[str, Any]:
    """The scenario after defaults, as plain data (what a run used)."""
    out: dict[str, Any] = scn.model_dump(mode="json", exclude_none=True)
    return out
