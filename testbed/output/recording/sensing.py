"""What the recorded agent measures (an imperfect network): its believed neighbour positions
beside the true ones in the world view, lost links dimmed.

Entities: ``world/sensing/measured`` (a segment from the agent to where it believes each
neighbour is: orange while it holds a measurement, dim grey where the edge is lost to it) and
``world/sensing/true`` (thin white segments to where they are). Both exist only under an
imperfect network (the plant's ``sensed_*`` extras).
"""

from __future__ import annotations

import numpy as np
import pyarrow as pa
import rerun as rr

from testbed.loop import Block
from testbed.output.recording.arrow import STRIP_COLORS, STRIPS, Batches, pad3, strips, ui

MEASURED = 0xFF8C00FF  # orange, opaque (RGBA)
LOST = 0x80808040  # grey, mostly transparent
TRUE = 0xFFFFFFA0


def log_sensing_style(rec: rr.RecordingStream) -> None:
    rec.log("world/sensing/measured", rr.LineStrips3D.from_fields(radii=ui(1.5)), static=True)
    rec.log("world/sensing/true", rr.LineStrips3D.from_fields(radii=ui(0.75)), static=True)


def add_sensing(out: Batches, block: Block, P: np.ndarray, agent: int) -> None:
    """The recorded agent's segments at every sample of the block (P (K, n, 3) the positions)."""
    x = block.extras
    if "sensed_neighbours" not in x:
        return
    K = len(block)
    believed = pad3(np.asarray(x["sensed_neighbours"], dtype=np.float64))  # (K, d, m) -> (K, d, 3)
    true = pad3(np.asarray(x["true_neighbours"], dtype=np.float64))
    seen = np.asarray(x["sensed_seen"], dtype=np.float64).reshape(K, -1) > 0
    d = seen.shape[1]
    if d == 0:
        return
    me = np.repeat(P[:, agent : agent + 1], d, axis=1)
    full = np.ones(K, dtype=bool)
    # a lost edge has no measurement: its segment runs to the true neighbour, dimmed
    ends = np.where(seen[..., None], believed, true)
    out.add(full, "world/sensing/measured", STRIPS, strips(np.stack([me, ends], axis=2).reshape(-1, 2, 3)), d)
    colors = np.where(seen, MEASURED, LOST).astype(np.uint32).reshape(-1)
    out.add(full, "world/sensing/measured", STRIP_COLORS, pa.array(colors, type=pa.uint32()), d)
    out.add(full, "world/sensing/true", STRIPS, strips(np.stack([me, true], axis=2).reshape(-1, 2, 3)), d)
    out.add(full, "world/sensing/true", STRIP_COLORS, pa.array(np.full(K * d, TRUE, np.uint32), type=pa.uint32()), d)
