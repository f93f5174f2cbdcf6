"""The shipped scenarios (``scenarios/``) and finding a scenario by path or shipped name."""

from __future__ import annotations

import difflib
import os
from pathlib import Path

from testbed.errors import InputError

REPO_ROOT = Path(__file__).resolve().parents[2]
SCENARIO_DIR = REPO_ROOT / "scenarios"


def find_scenario(ref: str) -> Path:
    """A path to a YAML file, or the name of a shipped scenario (``paper/tetra-motion``)."""
    p = Path(ref)
    if p.is_file():
        return p
    for candidate in (SCENARIO_DIR / ref, SCENARIO_DIR / f"{ref}.yaml", SCENARIO_DIR / f"{ref}.yml"):
        if candidate.is_file():
            return candidate
    # by name, never as a pattern: "**" or "*" are names that match nothing
    name = f"{Path(ref).name}.yaml"
    matches = sorted(q for q in SCENARIO_DIR.rglob("*.yaml") if q.name == name) if SCENARIO_DIR.is_dir() else []
    if len(matches) == 1:
        return matches[0]
    close = suggestions(ref)
    hint = f"did you mean {' or '.join(close)}? " if close else ""
    if p.suffix in (".yaml", ".yml") or (os.sep in ref and not matches):
        raise InputError(f"file not found; {hint}`testbed list` shows the shipped scenarios", file=ref)
    raise InputError(f"no such file or shipped scenario; {hint}`testbed list` shows them all", file=ref)


def suggestions(ref: str, n: int = 3) -> list[str]:
    """The shipped names (scenarios and sweeps) nearest to a mistyped one, by full name or by its
    last part (``tetra-moton`` -> ``paper/tetra-motion``)."""
    names = shipped_names() + shipped_sweep_names()
    stem = Path(ref).with_suffix("").as_posix() if ref.endswith((".yaml", ".yml")) else ref
    full = difflib.get_close_matches(stem, names, n=n, cutoff=0.6)
    by_leaf: dict[str, list[str]] = {}
    for name in names:
        by_leaf.setdefault(name.rsplit("/", 1)[-1], []).append(name)
    leaves = difflib.get_close_matches(stem.rsplit("/", 1)[-1], list(by_leaf), n=n, cutoff=0.6)
    out = list(dict.fromkeys(full + [name for leaf in leaves for name in by_leaf[leaf]]))
    return out[:n]


def find_sweep(ref: str) -> Path:
    """A path to a sweep file, or a shipped sweep's name (``sweeps/mismatch-region`` or
    ``mismatch-region``)."""
    p = Path(ref)
    if p.is_file():
        return p
    for base in (SCENARIO_DIR, SCENARIO_DIR / "sweeps"):
        for candidate in (base / ref, base / f"{ref}.yaml", base / f"{ref}.yml"):
            if candidate.is_file():
                return candidate
    close = suggestions(ref)
    hint = f"did you mean {' or '.join(close)}? " if close else ""
    shipped = ", ".join(shipped_sweep_names())
    raise InputError(f"no such sweep file or shipped sweep; {hint}shipped sweeps: {shipped}", file=ref)


def shipped_sweeps() -> list[Path]:
    folder = SCENARIO_DIR / "sweeps"
    return sorted(folder.rglob("*.yaml")) if folder.is_dir() else []


def shipped_sweep_names() -> list[str]:
    return [str(p.relative_to(SCENARIO_DIR).with_suffix("")) for p in shipped_sweeps()]


def looks_like_sweep(data: object) -> bool:
    """Whether parsed YAML is a sweep file (a base and a vary) rather than a scenario."""
    return isinstance(data, dict) and "base" in data and "vary" in data and "formation" not in data


def shipped_scenarios() -> list[Path]:
    if not SCENARIO_DIR.is_dir():
        return []
    return sorted(p for p in SCENARIO_DIR.rglob("*.yaml") if "sweeps" not in p.relative_to(SCENARIO_DIR).parts)


def shipped_names() -> list[str]:
    return [str(p.relative_to(SCENARIO_DIR).with_suffix("")) for p in shipped_scenarios()]
