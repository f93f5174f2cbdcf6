"""``testbed plot DIR``: figures of a run in the paper's style, into DIR/plots/."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from testbed.errors import EXIT_INVALID_INPUT, EXIT_OK
from testbed.output.plots import FORMATS, MissingMatplotlib, make_plots


def cmd_plot(args: argparse.Namespace) -> int:
    try:
        written = make_plots(args.path, args.out, fmt=args.format, dpi=args.dpi)
    except MissingMatplotlib as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INVALID_INPUT
    if not written:
        print(f"error: {args.path}: the recording holds no samples (the run stopped before its first block); "
              "nothing to plot", file=sys.stderr)
        return EXIT_INVALID_INPUT
    for p in written:
        print(p)
    return EXIT_OK


def register(sub: Any) -> None:
    plot = sub.add_parser("plot", help="write figures of a run (paper style) into DIR/plots/")
    plot.add_argument("path", help="a run directory (with recording.rrd) or an .rrd file")
    plot.add_argument("--out", help="where to write the figures (default DIR/plots)")
    plot.add_argument("--format", choices=FORMATS, default="png")
    plot.add_argument("--dpi", type=int, default=200)
    plot.set_defaults(func=cmd_plot)
