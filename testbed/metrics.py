"""Metrics of a run, the summary.json blocks and the evaluation of ``expect`` conditions."""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np

from guidance.analysis import rigid_body_fit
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
            raise ValueError(f"metric {path!r}: {part!r} is not a name with optional [index]")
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
    fit = rigid_body_fit(p, v)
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
