"""What a field accepts, in words, for error messages ("a positive number", "{low, high}").

Also the walk of pydantic annotations that messages need: unwrapping ``Annotated`` and
``X | None``, telling unions (plain and discriminated) apart, and finding the branch of a union
that one of pydantic's location tags names.
"""

from __future__ import annotations

import re
import types
import typing
from collections.abc import Iterable
from typing import Annotated, Any, Literal, TypeGuard

from pydantic import BaseModel, Tag
from pydantic.fields import FieldInfo


def is_union(ann: Any) -> bool:
    return typing.get_origin(ann) in (typing.Union, types.UnionType)


def strip(ann: Any) -> tuple[Any, list[Any]]:
    """Unwrap Annotated (collecting its metadata) and reduce ``X | None`` to ``X``."""
    meta: list[Any] = []
    while True:
        if typing.get_origin(ann) is Annotated:
            args = typing.get_args(ann)
            ann, meta = args[0], [*meta, *args[1:]]
        elif is_union(ann) and sum(a is not type(None) for a in typing.get_args(ann)) == 1:
            ann = next(a for a in typing.get_args(ann) if a is not type(None))
        else:
            return ann, meta


def bound(meta: Iterable[Any], name: str) -> Any:
    for m in meta:
        for sub in (m, *(getattr(m, "metadata", None) or ())):
            if getattr(sub, name, None) is not None:
                return getattr(sub, name)
    return None


def is_model(ann: Any) -> TypeGuard[type[BaseModel]]:
    return isinstance(ann, type) and issubclass(ann, BaseModel)


def join_or(parts: list[str]) -> str:
    parts = list(dict.fromkeys(parts))
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " or " + parts[-1]


def union_members(ann: Any) -> list[Any]:
    """The non-None members of a union (each with its own Annotated metadata kept)."""
    return [a for a in typing.get_args(strip(ann)[0]) if a is not type(None)]


def common_base(members: list[Any]) -> type[BaseModel] | None:
    """The model class every member subclasses (the branches of a discriminated union), if any."""
    models = [strip(a)[0] for a in members]
    if not models or not all(is_model(m) for m in models):
        return None
    for base in models[0].__mro__[1:]:
        if is_model(base) and base.model_fields and all(issubclass(m, base) for m in models):
            return base
    return None


def branch(union: Any, tag: str) -> Any:
    """The member of a union that pydantic's location tag names (None if it cannot tell).

    Plain unions tag a branch by its type (``UniformPositions``, ``list[...]``, ``literal[...]``,
    ``float``); discriminated unions by the discriminator's value (``gradient``), or by the
    ``Tag`` of the member (``quadrotor/geometric``); a discriminated union inside a plain one is
    tagged ``tagged-union[...]``.
    """
    members = typing.get_args(union)
    for arg in members:
        base, meta = strip(arg)
        origin = typing.get_origin(base)
        if any(isinstance(m, Tag) and m.tag == tag for m in meta):
            return arg
        if tag.startswith("tagged-union[") and is_union(base):
            return arg
        if is_model(base) and base.__name__ == tag:
            return arg
        if tag.startswith("list[") and origin is list:
            return arg
        if tag.startswith("literal[") and origin is Literal:
            return arg
        if isinstance(base, type) and tag in (base.__name__, f"constrained-{base.__name__}"):
            return arg
    for arg in members:  # a discriminated union by a field: the member whose Literal holds the tag
        base = strip(arg)[0]
        if is_model(base):
            for f in base.model_fields.values():
                ann = strip(f.annotation)[0]
                if typing.get_origin(ann) is Literal and tag in typing.get_args(ann):
                    return arg
    return None


def describe(ann: Any, meta: Iterable[Any] = ()) -> str | None:
    """What a value of this annotation looks like, for messages ("a positive number", "{low, high}")."""
    ann, more = strip(ann)
    meta = [*meta, *more]
    if is_union(ann):
        members = union_members(ann)
        base = common_base(members)
        if base is not None:  # a discriminated union: its branches share the base's keys
            return model_form(base)
        parts = [describe(a) for a in members]
        return join_or([p for p in parts if p]) if all(parts) else None
    origin = typing.get_origin(ann)
    if origin is Literal:
        return join_or([repr(v) if isinstance(v, str) else str(v) for v in typing.get_args(ann)])
    if origin is list:
        item, item_meta = strip((typing.get_args(ann) or (Any,))[0])
        if typing.get_origin(item) is list:
            inner = strip((typing.get_args(item) or (Any,))[0])[0]
            # "[ x" not "[x": the command line prints through rich, whose markup would eat "[x, ...]"
            if inner is float:
                return "a list of [ x, y(, z) ] rows"
            if bound(item_meta, "max_length") == 2 == bound(item_meta, "min_length"):
                return "a list of [ i, j ] pairs"
            return "a list of rows"
        if item is float:
            return "a list of numbers"
        if item is int:
            return "a list of integers"
        if is_model(item) or (is_union(item) and common_base(union_members(item)) is not None):
            return f"a list of mappings {describe(item)}"
        return "a list"
    if is_model(ann):
        return model_form(ann)
    if ann is bool:
        return "true/false"
    if ann is float or ann is int:
        noun = "number" if ann is float else "integer"
        gt, ge = bound(meta, "gt"), bound(meta, "ge")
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


def model_form(model: type[BaseModel], wrapper: bool = True) -> str:
    """``{uniform: {low, high}}`` for one-key wrappers, else ``{required keys}`` (all keys if none is)."""
    fields = model.model_fields
    if wrapper and len(fields) == 1:
        name, f = next(iter(fields.items()))
        inner = strip(f.annotation)[0]
        return "{" + name + ": " + (model_form(inner, wrapper=False) if is_model(inner) else "...") + "}"
    required = [n for n, f in fields.items() if f.is_required()]
    return "{" + ", ".join(required or list(fields)) + "}"


def mapping_form(model: type[BaseModel]) -> str:
    fields = model.model_fields
    required = [n for n, f in fields.items() if f.is_required()]
    optional = [n for n in fields if n not in required]
    if not required:
        return "a mapping with keys from: " + ", ".join(optional)
    text = "a mapping with " + ", ".join(required) + (" (required)" if optional else "")
    return text + (", " + ", ".join(optional) if optional else "")


def show(value: Any) -> str:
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


def model_of(annotation: Any) -> Any:
    """The first model class inside an annotation (through unions, lists and Annotated)."""
    if is_model(annotation):
        return annotation
    for arg in getattr(annotation, "__args__", ()) or ():
        found = model_of(arg)
        if found is not None:
            return found
    return None


def field_info(model: type[BaseModel], name: str) -> FieldInfo | None:
    return model.model_fields.get(name)


def models_in(annotation: Any) -> list[type[BaseModel]]:
    """Every model class inside an annotation (through unions, lists, dicts and Annotated)."""
    if is_model(annotation):
        return [annotation]
    found: list[type[BaseModel]] = []
    for arg in getattr(annotation, "__args__", ()) or ():
        found.extend(m for m in models_in(arg) if m not in found)
    return found


def field_unit(model: type[BaseModel], path: str) -> str | None:
    """The unit of the field at a dotted ``path`` of ``model`` (``guidance.rate`` -> ``Hz``): the
    first ``[...]`` of its description up to a comma, searched through every branch of a union; None if the path
    is not a field or its description states no unit."""
    candidates = [model]
    info: FieldInfo | None = None
    for part in path.split("."):
        if part.isdigit():
            continue  # an index into a list: the element's fields follow
        info = next((m.model_fields[part] for m in candidates if part in m.model_fields), None)
        if info is None:
            return None
        candidates = models_in(info.annotation)
    units = re.findall(r"\[([^\]]+)\]", (info.description or "") if info is not None else "")
    return units[0].split(",")[0].strip() if units else None
