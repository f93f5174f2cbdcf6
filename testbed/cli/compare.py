"""``testbed compare DIR...``: the key metrics of run directories side by side, and overlaid figures."""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from testbed.api import compare
from testbed.cli.common import err_console, out_console
from testbed.cli.report import fmt
from testbed.errors import EXIT_OK
from testbed.output.compare import Comparison, MetricRow, run_labels


def cell(x: Any) -> str:
    """A metric value for the table: 4 significant digits, "-" for absent, yes/no for flags."""
    return ("yes" if x else "no") if isinstance(x, bool) else fmt(x)


def _label(row: MetricRow) -> str:
    m = row.metric
    return f"{m.label} ({m.unit})" if m.unit else m.label


def print_comparison(c: Comparison, console: Console) -> None:
    """The comparison as a table: one row per metric, one column per run (bold: the best run of
    a metric that has a direction)."""
    table = Table(box=None, title="runs compared", title_justify="left", pad_edge=False)
    table.add_column("metric", style="bold", no_wrap=True)
    for label in run_labels(c.runs):
        table.add_column(escape(label), justify="right")
    for row in c.rows:
        cells = [escape(cell(v)) for v in row.values]
        if row.best is not None:
            cells[row.best] = f"[bold green]{cells[row.best]}[/]"
        table.add_row(escape(_label(row)), *cells)
    console.print(table)
    for r, label in zip(c.runs, run_labels(c.runs), strict=True):
        console.print(f"  {escape(label)}: {escape(str(r.directory))}", soft_wrap=True)


def default_out(dirs: list[str]) -> Path:
    """runs/compare/<a>-vs-<b>... from the directories' names."""
    stem = "-vs-".join(re.sub(r"[^A-Za-z0-9_.\-]", "-", Path(d.rstrip("/")).name or "run") for d in dirs)
    return Path("runs") / "compare" / stem[:120]


def cmd_compare(args: argparse.Namespace) -> int:
    out = Path(args.out) if args.out else default_out(args.dirs)
    c = compare(args.dirs, out=None if args.no_figures else out, fmt=args.format)
    print_comparison(c, out_console)
    if c.figures:
        out_console.print("figures: " + ", ".join(escape(str(p)) for p in c.figures), soft_wrap=True)
    if c.figure_message:
        err_console.print(f"[yellow]{escape(c.figure_message)}[/]", soft_wrap=True)
    return EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser("compare", help="compare run directories: key metrics side by side, overlaid figures")
    p.add_argument("dirs", nargs="+", metavar="DIR", help="run directories (what `testbed run --out DIR` wrote)")
    p.add_argument("--out", help="where to write the figures (default runs/compare/<a>-vs-<b>)")
    p.add_argument("--no-figures", action="store_true", help="only the table")
    p.add_argument("--format", choices=("png", "pdf", "svg"), default="png")
    p.set_defaults(func=cmd_compare)
