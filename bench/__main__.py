"""``python -m bench [--quick]``: print a table and write bench/results.json (ratios of one run)."""

from __future__ import annotations

import argparse
import json
import platform
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m bench")
    parser.add_argument("--quick", action="store_true", help="a short version (a few minutes)")
    parser.add_argument("--only", choices=["ideal", "closed-loop", "free-bodies", "rotorpy", "recording", "network",
                                          "sweep-validation"],
                        action="append")
    parser.add_argument("--out", default=str(Path(__file__).with_name("results.json")))
    args = parser.parse_args()
    only = set(args.only or ["ideal", "closed-loop", "free-bodies", "rotorpy", "recording", "network",
                             "sweep-validation"])
    results: dict[str, Any] = {"machine": {"python": platform.python_version(), "processor": platform.machine()},
                               "quick": args.quick}
    console = Console()
    if not console.is_terminal:  # a log file: wide enough for the tables
        console = Console(width=150)
    if "ideal" in only:
        from bench.ideal import bench_ideal

        sizes = (4, 10, 100) if args.quick else (4, 10, 100, 1000)
        r = bench_ideal(sizes, quick=args.quick)
        results.update(r)
        t = Table(title=f"ideal plant (RK4, Theorem est, backend {r['backend']}) vs naive numpy RK4")
        for col in ("n", "ours steps/s", "naive steps/s", "speed-up", "ns per agent-step"):
            t.add_column(col, justify="right")
        for n in r["ideal_vs_naive"]:
            t.add_row(n, f"{r['ideal_steps_per_s'][n]:,.0f}", f"{r['naive_steps_per_s'][n]:,.0f}",
                      f"{r['ideal_vs_naive'][n]:.1f}x", f"{r['ideal_ns_per_agent_step'][n]:.0f}")
        console.print(t)
    for name, module in (("closed-loop", "bench.closed_loop"), ("free-bodies", "bench.free_bodies"),
                         ("rotorpy", "bench.rotorpy_peer"), ("recording", "bench.recording"),
                         ("network", "bench.network"), ("sweep-validation", "bench.sweep_validation")):
        if name not in only:
            continue
        try:
            mod = __import__(module, fromlist=["run"])
        except ModuleNotFoundError as exc:
            if exc.name != module:
                raise
            continue
        results.update(mod.run(args.quick, console))
    Path(args.out).write_text(json.dumps(results, indent=2) + "\n")
    console.print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
