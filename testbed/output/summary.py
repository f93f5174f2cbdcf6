"""summary.json: the run's final state, its analysis, the plant's blocks and the expectations."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from testbed.assemble.built import Built
from testbed.config.schema import Scenario
from testbed.files import write_atomic
from testbed.loop import LoopResult
from testbed.metrics.expect import evaluate_expectations
from testbed.metrics.shape import twin_gaps
from testbed.metrics.state import state_block, to_jsonable
from testbed.plants.base import Plant


def plant_label(scn: Scenario) -> str:
    """"ideal", the vehicle name, or "mixed:a+b" for a fleet of several vehicles."""
    if not scn.groups:
        return "ideal"
    kinds = sorted({g.vehicle for g in scn.groups})
    return kinds[0] if len(kinds) == 1 else "mixed:" + "+".join(kinds)


def summarise(built: Built, plant: Plant, result: LoopResult, file: str, *, compile_s: float = 0.0,
              setup_s: float | None = None, setup_compile_s: float = 0.0) -> dict[str, Any]:
    """The contents of summary.json (see README: summary.json). compile_s: the part of the loop's
    wall time spent compiling (numba), left out of the real-time factor; setup_s: loading and
    assembly before the loop, of which setup_compile_s compiling (s)."""
    scn = built.scenario
    formation = built.formation
    p, v, s = plant.state()
    law = built.law
    final = state_block(formation, result.time, p, v, law.mu_hat(s), plant.trace.time_to_fraction(plant.dt))
    final["max_error_norm"] = plant.trace.max_error_norm
    bound = built.analysis.get("estimator_bound")
    final["within_estimator_bound"] = None if bound is None else bool(final["max_error_norm"] <= bound * (1 + 1e-9))
    c = result.checkpoint
    if c is not None and c.time < result.time:
        speeds = np.linalg.norm(v, axis=1)
        e_now = np.asarray(final["squared_errors"], dtype=float)
        final["steady"] = {
            "since": c.time,
            "speed_change": float(np.abs(speeds - c.speeds).max(initial=0.0)),
            "squared_error_change": float(np.abs(e_now - c.squared_errors).max(initial=0.0)),
        }
    compile_s = min(max(compile_s, 0.0), result.wall_s)
    wall = max(result.wall_s - compile_s, 1e-9)
    summary: dict[str, Any] = {
        "name": scn.name,
        "description": scn.description,
        "scenario_file": file,
        "law": scn.guidance.law,
        "plant": plant_label(scn),
        "dimension": scn.dimension,
        "agents": formation.n,
        "edges": [[t + 1, h + 1] for t, h in formation.graph.edges],
        "edge_names": formation.graph.edge_names(),
        "seed": scn.initial.seed,
        "status": result.status,
        "steps": result.steps,
        "samples": result.samples,
        "timing": {"wall_s": result.wall_s, "compile_s": compile_s, "setup_s": setup_s,
                   "setup_compile_s": setup_compile_s, "realtime_factor": result.time / wall},
        "final": final,
        "analysis": to_jsonable(built.analysis),
    }
    if result.failure is not None:
        f = result.failure
        summary["failure"] = {"time": f.time, "agent": f.agent, "reason": f.reason}
    summary.update(to_jsonable(plant.summary()))
    if isinstance(summary.get("ideal"), dict) and isinstance(summary.get("tracking"), dict):
        twin = np.asarray(summary["ideal"]["positions"], dtype=np.float64)  # None (non-finite) -> NaN
        summary["tracking"].update(twin_gaps(np.asarray(p, dtype=np.float64), twin))
    summary["expect"] = evaluate_expectations(summary, list(scn.expect))
    # A scenario may expect its own failure (e.g. a printed sign that diverges): an expectation on
    # ``status`` then replaces the requirement that the run completes.
    status_expected = any(e["metric"] == "status" for e in summary["expect"])
    completed = status_expected or result.status == "completed"
    summary["passed"] = completed and all(e["passed"] for e in summary["expect"])
    return summary


def write_summary(path: Path, summary: dict[str, Any]) -> None:
    """summary.json, atomically (a reader sees the old file or the new one)."""
    write_atomic(path, json.dumps(summary, indent=2, allow_nan=False) + "\n")
