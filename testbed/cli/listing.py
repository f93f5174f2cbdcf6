"""``testbed list [FILTER]``: the shipped scenarios and sweeps as a compact table;
``testbed schema``: the JSON Schema of scenario files."""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from testbed.assemble.formation import build_shape
from testbed.config.catalog import SCENARIO_DIR, shipped_scenarios, shipped_sweeps
from testbed.config.load import load_scenario
from testbed.config.model import scenario_model
from testbed.config.yaml_io import read_yaml
from testbed.errors import EXIT_OK, InputError
from testbed.output.summary import plant_label


def one_line(text: str, width: int = 72) -> str:
    """The first sentence of a description, cut to ``width`` characters."""
    flat = " ".join(str(text).split())
    first = re.split(r"(?<=[a-z0-9)][.;])\s+(?=[A-Z])", flat, maxsplit=1)[0].rstrip(".;")
    return first if len(first) <= width else first[: width - 3].rstrip() + "..."


def _name(p: Path) -> str:
    return str(p.relative_to(SCENARIO_DIR).with_suffix(""))


def _matches(words: list[str], *fields: str) -> bool:
    text = " ".join(fields).lower()
    return all(w.lower() in text for w in words)


def scenario_rows(words: list[str]) -> list[tuple[str, str, str, str, str]]:
    """(name, plant, agents, duration, description) of the shipped scenarios whose name, plant or
    description contains every word."""
    rows = []
    for p in shipped_scenarios():
        try:
            scn, _ = load_scenario(p)
            agents = str(build_shape(scn, str(p)).points.shape[0])
        except InputError:  # listed anyway; `testbed validate` says what is wrong
            rows.append((_name(p), "?", "?", "?", "(invalid: see testbed validate)"))
            continue
        plant = plant_label(scn)
        slow = " (slow)" if scn.slow else ""
        if not _matches(words, _name(p), plant, scn.description, scn.guidance.law):
            continue
        rows.append((_name(p), plant, agents, f"{scn.sim.duration:g} s",
                     one_line(scn.description) + slow))
    return rows


def sweep_rows(words: list[str]) -> list[tuple[str, str, str]]:
    """(name, base, description) of the shipped sweeps that match every word."""
    rows = []
    for p in shipped_sweeps():
        data, _ = read_yaml(p)
        data = data if isinstance(data, dict) else {}
        base, desc = str(data.get("base", "?")), str(data.get("description", ""))
        if _matches(words, _name(p), base, desc):
            rows.append((_name(p), base, one_line(desc)))
    return rows


def cmd_list(args: argparse.Namespace) -> int:
    words = list(args.filter or [])
    console = Console(highlight=False, width=None if sys.stdout.isatty() else 160)  # one line per row
    table = Table(box=None, pad_edge=False)
    rows = scenario_rows(words)
    for k, col in enumerate(("scenario", "plant", "agents", "duration", "description")):
        widest = max([len(col)] + [len(r[k]) for r in rows]) if col != "description" else None
        table.add_column(col, style="bold" if col == "scenario" else None, no_wrap=True, overflow="ellipsis",
                         justify="right" if col in ("agents", "duration") else "left", min_width=widest)
    for row in rows:
        table.add_row(*(escape(c) for c in row))
    console.print(table)
    sweeps = sweep_rows(words)
    if sweeps:
        st = Table(box=None, pad_edge=False)
        for col in ("sweep (testbed sweep NAME)", "base", "description"):
            st.add_column(col, style="bold" if col.startswith("sweep") else None, no_wrap=True, overflow="ellipsis")
        for srow in sweeps:
            st.add_row(*(escape(c) for c in srow))
        console.print(st)
    return EXIT_OK


def cmd_schema(args: argparse.Namespace) -> int:
    print(json.dumps(scenario_model().model_json_schema(), indent=2))
    return EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser("list", help="the shipped scenarios and sweeps (name, plant, agents, duration, description)")
    p.add_argument("filter", nargs="*", help="show only those whose name, plant, law or description holds every word")
    p.set_defaults(func=cmd_list)
    p = sub.add_parser("schema", help="print the JSON Schema of scenario files")
    p.set_defaults(func=cmd_schema)
