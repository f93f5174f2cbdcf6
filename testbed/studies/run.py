"""Running a sweep: validate every run, prepare the directory, run the pending ones, tabulate."""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from testbed.errors import InputError
from testbed.files import write_atomic
from testbed.studies.engines import import_ray, pool_engine, ray_engine, serial_engine
from testbed.studies.execute import make_task
from testbed.studies.expand import Sweep, load_sweep
from testbed.studies.figure import make_figure
from testbed.studies.journal import claim_out, table_rows, write_results
from testbed.studies.spec import FINAL_STATUSES
from testbed.studies.validate import validate_runs

# --- running a sweep -----------------------------------------------------------------------------


@dataclass
class SweepOutcome:
    sweep: Sweep
    out_dir: Path
    rows: dict[int, dict[str, Any]]
    complete: bool
    ran: int  # runs executed by this call
    files: list[Path] = field(default_factory=list)
    figure: Path | None = None
    figure_message: str | None = None

    @property
    def table(self) -> list[dict[str, Any]]:
        return table_rows(self.sweep, self.rows)


Reporter = Callable[[dict[str, Any]], None]


def run_sweep(
    path: str | Path,
    *,
    out: str | None = None,
    engine: Literal["local", "ray"] = "local",
    address: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    force: bool = False,
    record: bool = False,
    should_stop: Callable[[], bool] | None = None,
    on_start: Callable[[Sweep, Path, int], None] | None = None,
    on_row: Reporter | None = None,
    figure: bool = True,
) -> SweepOutcome:
    """Validate, run (or continue) and tabulate a sweep; see the module docstring."""
    sweep = load_sweep(path)
    validate_runs(sweep)
    if engine == "ray":
        import_ray()
    elif engine != "local":
        raise InputError(f"unknown engine {engine!r}; expected local or ray", file="--engine")
    if address and engine != "ray":
        raise InputError("--address names a Ray cluster; use it with --engine ray", file="--address")
    if workers is not None and workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}", file="--workers")
    d, rows, lock = claim_out(sweep, out, resume=resume, force=force)
    try:
        outcome = _run_pending(sweep, d, rows, engine, address, workers, record, should_stop, on_start, on_row)
    finally:
        lock.finish()
        lock.release()
    if figure and rows:
        outcome.figure, outcome.figure_message = make_figure(sweep, outcome.table, d / "success.png")
    return outcome


def _run_pending(sweep: Sweep, d: Path, rows: dict[int, dict[str, Any]], engine: str, address: str | None,
                 workers: int | None, record: bool, should_stop: Callable[[], bool] | None,
                 on_start: Callable[[Sweep, Path, int], None] | None, on_row: Reporter | None) -> SweepOutcome:
    stop = should_stop or (lambda: False)
    pending = [r for r in sweep.runs if r.index not in rows]
    if on_start is not None:
        on_start(sweep, d, len(rows))
    tasks = [make_task(sweep, r, d, record) for r in pending]
    n_workers = workers or os.cpu_count() or 1
    if engine == "ray":
        stream = ray_engine(tasks, address, workers, stop)
    elif n_workers == 1 or len(tasks) <= 1:
        stream = serial_engine(tasks, stop)
    else:
        stream = pool_engine(tasks, min(n_workers, len(tasks)), stop, d / "workers.log")
    ran = 0
    last_write = 0.0
    journal = open(d / "rows.jsonl", "a", encoding="utf-8")
    try:
        for result in stream:
            row = result["row"]
            if row["status"] not in FINAL_STATUSES:
                continue  # interrupted: run again on --resume
            if result.get("summary") is not None:
                write_run_summary(d, row["index"], result["summary"])
            journal.write(json.dumps(row, allow_nan=False, default=str) + "\n")
            journal.flush()
            os.fsync(journal.fileno())
            rows[row["index"]] = row
            ran += 1
            if on_row is not None:
                on_row(row)
            now = time.monotonic()
            if now - last_write >= 1.0:
                write_results(sweep, d, rows, parquet=False)
                last_write = now
    finally:
        closer = getattr(stream, "close", None)
        if closer is not None:
            closer()
        journal.close()
        files = write_results(sweep, d, rows)
    return SweepOutcome(sweep, d, rows, complete=len(rows) == len(sweep.runs), ran=ran, files=files)


def write_run_summary(d: Path, index: int, summary: dict[str, Any]) -> None:

    p = d / "runs" / str(index) / "summary.json"
    if not p.is_file():
        write_atomic(p, json.dumps(summary, indent=2, allow_nan=False) + "\n")
