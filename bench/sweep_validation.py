"""Validating a sweep's runs: shared frameworks and parsed overrides (cached) against validating each
run alone (uncached), CPU time per run, medians of interleaved repeats in one run."""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from testbed.studies.expand import load_sweep
from testbed.studies.validate import validate_runs


def sweep_text(seeds: int) -> str:
    """Mismatch scale (10) x guidance.c1 (10) x initial.seed on the mismatch-region study's base."""
    return ("base: paper/tetra-estimator\nvary:\n  mismatch_scale: [0.5, 1, 2, 3, 4, 5, 6, 7, 8, 9]\n"
            "  guidance.c1: [0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4, 4.5, 5]\n"
            f"  initial.seed: [{', '.join(str(i) for i in range(seeds))}]\n"
            "scale: {formation.mismatch: mismatch_scale}\nset: {sim.duration: 40, expect: []}\n"
            "metrics: [final.mu_hat_error]\n")


def run(quick: bool, console: Console) -> dict[str, Any]:
    sizes = (10,) if quick else (10, 400)  # 1,000 and 40,000 runs
    out: dict[str, Any] = {}
    t = Table(title="sweep validation, CPU ms per run (expanding and validating), medians of 3")
    for col in ("runs", "cached", "uncached", "uncached / cached"):
        t.add_column(col, justify="right")
    with tempfile.TemporaryDirectory() as tmp:
        for seeds in sizes:
            p = Path(tmp) / f"s{seeds}.yaml"
            p.write_text(sweep_text(seeds))
            load_sweep(p)  # warm-up: imports, the shipped scenario's cache
            times: dict[bool, list[float]] = {True: [], False: []}
            for _ in range(3):
                for cached in (True, False):
                    start = time.process_time()
                    validate_runs(load_sweep(p), cached=cached)
                    times[cached].append(time.process_time() - start)
            n = 100 * seeds
            ours, ref = statistics.median(times[True]) / n, statistics.median(times[False]) / n
            out[str(n)] = {"cached_ms_per_run": 1e3 * ours, "uncached_ms_per_run": 1e3 * ref, "ratio": ref / ours}
            t.add_row(f"{n:,}", f"{1e3 * ours:.2f}", f"{1e3 * ref:.2f}", f"{ref / ours:.1f}x")
    console.print(t)
    return {"sweep_validation": out}


if __name__ == "__main__":
    run("--quick" in sys.argv, Console(width=150))
