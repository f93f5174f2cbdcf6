"""Arrow fast paths for the recorder: columns built with numpy and sent as one record batch.

The SDK's archetype ``.columns()`` converts line strips one Python object per strip (about 10 us
each, 0.1 s per block of a 100-agent formation); these build the same Arrow arrays with numpy.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr

from guidance.graph import FloatArray

TIMELINE = "time"


class NoPandas:
    """An import hook that hides pandas, for pyarrow's one-time "is pandas here?" check."""

    def find_spec(self, name: str, path: Any = None, target: Any = None) -> None:
        if name == "pandas" or name.startswith("pandas."):
            raise ImportError("pandas is not needed to record")


def skip_pyarrow_pandas_check() -> None:
    """Spare the recording the import of pandas (0.4 s on the development machine).

    pyarrow imports pandas, if it is installed, on its first conversion of any data, only to ask
    whether the data are pandas objects; the recorder never passes any. When pandas is not
    imported yet, let that one check find no pandas. Explicit pandas conversions (to_pandas,
    from_pandas) still import it as usual, after which pyarrow recognises pandas objects again.
    """
    if "pandas" in sys.modules:
        return
    hook = NoPandas()
    sys.meta_path.insert(0, hook)
    try:
        pa.array([0.0])
    except ImportError:  # an older pyarrow that raises instead of remembering
        pass
    finally:
        sys.meta_path.remove(hook)


skip_pyarrow_pandas_check()

# arrow fast paths ---------------------------------------------------------------------------
# The SDK's archetype ``.columns()`` converts line strips one Python object per strip (about 10 us
# each, 0.1 s per block of a 100-agent formation); these build the same Arrow arrays with numpy.
F32 = pa.field("item", pa.float32(), nullable=False)
VEC3 = pa.list_(F32, 3)
QUAT = pa.list_(F32, 4)
STRIP = pa.list_(pa.field("item", VEC3, nullable=False))
SCALAR_META = {"rerun:archetype": "rerun.archetypes.Scalars", "rerun:component": "Scalars:scalars",
                "rerun:component_type": "rerun.components.Scalar", "rerun:kind": "data"}


class ArrowBatch:
    """A ready Arrow array as a component batch."""

    __slots__ = ("array",)

    def __init__(self, array: pa.Array):
        self.array = array

    def as_arrow_array(self) -> pa.Array:
        return self.array


def vec(a: np.ndarray, size: int = 3) -> pa.Array:
    flat = pa.array(np.ascontiguousarray(a, dtype=np.float32).reshape(-1))
    return pa.FixedSizeListArray.from_arrays(flat, type=VEC3 if size == 3 else QUAT)


def strips(seg: np.ndarray) -> pa.Array:
    """(S, L, 3) -> S line strips of L points each."""
    S, L = seg.shape[0], seg.shape[1]
    offsets = pa.array(np.arange(S + 1, dtype=np.int32) * L)
    return pa.ListArray.from_arrays(offsets, vec(seg.reshape(-1, 3)), type=STRIP)


def column(descriptor: Any, array: pa.Array, rows: int) -> rr.ComponentColumn:
    """``rows`` equal partitions of ``array`` (one per sample)."""
    per_row = len(array) // max(rows, 1)
    return rr.ComponentColumn(descriptor, ArrowBatch(array), offsets=np.arange(rows + 1, dtype=np.int32) * per_row)


POSITIONS = rr.Points3D.descriptor_positions()
STRIPS = rr.LineStrips3D.descriptor_strips()
STRIP_COLORS = rr.LineStrips3D.descriptor_colors()
TRANSLATION = rr.Transform3D.descriptor_translation()
QUATERNION = rr.Transform3D.descriptor_quaternion()
BOX_CENTERS = rr.Boxes3D.descriptor_centers()
BOX_QUATERNIONS = rr.Boxes3D.descriptor_quaternions()
SCALARS = rr.Scalars.descriptor_scalars()
ARROW_ORIGINS = rr.Arrows3D.descriptor_origins()
ARROW_VECTORS = rr.Arrows3D.descriptor_vectors()


def pad3(a: FloatArray) -> np.ndarray:
    """(..., m) -> (..., 3) float32 with z = 0 for planar data."""
    if a.shape[-1] == 3:
        return np.asarray(a, dtype=np.float32)
    out = np.zeros((*a.shape[:-1], 3), dtype=np.float32)
    out[..., : a.shape[-1]] = a
    return out


def ui(points: float) -> float:
    """A radius in UI points (constant on screen, whatever the scene's scale)."""
    return -abs(points)


class Batches:
    """The columns of one block, grouped by their time column, sent as one record batch each.

    Rerun makes one chunk per entity from a record batch, exactly as ``send_columns`` does, but in
    one call: the per-call cost (about 0.2 ms) is paid once per block, not once per entity.
    """

    def __init__(self, t: FloatArray):
        self.t = t
        self.groups: dict[bytes, tuple[np.ndarray, list[pa.Field], list[pa.Array]]] = {}

    def add(self, rows: np.ndarray, entity: str, descriptor: Any, values: pa.Array, per_row: int) -> None:
        """``values`` holds ``per_row`` instances for each selected row (sample) of the block."""
        key = rows.tobytes()
        if key not in self.groups:
            self.groups[key] = (rows, [], [])
        _, fields, arrays = self.groups[key]
        count = int(rows.sum())
        offsets = pa.array(np.arange(count + 1, dtype=np.int32) * per_row)
        meta = {"rerun:entity_path": f"/{entity}", "rerun:component": descriptor.component, "rerun:kind": "data"}
        if descriptor.archetype:
            meta["rerun:archetype"] = descriptor.archetype
        if descriptor.component_type:
            meta["rerun:component_type"] = descriptor.component_type
        fields.append(pa.field(f"/{entity}:{descriptor.component}", pa.list_(values.type), metadata=meta))
        arrays.append(pa.ListArray.from_arrays(offsets, values))

    def scalars(self, rows: np.ndarray, entity: str, values: np.ndarray) -> None:
        """(K_rows,) values give one series, (K_rows, m) give m series."""
        v = np.ascontiguousarray(values, dtype=np.float64)
        self.add(rows, entity, SCALARS, pa.array(v.reshape(-1)), 1 if v.ndim == 1 else v.shape[1])

    def send(self, rec: rr.RecordingStream) -> None:
        for rows, fields, arrays in self.groups.values():
            ns = np.round(self.t[rows] * 1e9).astype(np.int64)
            time_field = pa.field(TIMELINE, pa.duration("ns"), nullable=False,
                                  metadata={"rerun:index_name": TIMELINE, "rerun:kind": "index"})
            batch = pa.RecordBatch.from_arrays([pa.array(ns, type=pa.duration("ns")), *arrays],
                                               schema=pa.schema([time_field, *fields]))
            rec.send_record_batch(batch)
