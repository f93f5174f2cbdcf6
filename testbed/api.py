"""The Python API: :func:`load` a scenario, :func:`run` it. The command line and the sweeps call these.

>>> import testbed
>>> result = testbed.run("paper/tetra-motion", overrides={"sim.duration": 5.0})   # no files written
>>> result.summary["final"]["speeds"]                                             # summary.json's contents
>>> result.samples.positions.shape                                               # (K, n, m)
>>> scn = testbed.load("paper/tetra-motion"); scn.guidance.c1 = 2.0; testbed.run(scn, out="runs/x")
>>> testbed.compare(["runs/a", "runs/b"], out="runs/a-vs-b").values("final.time_to_1pct")  # [s, s]
"""

from __future__ import annotations

import time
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
from testbed.errors import InputError, RunError
from testbed.files import write_atomic
from testbed.loop import LoopResult, Observer, run_loop
from testbed.metrics.compile_time import compile_clock
from testbed.output.compare import Comparison, compare_runs
from testbed.output.recording.writer import Recorder
from testbed.output.rundir import directory_error, output_dir, take_directory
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


def _start_files(out_dir: Path, scn: Scenario, record: bool) -> None:
    """Remove what an earlier run left that must not pass for this one's, then write scenario.yaml."""
    try:
        (out_dir / "summary.json").unlink(missing_ok=True)
        if not record:
            (out_dir / "recording.rrd").unlink(missing_ok=True)
        write_atomic(out_dir / "scenario.yaml", yaml.safe_dump(resolved_dict(scn), sort_keys=False))
    except OSError as exc:
        raise directory_error(exc, out_dir) from None


def summary_reserve(built: Built) -> int:
    """Bytes held back on disk for summary.json (generous: about 1 kB per agent and edge)."""
    return 65536 + 1024 * (built.formation.n + built.formation.graph.num_edges)


def finish_summary(out_dir: Path, summary: dict[str, Any]) -> None:
    """summary.json; RunError (exit 3) naming the file when it cannot be written."""
    try:
        write_summary(out_dir / "summary.json", summary)
    except OSError as exc:
        raise RunError(f"{out_dir / 'summary.json'}: cannot write the summary: {exc.strerror or exc}") from None


def mark_failed(summary: dict[str, Any], time: float, reason: str) -> None:
    """The run could not write its results (a full disk): status "failed", the reason kept."""
    summary["status"] = "failed"
    summary["passed"] = False
    if "failure" in summary:  # diverged first: keep why, and add what the disk did
        summary["failure"]["write_error"] = reason
    else:
        summary["failure"] = {"time": time, "agent": None, "reason": reason}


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
    live: str | None = None,
) -> RunResult:
    """Run a scenario (see :func:`load` for ``scenario`` and ``overrides``).

    out: a directory for summary.json, scenario.yaml and (``record``, default True when ``out``
    is given) recording.rrd, the files the command line writes; an existing one that holds files
    needs ``force``. Without ``out`` nothing is written. keep_samples: keep the recorded samples
    in memory (``result.samples``). progress(t, step) is called at each sample; should_stop() is
    polled at each sample (the run then ends as "interrupted", with its summary and recording).
    live: a Rerun viewer's gRPC URL that the recording also streams to while the run goes.
    """
    started = time.perf_counter()
    scn, file = _load(scenario, overrides)
    with compile_clock() as setup_compiling:
        built = build(scn, file)
    record = out is not None if record is None else record
    if record and out is None:
        raise ValueError("record=True needs out (the directory that holds recording.rrd)")
    if live is not None and not record:
        raise InputError("a live view streams the recording: it needs one (drop --no-record, or give out)",
                         field="live")
    out_dir = None if out is None else output_dir(scn.name, out, force)
    lock = None if out_dir is None else take_directory(out_dir, "run", reserve=summary_reserve(built))
    try:
        if out_dir is not None:
            _start_files(out_dir, scn, record)
        with compile_clock() as plant_compiling:
            plant = plant_of(built)
        collector = SampleCollector(built.formation.d_head, built.formation.graph.edge_names(),
                                    built.law.order == 2) if keep_samples else None
        recorder = Recorder(built, out_dir / "recording.rrd", live=live) if record and out_dir is not None else None
        extra: list[Observer] = [o for o in (recorder, collector) if o is not None]
        if observers is not None:
            extra.extend(observers(built, plant, out_dir))
        summary: dict[str, Any] = {}  # empty until the loop returned
        setup_s = time.perf_counter() - started
        try:
            with compile_clock() as compiling:
                result = run_loop(plant, total_steps(scn), record_every(scn), observers=extra,
                                  max_speed=scn.sim.max_speed, progress=progress, should_stop=should_stop)
            summary = summarise(built, plant, result, file, compile_s=compiling.seconds, setup_s=setup_s,
                                setup_compile_s=setup_compiling.seconds + plant_compiling.seconds)
            summary["recording"] = "recording.rrd" if recorder is not None else None
        finally:
            problem = recorder.close(summary or None) if recorder is not None else None
        if problem is not None:
            mark_failed(summary, result.time, problem)
        if out_dir is not None and lock is not None:
            lock.release_reserve()
            finish_summary(out_dir, summary)
            lock.finish()
    finally:
        if lock is not None:
            lock.release()
    return RunResult(summary, collector.samples() if collector is not None else None, out_dir, scn, built, result)


def compare(runs: Sequence[str | Path | RunResult], *, out: str | Path | None = None, figures: bool = True,
            fmt: str = "png") -> Comparison:
    """Compare run directories (or :class:`RunResult` that wrote one): ``result.rows`` holds one
    row per key metric (``values`` per run, ``best``), ``result.values("final.time_to_1pct")``
    one metric; with ``out``, overlaid figures (errors, speeds, gap to the twin) are written there
    (``result.figures``). A directory without summary.json raises InputError naming it."""
    if isinstance(runs, str | Path):
        raise TypeError("compare takes a list of run directories, e.g. compare(['runs/a', 'runs/b'])")
    refs: list[str | Path] = []
    for d in runs:
        if isinstance(d, RunResult):
            if d.out_dir is None:
                raise InputError("this run wrote no files (run it with out=DIR to compare it)")
            refs.append(d.out_dir)
        else:
            refs.append(d)
    return compare_runs(refs, out=out, figures=figures, fmt=fmt)
