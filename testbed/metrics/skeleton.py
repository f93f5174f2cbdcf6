"""Checking ``expect`` (and sweep) metric paths before a run.

A run writes summary.json from the state blocks, the analysis computed when the scenario was
assembled and a few scalars. :func:`summary_skeleton` builds the same structure from the initial
state, so that every metric path can be checked (names, indices, what is null for this law)
before simulating. Which keys a law has is read from its registry entry (``has_estimator``,
``has_motion``, ``provides``), never from its name.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from guidance.graph import FloatArray
from guidance.laws import Formation, Law
from testbed.config.paths import parse_path
from testbed.config.schema import Scenario
from testbed.metrics.state import state_block, to_jsonable
from testbed.plugins.laws import LAWS, LawEntry


class _Free:
    """A block whose contents are known only after the run (a vehicle plant's own blocks)."""


class _Later:
    """A key that exists in summary.json but is computed from the expectations themselves."""


FREE = _Free()
LATER = _Later()
DYNAMIC_NULL = ("time_to_1pct",)  # may be null or a number, known only after the run

_AGENT_LISTS = frozenset({"positions", "velocities", "speeds", "predicted_speeds"})
_EDGE_LISTS = frozenset({"distances", "distance_errors", "squared_errors", "mu", "mu_hat", "mu_tilde", "edges",
                         "edge_names"})


@dataclass(frozen=True)
class _Need:
    """What a law must have for a key to hold a value, and how to say so."""

    capability: str  # "has_estimator", "has_motion", or a key of LawEntry.provides

    def met(self, entry: LawEntry) -> bool:
        if self.capability in ("has_estimator", "has_motion"):
            return bool(getattr(entry, self.capability))
        return self.capability in entry.provides

    def laws(self) -> list[str]:
        return [e.name for e in LAWS if self.met(e)]

    def reason(self) -> str:
        names = ", ".join(self.laws()) or "none of the registered laws"
        if self.capability == "has_estimator":
            return f"only the laws with an estimator estimate mu: {names}"
        if self.capability == "has_motion":
            return f"only the motion laws predict it: {names}"
        return f"only law {names} provides it"


_NEEDS: dict[str, _Need] = {
    "mu_hat": _Need("has_estimator"),
    "mu_hat_error": _Need("has_estimator"),
    "mu_hat_relative_error": _Need("has_estimator"),
    "within_estimator_bound": _Need("estimator_bound"),
    "estimator_bound": _Need("estimator_bound"),
    "assumption1": _Need("assumption1"),
    "predicted_speeds": _Need("has_motion"),
    "predicted_motion": _Need("has_motion"),
    "acceleration_term_exact": _Need("acceleration_term_exact"),
}
NULLABLE = frozenset(_NEEDS)  # keys that are null (or absent) for some laws


def summary_skeleton(scn: Scenario, formation: Formation, law: Law, p0: FloatArray, v0: FloatArray,
                     analysis: Mapping[str, Any], file: str,
                     plant_blocks: dict[str, Any] | None = None) -> dict[str, Any]:
    """The structure summary.json will have, with its values at the initial state;
    ``plant_blocks`` are the plant's own blocks (None: unknown, any name goes)."""
    final = state_block(formation, 0.0, p0, v0, law.mu_hat(law.initial_state()))
    final["max_error_norm"] = 0.0
    final["within_estimator_bound"] = None if analysis.get("estimator_bound") is None else True
    final["steady"] = {"since": 0.0, "speed_change": 0.0, "squared_error_change": 0.0}
    skeleton: dict[str, Any] = {
        "name": scn.name, "description": scn.description, "scenario_file": file, "law": scn.guidance.law,
        "plant": "ideal", "dimension": scn.dimension, "agents": formation.n,
        "edges": [[t + 1, h + 1] for t, h in formation.graph.edges], "edge_names": formation.graph.edge_names(),
        "seed": scn.initial.seed, "status": "completed", "steps": 0, "samples": 0,
        "timing": {"wall_s": 0.0, "compile_s": 0.0, "setup_s": 0.0, "setup_compile_s": 0.0, "realtime_factor": 0.0},
        "final": final,
        "analysis": to_jsonable(dict(analysis)),
        "failure": {"time": 0.0, "agent": 1, "reason": ""},
        "expect": LATER, "passed": LATER,
    }
    skeleton["analysis"]["warnings"] = FREE  # grows with the plant's checks
    if plant_blocks is None:
        skeleton[""] = FREE  # marks: other top-level names may exist
    else:
        skeleton.update(plant_blocks)
    return skeleton


def ideal_plant_blocks() -> dict[str, Any]:
    """The ideal plant's own keys of summary.json."""
    return {"integrator": "rk4", "backend": "numpy", "solver_steps": 0}


def needs_law(key: str, law: str) -> str | None:
    """Why ``key`` has no value for ``law`` (None if it can have one)."""
    need = _NEEDS.get(key)
    entry = LAWS.entries().get(law)
    if need is None or entry is None or need.met(entry):
        return None
    return need.reason()


def check_metric(skeleton: dict[str, Any], path: str, condition: str, law: str) -> str | None:
    """Why ``path`` cannot be evaluated with ``condition`` (below/above/near/equals), or None if it can."""
    try:
        parts = parse_path(path)
    except ValueError as exc:
        return str(exc)
    cur: Any = skeleton
    walked = ""
    for part in parts:
        if cur is FREE:
            return None
        if cur is LATER:
            return f"{walked} is computed from the expectations themselves; it cannot be expected"
        if cur is None:
            return _null_message(walked, law)
        if isinstance(part, int):
            if not isinstance(cur, list):
                what = "a block of named values" if isinstance(cur, dict) else "a single value"
                return f"{walked} is {what}, not a list: it has no [{part}]"
            if not -len(cur) <= part < len(cur):
                per = _per(walked)
                return (f"{walked}[{part}] is out of range: {walked} has {len(cur)} entries{per}, "
                        f"so [0] to [{len(cur) - 1}]" + (f" (or [-{len(cur)}] to [-1])" if cur else ""))
            cur = cur[part]
            walked += f"[{part}]"
            continue
        if not isinstance(cur, dict):
            what = "a list: index it, e.g. " + walked + "[0]" if isinstance(cur, list) else "a single value"
            return f"{walked} is {what}; it has no '{part}'"
        if part not in cur:
            if "" in cur:  # a vehicle plant: its own blocks are checked after the run
                return None
            why = needs_law(part, law)
            if why is not None:
                return f"{_join(walked, part)} is not in the summary for law {law} ({why})"
            keys = sorted(k for k in cur if k)
            close = difflib.get_close_matches(part, keys, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else f"; it holds: {', '.join(keys)}"
            return f"'{part}' does not exist in {walked or 'the summary'}{hint}"
        cur = cur[part]
        walked = _join(walked, part)
    if cur is FREE:
        return None
    if cur is LATER:
        return f"{walked} is computed from the expectations themselves; it cannot be expected"
    if isinstance(cur, dict):
        keys = [k for k in cur if k]
        return f"{walked} is a block, not a value; name one of its values: {', '.join(keys)}"
    if isinstance(cur, list):
        per = _per(walked.rsplit(".", 1)[-1])
        return f"{walked} is a list{per}, not a single value; index it, e.g. {walked}[0]"
    if cur is None:
        leaf = walked.rsplit(".", 1)[-1]
        if leaf in DYNAMIC_NULL:
            return None
        return _null_message(walked, law)
    if condition in ("below", "above", "near") and isinstance(cur, bool | str):
        kind = "true/false" if isinstance(cur, bool) else "a string"
        return f"{walked} is {kind}, so {condition} cannot apply; use equals"
    if condition == "equals" and isinstance(cur, int | float) and not isinstance(cur, bool):
        return f"{walked} is a number; equals compares strings and true/false: use near with tol, below or above"
    return None


def _join(walked: str, part: str) -> str:
    return f"{walked}.{part}" if walked else part


def _per(walked: str) -> str:
    if walked.endswith("]"):  # a row of a per-agent list: its coordinates (or an edge's [tail, head])
        return " (coordinates)" if walked.rsplit(".", 1)[-1].split("[", 1)[0] in _AGENT_LISTS else ""
    leaf = walked.rsplit(".", 1)[-1].split("[", 1)[0]
    if leaf in _AGENT_LISTS:
        return " (one per agent)"
    if leaf in _EDGE_LISTS:
        return " (one per edge)"
    return ""


def _null_message(walked: str, law: str) -> str:
    leaf = walked.rsplit(".", 1)[-1].split("[", 1)[0]
    why = needs_law(leaf, law)
    if why is not None:
        return f"{walked} is null for law {law}: {why}"
    if leaf == "mu_hat_relative_error":
        return f"{walked} is null for this scenario: formation.mismatch is zero, so there is no relative error"
    return f"{walked} is null for this scenario, so no condition on it can hold"
