"""Reading a recording back (tests, ``testbed plot``): per entity and component, times and rows."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr

from testbed.output.recording.arrow import TIMELINE

# -- reading a recording back -------------------------------------------------------------------


def flat(col: pa.Array) -> np.ndarray:
    """All leaf values of a (nested) list column, as numpy."""
    while pa.types.is_list(col.type) or pa.types.is_fixed_size_list(col.type) or pa.types.is_large_list(col.type):
        col = col.flatten()
    out: np.ndarray = col.to_numpy(zero_copy_only=False)
    return out


@dataclass
class RecordingData:
    """A recording read back: per entity and component, the times (s) and rows of each chunk.

    ``temporal[entity][component]`` is a list of (t (K,), Arrow list column of K rows), sorted by
    time; ``static[entity][component]`` is the last static value as Python data.
    """

    temporal: dict[str, dict[str, list[tuple[np.ndarray, pa.Array]]]]
    static: dict[str, dict[str, Any]]
    recording_id: str | None
    application_id: str | None

    @property
    def entities(self) -> list[str]:
        return sorted(set(self.temporal) | set(self.static))

    def has(self, entity: str, component: str = "Scalars:scalars") -> bool:
        return component in self.temporal.get(entity, {})

    def times(self, entity: str, component: str = "Scalars:scalars") -> np.ndarray:
        parts = self.temporal[entity][component]
        return np.concatenate([t for t, _ in parts]) if parts else np.zeros(0)

    def array(self, entity: str, component: str, *inner: int) -> tuple[np.ndarray, np.ndarray]:
        """(t (K,), values (K, *inner)): a component with the same number of values in every row."""
        t = self.times(entity, component)
        vals = np.concatenate([flat(col) for _, col in self.temporal[entity][component]])
        return t, vals.astype(np.float64).reshape(t.shape[0], *inner) if t.size else vals.reshape(0, *inner)

    def scalars(self, entity: str) -> tuple[np.ndarray, np.ndarray]:
        """(t (K,), values (K,) for one series or (K, k) for k series) of a Scalars entity."""
        t, v = self.array(entity, "Scalars:scalars", -1)
        return t, v[:, 0] if v.ndim == 2 and v.shape[1] == 1 else v

    def positions(self, entity: str = "world/agents") -> tuple[np.ndarray, np.ndarray]:
        """(t (K,), positions (K, n, 3)) of a Points3D entity with n points in every row."""
        return self.array(entity, "Points3D:positions", -1, 3)

    def rows(self, entity: str, component: str) -> list[Any]:
        """The rows of any component as Python data (slow; for checks)."""
        return [r for _, col in self.temporal[entity][component] for r in col.to_pylist()]

    def text(self, entity: str) -> str | None:
        doc = self.static.get(entity, {}).get("TextDocument:text")
        return None if doc is None else str(doc[0])


def read_recording(path: str | Path) -> RecordingData:
    """Read the first recording of an .rrd file (complete, or cut short without a footer)."""
    try:
        return _read(path)
    except RuntimeError as exc:  # rerun's reader: an empty, damaged or cut-mid-frame file
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"the file is empty, damaged or cut short in the middle of a write (Rerun: {reason})") \
            from None


def _read(path: str | Path) -> RecordingData:
    with warnings.catch_warnings():  # a file cut short (killed run) has no footer: fine for a full scan
        warnings.simplefilter("ignore")
        reader = rr.chunk.RrdReader(str(path))
    stores = reader.recordings()
    if not stores:
        raise ValueError(f"{path}: no recording in this file")
    store = stores[0]
    temporal: dict[str, dict[str, list[tuple[np.ndarray, pa.Array]]]] = {}
    static: dict[str, dict[str, Any]] = {}
    for chunk in reader.stream(store=store).to_chunks():
        entity = chunk.entity_path.lstrip("/")
        rb = chunk.to_record_batch()
        names = [nm for nm in rb.schema.names if ":" in nm and not nm.startswith("rerun.")]
        if chunk.is_static:
            comp = static.setdefault(entity, {})
            for nm in names:
                comp[nm] = rb.column(nm).to_pylist()[-1]
            continue
        if TIMELINE not in rb.schema.names:
            continue
        t = rb.column(TIMELINE).cast(pa.int64()).to_numpy().astype(np.float64) * 1e-9
        for nm in names:
            temporal.setdefault(entity, {}).setdefault(nm, []).append((t, rb.column(nm)))
    for comps in temporal.values():
        for nm, parts in comps.items():
            parts.sort(key=lambda part: float(part[0][0]) if part[0].size else 0.0)
            comps[nm] = parts
    return RecordingData(temporal, static, store.recording_id, getattr(store, "application_id", None))


def time_range(path: str | Path) -> tuple[int, int] | None:
    """(first, last) time in ns on the ``time`` timeline of the first recording, or None if it has none.

    One pass over the chunks' time columns (no component is decoded): what a viewer must have
    received before it can show the whole run.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reader = rr.chunk.RrdReader(str(path))
    stores = reader.recordings()
    if not stores:
        return None
    lo: int | None = None
    hi: int | None = None
    for chunk in reader.stream(store=stores[0]).to_chunks():
        if chunk.is_static or TIMELINE not in chunk.timeline_names:
            continue
        t = chunk.to_record_batch().column(TIMELINE).cast(pa.int64()).to_numpy()
        if t.size:
            lo = int(t.min()) if lo is None else min(lo, int(t.min()))
            hi = int(t.max()) if hi is None else max(hi, int(t.max()))
    return None if lo is None or hi is None else (lo, hi)
