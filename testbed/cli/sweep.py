"""``testbed sweep SWEEP.yaml``: a study over many runs (see docs/sweeps.md)."""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.text import Text

from testbed.errors import EXIT_INTERRUPTED, EXIT_INVALID_INPUT, EXIT_OK, EXIT_TERMINATED, InputError, InputErrors
from testbed.signals import StopOnSignal
from testbed.studies.execute import cell
from testbed.studies.expand import Sweep, describe_params, load_sweep
from testbed.studies.journal import csv_text
from testbed.studies.run import run_sweep
from testbed.studies.table import print_table
from testbed.studies.validate import validate_runs

# --- the command line ----------------------------------------------------------------------------




def cmd_sweep(args: argparse.Namespace) -> int:
    err = Console(stderr=True, highlight=False)
    try:
        return _cmd_sweep(args, err)
    except InputError as exc:  # printed without markup: messages hold [ ... ] and extras such as [ray]
        for e in exc.errors if isinstance(exc, InputErrors) else [exc]:
            err.print(Text.assemble(("error", "bold red"), f": {e}"), soft_wrap=True)
        return EXIT_INVALID_INPUT


def _cmd_sweep(args: argparse.Namespace, err: Any) -> int:
    out = Console(highlight=False, width=None if sys.stdout.isatty() else 160)
    if args.dry_run:
        sweep = load_sweep(args.sweep)
        validate_runs(sweep)
        print(csv_text(["index", *sweep.params, "overrides"],
                        [{"index": r.index, **{k: cell(v) for k, v in r.params.items()},
                          "overrides": " ".join(r.overrides)} for r in sweep.runs]), end="")
        err.print(f"{len(sweep.runs)} runs of {sweep.base}, all valid")
        return EXIT_OK
    progress: Any = None
    task_id: Any = None
    failures = 0
    current: list[Sweep] = []
    tty = sys.stderr.isatty() and not args.quiet

    def on_start(sweep: Sweep, d: Path, done: int) -> None:
        nonlocal progress, task_id
        stop.immediate = False  # from here on a signal stops the runs and keeps their rows
        current.append(sweep)
        if not args.quiet:
            resumed = f", {done} done before" if done else ""
            err.print(f"sweep [bold]{sweep.name}[/]: {len(sweep.runs)} runs of {sweep.base}{resumed} -> {d}")
        if tty:
            progress = Progress(TextColumn("[bold]runs"), BarColumn(), MofNCompleteColumn(),
                                TextColumn("{task.fields[failures]}"), TimeRemainingColumn(), console=err,
                                transient=True)
            task_id = progress.add_task("runs", total=len(sweep.runs), completed=done, failures="")
            progress.start()

    def on_row(row: dict[str, Any]) -> None:
        nonlocal failures
        if row["status"] != "completed":
            failures += 1
        if progress is not None:
            progress.update(task_id, advance=1, failures=f"[red]{failures} not completed[/]" if failures else "")
        elif not args.quiet:
            mark = "ok" if row["success"] else "--"
            extra = f": {row['message']}" if row["message"] else ""
            wall = "" if row["wall_s"] is None else f" {row['wall_s']:.2f} s"
            params = describe_params(current[0].runs[row["index"]].params)
            err.print(f"{mark} run {row['index']} ({params}) {row['status']}{wall}{extra}", markup=False,
                      soft_wrap=True)

    stop = StopOnSignal(immediate=True)  # reading and validating the sweep: Ctrl-C stops at once
    with stop:
        try:
            outcome = run_sweep(args.sweep, out=args.out, engine=args.engine, address=args.address,
                                workers=args.workers, resume=args.resume, force=args.force, record=args.record,
                                should_stop=stop, on_start=on_start, on_row=on_row)
        finally:
            if progress is not None:
                progress.stop()
    if args.quiet:
        print(outcome.out_dir)
    else:
        if outcome.rows:
            print_table(outcome, out)
        files = ", ".join(p.name for p in outcome.files)
        out.print(f"results: [bold]{outcome.out_dir}[/] ({files}" +
                  (f", {outcome.figure.name})" if outcome.figure else ")"))
        if outcome.figure_message:
            err.print(f"[yellow]{outcome.figure_message}[/]")
    if not outcome.complete:
        left = len(outcome.sweep.runs) - len(outcome.rows)
        err.print(f"interrupted: {len(outcome.rows)} rows kept, {left} runs left; continue with "
                  f"testbed sweep {args.sweep} --out {outcome.out_dir} --resume")
        return EXIT_TERMINATED if stop.signal == signal.SIGTERM else EXIT_INTERRUPTED
    return EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser("sweep", help="run a scenario over a grid or random sample of parameters (DIR/results.csv)")
    p.add_argument("sweep", help="a sweep file (YAML: base, vary, metrics, ...; see docs/sweeps.md) or a shipped "
                   "sweep such as sweeps/mismatch-region")
    p.add_argument("--out", help="output directory (default runs/<name>, a fresh one if it exists)")
    p.add_argument("--engine", choices=("local", "ray"), default="local",
                   help="local processes (default) or Ray (the optional extra 'ray')")
    p.add_argument("--address", help="with --engine ray: the address of an existing Ray cluster (default: local)")
    p.add_argument("--workers", type=int, help="parallel runs (default: the number of cores)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted sweep in --out, skipping "
                   "finished runs")
    p.add_argument("--force", action="store_true", help="start over in an --out that holds a sweep")
    p.add_argument("--record", action="store_true", help="keep each run's recording.rrd")
    p.add_argument("--quiet", action="store_true", help="no progress, print only the output directory")
    p.add_argument("--dry-run", action="store_true", help="validate and print the runs' parameters, run nothing")
    p.set_defaults(func=cmd_sweep)
