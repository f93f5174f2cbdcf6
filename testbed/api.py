"""The Python API: :func:`load` a scenario, :func:`run` it. The command line and the sweeps call these.

>>> import testbed
>>> result = testbed.run("paper/tetra-motion", overrides={"sim.duration": 5.0})   # no files written
>>> result.summary["final"]["speeds"]                                             # summary.json's contents
>>> result.samples.positions.shape                                               # (K, n, m)
>>> scn = testbed.load("paper/tetra-motion"); scn.guidance.c1 = 2.0; testbed.run(scn, out="runs/x")
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from testbed.assemble.build import build
from testbed.assemble.built import Built
from testbed.config.catalog import find_scenario
from testbed.config.load import Overrides, apply_overrides, load_scenario, resolved_dict, validate
from testbed.config.schema import Scenario
from testbed.config.timing import record_every, total_steps
from testbed.files import write_atomic
from testbed.loop import LoopResult, Observer, run_loop
from testbed.output.recording.writer import Recorder
from testbed.output.rundir import output_dir
from testbed.output.samples import SampleCollector, Samples
from testbed.output.summary import summarise, write_summary
from testbed.plants.base import Plant
from testbed.plants.make import make_plant

ScenarioSource = str | Path | Scenario | Mapping[str, Any]
ObserverFactory = Callable[[Built, Plant, Path | None], Sequence[Observer]]


@dataclass(frozen=True)
class RunResult:
    """What a run gives: ``summary`` (exactly summary.json's contents), ``samples`` (the recorded
    samples as arrays; None when not kept), ``out_dir`` (None when no files were written), the
    validated ``scenario`` and the assembled run (``built``)."""

    summary: dict[str, Any]
    samples: Samples | None
    out_dir: Path | None
    scenario: Scenario
    built: Built
    loop: LoopResult

    @property
    def passed(self) -> bool:
        return bool(self.summary["passed"])

    @property
    def status(self) -> str:
        return str(self.summary["status"])


def plant_of(built: Built) -> Plant:
    """The plant of an assembled run (ideal integrators or its vehicle fleet)."""
    return make_plant(built.scenario, built.law, built.p0, built.v0, built.fleet, built.rng, built.links)


def load(source: ScenarioSource, overrides: Overrides = ()) -> Scenario:
    """The validated scenario: a YAML path, a shipped name (``paper/tetra-motion``), plain data, or a
    Scenario (validated again with ``overrides``). Raises :class:`testbed.InputError` naming the
    file, field and line of each problem. Edit the result in Python (assignments are validated)."""
    scn, _ = _load(source, overrides)
    return scn


def _load(source: ScenarioSource, overrides: Overrides) -> tuple[Scenario, str]:
    if isinstance(source, Scenario):
        return validate(apply_overrides(source.model_dump(mode="json"), overrides), "<scenario>"), "<scenario>"
    if isinstance(source, Mapping):
        return validate(dict(source), "<scenario>", None, overrides), "<scenario>"
    path = find_scenario(str(source))
    scn, _ = load_scenario(path, overrides)
    return scn, str(path)


def run(
    scenario: ScenarioSource,
    *,
    overrides: Overrides = (),
    out: str | Path | None = None,
    record: bool | None = None,
    force: bool = False,
    keep_samples: bool = True,
    progress: Callable[[float, int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    observers: ObserverFactory | None = None,
) -> RunResult:
    """Run a scenario (see :func:`load` for ``scenario`` and ``overrides``).

    out: a directory for summary.json, scenario.yaml and (``record``, default True when ``out``
    is given) recording.rrd, the files the command line writes; an existing one that holds files
    needs ``force``. Without ``out`` nothing is written. keep_samples: keep the recorded samples
    in memory (``result.samples``). progress(t, step) is called at each sample; should_stop() is
    polled at each sample (the run then ends as "interrupted", with its summary and recording).
    """
    scn, file = _load(scenario, overrides)
    built = build(scn, file)
    record = out is not None if record is None else record
    if record and out is None:
        raise ValueError("record=True needs out (the directory that holds recording.rrd)")
    out_dir = None if out is None else output_dir(scn.name, out, force)
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        write_atomic(out_dir / "scenario.yaml", yaml.safe_dump(resolved_dict(scn), sort_keys=False))
        if not record:  # an earlier run's recording must not pass for this one's
            (out_dir / "recording.rrd").unlink(missing_ok=True)
    plant = plant_of(built)
    collector = SampleCollector(built.formation.d_head, built.formation.graph.edge_names(),
                                built.law.order == 2) if keep_samples else None
    recorder = Recorder(built, out_dir / "recording.rrd") if record and out_dir is not None else None
    extra: list[Observer] = [o for o in (recorder, collector) if o is not None]
    if observers is not None:
        extra.extend(observers(built, plant, out_dir))
    summary: dict[str, Any] | None = None
    try:
        result = run_loop(plant, total_steps(scn), record_every(scn), observers=extra, max_speed=scn.sim.max_speed,
                          progress=progress, should_stop=should_stop)
        summary = summarise(built, plant, result, file)
        summary["recording"] = "recording.rrd" if recorder is not None else None
    finally:
        if recorder is not None:
            recorder.close(summary)
    if out_dir is not None:
        write_summary(out_dir / "summary.json", summary)
    return RunResult(summary, collector.samples() if collector is not None else None, out_dir, scn, built, result)
