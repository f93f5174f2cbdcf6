"""Metrics of a run, the summary.json blocks and the evaluation of ``expect`` conditions."""

from __future__ import annotations

import difflib
import math
import re
from typing import Any

import numpy as np

from guidance.analysis import RigidMotion, rigid_body_fit
from guidance.graph import FloatArray, relative_positions
from guidance.laws import Formation

_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_\-]*)((?:\[-?\d+\])*)$")


def parse_metric_path(path: str) -> list[str | int]:
    """``final.speeds[3]`` -> ["final", "speeds", 3]; raises ValueError on bad syntax."""
    out: list[str | int] = []
    if not path or path.strip() != path:
        raise ValueError(f"metric {path!r} is not a dotted path such as final.speeds[3]")
    for part in path.split("."):
        m = _PART.match(part)
        if not m:
            raise ValueError(f"metric {path!r}: {part!r} is not a name with an optional index, such as speeds "
                             f"or speeds[3]")
        out.append(m.group(1))
        out.extend(int(i) for i in re.findall(r"\[(-?\d+)\]", m.group(2)))
    return out


class MetricError(LookupError):
    pass


def lookup(summary: dict[str, Any], path: str) -> Any:
    cur: Any = summary
    walked = ""
    for part in parse_metric_path(path):
        if isinstance(part, int):
            if not isinstance(cur, list):
                raise MetricError(f"{walked} is not a list, cannot index [{part}]")
            if not -len(cur) <= part < len(cur):
                raise MetricError(f"{walked}[{part}] is out of range (length {len(cur)})")
            cur = cur[part]
            walked += f"[{part}]"
        else:
            if not isinstance(cur, dict) or part not in cur:
                keys = sorted(cur) if isinstance(cur, dict) else []
                import difflib

                close = difflib.get_close_matches(part, keys, n=1)
                hint = f"; did you mean '{close[0]}'?" if close else (f"; available: {', '.join(keys)}" if keys else "")
                raise MetricError(f"'{part}' does not exist in {walked or 'the summary'}{hint}")
            cur = cur[part]
            walked += ("." if walked else "") + part
    return cur


def time_to_fraction(times: FloatArray, max_abs_e: FloatArray, fraction: float = 0.01) -> float | None:
    """First time after which max|e_k| stays below ``fraction`` of its initial value; None if never."""
    if times.size == 0:
        return None
    thresh = fraction * max_abs_e[0]
    above = np.flatnonzero(~(max_abs_e < thresh))
    if above.size == 0:
        return float(times[0])
    last = above[-1]
    if last + 1 >= times.size:
        return None
    return float(times[last + 1])


def _round(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return [_round(v) for v in x.tolist()] if x.ndim else _round(x.item())
    if isinstance(x, list | tuple):
        return [_round(v) for v in x]
    if isinstance(x, float | np.floating):
        f = float(x)
        return f if math.isfinite(f) else None
    if isinstance(x, np.integer):
        return int(x)
    return x


def state_block(
    formation: Formation,
    t: float,
    p: FloatArray,
    v: FloatArray,
    mu_hat: FloatArray | None,
    times: FloatArray | None = None,
    max_abs_e: FloatArray | None = None,
) -> dict[str, Any]:
    """The ``final`` (or ``ideal``) block of summary.json at one instant."""
    g = formation.graph
    z = relative_positions(p, g)
    dist = np.sqrt(np.einsum("ij,ij->i", z, z))
    sq_err = dist**2 - formation.d2_head
    d_err = dist - formation.d_head
    speeds = np.linalg.norm(v, axis=1)
    try:
        fit = rigid_body_fit(p, v)
    except np.linalg.LinAlgError:  # a run that overflowed (inf/NaN states): the summary says null, not crash
        nan = np.full(p.shape[1], np.nan)
        fit = RigidMotion(nan, nan if p.shape[1] == 3 else np.asarray(np.nan), float("nan"))
    mu = formation.mismatch
    block: dict[str, Any] = {
        "time": t,
        "positions": p,
        "velocities": v,
        "speeds": speeds,
        "max_speed": float(speeds.max(initial=0.0)),
        "distances": dist,
        "distance_errors": d_err,
        "squared_errors": sq_err,
        "max_abs_distance_error": float(np.abs(d_err).max(initial=0.0)),
        "max_abs_squared_error": float(np.abs(sq_err).max(initial=0.0)),
        "mu": mu,
        "mu_hat": mu_hat,
        "mu_hat_error": None if mu_hat is None else float(np.abs(mu_hat - mu).max(initial=0.0)),
        # relative to the largest mismatch, so that a mismatch near zero does not blow it up
        "mu_hat_relative_error": None if mu_hat is None or not np.any(mu) else
        float(np.abs(mu_hat - mu).max(initial=0.0) / np.abs(mu).max()),
        "centroid_velocity": fit.centroid_velocity,
        "angular_velocity": fit.angular_velocity,
        "centroid_speed": float(np.linalg.norm(fit.centroid_velocity)),
        "angular_speed": float(np.linalg.norm(fit.angular_velocity)),
        "rigid_motion_residual": fit.residual,
        "time_to_1pct": None if times is None or max_abs_e is None else time_to_fraction(times, max_abs_e),
    }
    return {k: _round(val) for k, val in block.items()}


def evaluate_expectations(summary: dict[str, Any], expectations: list[Any]) -> list[dict[str, Any]]:
    """Each expectation with its value and whether it passed; a missing metric fails with why."""
    out = []
    for exp in expectations:
        item: dict[str, Any] = {"metric": exp.metric}
        for key in ("below", "above", "near", "tol", "equals"):
            val = getattr(exp, key)
            if val is not None:
                item[key] = val
        try:
            value = lookup(summary, exp.metric)
        except MetricError as exc:
            item.update(value=None, passed=False, error=str(exc))
            out.append(item)
            continue
        item["value"] = value
        item["passed"] = _check(value, exp)
        if not item["passed"] and isinstance(value, list | dict):
            item["error"] = "the metric is not a single value; index it, e.g. final.speeds[0]"
        out.append(item)
    return out


def _check(value: Any, exp: Any) -> bool:
    if exp.equals is not None:
        return bool(value == exp.equals)
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    x = float(value)
    if not math.isfinite(x):
        return False
    ok = True
    if exp.below is not None:
        ok &= x < exp.below
    if exp.above is not None:
        ok &= x > exp.above
    if exp.near is not None:
        ok &= abs(x - exp.near) <= exp.tol
    return ok


def to_jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: to_jsonable(v) for k, v in x.items()}
    return _round(x)


# --- checking expect metrics before a run ---------------------------------------------------------
#
# A run writes summary.json from state_block (final), the analysis computed at build time and a few
# scalars. ``summary_skeleton`` builds the same structure from the initial state, so that every
# ``expect`` path can be checked (names, indices, what is null for this law) before simulating.


class _Free:
    """A block whose contents are known only after the run (a vehicle plant's own blocks)."""


class _Later:
    """A key that exists in summary.json but is computed from the expectations themselves."""


FREE = _Free()
LATER = _Later()
DYNAMIC_NULL = ("time_to_1pct",)  # may be null or a number, known only after the run

_ESTIMATOR_LAWS = ("estimator-velocity", "estimator-gain")
_AGENT_LISTS = frozenset({"positions", "velocities", "speeds", "predicted_speeds"})
_EDGE_LISTS = frozenset({"distances", "distance_errors", "squared_errors", "mu", "mu_hat", "mu_tilde", "edges",
                         "edge_names"})
# Why a key is null (or absent) for some scenarios: (laws for which it has a value, explanation).
_NULL_UNLESS: dict[str, tuple[tuple[str, ...], str]] = {
    "mu_hat": (_ESTIMATOR_LAWS, "only the estimator laws estimate mu"),
    "mu_hat_error": (_ESTIMATOR_LAWS, "only the estimator laws estimate mu"),
    "mu_hat_relative_error": (_ESTIMATOR_LAWS, "only the estimator laws estimate mu (and it needs a nonzero "
                                               "formation.mismatch)"),
    "within_estimator_bound": (("estimator-velocity",), "the bound of Theorem est is for estimator-velocity"),
    "estimator_bound": (("estimator-velocity",), "the bound of Theorem est is for estimator-velocity"),
    "assumption1": (("estimator-gain",), "Assumption 1 is checked for estimator-gain"),
    "predicted_speeds": (("motion", "first-order-motion"), "speeds are predicted for the motion laws"),
    "predicted_motion": (("motion", "first-order-motion"), "motion is predicted for the motion laws"),
    "acceleration_term_exact": (("motion",), "it describes the second-order motion law"),
}


def summary_skeleton(built: Any, plant_blocks: dict[str, Any] | None = None) -> dict[str, Any]:
    """The structure summary.json will have for ``built`` (a testbed.build.Built), with its values
    at the initial state; ``plant_blocks`` are the plant's own blocks (None: unknown, any name goes)."""
    scn, formation, law = built.scenario, built.formation, built.law
    final = state_block(formation, 0.0, built.p0, built.v0, law.mu_hat(law.initial_state()), None, None)
    final["max_error_norm"] = 0.0
    final["within_estimator_bound"] = None if built.analysis.get("estimator_bound") is None else True
    final["steady"] = {"since": 0.0, "speed_change": 0.0, "squared_error_change": 0.0}
    skeleton: dict[str, Any] = {
        "name": scn.name, "description": scn.description, "scenario_file": built.file, "law": scn.guidance.law,
        "plant": "ideal", "dimension": scn.dimension, "agents": formation.n,
        "edges": [[t + 1, h + 1] for t, h in formation.graph.edges], "edge_names": formation.graph.edge_names(),
        "seed": scn.initial.seed, "status": "completed", "steps": 0, "samples": 0,
        "timing": {"wall_s": 0.0, "realtime_factor": 0.0},
        "final": final,
        "analysis": to_jsonable(built.analysis),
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
    return {"integrator": "rk4", "backend": "numpy", "solver_steps": 0}


def check_metric(skeleton: dict[str, Any], path: str, condition: str, law: str) -> str | None:
    """Why ``path`` cannot be evaluated with ``condition`` (below/above/near/equals), or None if it can."""
    try:
        parts = parse_metric_path(path)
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
            if part in _NULL_UNLESS and law not in _NULL_UNLESS[part][0]:
                laws = " or ".join(_NULL_UNLESS[part][0])
                return f"{_join(walked, part)} is only in the summary for law {laws} ({_NULL_UNLESS[part][1]})"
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
    why = _NULL_UNLESS.get(leaf)
    if why is not None and law not in why[0]:
        return f"{walked} is null for law {law}: {why[1]}"
    if leaf == "mu_hat_relative_error":
        return f"{walked} is null for this scenario: formation.mismatch is zero, so there is no relative error"
    return f"{walked} is null for this scenario, so no condition on it can hold"
