"""Reading YAML files (scenarios and sweeps) with line numbers, and problems said plainly.

:func:`read_yaml` returns the data and a map from each key path to its line, refuses duplicate
keys (YAML would silently keep the last), and turns PyYAML's errors into one message with the
line, column and what to check.

Every document is composed once by :class:`BoundedLoader`, which refuses what would make the
loader or the walkers hang or overflow: files over :data:`MAX_BYTES`, nesting deeper than
:data:`MAX_DEPTH`, aliases that refer to a node still being composed (cycles) and documents whose
aliases would expand to more than :data:`MAX_NODES` nodes ("billion laughs"). The walkers below
visit each composed node once, so an alias costs nothing more there.
"""

from __future__ import annotations

import re
from collections import deque
from pathlib import Path
from typing import Any

import yaml

from testbed.config.paths import format_path
from testbed.errors import InputError

Lines = dict[tuple[str | int, ...], int]

MAX_BYTES = 1 << 20  # 1 MiB: the largest shipped scenario is a few kB
MAX_DEPTH = 100  # scenario files nest about 6 deep
MAX_NODES = 200_000  # nodes after expanding aliases (a 1 MiB file of plain data has fewer)


class YamlLimitError(yaml.YAMLError):
    """A document beyond one of the loader's limits; ``line`` is 1-based (or None)."""

    def __init__(self, message: str, line: int | None = None):
        super().__init__(message)
        self.message = message
        self.line = line


class BoundedLoader(yaml.SafeLoader):
    """SafeLoader whose composer refuses cycles, deep nesting and alias expansions over the budget."""

    def __init__(self, stream: str):
        super().__init__(stream)
        self._depth = 0
        self._open: set[str] = set()  # anchors whose node is being composed
        self._sizes: dict[int, int] = {}  # id(node) -> its node count with aliases expanded

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node | None:
        event: Any = self.peek_event()  # type: ignore[no-untyped-call]
        if self.check_event(yaml.AliasEvent):
            if event.anchor in self._open:
                raise YamlLimitError(f"the alias *{event.anchor} refers to a node that contains it (a cycle); "
                                     "write the data out instead", event.start_mark.line + 1)
        else:
            anchor = getattr(event, "anchor", None)
            if self._depth >= MAX_DEPTH:
                raise YamlLimitError(f"nesting deeper than {MAX_DEPTH} levels; scenario and sweep files "
                                     "nest a few levels only", event.start_mark.line + 1)
            self._depth += 1
            if anchor is not None:
                self._open.add(anchor)
            try:
                node = super().compose_node(parent, index)
            finally:
                self._depth -= 1
                if anchor is not None:
                    self._open.discard(anchor)
            if node is not None:
                self._count(node)
            return node
        return super().compose_node(parent, index)

    def _count(self, node: yaml.Node) -> None:
        """Record the node's expanded size (children are done first); refuse it over the budget."""
        key = id(node)
        if key in self._sizes:
            size = self._sizes[key]
        else:
            size = 1
            if isinstance(node, yaml.SequenceNode):
                size += sum(self._sizes.get(id(c), 1) for c in node.value)
            elif isinstance(node, yaml.MappingNode):
                size += sum(self._sizes.get(id(k), 1) + self._sizes.get(id(v), 1) for k, v in node.value)
            self._sizes[key] = size
        if size > MAX_NODES:
            raise YamlLimitError(f"aliases expand this document to more than {MAX_NODES} nodes; "
                                 "write the data out (or use fewer aliases)", node.start_mark.line + 1)


def compose(text: str) -> yaml.Node | None:
    """The document's root node within the limits (raises yaml.YAMLError, YamlLimitError)."""
    loader = BoundedLoader(text)
    try:
        return loader.get_single_node()
    finally:
        loader.dispose()


def construct(text: str) -> tuple[Any, yaml.Node | None]:
    """The data of a YAML document and its root node, composed once within the limits."""
    loader = BoundedLoader(text)
    try:
        root = loader.get_single_node()
        return (loader.construct_document(root) if root is not None else None), root
    finally:
        loader.dispose()


def safe_value(text: str) -> Any:
    """A small YAML value (``--set``) through the same limits."""
    data, _ = construct(text)
    return data


def line_map(root: yaml.Node | None) -> Lines:
    """Map from a path of keys/indices in a composed YAML document to its 1-based line.

    Each node is walked once: an alias's target keeps the lines of where it was written.
    """
    lines: Lines = {}
    seen: set[int] = set()
    stack: list[tuple[yaml.Node, tuple[str | int, ...]]] = [(root, ())] if root is not None else []
    while stack:
        node, path = stack.pop()
        lines.setdefault(path, node.start_mark.line + 1)
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                k = _key_of(key)
                lines[(*path, k)] = key.start_mark.line + 1
                stack.append((value, (*path, k)))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((item, (*path, i)) for i, item in enumerate(node.value))
    return lines


def _key_of(key: yaml.Node) -> str | int:
    """A mapping key as the validation errors name it: an int as itself, a string as itself, any
    other scalar as ``str`` of its value (``null:`` is 'None', ``true:`` 'True', as pydantic has it)."""
    if not isinstance(key, yaml.ScalarNode):
        return f"<{type(key).__name__}>"
    if key.tag == "tag:yaml.org,2002:str":
        return str(key.value)
    try:
        value = yaml.SafeLoader("").construct_object(key)
    except yaml.YAMLError:
        return str(key.value)
    if isinstance(value, int) and not isinstance(value, bool):
        return value
    return str(value)


# ``{metric: final.speeds[3], ...}`` is what users write (and what the README shows), but "[" is
# a flow indicator in YAML; quote such metric paths before parsing (line numbers unchanged).
_FLOW_METRIC = re.compile(r"(\bmetric:\s*)([A-Za-z_][\w.\-]*\[[^\]\n]*\][\w.\[\]\-]*)")


def _quote_metric_paths(text: str) -> str:
    return _FLOW_METRIC.sub(lambda m: f"{m.group(1)}'{m.group(2)}'", text)


def read_yaml(path: Path) -> tuple[Any, Lines]:
    """The data of a YAML file and its line map; InputError (exit 2) for anything unreadable."""
    file = str(path)
    text = read_text(path)
    text = _quote_metric_paths(text)
    try:
        data, root = construct(text)
    except YamlLimitError as exc:
        raise InputError(exc.message, file=file, line=exc.line) from None
    except yaml.YAMLError as exc:
        # ``{metrc: final.speeds[0], ...}``: a misspelt key leaves its path unquoted, and "[" breaks the
        # flow mapping. Retry with such values quoted, so that the schema can say "did you mean 'metric'".
        retry = _FLOW_INDEXED_VALUE.sub(lambda m: f"{m.group(1)}'{m.group(2)}'", text)
        try:
            data, root = construct(retry) if retry != text else (None, None)
        except yaml.YAMLError:
            data = None
        if data is None:
            raise InputError(_yaml_problem(exc), file=file, line=_yaml_line(exc)) from exc
        text = retry
    if data is None:
        raise InputError("the file is empty (or only comments); expected a mapping of scenario fields "
                         "(name, dimension, formation, guidance, initial, sim, ...)", file=file)
    duplicate = _duplicate_key(root)
    if duplicate is not None:
        key, where, line, first = duplicate
        raise InputError(f"duplicate key '{key}' (first on line {first}); YAML would silently keep only the last",
                         file=file, field=format_path(where), line=line)
    return data, line_map(root)


def read_text(path: Path) -> str:
    """The file's text (UTF-8, at most :data:`MAX_BYTES`); InputError naming it otherwise."""
    file = str(path)
    try:
        with path.open("rb") as f:
            raw = f.read(MAX_BYTES + 1)
    except FileNotFoundError as exc:
        raise InputError("file not found", file=file) from exc
    except IsADirectoryError as exc:
        raise InputError("is a directory; expected a YAML file", file=file) from exc
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror or exc}", file=file) from exc
    if len(raw) > MAX_BYTES:
        raise InputError(f"the file is larger than {MAX_BYTES // (1 << 20)} MiB, the limit for scenario and "
                         "sweep files", file=file)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"cannot read the file: not UTF-8 text ({exc.reason} at byte {exc.start})",
                         file=file) from exc


_FLOW_INDEXED_VALUE = re.compile(r"([{,]\s*[A-Za-z_][\w\-]*:\s*)([A-Za-z_][\w.\-]*\[[^\]\n]*\][\w.\[\]\-]*)(?=\s*[,}])")


def _yaml_line(exc: yaml.YAMLError) -> int | None:
    mark: Any = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    return int(mark.line) + 1 if mark is not None else None


def _yaml_problem(exc: yaml.YAMLError) -> str:
    """PyYAML's problem with its column and context ("while parsing a flow mapping opened on line 3")."""
    problem = getattr(exc, "problem", None) or str(exc)
    mark: Any = getattr(exc, "problem_mark", None)
    where = f" (column {mark.column + 1})" if mark is not None else ""
    context: Any = getattr(exc, "context", None)
    cmark: Any = getattr(exc, "context_mark", None)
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


def _duplicate_key(root: yaml.Node | None) -> tuple[str, tuple[str | int, ...], int, int] | None:
    """The first key given twice in one mapping: (key, its path, its line, the line of the first)."""
    stack: deque[tuple[yaml.Node, tuple[str | int, ...]]] = deque([(root, ())] if root is not None else [])
    seen_nodes: set[int] = set()
    while stack:
        node, path = stack.popleft()
        if id(node) in seen_nodes:
            continue
        seen_nodes.add(id(node))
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
