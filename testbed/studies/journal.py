"""A sweep's directory: sweep.json, the journal of finished rows (rows.jsonl), the results table."""

from __future__ import annotations

import csv
import io
import json
import math
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from testbed.errors import InputError
from testbed.files import MARKER, DirectoryLock, atomic_path, write_atomic
from testbed.output.rundir import check_output_path, take_directory
from testbed.studies.execute import cell
from testbed.studies.expand import Sweep
from testbed.studies.spec import FINAL_STATUSES, FIXED_COLUMNS, FORMAT

# --- the output directory ------------------------------------------------------------------------

OWN_FILES = ("rows.jsonl", "results.csv", "results.parquet", "success.png", "sweep.json", "workers.log", MARKER)


def claim_out(sweep: Sweep, out: str | None, *, resume: bool,
              force: bool) -> tuple[Path, dict[int, dict[str, Any]], DirectoryLock]:
    """The output directory, locked for this process (two sweeps, or two --resume, never write one
    directory at once), and the rows already finished there. A directory this call created is
    removed again when it refuses."""
    d = _out_dir(sweep, out, resume)
    check_output_path(d)
    existed = d.exists()
    lock = take_directory(d, "sweep")
    try:
        d, rows = prepare_out(sweep, d, resume=resume, force=force)
    except BaseException:
        lock.release()
        if not existed:
            shutil.rmtree(d, ignore_errors=True)
        else:
            lock.finish()
        raise
    return d, rows, lock


def _out_dir(sweep: Sweep, out: str | None, resume: bool) -> Path:
    if out is not None:
        d = Path(out)
    else:
        d = Path("runs") / sweep.name
        if not resume:
            k = 1
            while d.is_dir() and any(d.iterdir()):
                k += 1
                d = d.with_name(f"{sweep.name}-{k}")
    return d


def prepare_out(sweep: Sweep, d: Path, *, resume: bool, force: bool) -> tuple[Path, dict[int, dict[str, Any]]]:
    """The output directory ``d`` (locked by the caller) and the rows already finished there (``resume``)."""
    meta = d / "sweep.json"
    if resume:
        if not meta.is_file():
            if any(p.name != MARKER for p in d.iterdir()):
                raise InputError("there is no sweep.json here to resume from", file=str(d))
            return _start(sweep, d), {}
        try:
            old = json.loads(meta.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise InputError(f"cannot read sweep.json: {exc}", file=str(meta)) from None
        if old.get("hash") != sweep.hash:
            raise InputError("the sweep definition (or its base scenario) changed since this directory was started, "
                             "so its rows would not belong to one table; run it into a new --out, or --force to "
                             "start over here", file=str(meta), field="hash")
        return d, read_journal(d / "rows.jsonl", len(sweep.runs))
    if any(p.name != MARKER for p in d.iterdir()):
        if not force:
            raise InputError("the output directory already holds files; --resume continues a sweep, --force starts "
                             "over", file=str(d))
        if not meta.is_file() and any(p.name not in (*OWN_FILES, "runs") for p in d.iterdir()):
            raise InputError("--force replaces a sweep's own files only, and this directory holds other files",
                             file=str(d))
        for name in OWN_FILES:
            (d / name).unlink(missing_ok=True)
        shutil.rmtree(d / "runs", ignore_errors=True)
    return _start(sweep, d), {}


def _start(sweep: Sweep, d: Path) -> Path:

    (d / "runs").mkdir(parents=True, exist_ok=True)
    meta = {
        "format": FORMAT,
        "name": sweep.name,
        "description": sweep.spec.description,
        "sweep_file": str(sweep.file),
        "base": str(sweep.base),
        "hash": sweep.hash,
        "total": len(sweep.runs),
        "params": sweep.params,
        "columns": sweep.columns,
        "definition": sweep.spec.model_dump(mode="json", exclude_none=True),
        "runs": [{"index": r.index, "params": r.params, "overrides": list(r.overrides)} for r in sweep.runs],
    }
    write_atomic(d / "sweep.json", json.dumps(meta, indent=1) + "\n")
    (d / "rows.jsonl").touch()
    return d


def read_journal(path: Path, total: int | None = None) -> dict[int, dict[str, Any]]:
    """Finished rows by index; a torn last line (the process died while writing it) is dropped, and
    so is a row whose index is not one of the sweep's ``total`` runs (0 .. total - 1)."""
    rows: dict[int, dict[str, Any]] = {}
    if not path.is_file():
        return rows
    raw = path.read_bytes()
    if raw and not raw.endswith(b"\n"):
        cut = raw.rfind(b"\n") + 1
        with open(path, "r+b") as f:
            f.truncate(cut)
        raw = raw[:cut]
    for line in raw.decode("utf-8", errors="replace").splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue
        if not isinstance(row, dict) or row.get("status") not in FINAL_STATUSES:
            continue
        index = row.get("index")
        if isinstance(index, int) and not isinstance(index, bool) and (total is None or 0 <= index < total):
            rows[index] = row
    return rows


def table_rows(sweep: Sweep, rows: Mapping[int, Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Finished rows in index order with every column (the run's parameters from the definition)."""
    out = []
    for i in sorted(rows):
        r = rows[i]
        full = {"index": i, **{k: cell(v) for k, v in sweep.runs[i].params.items()}}
        full.update({c: r.get(c) for c in (*FIXED_COLUMNS, *sweep.metrics)})
        out.append(full)
    return out


def csv_text(columns: Sequence[str], rows: Sequence[Mapping[str, Any]]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_csv_cell(r.get(c)) for c in columns])
    return buf.getvalue()


def _csv_cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    return str(v)


def write_results(sweep: Sweep, d: Path, rows: Mapping[int, Mapping[str, Any]], *, parquet: bool = True) -> list[Path]:

    table = table_rows(sweep, rows)
    write_atomic(d / "results.csv", csv_text(sweep.columns, table))
    written = [d / "results.csv"]
    if parquet and _write_parquet(sweep.columns, table, d / "results.parquet"):
        written.append(d / "results.parquet")
    return written


def _write_parquet(columns: Sequence[str], rows: Sequence[Mapping[str, Any]], path: Path) -> bool:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return False
    arrays = []
    for c in columns:
        values = [r.get(c) for r in rows]
        try:
            arrays.append(pa.array(values))
        except (pa.ArrowInvalid, pa.ArrowTypeError, TypeError, ValueError):
            arrays.append(pa.array([None if v is None else json.dumps(v) for v in values], type=pa.string()))
    table = pa.Table.from_arrays(arrays, names=list(columns))
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)
    return True
