"""Scenario files: the pydantic schema, YAML loading with line numbers, and command-line overrides.

The schema is a contract: fields may be added, not renamed. Unknown keys are rejected with the
nearest valid name. Everything a scenario says is checked once here (types, ranges, shapes that do
not need the framework) and in :mod:`testbed.build` (counts, rigidity, law-specific data).
"""

from __future__ import annotations

import difflib
import math
import re
import types
import typing
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from testbed.errors import InputError, InputErrors


def _not_bool(v: Any) -> Any:
    """YAML reads yes/no/on/off/true as booleans; pydantic would take them as 1.0 and 0.0."""
    if isinstance(v, bool):
        raise ValueError(f"expected a number, got the boolean {str(v).lower()}")
    return v


_Num = BeforeValidator(_not_bool)
PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False), _Num]
NonNegFloat = Annotated[float, Field(ge=0, allow_inf_nan=False), _Num]
Finite = Annotated[float, Field(allow_inf_nan=False), _Num]
Vector = list[Finite]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# --- formation -------------------------------------------------------------------------------


MAX_AGENTS = 1000  # generated shapes beyond this would take minutes (rigidity SVD) or all the memory


def _at_most_agents(v: int) -> int:
    if v > MAX_AGENTS:
        raise ValueError(f"at most {MAX_AGENTS} agents are supported, got {v}")
    return v


def _seed_ok(v: int) -> int:
    if v < 0:
        raise ValueError(f"a seed is a non-negative integer, got {v}")
    return v


class PolygonSpec(_Model):
    sides: Annotated[int, Field(ge=3)]
    side: PositiveFloat

    @field_validator("sides")
    @classmethod
    def _not_huge(cls, v: int) -> int:
        return _at_most_agents(v)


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

    @field_validator("agents")
    @classmethod
    def _not_huge(cls, v: int) -> int:
        return _at_most_agents(v)

    @field_validator("seed")
    @classmethod
    def _seed(cls, v: int) -> int:
        return _seed_ok(v)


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
        if not math.isfinite(self.high - self.low):
            raise ValueError(f"the range high - low overflows ({self.low} to {self.high})")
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

    @field_validator("seed")
    @classmethod
    def _seed(cls, v: int) -> int:
        return _seed_ok(v)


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


# --- vehicles --------------------------------------------------------------------------------

VehicleName = Literal["point-mass", "quadrotor", "vessel", "vessel-underactuated"]
TrackerName = Literal["inversion", "indi", "geometric", "geometric-indi", "fully-actuated", "underactuated"]


class VehicleSpec(_Model):
    """A group of agents on one kind of vehicle with one tracking controller."""

    vehicle: VehicleName
    tracker: TrackerName | None = Field(
        None, description="point-mass: inversion | indi; quadrotor: geometric | geometric-indi; "
        "vessel: fully-actuated; vessel-underactuated: underactuated (the first is the default)"
    )
    params: dict[str, Any] = Field(default_factory=dict, description="vehicle parameters (see README: Vehicles)")
    gains: dict[str, Any] = Field(default_factory=dict, description="tracking-controller gains")
    agents: list[Annotated[int, Field(ge=1)]] | None = Field(
        None, description="agents (from 1) on this vehicle when the plant is a list; default all"
    )
    altitude: PositiveFloat | None = Field(None, description="flying vehicles in a planar formation: held altitude, m")
    heading: Literal["hold", "velocity"] = Field("hold", description="yaw held at its start, or facing the velocity")


class TrackingSpec(_Model):
    rate: PositiveFloat | None = Field(None, description="tracking rate, Hz (default: every physics step)")
    velocity_gain: PositiveFloat = Field(
        2.0, description="first-order guidance: the velocity loop's a = k (v_des - v), 1/s"
    )
    altitude_stiffness: PositiveFloat = Field(4.0, description="altitude hold of flying agents in 2D, 1/s²")
    altitude_damping: PositiveFloat = Field(4.0, description="altitude hold of flying agents in 2D, 1/s")
    backend: Literal["auto", "numpy"] = Field(
        "auto", description="auto: compiled tracking ticks where available (same commands), numpy: the reference"
    )


class SensorSpec(_Model):
    position_noise: NonNegFloat = Field(0.0, description="std of each measured position coordinate, m")
    velocity_noise: NonNegFloat = Field(0.0, description="std of each measured velocity coordinate, m/s")
    range_bias: Finite | list[Finite] | None = Field(
        None, description="per agent (or one for all), m: every distance it measures reads longer by this"
    )


class GustSpec(_Model):
    start: NonNegFloat
    duration: PositiveFloat
    velocity: Vector = Field(description="wind velocity during the gust, m/s (added to the steady wind)")


class WindSpec(_Model):
    velocity: Vector = Field(default_factory=lambda: [0.0, 0.0, 0.0], description="steady wind, m/s, world frame")
    gusts: list[GustSpec] = Field(default_factory=list)


class WorldSpec(_Model):
    collide: bool = Field(False, description="agents collide with each other")
    integrator: Literal["implicitfast", "euler", "rk4", "implicit"] = "implicitfast"
    density: NonNegFloat | None = Field(None, description="fluid density, kg/m³ (default: the medium's)")
    viscosity: NonNegFloat | None = Field(None, description="fluid viscosity, Pa s (default: the medium's)")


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
    plant: Literal["ideal"] | VehicleSpec | list[VehicleSpec] = Field(
        "ideal", description="ideal double integrators, one vehicle group, or a list of groups (a mixed fleet)"
    )
    tracking: TrackingSpec = TrackingSpec()
    sensors: SensorSpec = SensorSpec()
    wind: WindSpec = WindSpec()
    world: WorldSpec = WorldSpec()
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


_PRIMITIVE_TAGS = frozenset({"float", "int", "str", "bool", "none"})


def _is_branch_tag(part: Any) -> bool:
    """Whether a location part is one of pydantic's union-branch tags rather than a key."""
    return isinstance(part, str) and (
        part[:1].isupper() or "[" in part or part in _PRIMITIVE_TAGS or part.startswith(("function-", "constrained-"))
    )


def _clean_loc(loc: tuple[Any, ...]) -> tuple[str | int, ...]:
    """Drop pydantic's union-branch tags (class names, 'list[...]', 'float') from an error location.

    A fallback for locations the schema walk of :func:`_locate` cannot follow.
    """
    return tuple(part for part in loc if not _is_branch_tag(part))


# --- describing what a field accepts ------------------------------------------------------------


def _is_union(ann: Any) -> bool:
    return typing.get_origin(ann) in (typing.Union, types.UnionType)


def _strip(ann: Any) -> tuple[Any, list[Any]]:
    """Unwrap Annotated (collecting its metadata) and reduce ``X | None`` to ``X``."""
    meta: list[Any] = []
    while True:
        if typing.get_origin(ann) is Annotated:
            args = typing.get_args(ann)
            ann, meta = args[0], [*meta, *args[1:]]
        elif _is_union(ann) and sum(a is not type(None) for a in typing.get_args(ann)) == 1:
            ann = next(a for a in typing.get_args(ann) if a is not type(None))
        else:
            return ann, meta


def _bound(meta: Iterable[Any], name: str) -> Any:
    for m in meta:
        for sub in (m, *(getattr(m, "metadata", None) or ())):
            if getattr(sub, name, None) is not None:
                return getattr(sub, name)
    return None


def _is_model(ann: Any) -> bool:
    return isinstance(ann, type) and issubclass(ann, BaseModel)


def _join_or(parts: list[str]) -> str:
    parts = list(dict.fromkeys(parts))
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " or " + parts[-1]


def _describe(ann: Any, meta: Iterable[Any] = ()) -> str | None:
    """What a value of this annotation looks like, for messages ("a positive number", "{low, high}")."""
    ann, more = _strip(ann)
    meta = [*meta, *more]
    if _is_union(ann):
        parts = [_describe(a) for a in typing.get_args(ann) if a is not type(None)]
        return _join_or([p for p in parts if p]) if all(parts) else None
    origin = typing.get_origin(ann)
    if origin is Literal:
        return _join_or([repr(v) if isinstance(v, str) else str(v) for v in typing.get_args(ann)])
    if origin is list:
        item, item_meta = _strip((typing.get_args(ann) or (Any,))[0])
        if typing.get_origin(item) is list:
            inner = _strip((typing.get_args(item) or (Any,))[0])[0]
            # "[ x" not "[x": the command line prints through rich, whose markup would eat "[x, ...]"
            if inner is float:
                return "a list of [ x, y(, z) ] rows"
            if _bound(item_meta, "max_length") == 2 == _bound(item_meta, "min_length"):
                return "a list of [ i, j ] pairs"
            return "a list of rows"
        if item is float:
            return "a list of numbers"
        if item is int:
            return "a list of integers"
        if _is_model(item):
            return f"a list of mappings {_model_form(item)}"
        return "a list"
    if _is_model(ann):
        return _model_form(ann)
    if ann is bool:
        return "true/false"
    if ann is float or ann is int:
        noun = "number" if ann is float else "integer"
        gt, ge = _bound(meta, "gt"), _bound(meta, "ge")
        if gt == 0:
            return f"a positive {noun}"
        if ge == 0:
            return f"a non-negative {noun}"
        if ge is not None:
            return f"an integer ≥ {ge}" if ann is int else f"a number ≥ {ge}"
        return f"a {noun}" if ann is float else "an integer"
    if ann is str:
        return "a string"
    return None


def _model_form(model: type[BaseModel], wrapper: bool = True) -> str:
    """``{uniform: {low, high}}`` for one-key wrappers, else ``{required keys}`` (all keys if none is)."""
    fields = model.model_fields
    if wrapper and len(fields) == 1:
        name, f = next(iter(fields.items()))
        inner = _strip(f.annotation)[0]
        return "{" + name + ": " + (_model_form(inner, wrapper=False) if _is_model(inner) else "...") + "}"
    required = [n for n, f in fields.items() if f.is_required()]
    return "{" + ", ".join(required or list(fields)) + "}"


def _mapping_form(model: type[BaseModel]) -> str:
    fields = model.model_fields
    required = [n for n, f in fields.items() if f.is_required()]
    optional = [n for n in fields if n not in required]
    if not required:
        return "a mapping with keys from: " + ", ".join(optional)
    text = "a mapping with " + ", ".join(required) + (" (required)" if optional else "")
    return text + (", " + ", ".join(optional) if optional else "")


def _show(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, dict):
        return "a mapping" if value else "an empty mapping"
    if isinstance(value, list):
        return "a list" if value else "an empty list"
    if isinstance(value, bool):
        return str(value).lower()
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


# --- following an error location through the schema ---------------------------------------------


class _Located:
    """One pydantic error with its location cleaned of union tags and the schema at that place."""

    def __init__(self, err: Any, model: type[BaseModel]):
        self.err = err
        self.kind: str = err["type"]
        self.input: Any = err.get("input")
        self.msg: str | None = None  # set when the message is composed here (a collapsed union)
        loc: list[str | int] = []
        self.unions: list[tuple[int, str, Any]] = []  # (position in loc, branch tag, union annotation)
        self.parent: type[BaseModel] | None = None  # the model that holds the last key of loc
        ann: Any = model
        meta: list[Any] = []
        known = True
        for part in err["loc"]:
            if not known:
                if not _is_branch_tag(part):
                    loc.append(part)
                continue
            ann, more = _strip(ann)
            meta = [*meta, *more]
            if _is_union(ann):
                self.unions.append((len(loc), str(part), ann))
                ann, meta = _branch(ann, str(part)), []
                known = ann is not None
                continue
            loc.append(part)
            if isinstance(part, int):
                args = typing.get_args(ann) if typing.get_origin(ann) is list else ()
                ann, meta = (args[0] if args else None), []
            elif _is_model(ann):
                self.parent = ann
                f = ann.model_fields.get(part)
                ann, meta = (f.annotation, list(f.metadata)) if f is not None else (None, [])
            else:
                ann = None
            known = ann is not None
        self.loc: tuple[str | int, ...] = tuple(loc)
        self.ann: Any = ann if known else None
        self.meta = meta


def _branch(union: Any, tag: str) -> Any:
    """The member of a union that pydantic's branch tag names (None if it cannot tell)."""
    for arg in typing.get_args(union):
        base = _strip(arg)[0]
        origin = typing.get_origin(base)
        if _is_model(base) and base.__name__ == tag:
            return arg
        if tag.startswith("list[") and origin is list:
            return arg
        if tag.startswith("literal[") and origin is Literal:
            return arg
        if isinstance(base, type) and tag in (base.__name__, f"constrained-{base.__name__}"):
            return arg
    return None


_TYPE_MISMATCH = frozenset({
    "list_type", "model_type", "model_attributes_type", "dict_type", "literal_error", "float_type",
    "float_parsing", "int_type", "int_parsing", "int_from_float", "string_type", "bool_type", "bool_parsing",
    "is_instance_of", "none_required", "tuple_type",
})


def _collapse_unions(items: list[_Located], depth: int = 0) -> list[_Located]:
    """Pydantic reports a failed union once per branch; keep the branches the input was meant for.

    The input "means" a branch when the branch does not reject its type outright and, for a mapping,
    when at least one of its keys belongs to the branch. When no branch fits, one message says
    which forms are accepted.
    """
    out: list[Any] = []
    groups: dict[tuple[Any, ...], list[_Located]] = {}
    for it in items:
        if len(it.unions) <= depth:
            out.append(it)
            continue
        pos, _, union = it.unions[depth]
        key = (it.loc[:pos], id(union))
        if key not in groups:
            groups[key] = []
            out.append(key)
        groups[key].append(it)
    result: list[_Located] = []
    for entry in out:
        if isinstance(entry, _Located):
            result.append(entry)
        else:
            result.extend(_choose_branches(groups[entry], depth))
    return result


_NO_VALUE = object()


def _choose_branches(members: list[_Located], depth: int) -> list[_Located]:
    pos, _, union = members[0].unions[depth]
    by_tag: dict[str, list[_Located]] = {}
    for m in members:
        by_tag.setdefault(m.unions[depth][1], []).append(m)
    value: Any = _NO_VALUE
    for m in members:
        if len(m.loc) == pos:
            value = m.input
            break
        if m.kind in ("missing", "extra_forbidden") and len(m.loc) == pos + 1:
            value = m.input if m.kind == "missing" else _NO_VALUE
            if value is not _NO_VALUE:
                break
    plausible = []
    for tag, errs in by_tag.items():
        if any(len(e.loc) == pos and e.kind in _TYPE_MISMATCH for e in errs):
            continue
        if isinstance(value, dict):
            extra = {e.loc[pos] for e in errs if e.kind == "extra_forbidden" and len(e.loc) == pos + 1}
            if not value or all(k in extra for k in value):
                continue
        plausible.append(tag)
    if plausible:
        return _collapse_unions([m for t in plausible for m in by_tag[t]], depth + 1)
    # no branch fits: one message naming the accepted forms
    forms = _describe(union) or "one of the accepted forms"
    members_ = [_strip(a)[0] for a in typing.get_args(union)]
    keys = [k for b in members_ if _is_model(b) for k in b.model_fields]
    words = [str(v) for b in members_ if typing.get_origin(b) is Literal for v in typing.get_args(b)]
    first = members[0]
    made: list[_Located] = []
    if isinstance(value, dict) and value:
        for k in value:
            close = difflib.get_close_matches(str(k), keys, n=1, cutoff=0.6)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            made.append(_made(first, (*first.loc[:pos], k), f"unknown key '{k}'{hint}; expected {forms}"))
    else:
        hint = ""
        if isinstance(value, str):
            close = difflib.get_close_matches(value, words + keys, n=1, cutoff=0.6)
            if close and close[0] in words:
                hint = f"; did you mean '{close[0]}'?"
            elif close:
                form = next(_model_form(b) for b in members_ if _is_model(b) and close[0] in b.model_fields)
                hint = f"; did you mean {form}?"
        got = "" if value is _NO_VALUE else f" (got {_show(value)})"
        made.append(_made(first, first.loc[:pos], f"expected {forms}{got}{hint}"))
    return made


def _made(like: _Located, loc: tuple[str | int, ...], msg: str) -> _Located:
    it = _Located.__new__(_Located)
    it.__dict__.update(like.__dict__)
    it.loc, it.msg, it.unions = loc, msg, []
    return it


# --- the messages -------------------------------------------------------------------------------

_NAME_PATTERN_HELP = "may hold only letters, digits, '_', '.' and '-' (it names the output directory)"


def _message(it: _Located, model: type[BaseModel]) -> str:
    if it.msg is not None:
        return it.msg
    err, kind, loc = it.err, it.kind, it.loc
    if kind == "extra_forbidden":
        key = str(loc[-1]) if loc else "?"
        allowed = list(it.parent.model_fields) if it.parent is not None else _allowed_keys(model, loc[:-1])
        close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
        listed = f"; expected one of: {', '.join(allowed)}" if allowed else ""
        hint = f"; did you mean '{close[0]}'?" if close else listed
        return f"unknown key '{key}'{hint}"
    desc = _describe(it.ann, it.meta) if it.ann is not None else None
    base = _strip(it.ann)[0] if it.ann is not None else None
    if kind == "missing":
        if _is_model(base):
            desc = _mapping_form(base)
        return "required field is missing" + (f"; expected {desc}" if desc else "")
    if kind in ("model_type", "dict_type", "model_attributes_type") and _is_model(base):
        msg = f"expected {_mapping_form(base)} (got {_show(it.input)})"
        if isinstance(it.input, str) and it.input in base.model_fields:
            inner = _strip(base.model_fields[it.input].annotation)[0]
            form = _model_form(inner, wrapper=False) if _is_model(inner) else "..."
            msg += f"; did you mean {{{it.input}: {form}}}?"
        return msg
    if kind == "list_type" and desc and desc.startswith("a list"):
        return f"expected {desc} (got {_show(it.input)})"
    msg = str(err["msg"])
    for prefix in ("Value error, ", "Assertion failed, "):
        if msg.startswith(prefix):
            msg = msg[len(prefix):]
    if kind in ("too_short", "too_long"):
        msg = msg.replace(" after validation", "")
        desc_field = _field_description(model, loc)
        if desc_field:  # "[tail, head] pairs" -> "(tail, head) pairs": rich markup would eat the brackets
            msg += " (" + re.sub(r"\[([a-z#/@][^\[\]]*)\]", r"(\1)", desc_field) + ")"
    if kind == "string_pattern_mismatch" and loc == ("name",):
        msg = _NAME_PATTERN_HELP
    if kind != "value_error" and "input" in err and kind not in ("too_short", "too_long"):
        msg += f" (got {_show(err['input'])})"
    if kind == "literal_error" and isinstance(it.input, str) and typing.get_origin(base) is Literal:
        close = difflib.get_close_matches(it.input, [str(v) for v in typing.get_args(base)], n=1, cutoff=0.6)
        if close:
            msg += f"; did you mean '{close[0]}'?"
    return msg


def _suggestion(it: _Located) -> str | None:
    """The valid key an unknown key is a near miss of."""
    if not it.loc or it.parent is None:
        return None
    close = difflib.get_close_matches(str(it.loc[-1]), list(it.parent.model_fields), n=1, cutoff=0.6)
    return close[0] if close else None


def _field_description(model: type[BaseModel], loc: tuple[str | int, ...]) -> str | None:
    """The schema description of the deepest named field on ``loc`` that has one."""
    current: Any = model
    found = None
    for part in loc:
        if isinstance(part, int):
            continue
        fields = getattr(_strip(current)[0], "model_fields", None)
        if not fields or part not in fields:
            break
        found = fields[part].description or found
        current = _model_of(fields[part].annotation)
    return found


def validation_errors(
    exc: ValidationError, file: str, lines: Mapping[tuple[str | int, ...], int], model: type[BaseModel]
) -> InputErrors:
    errors: list[InputError] = []
    seen: set[tuple[tuple[str | int, ...], str]] = set()
    items = _collapse_unions([_Located(err, model) for err in exc.errors(include_url=False)])
    # "dimension: required field is missing" says nothing that "dimenson: unknown key; did you mean
    # 'dimension'?" does not: drop it.
    suggested = {(it.loc[:-1], _suggestion(it)) for it in items if it.kind == "extra_forbidden" and it.msg is None}
    items = [it for it in items
             if not (it.kind == "missing" and it.msg is None and it.loc and (it.loc[:-1], it.loc[-1]) in suggested)]
    for it in items:
        loc = it.loc
        msg = _message(it, model)
        sig = (loc, msg)
        if sig in seen:
            continue
        seen.add(sig)
        errors.append(InputError(msg, file=file, field=format_loc(loc) or None, line=_line_of(lines, loc)))
    return InputErrors(_prune_union_noise(errors))


def _line_of(lines: Mapping[tuple[str | int, ...], int], loc: Iterable[str | int]) -> int | None:
    """The line of ``loc`` or of its nearest enclosing key that the file has."""
    loc = tuple(loc)
    for cut in range(len(loc), -1, -1):
        if loc[:cut] in lines:
            return lines[loc[:cut]]
    return None


def _prune_union_noise(errors: list[InputError]) -> list[InputError]:
    """When a location has a message and so do places inside it, the inner ones say the most."""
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
        # ``{metrc: final.speeds[0], ...}``: a misspelt key leaves its path unquoted, and "[" breaks the
        # flow mapping. Retry with such values quoted, so that the schema can say "did you mean 'metric'".
        retry = _FLOW_INDEXED_VALUE.sub(lambda m: f"{m.group(1)}'{m.group(2)}'", text)
        try:
            data = yaml.safe_load(retry) if retry != text else None
        except yaml.YAMLError:
            data = None
        if data is None:
            raise InputError(_yaml_problem(exc), file=file, line=_yaml_line(exc)) from exc
        text = retry
    if data is None:
        raise InputError("the file is empty (or only comments); expected a mapping of scenario fields "
                         "(name, dimension, formation, guidance, initial, sim, ...)", file=file)
    duplicate = _duplicate_key(text)
    if duplicate is not None:
        key, path, line, first = duplicate
        raise InputError(f"duplicate key '{key}' (first on line {first}); YAML would silently keep only the last",
                         file=file, field=format_loc(path), line=line)
    return data, _line_map(text)


_FLOW_INDEXED_VALUE = re.compile(r"([{,]\s*[A-Za-z_][\w\-]*:\s*)([A-Za-z_][\w.\-]*\[[^\]\n]*\][\w.\[\]\-]*)(?=\s*[,}])")


def _yaml_line(exc: yaml.YAMLError) -> int | None:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    return mark.line + 1 if mark is not None else None


def _yaml_problem(exc: yaml.YAMLError) -> str:
    """PyYAML's problem with its column and context ("while parsing a flow mapping opened on line 3")."""
    problem = getattr(exc, "problem", None) or str(exc)
    mark = getattr(exc, "problem_mark", None)
    where = f" (column {mark.column + 1})" if mark is not None else ""
    context, cmark = getattr(exc, "context", None), getattr(exc, "context_mark", None)
    text = f"invalid YAML{where}: {problem}"
    if context:
        elsewhere = cmark is not None and (mark is None or cmark.line != mark.line)
        opened = f" started on line {cmark.line + 1}" if elsewhere else ""
        text += f" ({context}{opened})"
    if "\\t" in problem or "\t" in problem:
        text += "; YAML indents with spaces, not tabs"
    elif "expected <block end>" in problem or problem.startswith("mapping values are not allowed"):
        text += "; check the indentation of this line (the keys of one mapping line up), or quote a value with ': '"
    if problem.startswith("could not determine a constructor"):
        text += "; scenario files hold plain data only (no tags such as !!python/...)"
    return text


def _duplicate_key(text: str) -> tuple[str, tuple[str | int, ...], int, int] | None:
    """The first key given twice in one mapping: (key, its path, its line, the line of the first)."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError:
        return None
    stack: list[tuple[yaml.Node, tuple[str | int, ...]]] = [(root, ())] if root is not None else []
    while stack:
        node, path = stack.pop(0)
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, int] = {}
            for key, value in node.value:
                k = key.value if isinstance(key, yaml.ScalarNode) else id(key)
                if k in seen:
                    return str(k), (*path, str(k)), key.start_mark.line + 1, seen[k]
                seen[k] = key.start_mark.line + 1
                stack.append((value, (*path, str(k))))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((item, (*path, i)) for i, item in enumerate(node.value))
    return None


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
        raise InputError(f"expected a mapping of scenario fields at the top level, got {type(data).__name__}",
                         file=file)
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
