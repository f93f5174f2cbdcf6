"""Guard: a perfect network (the default) changes no shipped scenario.

Runs every scenario in scenarios/ (except scale/*-1000 and sweeps) with ``--out`` under a
checkout, then compares two such directories: summary.json without timing, and the recordings'
samples (``testbed.output.recording.reader``) exactly.

    python -m bench.network_guard run CHECKOUT OUTDIR      # with CHECKOUT's code first on sys.path
    python -m bench.network_guard compare BEFORE AFTER
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any


def scenarios(root: Path) -> list[Path]:
    out = []
    for p in sorted((root / "scenarios").rglob("*.yaml")):
        rel = p.relative_to(root / "scenarios")
        if rel.parts[0] in ("sweeps", "network") or (rel.parts[0] == "scale" and p.stem.endswith("-1000")):
            continue
        out.append(p)
    return out


def run(checkout: Path, outdir: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(checkout))
    for p in scenarios(checkout):
        rel = p.relative_to(checkout / "scenarios").with_suffix("")
        dest = outdir / str(rel).replace("/", "__")
        r = subprocess.run([sys.executable, "-m", "testbed.cli", "run", str(p), "--out", str(dest), "--force"],
                           env=env, cwd=checkout, capture_output=True, text=True)
        print(f"{rel}: exit {r.returncode}", flush=True)


def strip(summary: dict[str, Any]) -> dict[str, Any]:
    summary = dict(summary)
    summary.pop("timing", None)
    summary.pop("scenario_file", None)
    return summary


def samples(rrd: Path) -> dict[str, Any]:
    """Every temporal component of the recording: (entity, component) -> (times, values)."""
    import numpy as np

    from testbed.output.recording.reader import flat, read_recording

    rec = read_recording(rrd)
    out: dict[str, Any] = {}
    for entity, comps in rec.temporal.items():
        for comp, parts in comps.items():
            t = np.concatenate([tt for tt, _ in parts])
            vals = [flat(col) for _, col in parts]
            out[f"{entity}|{comp}|t"] = t
            out[f"{entity}|{comp}|v"] = np.concatenate(vals) if vals else np.zeros(0)
    return out


def compare(before: Path, after: Path) -> int:
    import numpy as np

    bad = 0
    names = sorted(d.name for d in before.iterdir() if d.is_dir())
    for name in names:
        a, b = before / name, after / name
        if not (b / "recording.rrd").exists():
            print(f"{name}: MISSING after")
            bad += 1
            continue
        sa = strip(json.loads((a / "summary.json").read_text()))
        sb = strip(json.loads((b / "summary.json").read_text())) if (b / "summary.json").exists() else None
        same_summary = sa == sb
        ra, rb = samples(a / "recording.rrd"), samples(b / "recording.rrd")
        same_rec = ra.keys() == rb.keys() and all(np.array_equal(ra[k], rb[k], equal_nan=True) for k in ra)
        print(f"{name}: summary {'same' if same_summary else 'DIFFERS'}, samples {'same' if same_rec else 'DIFFER'}")
        bad += (not same_summary) + (not same_rec)
    print(f"{len(names)} scenarios, {bad} differences")
    return 1 if bad else 0


if __name__ == "__main__":
    cmd = sys.argv[1]
    if cmd == "run":
        run(Path(sys.argv[2]).resolve(), Path(sys.argv[3]).resolve())
    else:
        raise SystemExit(compare(Path(sys.argv[2]), Path(sys.argv[3])))
