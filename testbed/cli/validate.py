"""``testbed validate SCENARIO...``: load and assemble without running; print the analysis.

It goes through the same loading and assembly as ``testbed run``, so it rejects exactly what a run
would reject.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.markup import escape

from testbed.assemble.build import build
from testbed.cli.common import out_console, print_input_error
from testbed.config.catalog import find_scenario, looks_like_sweep
from testbed.config.load import load_scenario
from testbed.config.yaml_io import read_yaml
from testbed.errors import EXIT_INVALID_INPUT, EXIT_OK, InputError
from testbed.studies.expand import load_sweep
from testbed.studies.validate import validate_runs


def cmd_validate(args: argparse.Namespace) -> int:
    worst = EXIT_OK
    for ref in args.scenarios:
        try:
            path = find_scenario(ref)
            if looks_like_sweep(read_yaml(path)[0]):
                validate_sweep(path)
                continue
            scn, _ = load_scenario(path, args.set or [])
            built = build(scn, str(path))
        except InputError as exc:
            print_input_error(exc)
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
        if a.get("delay_margin") is not None:
            lines.append(f"  delay margin {a['delay_margin']:.4g} s ({a['delay']['method']}"
                         f"{', approximate' if not a['delay']['exact'] else ''})")
        for w in a.get("warnings", []):
            lines.append(f"  [yellow]warning[/]: {w}")
        for line in lines:
            out_console.print(line)
    return worst


def validate_sweep(path: Path) -> None:
    """A sweep file validated as a sweep: its fields, then every run it expands to."""
    sweep = load_sweep(path)
    validate_runs(sweep)
    out_console.print(f"[green]ok[/] {escape(str(path))}: sweep {escape(sweep.name)}, {len(sweep.runs)} runs of "
                      f"{escape(str(sweep.base))} over {escape(', '.join(sweep.params))}, all valid", soft_wrap=True)


def register(sub: Any) -> None:
    p = sub.add_parser("validate", help="check scenarios (or sweep files) without running them; print the analysis")
    p.add_argument("scenarios", nargs="+")
    p.add_argument("--set", action="append", metavar="KEY=VALUE")
    p.set_defaults(func=cmd_validate)
