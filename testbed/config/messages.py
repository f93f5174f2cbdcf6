"""Pydantic's validation errors as messages a user can act on: file, line, field, what was expected.

Pydantic reports a failed plain union once per branch, and locates errors with branch tags
(``UniformPositions``, ``tagged-union[...]``, ``gradient``) between the keys. Each error is
followed through the schema (:class:`Located`) to the keys the user wrote and the annotation
there; failed unions are reduced to the branches the input was meant for, discriminated unions
say which name (law, vehicle, tracker) is unknown, and unknown keys get the nearest valid name.
"""

from __future__ import annotations

import difflib
import re
import typing
from collections.abc import Iterable, Mapping
from typing import Any, Literal

from pydantic import BaseModel, ValidationError

from testbed.config.describe import (
    branch,
    describe,
    is_model,
    is_union,
    mapping_form,
    model_form,
    model_of,
    show,
    strip,
    union_members,
)
from testbed.config.paths import format_path
from testbed.errors import InputError, InputErrors
from testbed.plugins.laws import LAWS, LawParams
from testbed.plugins.trackers import trackers_for
from testbed.plugins.vehicles import VEHICLES

Lines = Mapping[tuple[str | int, ...], int]

_PRIMITIVE_TAGS = frozenset({"float", "int", "str", "bool", "none"})


def is_branch_tag(part: Any) -> bool:
    """Whether a location part is one of pydantic's union-branch tags rather than a key."""
    return isinstance(part, str) and (
        part[:1].isupper() or "[" in part or part in _PRIMITIVE_TAGS or part.startswith(("function-", "constrained-"))
    )


def line_of(lines: Lines, loc: Iterable[str | int]) -> int | None:
    """The line of ``loc`` or of its nearest enclosing key that the file has."""
    loc = tuple(loc)
    # an integer mapping key (agents: {3: ...}) may be held as a number or as its text
    keys = tuple(str(p) if isinstance(p, int) else p for p in loc)
    ints = tuple(int(p) if isinstance(p, str) and p.isdigit() else p for p in loc)
    for cut in range(len(loc), -1, -1):
        for path in (loc[:cut], keys[:cut], ints[:cut]):
            if path in lines:
                return lines[path]
    return None


class Located:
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
                if not is_branch_tag(part):
                    loc.append(part)
                continue
            ann, more = strip(ann)
            meta = [*meta, *more]
            if is_union(ann):
                self.unions.append((len(loc), str(part), ann))
                ann, meta = branch(ann, str(part)), []
                known = ann is not None
                continue
            loc.append(part)
            if isinstance(part, int):
                args = typing.get_args(ann) if typing.get_origin(ann) is list else ()
                ann, meta = (args[0] if args else None), []
            elif is_model(ann):
                self.parent = ann
                f = ann.model_fields.get(part)
                ann, meta = (f.annotation, list(f.metadata)) if f is not None else (None, [])
            else:
                ann = None
            known = ann is not None
        self.loc: tuple[str | int, ...] = tuple(loc)
        self.ann: Any = ann if known else None
        self.meta = meta

    def made(self, loc: tuple[str | int, ...], msg: str) -> Located:
        """A copy at ``loc`` with a composed message."""
        it = Located.__new__(Located)
        it.__dict__.update(self.__dict__)
        it.loc, it.msg, it.unions = loc, msg, []
        return it


_TYPE_MISMATCH = frozenset({
    "list_type", "model_type", "model_attributes_type", "dict_type", "literal_error", "float_type",
    "float_parsing", "int_type", "int_parsing", "int_from_float", "string_type", "bool_type", "bool_parsing",
    "is_instance_of", "none_required", "tuple_type",
})
_TAG_ERRORS = frozenset({"union_tag_invalid", "union_tag_not_found"})


def _mismatch(e: Located, pos: int) -> bool:
    """Whether the branch rejects the input's type outright (not meant for this input)."""
    if len(e.loc) != pos:
        return False
    return e.kind in _TYPE_MISMATCH or (e.kind in _TAG_ERRORS and not isinstance(e.input, dict))


def collapse_unions(items: list[Located], depth: int = 0) -> list[Located]:
    """Pydantic reports a failed union once per branch; keep the branches the input was meant for.

    The input "means" a branch when the branch does not reject its type outright and, for a mapping,
    when at least one of its keys belongs to the branch. When no branch fits, one message says
    which forms are accepted.
    """
    out: list[Any] = []
    groups: dict[tuple[Any, ...], list[Located]] = {}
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
    result: list[Located] = []
    for entry in out:
        if isinstance(entry, Located):
            result.append(entry)
        else:
            result.extend(_choose_branches(groups[entry], depth))
    return result


_NO_VALUE = object()


def _choose_branches(members: list[Located], depth: int) -> list[Located]:
    pos, _, union = members[0].unions[depth]
    by_tag: dict[str, list[Located]] = {}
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
        if any(_mismatch(e, pos) for e in errs):
            continue
        if isinstance(value, dict):
            extra = {e.loc[pos] for e in errs if e.kind == "extra_forbidden" and len(e.loc) == pos + 1}
            if not value or all(k in extra for k in value):
                continue
        plausible.append(tag)
    if plausible:
        return collapse_unions([m for t in plausible for m in by_tag[t]], depth + 1)
    # no branch fits: one message naming the accepted forms
    forms = describe(union) or "one of the accepted forms"
    members_ = [strip(a)[0] for a in typing.get_args(union)]
    keys = [k for b in members_ if is_model(b) for k in b.model_fields]
    words = [str(v) for b in members_ if typing.get_origin(b) is Literal for v in typing.get_args(b)]
    first = members[0]
    made: list[Located] = []
    if isinstance(value, dict) and value:
        for k in value:
            close = difflib.get_close_matches(str(k), keys, n=1, cutoff=0.6)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            made.append(first.made((*first.loc[:pos], k), f"unknown key '{k}'{hint}; expected {forms}"))
    else:
        hint = ""
        if isinstance(value, str):
            close = difflib.get_close_matches(value, words + keys, n=1, cutoff=0.6)
            if close and close[0] in words:
                hint = f"; did you mean '{close[0]}'?"
            elif close:
                form = next(model_form(b) for b in members_ if is_model(b) and close[0] in b.model_fields)
                hint = f"; did you mean {form}?"
        got = "" if value is _NO_VALUE else f" (got {show(value)})"
        made.append(first.made(first.loc[:pos], f"expected {forms}{got}{hint}"))
    return made


# --- names a discriminated union does not know ---------------------------------------------------


def _names(values: Iterable[str]) -> str:
    return ", ".join(values)


def _closest(word: Any, choices: list[str]) -> str:
    close = difflib.get_close_matches(str(word), choices, n=1, cutoff=0.5) if isinstance(word, str) else []
    return f"; did you mean '{close[0]}'?" if close else ""


def _tag_error(it: Located) -> Located:
    """A failed discriminator as the field the user got wrong: guidance.law, plant.vehicle or
    plant.tracker."""
    value = it.input
    if not isinstance(value, dict):
        form = describe(it.ann) if it.ann is not None else "a mapping"
        return it.made(it.loc, f"expected {form} (got {show(value)})")
    if str(it.err.get("ctx", {}).get("discriminator")) == "'law'":
        laws = list(LAWS.entries())
        quoted = ", ".join(repr(n) for n in laws)
        if "law" not in value:
            return it.made((*it.loc, "law"), f"required field is missing; expected {quoted}")
        return it.made((*it.loc, "law"), f"unknown law: expected {quoted} (got {show(value['law'])})"
                                         f"{_closest(value['law'], laws)}")
    vehicles = list(VEHICLES.entries())
    vehicle = value.get("vehicle")
    if vehicle is None:
        return it.made((*it.loc, "vehicle"), f"required field is missing; expected one of: {_names(vehicles)}")
    if vehicle not in vehicles:
        return it.made((*it.loc, "vehicle"), f"unknown vehicle {show(vehicle)}{_closest(vehicle, vehicles)} "
                                             f"(vehicles: {_names(vehicles)})")
    drives = [t.name for t in trackers_for(str(vehicle))]
    tracker = value.get("tracker")
    if not drives:
        return it.made((*it.loc, "vehicle"), f"no registered tracker drives a {vehicle}")
    return it.made((*it.loc, "tracker"), f"tracker {show(tracker)} does not drive a {vehicle}; expected one of: "
                                         f"{_names(drives)}{_closest(tracker, drives)}")


# --- the messages -------------------------------------------------------------------------------

_NAME_PATTERN_HELP = "may hold only letters, digits, '_', '.' and '-' (it names the output directory)"


def _law_of(model: type[BaseModel]) -> str | None:
    """The law a guidance branch belongs to (its ``law`` Literal), or None."""
    if not issubclass(model, LawParams):
        return None
    ann = strip(model.model_fields["law"].annotation)[0]
    args = typing.get_args(ann) if typing.get_origin(ann) is Literal else ()
    return str(args[0]) if args else None


def _unknown_key(it: Located, model: type[BaseModel]) -> str:
    key = str(it.loc[-1]) if it.loc else "?"
    allowed = list(it.parent.model_fields) if it.parent is not None else allowed_keys(model, it.loc[:-1])
    close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
    listed = f"; expected one of: {', '.join(allowed)}" if allowed else ""
    law = _law_of(it.parent) if it.parent is not None else None
    if law is not None and not close:  # a parameter of another law, or a near miss of one
        owners: dict[str, str] = {}
        for entry in LAWS:
            for f in entry.params.model_fields:
                owners.setdefault(f, entry.name)
        near = difflib.get_close_matches(key, list(owners), n=1, cutoff=0.6)
        if key in owners:
            return f"unknown key '{key}' for law {law}: it is a parameter of law {owners[key]}{listed}"
        if near:
            return f"unknown key '{key}'; did you mean '{near[0]}' (a parameter of law {owners[near[0]]})?{listed}"
    hint = f"; did you mean '{close[0]}'?" if close else listed
    return f"unknown key '{key}'{hint}"


def message(it: Located, model: type[BaseModel]) -> str:
    if it.msg is not None:
        return it.msg
    err, kind, loc = it.err, it.kind, it.loc
    if kind == "extra_forbidden":
        return _unknown_key(it, model)
    desc = describe(it.ann, it.meta) if it.ann is not None else None
    base = strip(it.ann)[0] if it.ann is not None else None
    if kind == "missing":
        if is_model(base):
            desc = mapping_form(base)
        law = _law_of(it.parent) if it.parent is not None else None
        block = " block" if is_model(base) else ""
        needs = f" (law {law} needs a {loc[-1]}{block})" if law is not None and loc else ""
        return f"required field is missing{needs}" + (f"; expected {desc}" if desc else "")
    if kind in ("model_type", "dict_type", "model_attributes_type") and is_model(base):
        msg = f"expected {mapping_form(base)} (got {show(it.input)})"
        if isinstance(it.input, str) and it.input in base.model_fields:
            inner = strip(base.model_fields[it.input].annotation)[0]
            form = model_form(inner, wrapper=False) if is_model(inner) else "..."
            msg += f"; did you mean {{{it.input}: {form}}}?"
        return msg
    if kind == "list_type" and desc and desc.startswith("a list"):
        return f"expected {desc} (got {show(it.input)})"
    msg = str(err["msg"])
    for prefix in ("Value error, ", "Assertion failed, "):
        if msg.startswith(prefix):
            msg = msg[len(prefix):]
    if kind in ("too_short", "too_long"):
        msg = msg.replace(" after validation", "")
        desc_field = field_description(model, loc)
        if desc_field:  # "[tail, head] pairs" -> "(tail, head) pairs": rich markup would eat the brackets
            msg += " (" + re.sub(r"\[([a-z#/@^][^\[\]]*)\]", r"(\1)", desc_field) + ")"
    if kind == "string_pattern_mismatch" and loc == ("name",):
        msg = _NAME_PATTERN_HELP
    if kind != "value_error" and "input" in err and kind not in ("too_short", "too_long"):
        msg += f" (got {show(err['input'])})"
    if kind == "literal_error" and isinstance(it.input, str) and typing.get_origin(base) is Literal:
        close = difflib.get_close_matches(it.input, [str(v) for v in typing.get_args(base)], n=1, cutoff=0.6)
        if close:
            msg += f"; did you mean '{close[0]}'?"
    return msg


def _suggestion(it: Located) -> str | None:
    """The valid key an unknown key is a near miss of."""
    if not it.loc or it.parent is None:
        return None
    close = difflib.get_close_matches(str(it.loc[-1]), list(it.parent.model_fields), n=1, cutoff=0.6)
    return close[0] if close else None


def field_description(model: type[BaseModel], loc: tuple[str | int, ...]) -> str | None:
    """The schema description of the deepest named field on ``loc`` that has one."""
    current: Any = model
    found = None
    for part in loc:
        if isinstance(part, int):
            continue
        fields = getattr(strip(current)[0], "model_fields", None)
        if not fields or part not in fields:
            break
        found = fields[part].description or found
        current = model_of(fields[part].annotation)
    return found


def allowed_keys(model: type[BaseModel], loc: tuple[str | int, ...]) -> list[str]:
    """Field names valid at ``loc`` (for "did you mean"), following nested models."""
    current: Any = model
    for part in loc:
        if isinstance(part, int) or current is None:
            continue
        fields = getattr(current, "model_fields", None)
        if not fields or part not in fields:
            return []
        current = model_of(fields[part].annotation)
    return list(getattr(current, "model_fields", {}) or [])


def validation_errors(exc: ValidationError, file: str, lines: Lines, model: type[BaseModel]) -> InputErrors:
    """The errors of ``exc`` (raised validating ``model``) as InputErrors naming file, line, field."""
    errors: list[InputError] = []
    seen: set[tuple[tuple[str | int, ...], str]] = set()
    items = collapse_unions([Located(err, model) for err in exc.errors(include_url=False)])
    items = [_tag_error(it) if it.kind in _TAG_ERRORS and it.msg is None else it for it in items]
    # "dimension: required field is missing" says nothing that "dimenson: unknown key; did you mean
    # 'dimension'?" does not: drop it.
    suggested = {(it.loc[:-1], _suggestion(it)) for it in items if it.kind == "extra_forbidden" and it.msg is None}
    items = [it for it in items
             if not (it.kind == "missing" and it.msg is None and it.loc and (it.loc[:-1], it.loc[-1]) in suggested)]
    for it in items:
        loc = it.loc
        msg = message(it, model)
        sig = (loc, msg)
        if sig in seen:
            continue
        seen.add(sig)
        errors.append(InputError(msg, file=file, field=format_path(loc) or None, line=line_of(lines, loc)))
    return InputErrors(_prune_union_noise(errors))


def _prune_union_noise(errors: list[InputError]) -> list[InputError]:
    """When a location has a message and so do places inside it, the inner ones say the most."""
    if len(errors) <= 1:
        return errors
    fields = [e.field or "" for e in errors]
    kept = [e for e in errors if not any(f != (e.field or "") and f.startswith((e.field or "") + ".") for f in fields)]
    return kept or errors


__all__ = ["Located", "collapse_unions", "is_branch_tag", "line_of", "union_members", "validation_errors"]
