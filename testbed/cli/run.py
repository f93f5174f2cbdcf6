"""``testbed run SCENARIO``: one run into DIR (summary.json, recording.rrd), its table or CI lines."""

from __future__ import annotations

import argparse
import signal
from typing import Any

from rich.console import Console
from rich.table import Table

from testbed.api import run
from testbed.cli.common import err_console, out_console, progress_bar
from testbed.config.catalog import find_scenario
from testbed.config.load import load_scenario
from testbed.errors import (
    EXIT_EXPECTATION_FAILED,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_RUN_FAILED,
    EXIT_TERMINATED,
)
from testbed.output.live import live_target
from testbed.output.rundir import output_dir
from testbed.signals import StopOnSignal


def _fmt(x: Any, digits: int = 4) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.{digits}g}"
    return str(x)


def print_summary(summary: dict[str, Any], out_dir: str, console: Console) -> None:
    final = summary["final"]
    table = Table(title=f"{summary['name']}: {summary['status']}", show_header=False, box=None, pad_edge=False)
    table.add_column(style="bold")
    table.add_column()
    table.add_row("law / plant", f"{summary['law']} on {summary['plant']} ({summary['agents']} agents)")
    table.add_row("simulated", f"{_fmt(final['time'])} s in {_fmt(summary['timing']['wall_s'], 3)} s "
                  f"({_fmt(summary['timing']['realtime_factor'], 3)}x real time, {summary['steps']} steps)")
    table.add_row("max |distance error|", _fmt(final["max_abs_distance_error"]))
    table.add_row("max |squared error|", _fmt(final["max_abs_squared_error"]))
    more = " ..." if len(final["speeds"]) > 12 else ""
    table.add_row("speeds", ", ".join(_fmt(s) for s in final["speeds"][:12]) + more)
    if final.get("mu_hat_error") is not None:
        table.add_row("max |mu_hat - mu|", _fmt(final["mu_hat_error"]))
    table.add_row("time to 1% error", _fmt(final["time_to_1pct"]) + (" s" if final["time_to_1pct"] is not None else ""))
    if "tracking" in summary:
        tr = summary["tracking"]
        table.add_row("gap to ideal twin", _fmt(tr.get("max_gap_to_ideal")) + " m")
    warned = {k: v for k, v in (summary.get("mujoco_warnings") or {}).items() if v}
    if warned:
        table.add_row("[yellow]MuJoCo warnings[/]", ", ".join(f"{k} x{v}" for k, v in warned.items()))
    if "failure" in summary:
        f = summary["failure"]
        table.add_row("[red]stopped[/]", f"t = {_fmt(f['time'])} s: {f['reason']}")
    console.print(table)
    exp = summary["expect"]
    if exp:
        et = Table(title="expectations", box=None)
        et.add_column("")
        et.add_column("metric")
        et.add_column("condition")
        et.add_column("value")
        for e in exp:
            cond = " ".join(
                f"{k} {e[k]}" for k in ("below", "above", "near", "tol", "equals") if k in e
            )
            mark = "[green]pass[/]" if e["passed"] else "[red]FAIL[/]"
            et.add_row(mark, e["metric"], cond, e.get("error") or _fmt(e["value"], 6))
        console.print(et)
    files = "summary.json, recording.rrd" if summary.get("recording") else "summary.json"
    console.print(f"results: [bold]{out_dir}[/] ({files})")


def cmd_run(args: argparse.Namespace) -> int:
    path = find_scenario(args.scenario)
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
            for e in summary["expect"]:
                status = "PASS" if e["passed"] else "FAIL"
                value = e.get("error") or e["value"]
                print(f"{status} {summary['name']}: {e['metric']} = {value}")
            print(f"{summary['status'].upper()} {summary['name']}: {sum(e['passed'] for e in summary['expect'])}/"
                  f"{len(summary['expect'])} expectations, results in {outcome.out_dir}")
        elif not args.quiet:
            print_summary(summary, str(outcome.out_dir), out_console)
        else:
            print(outcome.out_dir)
        if summary["status"] == "interrupted":
            return EXIT_TERMINATED if stop.signal == signal.SIGTERM else EXIT_INTERRUPTED
    if summary["passed"]:
        return EXIT_OK
    if summary["status"] == "diverged":
        f = summary.get("failure", {})
        err_console.print(f"[red]run failed[/]: at t = {f.get('time')} s, {f.get('reason')}")
        return EXIT_RUN_FAILED
    return EXIT_EXPECTATION_FAILED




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
