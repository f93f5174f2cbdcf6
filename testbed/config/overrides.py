"""``--set KEY=VALUE``: overriding any scenario field by its dotted path with a YAML value."""

from __future__ import annotations

import re
from typing import Any

import yaml

from testbed.config.yaml_io import YamlLimitError, safe_value
from testbed.errors import InputError


def parse_override(text: str) -> tuple[list[str | int], Any]:
    """``a.b[2].c=VALUE`` -> (["a", "b", 2, "c"], yaml-parsed VALUE)."""
    if "=" not in text:
        raise InputError(f"--set expects KEY=VALUE, got {text!r}", file="--set")
    key, _, value = text.partition("=")
    if key.count("[") != key.count("]"):
        raise InputError(f"unclosed bracket in {key!r}; expected KEY[INDEX]=VALUE", file="--set", field=key)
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
        parsed = plain_number(value)
        if parsed is None:
            parsed = safe_value(value)
    except YamlLimitError as exc:
        raise InputError(f"value of {key!r}: {exc.message}", file="--set", field=key) from None
    except yaml.YAMLError as exc:
        raise InputError(f"value {value!r} is not valid YAML: {exc}", file="--set", field=key) from exc
    return path, parsed


# The numbers PyYAML reads as int or float exactly as Python does (no "_", no "1e5" without a
# dot, which YAML 1.1 reads as a string): a sweep's overrides are mostly such numbers, and
# reading them without a YAML parser makes validating thousands of runs several times faster.
_INT = re.compile(r"[-+]?(?:0|[1-9][0-9]*)")
_FLOAT = re.compile(r"[-+]?[0-9]+\.[0-9]*(?:[eE][-+][0-9]+)?")


def plain_number(text: str) -> int | float | None:
    """The int or float ``text`` reads as in YAML, if it is a plain number; else None."""
    if _INT.fullmatch(text):
        return int(text)
    if _FLOAT.fullmatch(text):
        return float(text)
    return None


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
