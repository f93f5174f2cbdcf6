"""One run of a sweep (in a worker process, a Ray task or in process): its table row."""

from __future__ import annotations

import ctypes
import json
import os
import shutil
import signal
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from types import FrameType
from typing import Any

from testbed.api import run
from testbed.config.schema import Expectation
from testbed.errors import EXIT_TERMINATED, InputError
from testbed.metrics.expect import MetricError, evaluate_expectations, lookup
from testbed.studies.expand import RunSpec, Sweep
from testbed.studies.spec import metric_value, parse_metric

# --- one run (in a worker process, a Ray task or in process) -------------------------------------

_STOP_EVENT: Any = None
_TERMINATED = False


def init_worker(event: Any, log: str | None = None, parent: int | None = None) -> None:
    """Pool workers: Ctrl-C is the parent's to handle; SIGTERM or the parent's event stop the run.
    What a worker prints (native libraries included) goes to ``log`` rather than over the progress.
    A worker ends when the sweep process ``parent`` (pid) dies, however it dies (see :func:`die_with`)."""
    global _STOP_EVENT
    _STOP_EVENT = event
    if parent is not None:
        die_with(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if log is not None:
        fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        os.close(fd)

    def _term(signum: int, frame: FrameType | None) -> None:
        global _TERMINATED
        _TERMINATED = True

    signal.signal(signal.SIGTERM, _term)


_PR_SET_PDEATHSIG = 1


def die_with(parent: int) -> None:
    """End this process when ``parent`` does: the kernel's parent-death signal (for the process that
    forked this one: the forkserver, which exits with the sweep) and a thread that polls ``parent``
    (a sweep killed with SIGKILL cannot tell its workers; results could not reach it anyway)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # not Linux: the thread alone
        pass

    def watch() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() == 1 or not _alive(parent):
                os._exit(EXIT_TERMINATED)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def worker_should_stop() -> bool:
    return _TERMINATED or (_STOP_EVENT is not None and _STOP_EVENT.is_set())


def make_task(sweep: Sweep, run: RunSpec, out_dir: Path, record: bool) -> dict[str, Any]:
    return {
        "index": run.index,
        "base": str(sweep.base.resolve()),
        "base_text": sweep.base_text,
        "overrides": list(run.overrides),
        "out": str((out_dir / "runs" / str(run.index)).resolve()),
        "sweep_out": str(out_dir.resolve()),
        "record": record,
        "metrics": sweep.metrics,
        "success": [c.model_dump(mode="json", exclude_none=True) for c in sweep.spec.conditions],
        "return_summary": False,
    }


def execute(task: dict[str, Any], should_stop: Callable[[], bool] | None = None) -> dict[str, Any]:
    """Run one task; never raises for a run's own failure: the row carries the status."""
    start = time.perf_counter()
    row: dict[str, Any] = {"index": task["index"]}
    summary: dict[str, Any] | None = None
    message = None
    base, tmp = task["base"], None
    out = task["out"]
    if not Path(base).is_file() or not Path(task["sweep_out"]).is_dir():  # a Ray node without the driver's files
        tmp = tempfile.mkdtemp(prefix="testbed-sweep-")
        if not Path(base).is_file():
            base = str(Path(tmp) / Path(base).name)
            Path(base).write_text(task["base_text"], encoding="utf-8")
        if not Path(task["sweep_out"]).is_dir():
            out = str(Path(tmp) / "run")
    try:
        outcome = run(base, overrides=task["overrides"], out=out, force=True, record=task["record"],
                      keep_samples=False, should_stop=should_stop or worker_should_stop)
        summary = outcome.summary
        status = summary["status"]
        if "failure" in summary:
            f = summary["failure"]
            message = f"t = {f['time']:.6g} s: {f['reason']}"
    except InputError as exc:
        status, message = "invalid", str(exc)
    except Exception as exc:
        status, message = "failed", f"{type(exc).__name__}: {exc}"
        try:
            Path(out).mkdir(parents=True, exist_ok=True)
            (Path(out) / "error.txt").write_text(traceback.format_exc(), encoding="utf-8")
        except OSError:
            pass
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    row["status"] = status
    row["passed"] = bool(summary["passed"]) if summary is not None else False
    row["success"] = _success(summary, task["success"])
    row["wall_s"] = time.perf_counter() - start
    row["message"] = message
    for m in task["metrics"]:
        row[m] = None if summary is None else cell(metric_value(summary, m))
        if summary is not None and status == "completed" and row[m] is None:
            try:
                lookup(summary, parse_metric(m)[1])
            except MetricError as exc:  # a vehicle plant's own blocks are known only after the run
                row["message"] = (row["message"] + "; " if row["message"] else "") + f"metric {m}: {exc}"
    return {"row": row, "summary": summary if task.get("return_summary") else None}


def _success(summary: dict[str, Any] | None, conditions: list[dict[str, Any]]) -> bool:
    if summary is None:
        return False
    if not conditions:
        return bool(summary["passed"])
    results = evaluate_expectations(summary, [Expectation.model_validate(c) for c in conditions])
    status_named = any(c["metric"] == "status" for c in conditions)
    return (status_named or summary["status"] == "completed") and all(r["passed"] for r in results)


def cell(value: Any) -> Any:
    """Table cells are scalars: lists and blocks are JSON-encoded."""
    if isinstance(value, list | dict):
        return json.dumps(value, separators=(",", ":"))
    return value
