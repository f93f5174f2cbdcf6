"""The ``testbed`` command line: run, validate, list, schema, view, plot, sweep."""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from testbed.errors import (
    EXIT_EXPECTATION_FAILED,
    EXIT_INTERRUPTED,
    EXIT_INVALID_INPUT,
    EXIT_OK,
    EXIT_RUN_FAILED,
    EXIT_TERMINATED,
    InputError,
    InputErrors,
)
from testbed.signals import StopOnSignal

err_console = Console(stderr=True, highlight=False)
out_console = Console(highlight=False)


def _print_input_error(exc: InputError) -> None:
    errors = exc.errors if isinstance(exc, InputErrors) else [exc]
    for e in errors:
        err_console.print(f"[bold red]error[/]: {escape(str(e))}", markup=True, soft_wrap=True)




def _progress_factory(duration: float, quiet: bool) -> tuple[Callable[[float, int], None] | None, Callable[[], None]]:
    if quiet or not sys.stderr.isatty():
        return None, lambda: None
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    prog = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("t = {task.completed:.2f} / {task.total:.2f} s"),
        TextColumn("{task.fields[rate]}"),
        TimeRemainingColumn(),
        console=err_console,
        transient=True,
    )
    task = prog.add_task("simulating", total=duration, rate="")
    start = time.perf_counter()
    started = False

    def update(t: float, step: int) -> None:
        nonlocal started
        elapsed = time.perf_counter() - start
        if not started:
            if elapsed < 1.0:  # short runs get no bar
                return
            prog.start()
            started = True
        prog.update(task, completed=t, rate=f"{t / max(elapsed, 1e-9):.1f}x real time")

    def stop() -> None:
        if started:
            prog.stop()

    return update, stop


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
    from testbed.run import find_scenario, run_scenario
    from testbed.scenario import load_scenario

    path = find_scenario(args.scenario)
    scn, _ = load_scenario(path, args.set or [])
    progress, stop_progress = _progress_factory(scn.sim.duration, args.quiet or args.check)
    with StopOnSignal() as stop:
        try:
            outcome = run_scenario(
                args.scenario, overrides=args.set or [], out=args.out, force=args.force,
                record=not args.no_record, progress=progress, should_stop=stop,
            )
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


def cmd_validate(args: argparse.Namespace) -> int:
    from testbed.build import build
    from testbed.run import find_scenario
    from testbed.scenario import load_scenario

    worst = EXIT_OK
    for ref in args.scenarios:
        try:
            path = find_scenario(ref)
            scn, _ = load_scenario(path, args.set or [])
            built = build(scn, str(path))
        except InputError as exc:
            _print_input_error(exc)
            worst = EXIT_INVALID_INPUT
            continue
        a = built.analysis
        f = built.formation
        lines = [f"[green]ok[/] {path}: {scn.name} ({f.n} agents, {f.graph.num_edges} edges, "
                 f"{scn.dimension}D, law {scn.guidance.law})"]
        lines.append(f"  rigidity: {'infinitesimally rigid' if a['rigid'] else 'NOT rigid'}"
                     f"{' and minimal' if a['minimally_rigid'] else ''} "
                     f"(rank {a['rigidity_rank']} of {a['required_rank']})")
        if a.get("assumption1") is not None:
            a1 = a["assumption1"]
            lines.append(f"  Assumption 1: {'holds' if a1['hurwitz'] else 'FAILS'} "
                         f"(largest real eigenvalue of F {a1['max_real_eigenvalue']:.3g})")
        if a.get("predicted_speeds") is not None:
            pm = a["predicted_motion"]
            lines.append("  predicted steady speeds: " + ", ".join(f"{s:.4f}" for s in a["predicted_speeds"]))
            lines.append(f"  predicted centroid speed {pm['centroid_speed']:.4f}, "
                         f"angular speed {pm['angular_speed']:.4f} rad/s")
        for w in a.get("warnings", []):
            lines.append(f"  [yellow]warning[/]: {w}")
        for line in lines:
            out_console.print(line)
    return worst


def cmd_list(args: argparse.Namespace) -> int:
    from testbed.run import SCENARIO_DIR, shipped_scenarios
    from testbed.scenario import read_yaml

    table = Table(box=None)
    table.add_column("scenario", style="bold")
    table.add_column("description")
    for p in shipped_scenarios():
        data, _ = read_yaml(p)
        desc = data.get("description", "") if isinstance(data, dict) else ""
        slow = " [dim](slow)[/]" if isinstance(data, dict) and data.get("slow") else ""
        table.add_row(str(p.relative_to(SCENARIO_DIR).with_suffix("")), str(desc).strip() + slow)
    out_console.print(table)
    return EXIT_OK


def cmd_schema(args: argparse.Namespace) -> int:
    from testbed.scenario import Scenario

    print(json.dumps(Scenario.model_json_schema(), indent=2))
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="testbed", description="Formation guidance on ideal and MuJoCo vehicles.")
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="run a scenario and write DIR/summary.json and DIR/recording.rrd")
    run.add_argument("scenario", help="a YAML file or a shipped scenario name such as paper/tetra-motion")
    run.add_argument("--out", help="output directory (default runs/<name>, a fresh one if it exists)")
    run.add_argument("--force", action="store_true", help="overwrite an existing --out directory")
    run.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a field (dotted path, YAML value)")
    run.add_argument("--no-record", action="store_true", help="do not write recording.rrd")
    run.add_argument("--quiet", action="store_true", help="no progress bar, print only the output directory")
    run.add_argument("--check", action="store_true", help="CI mode: one line per expectation, exit code as usual")
    run.set_defaults(func=cmd_run)

    val = sub.add_parser("validate", help="check scenarios without running them and print the analysis")
    val.add_argument("scenarios", nargs="+")
    val.add_argument("--set", action="append", metavar="KEY=VALUE")
    val.set_defaults(func=cmd_validate)

    lst = sub.add_parser("list", help="list the shipped scenarios")
    lst.set_defaults(func=cmd_list)

    sch = sub.add_parser("schema", help="print the JSON Schema of scenario files")
    sch.set_defaults(func=cmd_schema)

    for register in _extensions():
        register(sub)
    return parser


def _extensions() -> list[Callable[[Any], None]]:
    """Subcommands that live in their own modules (view, plot, sweep)."""
    found: list[Callable[[Any], None]] = []
    for module in ("testbed.viewer", "testbed.plot", "testbed.sweep"):
        try:
            mod = __import__(module, fromlist=["register"])
        except ModuleNotFoundError as exc:
            if exc.name != module:
                raise
            continue
        found.append(mod.register)
    return found


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
    except InputError as exc:
        _print_input_error(exc)
        return EXIT_INVALID_INPUT
    except KeyboardInterrupt:
        err_console.print("interrupted")
        return EXIT_INTERRUPTED
    return code


if __name__ == "__main__":
    sys.exit(main())
