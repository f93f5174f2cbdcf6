"""``testbed run SCENARIO``: one run into DIR (summary.json, recording.rrd), its table or CI lines."""

from __future__ import annotations

import argparse
import signal
from pathlib import Path
from typing import Any

from rich.markup import escape

from testbed.api import run
from testbed.cli.common import err_console, out_console, progress_bar
from testbed.cli.report import check_lines, print_summary, run_warnings
from testbed.config.catalog import find_scenario, looks_like_sweep
from testbed.config.load import load_scenario
from testbed.config.yaml_io import read_yaml
from testbed.errors import (
    EXIT_EXPECTATION_FAILED,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_RUN_FAILED,
    EXIT_TERMINATED,
    InputError,
)
from testbed.output.live import live_target
from testbed.output.rundir import output_dir
from testbed.signals import StopOnSignal


def cmd_run(args: argparse.Namespace) -> int:
    path = find_scenario(args.scenario)
    refuse_sweep(path, args.scenario)
    scn, _ = load_scenario(path, args.set or [])
    out = output_dir(scn.name, args.out, args.force)
    live = live_target(args.live, args.connect)
    if live.message:
        err_console.print(live.message)
    progress, stop_progress = progress_bar(scn.sim.duration, args.quiet or args.check)
    with StopOnSignal() as stop:
        try:
            outcome = run(path, overrides=args.set or [], out=out, force=True, record=not args.no_record,
                          keep_samples=False, progress=progress, should_stop=stop, live=live.url)
        finally:
            stop_progress()
        summary = outcome.summary
        if args.check:
            print("\n".join(check_lines(summary, str(outcome.out_dir))))
        elif not args.quiet:
            print_summary(summary, str(outcome.out_dir), out_console)
        else:
            print(outcome.out_dir)
            for w in run_warnings(summary):
                err_console.print(f"[yellow]warning[/]: {escape(w)}", soft_wrap=True)
        if summary["status"] == "interrupted":
            return EXIT_TERMINATED if stop.signal == signal.SIGTERM else EXIT_INTERRUPTED
    if summary["passed"]:
        return EXIT_OK
    if summary["status"] in ("diverged", "failed"):
        f = summary.get("failure", {})
        err_console.print(f"[red]run failed[/]: at t = {f.get('time')} s, {f.get('reason')}")
        return EXIT_RUN_FAILED
    return EXIT_EXPECTATION_FAILED


def refuse_sweep(path: Path, ref: str) -> None:
    """A sweep file given to ``run``: say which command runs it."""
    if looks_like_sweep(read_yaml(path)[0]):
        raise InputError(f"this is a sweep file (base, vary): run it with `testbed sweep {ref}`", file=str(path))


def register(sub: Any) -> None:
    p = sub.add_parser("run", help="run a scenario and write DIR/summary.json and DIR/recording.rrd")
    p.add_argument("scenario", help="a YAML file or a shipped scenario name such as paper/tetra-motion")
    p.add_argument("--out", help="output directory (default runs/<name>, a fresh one if it exists)")
    p.add_argument("--force", action="store_true", help="overwrite an existing --out directory")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a field (dotted path, YAML value)")
    p.add_argument("--no-record", action="store_true", help="do not write recording.rrd")
    p.add_argument("--live", action="store_true",
                   help="stream to a new Rerun viewer window while the run goes (headless without a display)")
    p.add_argument("--connect", metavar="ADDR",
                   help="stream live to a viewer already listening: a port, host:port or rerun+http://host:port/proxy")
    p.add_argument("--quiet", action="store_true", help="no progress bar, print only the output directory")
    p.add_argument("--check", action="store_true", help="CI mode: one line per expectation, exit code as usual")
    p.set_defaults(func=cmd_run)
