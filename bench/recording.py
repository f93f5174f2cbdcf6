"""What the Rerun recording costs: the same vehicle run with and without the ``Recorder``.

The scenario of bench/closed_loop.py (gradient law on a random minimally rigid framework, guidance
100 Hz, tracking 500 Hz, sim.dt 1 ms, one sample per guidance tick) on rigid-body quadrotors: a
large fleet (100, the design point: per-sample recording cost against real physics) and a small
one (4, where the recording's fixed per-run costs weigh most). With: the ``Recorder`` created on a
temporary file, fed every block as an observer of the loop and closed with the summary, all inside
the timed part. Without: the same loop with no observer. The figure is the median over interleaved
pairs of (wall with) / (wall without); the overhead is that minus 1.
"""

from __future__ import annotations

import tempfile
from typing import Any

from bench.closed_loop import Case, Clock, fresh_plant, make_case, paired, run_ours, warm_up

TARGET = 1.05  # with / without at most


def measure(case: Case, repeats: int) -> dict[str, Any]:
    def once(k: int) -> tuple[Clock, Clock]:
        plants = fresh_plant(case), fresh_plant(case)  # both built before either runs
        with tempfile.TemporaryDirectory(prefix="bench-") as tmp:
            if k % 2 == 0:
                ca, _ = run_ours(case, plants[0], True, tmp)
                cb, _ = run_ours(case, plants[1], False, tmp)
            else:
                cb, _ = run_ours(case, plants[1], False, tmp)
                ca, _ = run_ours(case, plants[0], True, tmp)
        return ca, cb

    m = paired(once, repeats)
    return {"ratio": m.ratio, "ratios": m.ratios, "cpu_ratio": m.cpu_ratio, "with_s": m.ours, "without_s": m.ref,
            "steps": case.steps, "us_per_step_with": m.ours / case.steps * 1e6,
            "us_per_step_without": m.ref / case.steps * 1e6, "recording_ms_per_run": (m.ours - m.ref) * 1e3}


def run(quick: bool, console: Any) -> dict[str, Any]:
    from rich.table import Table

    cases = [("quadrotor", 100, 2.0 if quick else 5.0), ("quadrotor", 4, 5.0 if quick else 10.0)]
    repeats = 3 if quick else 7
    warm_up()
    detail: dict[str, Any] = {}
    table = Table(title=f"recording overhead: wall with / without the Recorder, median of {repeats} pairs")
    for col in ("run", "with us/step", "without us/step", "with / without", "(CPU time)", "target"):
        table.add_column(col, justify="right")
    for vehicle, n, duration in cases:
        r = measure(make_case(vehicle, n, duration), repeats)
        key = f"{vehicle}-{n}"
        detail[key] = {**r, "duration_s": duration}
        table.add_row(f"{n} {vehicle}s, {duration:g} s", f"{r['us_per_step_with']:.1f}",
                      f"{r['us_per_step_without']:.1f}", f"{r['ratio']:.3f}", f"{r['cpu_ratio']:.3f}",
                      f"<= {TARGET:g} " + ("met" if r["ratio"] <= TARGET else "MISSED"))
    console.print(table)
    large, small = detail["quadrotor-100"], detail["quadrotor-4"]
    return {"recording_overhead": large["ratio"], "recording_overhead_small": small["ratio"],
            "recording_detail": detail}


if __name__ == "__main__":  # python -m bench.recording [--quick]
    import sys

    from rich.console import Console

    run("--quick" in sys.argv, Console())
