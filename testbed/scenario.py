"""Scenario files: the pydantic schema, YAML loading with line numbers, and command-line overrides.

The schema is a contract: fields may be added, not renamed. Unknown keys are rejected with the
nearest valid name. Everything a scenario says is checked once here (types, ranges, shapes that do
not need the framework) and in :mod:`testbed.build` (counts, rigidity, law-specific data).
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from testbed.errors import InputError, InputErrors

PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegFloat = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]
Vector = list[Finite]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# --- formation -------------------------------------------------------------------------------


class PolygonSpec(_Model):
    sides: Annotated[int, Field(ge=3)]
    side: PositiveFloat


class SideSpec(_Model):
    side: PositiveFloat


class SquareSpec(_Model):
    side: PositiveFloat
    diagonal: bool = True


class RandomFrameworkSpec(_Model):
    """A random minimally rigid framework: Henneberg (2D) or tetrahedral insertion (3D)."""

    agents: Annotated[int, Field(ge=2)]
    side: PositiveFloat = 1.0
    seed: int = 0


class ShapeSpec(_Model):
    """Exactly one of the keys."""

    polygon: PolygonSpec | None = None
    triangle: SideSpec | None = None
    square: SquareSpec | None = None
    tetrahedron: SideSpec | None = None
    paper_hexagon: SideSpec | None = None
    points: list[Vector] | None = None
    random: RandomFrameworkSpec | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> ShapeSpec:
        given = [k for k in type(self).model_fields if getattr(self, k) is not None]
        if len(given) != 1:
            kinds = ", ".join(type(self).model_fields)
            raise ValueError(f"give exactly one shape ({kinds}); got {len(given)}: {', '.join(given) or 'none'}")
        return self

    @property
    def kind(self) -> str:
        return next(k for k in type(self).model_fields if getattr(self, k) is not None)


class FormationSpec(_Model):
    shape: ShapeSpec
    incidence: list[list[int]] | None = Field(
        None, description="rows agents, columns edges: +1 tail, -1 head (as printed in the paper)"
    )
    edges: list[Annotated[list[int], Field(min_length=2, max_length=2)]] | None = Field(
        None, description="[tail, head] pairs, agents numbered from 1"
    )
    mismatch: Vector | None = Field(None, description="mu per edge: the tail prescribes d² - mu")
    allow_flexible: bool = False

    @model_validator(mode="after")
    def _one_graph(self) -> FormationSpec:
        if self.incidence is not None and self.edges is not None:
            raise ValueError("give either incidence or edges, not both")
        return self


# --- guidance --------------------------------------------------------------------------------

LawName = Literal[
    "gradient", "estimator-velocity", "estimator-gain", "motion", "first-order-gradient", "first-order-motion"
]


class MotionSpec(_Model):
    """Motion parameters: explicit (mu, mu_tilde) per edge, or designed from body-frame velocities."""

    mu: Vector | None = None
    mu_tilde: Vector | None = None
    velocity: Vector | None = Field(None, description="desired centroid velocity in the shape's body frame")
    angular_velocity: Finite | Vector | None = Field(
        None, description="desired angular velocity in the body frame (rad/s); a scalar in 2D"
    )
    acceleration_term: Literal["distributed", "full"] = "distributed"

    @model_validator(mode="after")
    def _explicit_or_designed(self) -> MotionSpec:
        explicit = self.mu is not None or self.mu_tilde is not None
        designed = self.velocity is not None or self.angular_velocity is not None
        if explicit and designed:
            raise ValueError("give either mu and mu_tilde, or velocity and angular_velocity, not both")
        if explicit and (self.mu is None or self.mu_tilde is None):
            raise ValueError("explicit motion parameters need both mu and mu_tilde")
        if not explicit and not designed:
            raise ValueError("give mu and mu_tilde, or velocity and/or angular_velocity")
        return self

    @property
    def designed(self) -> bool:
        return self.mu is None


class GuidanceSpec(_Model):
    law: LawName
    c1: PositiveFloat = 1.0
    c2: PositiveFloat = 1.0
    kappa: PositiveFloat | None = Field(None, description="estimator gain (estimator-gain only)")
    mu_hat0: Vector | None = Field(None, description="initial estimates (default 0)")
    estimator_sign: Literal[-1, 1] = Field(
        -1, description="estimator-velocity: d(mu_hat)/dt = sign · D_zᵀ S̄1ᵀ v; -1 is eq. (uhat), +1 the proof's (Vest)"
    )
    motion: MotionSpec | None = None
    rate: PositiveFloat | None = Field(None, description="guidance rate in Hz (vehicles); default every tracking tick")


# --- initial conditions ----------------------------------------------------------------------


class UniformSpec(_Model):
    low: Finite
    high: Finite

    @model_validator(mode="after")
    def _order(self) -> UniformSpec:
        if not self.high > self.low:
            raise ValueError(f"high ({self.high}) must be greater than low ({self.low})")
        return self


class UniformPositions(_Model):
    uniform: UniformSpec


class AroundShapeSpec(_Model):
    sigma: NonNegFloat = Field(description="standard deviation per coordinate")
    offset: Vector | None = Field(None, description="where the shape's centroid is placed")


class AroundShapePositions(_Model):
    around_shape: AroundShapeSpec


class RandomVelocitySpec(_Model):
    max_speed: NonNegFloat


class RandomVelocities(_Model):
    random: RandomVelocitySpec


class NormalVelocitySpec(_Model):
    sigma: NonNegFloat


class NormalVelocities(_Model):
    normal: NormalVelocitySpec


class InitialSpec(_Model):
    positions: list[Vector] | UniformPositions | AroundShapePositions
    velocities: Literal["zero"] | list[Vector] | RandomVelocities | NormalVelocities = "zero"
    seed: int = 0


# --- simulation ------------------------------------------------------------------------------


class SimSpec(_Model):
    duration: PositiveFloat
    dt: PositiveFloat = 1e-3
    integrator: Literal["rk4", "semi-implicit", "adaptive"] = "rk4"
    rtol: PositiveFloat = 1e-9
    atol: PositiveFloat = 1e-9
    max_speed: PositiveFloat = Field(1e6, description="a run whose speed exceeds this stops as diverged")
    backend: Literal["auto", "numpy", "compiled"] = Field(
        "auto", description="ideal plant: compiled (numba) kernels when available, or the numpy laws"
    )

    @model_validator(mode="after")
    def _steps(self) -> SimSpec:
        if self.dt > self.duration:
            raise ValueError(f"dt ({self.dt}) must not exceed duration ({self.duration})")
        return self


class RecordSpec(_Model):
    every: Annotated[int, Field(ge=1)] | None = Field(
        None, description="record every N steps (default: about 2000 samples per run)"
    )
    trails: bool = True


class Expectation(_Model):
    metric: str = Field(description="dotted path into summary.json, with optional [i]")
    below: Finite | None = None
    above: Finite | None = None
    near: Finite | None = None
    tol: NonNegFloat | None = None
    equals: bool | str | None = None

    @model_validator(mode="after")
    def _condition(self) -> Expectation:
        if self.below is None and self.above is None and self.near is None and self.equals is None:
            raise ValueError("give a condition: below, above, near (with tol) or equals")
        if (self.near is None) != (self.tol is None):
            raise ValueError("near and tol go together")
        return self

    @field_validator("metric")
    @classmethod
    def _metric_syntax(cls, v: str) -> str:
        from testbed.metrics import parse_metric_path

        parse_metric_path(v)
        return v


class Scenario(_Model):
    """A scenario file (see README: "Scenario files")."""

    name: Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z0-9_.\-]+$")]
    description: str = ""
    dimension: Literal[2, 3]
    slow: bool = Field(False, description="skipped by the default test run (make test-all runs it)")
    formation: FormationSpec
    guidance: GuidanceSpec
    initial: InitialSpec
    plant: Any = Field("ideal", description="ideal, or a vehicle fleet (see README)")
    sim: SimSpec
    record: RecordSpec = RecordSpec()
    expect: list[Expectation] = []


# --- loading ---------------------------------------------------------------------------------


def _line_map(text: str) -> dict[tuple[str | int, ...], int]:
    """Map from a path of keys/indices in a YAML document to its 1-based line."""
    lines: dict[tuple[str | int, ...], int] = {}
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError:
        return lines

    def walk(node: yaml.Node, path: tuple[str | int, ...]) -> None:
        lines[path] = node.start_mark.line + 1
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                k = key.value
                lines[(*path, k)] = key.start_mark.line + 1
                walk(value, (*path, k))
                lines[(*path, k)] = key.start_mark.line + 1
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                walk(item, (*path, i))

    if root is not None:
        walk(root, ())
    return lines


def format_loc(loc: Iterable[str | int]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _allowed_keys(model: type[BaseModel], loc: tuple[str | int, ...]) -> list[str]:
    """Field names valid at ``loc`` (for "did you mean"), following nested models."""
    current: Any = model
    for part in loc:
        if isinstance(part, int) or current is None:
            continue
        fields = getattr(current, "model_fields", None)
        if not fields or part not in fields:
            return []
        current = _model_of(fields[part].annotation)
    return list(getattr(current, "model_fields", {}) or [])


def _model_of(annotation: Any) -> Any:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in getattr(annotation, "__args__", ()) or ():
        found = _model_of(arg)
        if found is not None:
            return found
    return None


def _clean_loc(loc: tuple[Any, ...]) -> tuple[str | int, ...]:
    """Drop pydantic's union-branch tags (class names, 'list[...]') from an error location."""
    out: list[str | int] = []
    for part in loc:
        if isinstance(part, int):
            out.append(part)
        elif isinstance(part, str) and (part[:1].isupper() or "[" in part or part in ("literal['zero']",)):
            continue
        else:
            out.append(part)
    return tuple(out)


def validation_errors(exc: ValidationError, file: str, lines: Mapping[tuple[str | int, ...], int], model: type[BaseModel]) -> InputErrors:
    errors: list[InputError] = []
    seen: set[tuple[tuple[str | int, ...], str]] = set()
    raw = exc.errors(include_url=False)
    # For unions, pydantic reports one error per branch; keep those on the deepest location.
    for err in raw:
        loc = _clean_loc(tuple(err["loc"]))
        kind = err["type"]
        if kind == "extra_forbidden":
            key = str(loc[-1])
            allowed = _allowed_keys(model, loc[:-1])
            close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
            hint = f"; did you mean '{close[0]}'?" if close else (f"; expected one of: {', '.join(allowed)}" if allowed else "")
            msg = f"unknown key '{key}'{hint}"
        elif kind == "missing":
            msg = "required field is missing"
        else:
            msg = err["msg"]
            if msg.startswith("Value error, "):
                msg = msg[len("Value error, ") :]
            if "input" in err and kind not in ("model_type",) and not isinstance(err["input"], dict | list):
                msg += f" (got {err['input']!r})"
        sig = (loc, msg)
        if sig in seen:
            continue
        seen.add(sig)
        line = None
        for cut in range(len(loc), -1, -1):
            if tuple(loc[:cut]) in lines:
                line = lines[tuple(loc[:cut])]
                break
        errors.append(InputError(msg, file=file, field=format_loc(loc) or None, line=line))
    # union noise: when one location has several messages, the deepest ones say the most
    return InputErrors(_prune_union_noise(errors))


def _prune_union_noise(errors: list[InputError]) -> list[InputError]:
    if len(errors) <= 1:
        return errors
    fields = [e.field or "" for e in errors]
    kept = [e for e in errors if not any(f != (e.field or "") and f.startswith((e.field or "") + ".") for f in fields)]
    return kept or errors


def parse_override(text: str) -> tuple[list[str | int], Any]:
    """``a.b[2].c=VALUE`` -> (["a", "b", 2, "c"], yaml-parsed VALUE)."""
    if "=" not in text:
        raise InputError(f"--set expects KEY=VALUE, got {text!r}", file="--set")
    key, _, value = text.partition("=")
    path: list[str | int] = []
    for part in key.strip().split("."):
        while "[" in part:
            head, _, rest = part.partition("[")
            if head:
                path.append(head)
            idx, _, part = rest.partition("]")
            try:
                path.append(int(idx))
            except ValueError as exc:
                raise InputError(f"index [{idx}] in {key!r} is not an integer", file="--set", field=key) from exc
        if part:
            path.append(part)
    try:
        parsed = yaml.safe_load(value)
    except yaml.YAMLError as exc:
        raise InputError(f"value {value!r} is not valid YAML: {exc}", file="--set", field=key) from exc
    return path, parsed


def apply_override(data: Any, path: list[str | int], value: Any, *, label: str) -> Any:
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(head, int):
        if not isinstance(data, list) or not -len(data) <= head < len(data):
            raise InputError(f"index [{head}] is out of range", file="--set", field=label)
        data = list(data)
        data[head] = apply_override(data[head], rest, value, label=label)
        return data
    base = dict(data) if isinstance(data, dict) else {}
    if data is not None and not isinstance(data, dict):
        base = {}
    base[head] = apply_override(base.get(head), rest, value, label=label)
    return base


# ``{metric: final.speeds[3], ...}`` is what users write (and what the README shows), but "[" is
# a flow indicator in YAML; quote such metric paths before parsing (line numbers unchanged).
_FLOW_METRIC = re.compile(r"(\bmetric:\s*)([A-Za-z_][\w.\-]*\[[^\]\n]*\][\w.\[\]\-]*)")


def _quote_metric_paths(text: str) -> str:
    return _FLOW_METRIC.sub(lambda m: f"{m.group(1)}'{m.group(2)}'", text)


def read_yaml(path: Path) -> tuple[Any, dict[tuple[str | int, ...], int]]:
    file = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise InputError("file not found", file=file) from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the file: {exc}", file=file) from exc
    text = _quote_metric_paths(text)
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise InputError(f"invalid YAML: {problem}", file=file, line=line) from exc
    return data, _line_map(text)


def load_scenario(path: str | Path, overrides: Iterable[str] = ()) -> tuple[Scenario, dict[tuple[str | int, ...], int]]:
    """Read and validate a scenario file; ``overrides`` are ``KEY=VALUE`` strings (dotted paths)."""
    p = Path(path)
    data, lines = read_yaml(p)
    return scenario_from_data(data, str(p), lines, overrides), lines


def scenario_from_data(
    data: Any, file: str, lines: Mapping[tuple[str | int, ...], int] | None = None, overrides: Iterable[str] = ()
) -> Scenario:
    lines = lines or {}
    if not isinstance(data, dict):
        raise InputError(f"expected a mapping of scenario fields at the top level, got {type(data).__name__}", file=file)
    for item in overrides:
        key, value = parse_override(item)
        data = apply_override(data, key, value, label=item.partition("=")[0])
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise validation_errors(exc, file, lines, Scenario) from None


def resolved_dict(scn: Scenario) -> dict[str, Any]:
    """The scenario after defaults, as plain data (what a run used)."""
    return scn.model_dump(mode="json", exclude_none=True)


def finite(x: float) -> bool:
    return math.isfinite(x)
