"""What ``testbed run`` prints about a finished run: its table, its warnings, its ``--check`` lines.

Honest by construction: validation's warnings are repeated after the run, a fleet that spent most
of the run saturated says so, an interrupted run's expectations are shown as not checked (they
were evaluated on a partial run), and the real-time factor excludes one-off compilation.
"""

from __future__ import annotations

from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.table import Table

SATURATED_WARN = 0.5  # fraction of tracking ticks above which a vehicle's saturation is reported


def fmt(x: Any, digits: int = 4) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.{digits}g}"
    return str(x)


def condition(e: dict[str, Any]) -> str:
    """An expectation's condition as text: ``near 9.186 ± 0.01``, ``below 0.001``, ``equals completed``."""
    parts = []
    if "near" in e:
        parts.append(f"near {fmt(e['near'], 6)} ± {fmt(e.get('tol'), 3)}")
    parts += [f"{k} {fmt(e[k], 6)}" for k in ("below", "above", "equals") if k in e]
    return ", ".join(parts)


def _value(e: dict[str, Any]) -> str:
    return str(e.get("error") or fmt(e["value"], 6))


def run_warnings(summary: dict[str, Any]) -> list[str]:
    """Validation's warnings (from the analysis) and what the run showed: vehicles saturated for
    most of the run, MuJoCo warnings."""
    out = [str(w) for w in (summary.get("analysis") or {}).get("warnings") or []]
    tr = summary.get("tracking") or {}
    sat = tr.get("saturated_fraction")
    if isinstance(sat, list) and sat:
        hot = [(i + 1, float(f)) for i, f in enumerate(sat) if f is not None and f >= SATURATED_WARN]
        if len(hot) == len(sat):
            low = min(f for _, f in hot)
            share = "all" if low >= 0.995 else f"at least {low:.0%}"
            out.append(f"every vehicle was saturated for {share} of the tracking ticks: the vehicles could not "
                       "follow the guidance, so this run does not show the law's behaviour")
        elif hot:
            out.append("saturated for most of the run: " + ", ".join(f"agent {i} ({f:.0%})" for i, f in hot))
    warned = {k: v for k, v in (summary.get("mujoco_warnings") or {}).items() if v}
    if warned:
        out.append("MuJoCo warnings: " + ", ".join(f"{k} x{v}" for k, v in warned.items()))
    return out


def _timing(summary: dict[str, Any]) -> str:
    final, timing = summary["final"], summary["timing"]
    text = (f"{fmt(final['time'])} s in {fmt(timing['wall_s'], 3)} s ({fmt(timing['realtime_factor'], 3)}x real "
            f"time, {summary['steps']} steps)")
    extra = []
    if timing.get("compile_s"):
        extra.append(f"{fmt(timing['compile_s'], 2)} s compiling (numba)")
    if timing.get("setup_s") is not None:
        inner = f", {fmt(timing['setup_compile_s'], 2)} s of it compiling" if timing.get("setup_compile_s") else ""
        extra.append(f"set-up {fmt(timing['setup_s'], 2)} s{inner}")
    if extra:
        text += "; not counted: " + "; ".join(extra)
    return text


def worst(values: Any) -> Any:
    """The largest of per-agent values (a list), or the value itself."""
    if isinstance(values, list):
        nums = [float(v) for v in values if v is not None]
        return max(nums) if nums else None
    return values


def _tracking_rows(table: Table, summary: dict[str, Any]) -> None:
    tr = summary["tracking"]
    sat = tr.get("saturated_fraction")
    if isinstance(sat, list):
        table.add_row("saturated (per agent)", ", ".join(f"{float(f):.0%}" for f in sat[:8] if f is not None)
                      + (" ..." if len(sat) > 8 else "") + " of ticks")
    table.add_row("accel tracking error", f"rms {fmt(worst(tr.get('accel_rms_error')), 3)}, "
                  f"max {fmt(worst(tr.get('accel_max_error')), 3)} m/s² (worst agent)")
    table.add_row("gap to ideal twin", f"max {fmt(tr.get('max_gap_to_ideal'), 3)} m, "
                  f"final {fmt(tr.get('final_gap_to_ideal'), 3)} m")
    if "shape_gap_to_ideal" in tr:
        table.add_row("  in shape (rigid motion removed)", f"final {fmt(tr.get('shape_gap_to_ideal'), 3)} m")


def print_summary(summary: dict[str, Any], out_dir: str, console: Console) -> None:
    """The run's table, its warnings and its expectations (not checked when interrupted)."""
    final = summary["final"]
    table = Table(title=f"{summary['name']}: {summary['status']}", show_header=False, box=None, pad_edge=False)
    table.add_column(style="bold")
    table.add_column()
    table.add_row("law / plant", f"{summary['law']} on {summary['plant']} ({summary['agents']} agents)")
    table.add_row("simulated", _timing(summary))
    table.add_row("max |distance error|", fmt(final["max_abs_distance_error"]) + " m")
    table.add_row("max |squared error|", fmt(final["max_abs_squared_error"]) + " m²")
    more = " ..." if len(final["speeds"]) > 12 else ""
    table.add_row("speeds", ", ".join(fmt(s) for s in final["speeds"][:12]) + more + " m/s")
    if final.get("mu_hat_error") is not None:
        table.add_row("max |mu_hat - mu|", fmt(final["mu_hat_error"]) + " m²")
    t1 = final["time_to_1pct"]
    table.add_row("time to 1% error", fmt(t1) + (" s" if t1 is not None else " (not reached)"))
    if isinstance(summary.get("tracking"), dict):
        _tracking_rows(table, summary)
    if "failure" in summary:
        f = summary["failure"]
        table.add_row("[red]stopped[/]", escape(f"t = {fmt(f['time'])} s: {f['reason']}"))
    console.print(table)
    for w in run_warnings(summary):
        console.print(f"[yellow]warning[/]: {escape(w)}", soft_wrap=True)
    exp = summary["expect"]
    interrupted = summary["status"] == "interrupted"
    if exp:
        title = "expectations (not checked: the run was interrupted)" if interrupted else "expectations"
        et = Table(title=title, box=None)
        for col in ("", "metric", "condition", "value"):
            et.add_column(col)
        for e in exp:
            mark = "[yellow]--[/]" if interrupted else ("[green]pass[/]" if e["passed"] else "[red]FAIL[/]")
            et.add_row(mark, escape(e["metric"]), escape(condition(e)), escape(_value(e)))
        console.print(et)
    files = "summary.json, recording.rrd" if summary.get("recording") else "summary.json"
    console.print(f"results: [bold]{escape(out_dir)}[/] ({files})")


def check_lines(summary: dict[str, Any], out_dir: str) -> list[str]:
    """``--check``: one line per expectation with its condition (``name: final.speeds[0] = 11.08, near
    9.186 ± 0.01: FAIL``), warnings, then the run's status line. An interrupted run's expectations
    are NOT CHECKED."""
    name = summary["name"]
    interrupted = summary["status"] == "interrupted"
    lines = []
    for e in summary["expect"]:
        verdict = "NOT CHECKED (interrupted)" if interrupted else ("PASS" if e["passed"] else "FAIL")
        cond = condition(e)
        lines.append(f"{name}: {e['metric']} = {_value(e)}{', ' + cond if cond else ''}: {verdict}")
    lines += [f"WARNING {name}: {w}" for w in run_warnings(summary)]
    held = sum(bool(e["passed"]) for e in summary["expect"])
    count = "not checked" if interrupted else f"{held}/{len(summary['expect'])} expectations hold"
    lines.append(f"{summary['status'].upper()} {name}: {count}, results in {out_dir}")
    return lines
