"""One run from a scenario file to DIR/summary.json (and the recording): the library entry point."""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from testbed.build import Built, build
from testbed.errors import InputError
from testbed.files import write_atomic
from testbed.loop import IdealPlant, LoopResult, Observer, Plant, run_loop
from testbed.metrics import evaluate_expectations, state_block, to_jsonable
from testbed.scenario import Scenario, load_scenario, resolved_dict

REPO_ROOT = Path(__file__).resolve().parents[1]
SCENARIO_DIR = REPO_ROOT / "scenarios"


def find_scenario(ref: str) -> Path:
    """A path to a YAML file, or the name of a shipped scenario (``paper/tetra-motion``)."""
    p = Path(ref)
    if p.is_file():
        return p
    for candidate in (SCENARIO_DIR / ref, SCENARIO_DIR / f"{ref}.yaml", SCENARIO_DIR / f"{ref}.yml"):
        if candidate.is_file():
            return candidate
    matches = sorted(SCENARIO_DIR.rglob(f"{Path(ref).name}.yaml")) if SCENARIO_DIR.is_dir() else []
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


def output_dir(name: str, out: str | None, force: bool) -> Path:
    """``--out`` as given (an existing run there needs ``force``), else a fresh runs/<name>[-k]."""
    if out is not None:
        d = Path(out)
        if d.exists() and any(d.iterdir()) and not force:
            raise InputError("the output directory already holds files; pass --force to overwrite them", file=str(d))
        return d
    base = Path("runs") / name
    d, k = base, 1
    while d.exists() and any(d.iterdir()):
        k += 1
        d = base.with_name(f"{name}-{k}")
    return d


@dataclass
class RunOutcome:
    summary: dict[str, Any]
    out_dir: Path
    result: LoopResult


def make_plant(built: Built) -> Plant:
    scn = built.scenario
    if scn.plant in ("ideal", None):
        try:
            return IdealPlant(built.law, built.p0, built.v0, scn.sim.dt, scn.sim.integrator, scn.sim.duration,
                              scn.sim.rtol, scn.sim.atol, scn.sim.backend)
        except ValueError as exc:
            raise InputError(str(exc), file=built.file, field="sim.backend") from None
    from testbed.vehicles import make_vehicle_plant

    return make_vehicle_plant(built)


def default_record_every(scn: Scenario) -> int:
    """``record.every``, or about 2000 samples per run; on vehicles at most one per guidance tick
    (nothing the guidance commands changes faster), on a whole number of guidance periods."""
    if scn.record.every:
        return scn.record.every
    steps = max(1, round(scn.sim.duration / scn.sim.dt))
    every = max(1, steps // 2000)
    if scn.plant != "ideal":
        from testbed.vehicles import rates

        _, k_guid = rates(scn, "<scenario>")  # checked when the scenario was built
        every = max(k_guid, every // k_guid * k_guid)
    return every


def summarise(built: Built, plant: Plant, result: LoopResult, file: str) -> dict[str, Any]:
    scn = built.scenario
    formation = built.formation
    p, v, s = plant.state()
    law = built.law
    final = state_block(formation, result.time, p, v, law.mu_hat(s), result.times, result.max_abs_e)
    final["max_error_norm"] = result.max_error_norm
    bound = built.analysis.get("estimator_bound")
    final["within_estimator_bound"] = None if bound is None else bool(result.max_error_norm <= bound * (1 + 1e-9))
    if result.checkpoint is not None and result.checkpoint[0] < result.time:
        t0, speeds0, e0 = result.checkpoint
        speeds = np.linalg.norm(v, axis=1)
        e_now = np.asarray(final["squared_errors"], dtype=float)
        final["steady"] = {
            "since": t0,
            "speed_change": float(np.abs(speeds - speeds0).max(initial=0.0)),
            "squared_error_change": float(np.abs(e_now - e0).max(initial=0.0)),
        }
    wall = max(result.wall_s, 1e-9)
    summary: dict[str, Any] = {
        "name": scn.name,
        "description": scn.description,
        "scenario_file": file,
        "law": scn.guidance.law,
        "plant": plant_label(scn.plant),
        "dimension": scn.dimension,
        "agents": formation.n,
        "edges": [[t + 1, h + 1] for t, h in formation.graph.edges],
        "edge_names": formation.graph.edge_names(),
        "seed": scn.initial.seed,
        "status": result.status,
        "steps": result.steps,
        "samples": result.samples,
        "timing": {"wall_s": result.wall_s, "realtime_factor": result.time / wall},
        "final": final,
        "analysis": to_jsonable(built.analysis),
    }
    if result.failure is not None:
        f = result.failure
        summary["failure"] = {"time": f.time, "agent": f.agent, "reason": f.reason}
    summary.update(to_jsonable(plant.summary()))
    summary["expect"] = evaluate_expectations(summary, list(scn.expect))
    # A scenario may expect its own failure (e.g. a printed sign that diverges): an expectation on
    # ``status`` then replaces the requirement that the run completes.
    status_expected = any(e["metric"] == "status" for e in summary["expect"])
    completed = status_expected or result.status == "completed"
    summary["passed"] = completed and all(e["passed"] for e in summary["expect"])
    return summary


def plant_label(plant: Any) -> str:
    """"ideal", the vehicle name, or "mixed:a+b" for a fleet of several vehicles."""
    if isinstance(plant, list):
        kinds = sorted({p.vehicle for p in plant})
        return kinds[0] if len(kinds) == 1 else "mixed:" + "+".join(kinds)
    return str(getattr(plant, "vehicle", plant))


ObserverFactory = Callable[[Built, Plant, Path], Sequence[Observer]]


def run_scenario(
    ref: str,
    *,
    overrides: Iterable[str] = (),
    out: str | None = None,
    force: bool = False,
    record: bool = True,
    progress: Callable[[float, int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    extra_observers: ObserverFactory | None = None,
) -> RunOutcome:
    """Load, build, run and write ``summary.json`` (and ``recording.rrd`` unless ``record`` is off)."""
    path = find_scenario(ref)
    scn, _ = load_scenario(path, overrides)
    built = build(scn, str(path))
    out_dir = output_dir(scn.name, out, force)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_atomic(out_dir / "scenario.yaml", yaml.safe_dump(resolved_dict(scn), sort_keys=False))
    plant = make_plant(built)
    observers: list[Observer] = []
    recorder = None
    if not record:  # an earlier run's recording must not pass for this one's
        (out_dir / "recording.rrd").unlink(missing_ok=True)
    if record:
        from testbed.record import Recorder

        recorder = Recorder(built, out_dir / "recording.rrd")
        observers.append(recorder)
    if extra_observers is not None:
        observers.extend(extra_observers(built, plant, out_dir))
    total = max(1, round(scn.sim.duration / scn.sim.dt))
    try:
        result = run_loop(
            plant, total, default_record_every(scn), observers=observers, max_speed=scn.sim.max_speed,
            progress=progress, should_stop=should_stop,
        )
        summary = summarise(built, plant, result, str(path))
        summary["recording"] = "recording.rrd" if record else None
    finally:
        if recorder is not None:
            recorder.close(locals().get("summary"))
    write_atomic(out_dir / "summary.json", json.dumps(summary, indent=2, allow_nan=False) + "\n")
    return RunOutcome(summary, out_dir, result)


def jsonable_array(a: np.ndarray) -> list[Any]:
    return to_jsonable(a)  # type: ignore[no-any-return]
