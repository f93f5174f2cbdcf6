"""The shipped scenarios (``scenarios/``) and finding a scenario by path or shipped name."""

from __future__ import annotations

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
    if p.suffix in (".yaml", ".yml") or (os.sep in ref and not matches):
        raise InputError("file not found", file=ref)
    names = ", ".join(shipped_names()[:8])
    raise InputError(f"no such file or shipped scenario (shipped: {names}, ...; see `testbed list`)", file=ref)


def shipped_scenarios() -> list[Path]:
    if not SCENARIO_DIR.is_dir():
        return []
    return sorted(p for p in SCENARIO_DIR.rglob("*.yaml") if "sweeps" not in p.relative_to(SCENARIO_DIR).parts)


def shipped_names() -> list[str]:
    return [str(p.relative_to(SCENARIO_DIR).with_suffix("")) for p in shipped_scenarios()]
