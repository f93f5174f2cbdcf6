"""The recording of a run: ``DIR/recording.rrd``, a Rerun file with a default layout.

The :class:`Recorder` is an observer of the simulation loop. It receives blocks of samples
(columns over time) and sends each block at once as columns: one chunk per entity, built with
numpy and sent as one Arrow record batch per block (the columnar path of ``send_columns``
without its per-call cost), never one ``log`` per sample. Rerun's writer thread puts each block
on disk within its flush tick (0.2 s), and :meth:`Recorder.close` (called whatever the run's
outcome) flushes and finishes the file, so a run that stops early (diverged, interrupted,
raised, even killed) leaves a readable file with everything up to its last block.

The file is deterministic: an explicit stream (never the global one), a recording id derived
from the scenario name and seed, no wall-clock timeline and no wall-clock values (the summary
document leaves out ``timing``), so the same run gives a file with the same content
(``rerun rrd compare a.rrd b.rrd`` exits 0).

Entity paths (a contract; docs/recordings.md), on the ``time`` timeline (a duration in seconds):

- ``world/agents`` (points, labels 1..n, the paper's colours), ``world/trails``, ``world/edges``
  (coloured by relative distance error), ``world/desired`` (the desired shape at its best-fit
  pose, a ghost), ``world/start`` (crosses); with vehicles ``world/vehicles/<i>`` (transforms with
  a body box) and the ideal twin ``world/ideal/agents`` and ``world/ideal/trails``.
- ``errors/squared/<k>``, ``errors/distance/<k>`` per edge "i-j"; ``speed/<i>`` per agent;
  ``estimator/mu_hat/<k>`` and ``estimator/mu/<k>``; ``energy/V``; ``motion/speed_target/<i>``;
  ``accel/<i>/desired`` and ``accel/<i>/tracked`` (x, y[, z] series); ``tracking/gap_to_ideal/<i>``.
- Static text documents ``scenario`` (YAML), ``analysis`` and ``summary`` (markdown).

Large formations (more than :data:`PER_AGENT_LIMIT` agents) keep the number of entities bounded:
per-agent and per-edge series are replaced by summaries (``speed/max``, ``speed/mean``,
``speed/min``, ``errors/squared/max_abs``, ``errors/distance/max_abs``, ``errors/distance/rms``,
``estimator/mu_hat_error/max_abs``, ``accel/desired/max_norm``, ``accel/tracking_error/max_norm``,
``tracking/gap_to_ideal/max``, ``tracking/gap_to_ideal/mean``), vehicles are one entity
``world/vehicles`` of boxes, labels are hidden (shown on hover) and the world entities are
decimated in time to a fixed budget of points and segments.
"""

from __future__ import annotations

import math
import re
import sys
import uuid
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa  # type: ignore[import-untyped]
import rerun as rr
import rerun.blueprint as rrb
import yaml

from guidance.graph import FloatArray

if TYPE_CHECKING:
    from testbed.build import Built
    from testbed.loop import Block


class _NoPandas:
    """An import hook that hides pandas, for pyarrow's one-time "is pandas here?" check."""

    def find_spec(self, name: str, path: Any = None, target: Any = None) -> None:
        if name == "pandas" or name.startswith("pandas."):
            raise ImportError("pandas is not needed to record")


def _skip_pyarrow_pandas_check() -> None:
    """Spare the recording the import of pandas (0.4 s on the development machine).

    pyarrow imports pandas, if it is installed, on its first conversion of any data, only to ask
    whether the data are pandas objects; the recorder never passes any. When pandas is not
    imported yet, let that one check find no pandas. Explicit pandas conversions (to_pandas,
    from_pandas) still import it as usual, after which pyarrow recognises pandas objects again.
    """
    if "pandas" in sys.modules:
        return
    hook = _NoPandas()
    sys.meta_path.insert(0, hook)
    try:
        pa.array([0.0])
    except ImportError:  # an older pyarrow that raises instead of remembering
        pass
    finally:
        sys.meta_path.remove(hook)


_skip_pyarrow_pandas_check()

APPLICATION_ID = "formation-testbed"
TIMELINE = "time"
PER_AGENT_LIMIT = 50  # above this many agents: summary series instead of one per agent/edge
TRAIL_BUDGET = 250_000  # trail points over the whole run (decimated in time beyond it)
SEGMENT_BUDGET = 250_000  # edge and ghost segments over the whole run (decimated beyond it)
RANGE_FROM = 0.1  # plots' y ranges fit the samples after this fraction of the duration
NAMESPACE = uuid.UUID("3f9a4c52-4a43-5b0e-9d1b-6f7e1c0a2b11")  # fixed: recording ids from name + seed

# The paper's colours for agents 1-6 (red, green, blue, black, magenta, cyan), darkened where
# pure RGB is unreadable on white; then a palette (matplotlib's tab10 without its reds/greens/blues).
PAPER_COLORS: tuple[tuple[int, int, int], ...] = (
    (220, 0, 0), (0, 150, 0), (0, 0, 230), (0, 0, 0), (210, 0, 210), (0, 180, 200),
)
PALETTE: tuple[tuple[int, int, int], ...] = (
    (255, 127, 14), (148, 103, 189), (140, 86, 75), (227, 119, 194), (127, 127, 127),
    (188, 189, 34), (23, 190, 207), (31, 119, 180), (44, 160, 44), (214, 39, 40),
)
AXIS_COLORS: tuple[tuple[int, int, int], ...] = ((214, 39, 40), (44, 160, 44), (31, 119, 180))
AXES = ("x", "y", "z")
GHOST = (90, 90, 90, 110)


def agent_colors(n: int) -> np.ndarray:
    """(n, 3) uint8: the paper's colours for agents 1-6, then the palette, cycled."""
    cols = [PAPER_COLORS[i] if i < len(PAPER_COLORS) else PALETTE[(i - len(PAPER_COLORS)) % len(PALETTE)]
            for i in range(n)]
    return np.asarray(cols, dtype=np.uint8).reshape(n, 3)


def edge_colors(E: int) -> np.ndarray:
    """(E, 3) uint8: distinct colours for the per-edge series."""
    return np.asarray([PALETTE[k % len(PALETTE)] for k in range(E)], dtype=np.uint8).reshape(E, 3)


# green (exact) -> yellow -> red (>= 10 % of the edge length), on a log scale from 0.01 %
_ERROR_STOPS = np.array([[0, 170, 0], [150, 200, 0], [240, 200, 0], [245, 120, 0], [220, 0, 0]], dtype=np.float64)
ERROR_LOG_RANGE = (-4.0, -1.0)  # log10 of |distance error| / d_k mapped to green .. red
_LUT_SIZE = 256


def _error_lut() -> np.ndarray:
    x = np.linspace(0.0, len(_ERROR_STOPS) - 1, _LUT_SIZE)
    i = np.minimum(x.astype(np.intp), len(_ERROR_STOPS) - 2)
    f = (x - i)[:, None]
    rgb: np.ndarray = ((1 - f) * _ERROR_STOPS[i] + f * _ERROR_STOPS[i + 1]).round().astype(np.uint8)
    return rgb


_ERROR_RGB = _error_lut()


def _error_index(relative_error: FloatArray) -> np.ndarray:
    with np.errstate(all="ignore"):
        lo, hi = ERROR_LOG_RANGE
        x = (np.log10(np.abs(relative_error)) - lo) * ((_LUT_SIZE - 1) / (hi - lo))
    x = np.nan_to_num(x, nan=_LUT_SIZE - 1, posinf=_LUT_SIZE - 1, neginf=0.0)
    out: np.ndarray = np.clip(x, 0, _LUT_SIZE - 1).astype(np.intp)
    return out


def error_colors(relative_error: FloatArray) -> np.ndarray:
    """uint8 RGB for |distance error| / d_k (any shape): log scale, 1e-4 green, 1e-1 and above red."""
    out: np.ndarray = _ERROR_RGB[_error_index(relative_error)]
    return out


def application_id(name: str) -> str:
    """``formation-testbed-<scenario>`` (Rerun 0.41 wants letters, digits, - and _ only)."""
    return f"{APPLICATION_ID}-" + re.sub(r"[^A-Za-z0-9_-]", "_", name)


def recording_id(name: str, seed: int) -> uuid.UUID:
    """The recording id of a run: the same scenario name and seed give the same id."""
    return uuid.uuid5(NAMESPACE, f"{name}/seed={seed}")


def best_fit_shape(shape: FloatArray, p: FloatArray) -> FloatArray:
    """The desired shape (n, m) moved onto positions p (K, n, m) by a proper rigid motion.

    Kabsch/Procrustes per sample, vectorised over samples: the rotation (no reflection) and
    translation that minimise the squared distances. Non-finite samples give NaN.
    """
    K, n, m = p.shape
    out = np.full((K, n, m), np.nan)
    ok = np.isfinite(p).all(axis=(1, 2))
    if not ok.any():
        return out
    q = p[ok]
    s0 = shape - shape.mean(axis=0)
    qc = q.mean(axis=1, keepdims=True)
    H = np.matmul(s0.T, q - qc)  # (K, m, m) covariance of the shape (rows) and the positions
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(np.matmul(U, Vt)))
    d[d == 0] = 1.0
    Vt[:, -1, :] *= d[:, None]
    R = np.matmul(U, Vt)  # maps shape coordinates (rows) to the positions' frame
    out[ok] = np.matmul(s0, R) + qc
    return out


def _pad3(a: FloatArray) -> np.ndarray:
    """(..., m) -> (..., 3) float32 with z = 0 for planar data."""
    if a.shape[-1] == 3:
        return np.asarray(a, dtype=np.float32)
    out = np.zeros((*a.shape[:-1], 3), dtype=np.float32)
    out[..., : a.shape[-1]] = a
    return out


# -- arrow fast paths ---------------------------------------------------------------------------
# The SDK's archetype ``.columns()`` converts line strips one Python object per strip (about 10 us
# each, 0.1 s per block of a 100-agent formation); these build the same Arrow arrays with numpy.
_F32 = pa.field("item", pa.float32(), nullable=False)
_VEC3 = pa.list_(_F32, 3)
_QUAT = pa.list_(_F32, 4)
_STRIP = pa.list_(pa.field("item", _VEC3, nullable=False))
_SCALAR_META = {"rerun:archetype": "rerun.archetypes.Scalars", "rerun:component": "Scalars:scalars",
                "rerun:component_type": "rerun.components.Scalar", "rerun:kind": "data"}


class _Arrow:
    """A ready Arrow array as a component batch."""

    __slots__ = ("array",)

    def __init__(self, array: pa.Array):
        self.array = array

    def as_arrow_array(self) -> pa.Array:
        return self.array


def _vec(a: np.ndarray, size: int = 3) -> pa.Array:
    flat = pa.array(np.ascontiguousarray(a, dtype=np.float32).reshape(-1))
    return pa.FixedSizeListArray.from_arrays(flat, type=_VEC3 if size == 3 else _QUAT)


def _strips(seg: np.ndarray) -> pa.Array:
    """(S, L, 3) -> S line strips of L points each."""
    S, L = seg.shape[0], seg.shape[1]
    offsets = pa.array(np.arange(S + 1, dtype=np.int32) * L)
    return pa.ListArray.from_arrays(offsets, _vec(seg.reshape(-1, 3)), type=_STRIP)


def rgba32(colors: np.ndarray, alpha: int = 255) -> np.ndarray:
    """(N, 3) or (N, 4) uint8 -> (N,) uint32 0xRRGGBBAA, Rerun's colour encoding."""
    c = np.asarray(colors, dtype=np.uint32)
    a = c[:, 3] if c.shape[1] == 4 else np.uint32(alpha)
    out: np.ndarray = (c[:, 0] << 24) | (c[:, 1] << 16) | (c[:, 2] << 8) | a
    return out


_ERROR_RGBA = rgba32(_ERROR_RGB)


def _column(descriptor: Any, array: pa.Array, rows: int) -> rr.ComponentColumn:
    """``rows`` equal partitions of ``array`` (one per sample)."""
    per_row = len(array) // max(rows, 1)
    return rr.ComponentColumn(descriptor, _Arrow(array), offsets=np.arange(rows + 1, dtype=np.int32) * per_row)


_POSITIONS = rr.Points3D.descriptor_positions()
_STRIPS = rr.LineStrips3D.descriptor_strips()
_STRIP_COLORS = rr.LineStrips3D.descriptor_colors()
_TRANSLATION = rr.Transform3D.descriptor_translation()
_QUATERNION = rr.Transform3D.descriptor_quaternion()
_BOX_CENTERS = rr.Boxes3D.descriptor_centers()
_BOX_QUATERNIONS = rr.Boxes3D.descriptor_quaternions()
_SCALARS = rr.Scalars.descriptor_scalars()


def _fmt(x: Any) -> str:
    if isinstance(x, float):
        return f"{x:.6g}"
    if isinstance(x, list | tuple):
        return "[" + ", ".join(_fmt(v) for v in x) + "]"
    return str(x)


def analysis_markdown(built: Built) -> str:
    """The analysis of the framework and law (built.analysis) as a markdown document."""
    scn = built.scenario
    f = built.formation
    a = dict(built.analysis)
    lines = [f"# {scn.name}", ""]
    if scn.description:
        lines += [scn.description.strip(), ""]
    plant = scn.plant if isinstance(scn.plant, str) else "vehicles"
    lines += [f"- **law** {scn.guidance.law} (c1 = {_fmt(scn.guidance.c1)}, c2 = {_fmt(scn.guidance.c2)}), "
              f"**plant** {plant}, **{f.n} agents**, **{f.graph.num_edges} edges**, {scn.dimension}D"]
    if "rigid" in a:
        lines.append(
            f"- **rigidity**: {'infinitesimally rigid' if a.get('rigid') else 'NOT rigid'}"
            f"{' and minimal' if a.get('minimally_rigid') else ''} "
            f"(rank {a.get('rigidity_rank')} of {a.get('required_rank')})"
        )
    a1 = a.get("assumption1")
    if a1:
        lines.append(f"- **Assumption 1**: {'holds' if a1.get('hurwitz') else 'FAILS'} "
                     f"(largest real eigenvalue of F: {_fmt(a1.get('max_real_eigenvalue'))})")
    if a.get("estimator_bound") is not None:
        lines.append(f"- **estimator bound** on ||e(t)||: {_fmt(a['estimator_bound'])}")
    speeds = a.get("predicted_speeds")
    if speeds:
        lines.append("- **predicted steady speeds**: " + ", ".join(f"{i + 1}: {s:.4f}" for i, s in enumerate(speeds)))
    pm = a.get("predicted_motion")
    if pm:
        lines.append(f"- **predicted motion**: centroid speed {_fmt(pm.get('centroid_speed'))}, "
                     f"angular speed {_fmt(pm.get('angular_speed'))} rad/s")
    for w in a.get("warnings") or []:
        lines.append(f"- warning: {w}")
    if f.graph.num_edges <= 60:
        lines += ["", "| edge | d_k | mu_k |", "|---|---|---|"]
        for name, d, mu in zip(f.graph.edge_names(), f.d_head, f.mismatch, strict=True):
            lines.append(f"| {name} | {d:.6g} | {mu:.6g} |")
    shown = {"rigid", "minimally_rigid", "rigidity_rank", "required_rank", "assumption1", "estimator_bound",
             "predicted_speeds", "warnings"}
    rest = {k: v for k, v in a.items() if k not in shown and v is not None}
    if rest:
        lines += ["", "## all values", "", "```yaml", yaml.safe_dump(_plain(rest), sort_keys=False).rstrip(), "```"]
    return "\n".join(lines) + "\n"


def summary_markdown(summary: Mapping[str, Any] | None) -> str:
    """Final metrics and expectations as markdown; wall-clock values are left out (determinism)."""
    if summary is None:
        return ("# summary\n\nThe run raised before it could be summarised; "
                "the recording holds every sample up to then.\n")
    final = summary.get("final", {})
    lines = [f"# {summary.get('name', '')}: {summary.get('status', '')}", ""]
    if "passed" in summary:
        lines.append(f"- **passed**: {summary['passed']}")
    lines.append(f"- **simulated** {_fmt(final.get('time'))} s, {summary.get('steps')} steps, "
                 f"{summary.get('samples')} samples")
    if "failure" in summary:
        fl = summary["failure"]
        lines.append(f"- **stopped** at t = {_fmt(fl.get('time'))} s: {fl.get('reason')}")
    for key in ("max_abs_distance_error", "max_abs_squared_error", "mu_hat_error", "centroid_speed",
                "angular_speed", "max_speed", "time_to_1pct"):
        if final.get(key) is not None:
            lines.append(f"- {key}: {_fmt(final[key])}")
    if final.get("speeds") is not None and len(final["speeds"]) <= PER_AGENT_LIMIT:
        lines.append("- speeds: " + ", ".join(f"{i + 1}: {_fmt(s)}" for i, s in enumerate(final["speeds"])))
    tracking = summary.get("tracking")
    if isinstance(tracking, dict):
        worst = {key: max(val) if isinstance(val, list) and val else val for key, val in tracking.items()
                 if key in ("max_gap_to_ideal", "accel_rms_error", "accel_max_error", "saturated_fraction")}
        lines.append("- tracking (worst agent): " + ", ".join(f"{k} {_fmt(v)}" for k, v in worst.items()))
    exp = summary.get("expect") or []
    if exp:
        lines += ["", "| | metric | condition | value |", "|---|---|---|---|"]
        for e in exp:
            cond = " ".join(f"{k} {e[k]}" for k in ("below", "above", "near", "tol", "equals") if k in e)
            value = e.get("error") or _fmt(e.get("value"))
            lines.append(f"| {'pass' if e.get('passed') else '**FAIL**'} | {e.get('metric')} | {cond} | {value} |")
    return "\n".join(lines) + "\n"


def _plain(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, np.generic):
        return x.item()
    return x


def _ui(points: float) -> float:
    """A radius in UI points (constant on screen, whatever the scene's scale)."""
    return -abs(points)


@dataclass
class _Layout:
    """What the default blueprint shows, decided from the scenario before the first sample."""

    planar: bool
    estimator: bool
    motion: bool
    second_order: bool
    vehicles: bool
    per_agent: bool
    energy: bool
    p0: np.ndarray  # where the camera looks: the start, and the end once the run is over
    scale: float
    t_range: tuple[float, float] = (0.0, 1.0)  # the plots' time axis
    start: np.ndarray | None = None  # the start positions, framed with p0 when near
    velocity: np.ndarray | None = None  # the formation's mean velocity at p0 (where the camera goes)


class _Batches:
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
        self.add(rows, entity, _SCALARS, pa.array(v.reshape(-1)), 1 if v.ndim == 1 else v.shape[1])

    def send(self, rec: rr.RecordingStream) -> None:
        for rows, fields, arrays in self.groups.values():
            ns = np.round(self.t[rows] * 1e9).astype(np.int64)
            time_field = pa.field(TIMELINE, pa.duration("ns"), nullable=False,
                                  metadata={"rerun:index_name": TIMELINE, "rerun:kind": "index"})
            batch = pa.RecordBatch.from_arrays([pa.array(ns, type=pa.duration("ns")), *arrays],
                                               schema=pa.schema([time_field, *fields]))
            rec.send_record_batch(batch)


class Recorder:
    """Writes ``recording.rrd`` as blocks arrive; ``close(summary)`` finishes the file.

    Cheap by construction: per block, arrays computed by numpy over the whole block (no Python
    loop over samples, a loop over entities only to name the columns) and one record batch sent.
    """

    def __init__(self, built: Built, path: str | Path, *, blueprint: bool = True):
        from testbed.scenario import resolved_dict

        self.built = built
        self.path = Path(path)
        scn = built.scenario
        f = built.formation
        law = built.law
        self.n, self.m, self.E = f.n, f.dimension, f.graph.num_edges
        self.tails = np.asarray(f.graph.tails)
        self.heads = np.asarray(f.graph.heads)
        self.d = np.asarray(f.d_head, dtype=np.float64)
        self.shape = np.asarray(f.shape, dtype=np.float64)
        self.mu = np.asarray(f.mismatch, dtype=np.float64)
        self.edge_names = f.graph.edge_names()
        self.colors = agent_colors(self.n)
        self.per_agent = self.n <= PER_AGENT_LIMIT
        self.second_order = getattr(law, "order", 2) == 2
        self.estimator = law.mu_hat(law.initial_state()) is not None
        speeds = built.analysis.get("predicted_speeds")
        self.speed_targets = None if speeds is None else np.asarray(speeds, dtype=np.float64)
        self.vehicles = scn.plant not in ("ideal", None)
        self.trails = bool(getattr(scn.record, "trails", True))
        expected = self._expected_samples()
        self.trail_stride = max(1, math.ceil(self.n * expected / TRAIL_BUDGET))
        self.world_stride = max(1, math.ceil(max(self.E, 1) * expected / SEGMENT_BUDGET))
        self.samples = 0  # samples received so far (the index of the next one)
        self.t_first: float | None = None
        self.t_last: float | None = None
        self._extras_styled: set[str] = set()
        self._trail_last: dict[str, np.ndarray] = {}
        self._p_last: np.ndarray | None = None
        self._v_last: np.ndarray | None = None
        # y ranges of the plots over the last 90 % of the run (the default layout's axes)
        self.range_from = RANGE_FROM * scn.sim.duration
        self._ranges: dict[str, tuple[float, float]] = {}
        self.closed = False

        # one application per scenario: the viewer keeps one layout per application, and this
        # layout (camera, axis ranges) belongs to this scenario
        self.rec = rr.RecordingStream(
            application_id(scn.name), recording_id=recording_id(scn.name, scn.initial.seed),
            send_properties=False,
        )
        self.rec.set_log_time_enabled(False)
        self.rec.set_log_tick_enabled(False)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        layout = _Layout(
            planar=self.m == 2, estimator=self.estimator, motion=self.speed_targets is not None,
            second_order=self.second_order, vehicles=self.vehicles, per_agent=self.per_agent,
            energy=self._has_energy(), p0=np.asarray(built.p0, dtype=np.float64),
            scale=float(self.d.max(initial=1.0)), t_range=(0.0, float(scn.sim.duration)),
        )
        self.layout = layout
        self.blueprint = blueprint
        self.rec.save(self.path, default_blueprint=default_blueprint(layout) if blueprint else None)
        self.rec.send_recording_name(f"{scn.name} (seed {scn.initial.seed})")
        self._log_static(yaml.safe_dump(resolved_dict(scn), sort_keys=False), analysis_markdown(built))
        self.rec.flush()

    # -- setup --------------------------------------------------------------------------------

    def _has_energy(self) -> bool:
        """Whether the law gives a Lyapunov function here (NaN at the start means never)."""
        law = self.built.law
        with np.errstate(all="ignore"):
            try:
                V = law.lyapunov(np.asarray(self.built.p0), np.asarray(self.built.v0), law.initial_state())
            except Exception:  # a law without one: nothing to plot
                return False
        return bool(np.isfinite(V))

    def _expected_samples(self) -> int:
        from testbed.run import default_record_every

        scn = self.built.scenario
        steps = max(1, round(scn.sim.duration / scn.sim.dt))
        every = default_record_every(scn)
        return steps // every + 1 + int(steps % every != 0)  # as the loop samples: 0, every, ..., the last

    def _log_static(self, scenario_yaml: str, analysis_md: str) -> None:
        rec = self.rec
        n, m = self.n, self.m
        labels = [str(i + 1) for i in range(n)]
        rec.log("scenario", rr.TextDocument(scenario_yaml, media_type="text/plain"), static=True)
        rec.log("analysis", rr.TextDocument(analysis_md, media_type="text/markdown"), static=True)
        rec.log("world/agents", rr.Points3D.from_fields(
            colors=self.colors, labels=labels, radii=_ui(5.0 if n <= 20 else 3.0 if n <= 200 else 1.5),
            show_labels=self.per_agent,
        ), static=True)
        if self.trails:
            rec.log("world/trails", rr.LineStrips3D.from_fields(colors=self.colors, radii=_ui(0.75)), static=True)
        rec.log("world/edges", rr.LineStrips3D.from_fields(radii=_ui(1.5 if self.E <= 200 else 0.6)), static=True)
        rec.log("world/desired", rr.LineStrips3D.from_fields(colors=[GHOST], radii=_ui(0.75)), static=True)
        # start: a cross per agent, arms along each axis, 3 % of the largest desired distance
        p0 = _pad3(np.asarray(self.built.p0, dtype=np.float64))
        arm = 0.03 * float(self.d.max(initial=1.0))
        eye = np.eye(3, dtype=np.float32)[:m] * arm
        strips = np.stack([p0[:, None, :] - eye[None], p0[:, None, :] + eye[None]], axis=2).reshape(n * m, 2, 3)
        rec.log("world/start", rr.LineStrips3D(strips, colors=np.repeat(self.colors, m, axis=0), radii=_ui(1.0)),
                static=True)
        ecol = edge_colors(self.E)
        if self.per_agent:
            for k, name in enumerate(self.edge_names):
                c = ecol[k]
                rec.log(f"errors/squared/{name}", rr.SeriesLines(colors=c, names=f"e {name}", widths=1.5), static=True)
                rec.log(f"errors/distance/{name}", rr.SeriesLines(colors=c, names=f"|z| - d {name}", widths=1.5),
                        static=True)
                if self.estimator:
                    rec.log(f"estimator/mu_hat/{name}", rr.SeriesLines(colors=c, names=f"mu_hat {name}", widths=2.0),
                            static=True)
                    rec.log(f"estimator/mu/{name}", rr.SeriesLines(colors=[*c, 150], names=f"mu {name}", widths=0.75),
                            static=True)
            for i in range(n):
                c = self.colors[i]
                rec.log(f"speed/{i + 1}", rr.SeriesLines(colors=c, names=f"speed {i + 1}", widths=1.5), static=True)
                if self.speed_targets is not None:
                    rec.log(f"motion/speed_target/{i + 1}",
                            rr.SeriesLines(colors=[*c, 150], names=f"target {i + 1}", widths=0.75), static=True)
                if self.second_order:
                    rec.log(f"accel/{i + 1}/desired", rr.SeriesLines(
                        colors=list(AXIS_COLORS[:m]), names=[f"{i + 1} {a} desired" for a in AXES[:m]],
                        widths=[1.0] * m), static=True)
        else:
            summaries = {
                "speed/max": ((220, 0, 0), "max speed"), "speed/mean": ((0, 0, 0), "mean speed"),
                "speed/min": ((0, 0, 230), "min speed"),
                "errors/squared/max_abs": ((220, 0, 0), "max |e_k|"),
                "errors/distance/max_abs": ((220, 0, 0), "max ||z_k|| - d_k|"),
                "errors/distance/rms": ((0, 0, 230), "rms (||z_k|| - d_k)"),
            }
            if self.estimator:
                summaries["estimator/mu_hat_error/max_abs"] = ((148, 103, 189), "max |mu_hat_k - mu_k|")
            if self.second_order:
                summaries["accel/desired/max_norm"] = ((0, 0, 0), "max ||a_desired||")
            for path, (c, name) in summaries.items():
                rec.log(path, rr.SeriesLines(colors=c, names=name, widths=1.5), static=True)
        rec.log("energy/V", rr.SeriesLines(colors=(0, 0, 0), names="V (Lyapunov)", widths=1.5), static=True)

    def _style_extras(self, keys: Sequence[str]) -> None:
        """Static styles for the vehicle entities, the first time each key shows up."""
        rec = self.rec
        n, m = self.n, self.m
        new = [k for k in keys if k not in self._extras_styled]
        for key in new:
            self._extras_styled.add(key)
            if key == "accel_tracked" and self.per_agent:
                for i in range(n):
                    rec.log(f"accel/{i + 1}/tracked", rr.SeriesLines(
                        colors=list(AXIS_COLORS[:m]), names=[f"{i + 1} {a} tracked" for a in AXES[:m]],
                        widths=[2.0] * m), static=True)
            elif key == "accel_tracked":
                rec.log("accel/tracking_error/max_norm", rr.SeriesLines(
                    colors=(220, 0, 0), names="max ||a_tracked - a_desired||", widths=1.5), static=True)
            elif key == "gap" and self.per_agent:
                for i in range(n):
                    rec.log(f"tracking/gap_to_ideal/{i + 1}", rr.SeriesLines(
                        colors=self.colors[i], names=f"gap {i + 1}", widths=1.5), static=True)
            elif key == "gap":
                rec.log("tracking/gap_to_ideal/max", rr.SeriesLines(colors=(220, 0, 0), names="max gap"), static=True)
                rec.log("tracking/gap_to_ideal/mean", rr.SeriesLines(colors=(0, 0, 0), names="mean gap"), static=True)
            elif key == "saturated":
                rec.log("tracking/saturated", rr.SeriesLines(colors=(148, 103, 189), names="saturated agents",
                                                             widths=1.0), static=True)
            elif key == "accel_desired" and self.per_agent and not self.second_order:
                for i in range(n):
                    rec.log(f"accel/{i + 1}/desired", rr.SeriesLines(
                        colors=list(AXIS_COLORS[:m]), names=[f"{i + 1} {a} desired" for a in AXES[:m]],
                        widths=[1.0] * m), static=True)
            elif key == "accel_desired" and not self.second_order:
                rec.log("accel/desired/max_norm", rr.SeriesLines(colors=(0, 0, 0), names="max ||a_desired||",
                                                                 widths=1.5), static=True)
            elif key == "ideal_p":
                rec.log("world/ideal/agents", rr.Points3D.from_fields(
                    colors=np.concatenate([self.colors, np.full((n, 1), 110, np.uint8)], axis=1),
                    radii=_ui(3.5)), static=True)
                if self.trails:
                    rec.log("world/ideal/trails", rr.LineStrips3D.from_fields(
                        colors=np.concatenate([self.colors, np.full((n, 1), 90, np.uint8)], axis=1),
                        radii=_ui(0.5)), static=True)
            elif key == "quat":
                # a body 3 % of the largest desired distance across, translucent, so that the
                # agent's point and label show through
                size = 0.015 * float(self.d.max(initial=1.0))
                body = np.concatenate([self.colors, np.full((n, 1), 150, np.uint8)], axis=1)
                if self.per_agent:
                    for i in range(n):
                        rec.log(f"world/vehicles/{i + 1}", rr.TransformAxes3D(3.0 * size), static=True)
                        rec.log(f"world/vehicles/{i + 1}/body", rr.Boxes3D(
                            half_sizes=[size, size, 0.3 * size], colors=body[i], fill_mode="solid"),
                            static=True)
                else:
                    rec.log("world/vehicles", rr.Boxes3D.from_fields(
                        half_sizes=[[size, size, 0.3 * size]], colors=body, fill_mode="solid"), static=True)
        if new:
            self.rec.flush(timeout_sec=0.0)

    # -- per block ----------------------------------------------------------------------------

    def on_block(self, block: Block) -> None:
        K = len(block)
        if K == 0 or self.closed:
            return
        n, E = self.n, self.E
        t = np.asarray(block.t, dtype=np.float64)
        if self.t_first is None:
            self.t_first = float(t[0])
        self.t_last = float(t[-1])
        self._p_last = np.asarray(block.p[-1], dtype=np.float64)
        self._v_last = np.asarray(block.v[-1], dtype=np.float64).mean(axis=0)
        index = self.samples + np.arange(K)
        self.samples += K
        if block.extras:
            self._style_extras(list(block.extras))
        out = _Batches(t)

        with np.errstate(all="ignore"):
            p = np.asarray(block.p, dtype=np.float64)
            P = _pad3(p)
            full = np.ones(K, dtype=bool)
            out.add(full, "world/agents", _POSITIONS, _vec(P), n)
            if self.trails:
                self._add_trail(out, "world/trails", P, index)
            # edges coloured by relative distance error, and the desired shape at its best fit
            e = np.asarray(block.squared_errors, dtype=np.float64)
            d_err = np.sqrt(np.maximum(e + self.d * self.d, 0.0)) - self.d  # ||z_k|| - d_k from e_k
            wsel = index % self.world_stride == 0
            if wsel.any() and E:
                cols = _ERROR_RGBA[_error_index(d_err[wsel] / np.maximum(self.d, 1e-300)).reshape(-1)]
                out.add(wsel, "world/edges", _STRIPS, _strips(self._segments(P[wsel])), E)
                out.add(wsel, "world/edges", _STRIP_COLORS, pa.array(cols, type=pa.uint32()), E)
                ghost = _pad3(best_fit_shape(self.shape, p[wsel]))
                out.add(wsel, "world/desired", _STRIPS, _strips(self._segments(ghost)), E)

            v = np.asarray(block.v, dtype=np.float64)
            speed = np.sqrt(np.einsum("kij,kij->ki", v, v))
            u = np.asarray(block.output, dtype=np.float64)
            mu_hat = None if block.mu_hat is None else np.asarray(block.mu_hat, dtype=np.float64)
            # what the trackers are asked for: the vehicles' own column, else the second-order law's output
            a_des = block.extras.get("accel_desired")
            if a_des is not None:
                a_des = np.asarray(a_des, dtype=np.float64).reshape(K, n, -1)
            elif self.second_order:
                a_des = u
            series: list[tuple[str, str, np.ndarray]] = []  # (entity, plot, values (K,) or (K, m))
            if self.per_agent:
                for k, name in enumerate(self.edge_names):
                    series.append((f"errors/squared/{name}", "squared", e[:, k]))
                    series.append((f"errors/distance/{name}", "distance", d_err[:, k]))
                series += [(f"speed/{i + 1}", "speed", speed[:, i]) for i in range(n)]
                if mu_hat is not None:
                    series += [(f"estimator/mu_hat/{name}", "estimator", mu_hat[:, k])
                               for k, name in enumerate(self.edge_names)]
                if a_des is not None:
                    series += [(f"accel/{i + 1}/desired", "accel" if i == 0 else "", a_des[:, i]) for i in range(n)]
            else:
                series += [("speed/max", "speed", speed.max(axis=1)), ("speed/mean", "speed", speed.mean(axis=1)),
                           ("speed/min", "speed", speed.min(axis=1))]
                if E:
                    series += [("errors/squared/max_abs", "squared", np.abs(e).max(axis=1)),
                               ("errors/distance/max_abs", "distance", np.abs(d_err).max(axis=1)),
                               ("errors/distance/rms", "distance", np.sqrt(np.mean(d_err * d_err, axis=1)))]
                if mu_hat is not None and E:
                    series.append(("estimator/mu_hat_error/max_abs", "estimator", np.abs(mu_hat - self.mu).max(axis=1)))
                if a_des is not None:
                    norm = np.sqrt(np.einsum("kij,kij->ki", a_des, a_des)).max(axis=1)
                    series.append(("accel/desired/max_norm", "accel", norm))
            series += self._extra_series(block, a_des)
            for entity, group, values in series:
                out.scalars(full, entity, values)
                if group:
                    self._track(group, t, values)
            V = np.asarray(block.lyapunov, dtype=np.float64)
            ok = np.isfinite(V)
            if ok.any():
                out.scalars(ok, "energy/V", V[ok])
                self._track("energy", t[ok], V[ok])
            self._add_world_extras(out, block, P, index)
        out.send(self.rec)
        if self.samples == K:  # the first block: the constant references start here
            self._send_references(self.t_first)

    def _segments(self, P: np.ndarray) -> np.ndarray:
        """(K, n, 3) positions -> (K E, 2, 3) float32 segments tail-head, edge by edge."""
        # one gather of the interleaved ends t0, h0, t1, h1, ... (14x faster than two strided
        # fancy-index assignments at 100 agents: 0.25 ms instead of 3.5 ms per block)
        ends = np.stack([self.tails, self.heads], axis=1).reshape(-1)
        out: np.ndarray = np.take(np.asarray(P, dtype=np.float32), ends, axis=1).reshape(-1, 2, 3)
        return out

    def _extra_series(self, block: Block, a_des: FloatArray | None) -> list[tuple[str, str, np.ndarray]]:
        """The time series of the vehicle extras (tracked accelerations, gap to the ideal twin)."""
        x = block.extras
        out: list[tuple[str, str, np.ndarray]] = []
        n, K = self.n, len(block)
        if "accel_tracked" in x:
            a = np.asarray(x["accel_tracked"], dtype=np.float64).reshape(K, n, -1)
            if self.per_agent:
                out += [(f"accel/{i + 1}/tracked", "accel" if i == 0 else "", a[:, i]) for i in range(n)]
            elif a_des is not None:
                diff = a - a_des
                out.append(("accel/tracking_error/max_norm", "accel",
                            np.sqrt(np.einsum("kij,kij->ki", diff, diff)).max(axis=1)))
        if "gap" in x:
            gap = np.asarray(x["gap"], dtype=np.float64).reshape(K, n)
            if self.per_agent:
                out += [(f"tracking/gap_to_ideal/{i + 1}", "gap", gap[:, i]) for i in range(n)]
            else:
                out += [("tracking/gap_to_ideal/max", "gap", gap.max(axis=1)),
                        ("tracking/gap_to_ideal/mean", "gap", gap.mean(axis=1))]
        if "saturated" in x:
            sat = np.asarray(x["saturated"], dtype=np.float64).reshape(K, n)
            out.append(("tracking/saturated", "", sat.sum(axis=1)))
        return out

    def _add_world_extras(self, out: _Batches, block: Block, P: np.ndarray, index: np.ndarray) -> None:
        """The ideal twin and the vehicles' attitudes in the world view."""
        x = block.extras
        n, K = self.n, len(block)
        full = np.ones(K, dtype=bool)
        if "ideal_p" in x:
            Q = _pad3(np.asarray(x["ideal_p"], dtype=np.float64).reshape(K, n, -1))
            out.add(full, "world/ideal/agents", _POSITIONS, _vec(Q), n)
            if self.trails:
                self._add_trail(out, "world/ideal/trails", Q, index)
        if "quat" in x:
            q = np.asarray(x["quat"], dtype=np.float64).reshape(K, n, 4)
            xyzw = np.concatenate([q[..., 1:], q[..., :1]], axis=-1).astype(np.float32)  # MuJoCo wxyz -> xyzw
            if self.per_agent:
                for i in range(n):
                    out.add(full, f"world/vehicles/{i + 1}", _TRANSLATION, _vec(P[:, i]), 1)
                    out.add(full, f"world/vehicles/{i + 1}", _QUATERNION, _vec(xyzw[:, i], 4), 1)
            else:
                out.add(full, "world/vehicles", _BOX_CENTERS, _vec(P), n)
                out.add(full, "world/vehicles", _BOX_QUATERNIONS, _vec(xyzw, 4), n)

    def _track(self, group: str, t: FloatArray, values: FloatArray) -> None:
        """Widen the y range of a plot by the finite values at times after ``range_from``."""
        late = t >= self.range_from
        if not late.any():
            return
        v = np.asarray(values)[late]
        v = v[np.isfinite(v)]
        if v.size == 0:
            return
        lo, hi = float(v.min()), float(v.max())
        if group in self._ranges:
            a, b = self._ranges[group]
            lo, hi = min(a, lo), max(b, hi)
        self._ranges[group] = (lo, hi)

    def plot_ranges(self) -> dict[str, tuple[float, float]]:
        """The y ranges of the default layout's plots, padded by 8 % (those with data late in the run)."""
        out = {}
        for group, (lo, hi) in self._ranges.items():
            pad = max(0.08 * (hi - lo), 1e-9 * max(abs(lo), abs(hi)), 1e-12)
            out[group] = (lo - pad, hi + pad)
        return out

    def _add_trail(self, out: _Batches, entity: str, P: np.ndarray, index: np.ndarray) -> None:
        """Each sample (every ``trail_stride``-th) adds one segment per agent, from the previous one.

        The blueprint shows the segments from the start up to the time cursor, so the trail grows
        with the cursor and never lags the agent. The first sample adds a segment of length 0.
        """
        sel = index % self.trail_stride == 0
        if not sel.any():
            return
        pts = P[sel]
        last = self._trail_last.get(entity)
        prev = np.concatenate([(pts[0] if last is None else last)[None], pts[:-1]])
        self._trail_last[entity] = pts[-1].copy()
        strips = np.stack([prev, pts], axis=2).reshape(-1, 2, 3)  # (K, n, 2, 3) -> (K n, 2, 3)
        out.add(sel, entity, _STRIPS, _strips(strips), pts.shape[1])

    def _send_references(self, t: float | None) -> None:
        """The constant references (mu, the predicted speeds) at one time; drawn as lines between."""
        if t is None or not self.per_agent:
            return
        tc = [rr.TimeColumn(TIMELINE, duration=[t])]
        always = np.full(max(self.E, self.n), np.inf)  # the references count for the y ranges whatever t
        if self.estimator:
            self._track("estimator", always[: self.E], self.mu)
        if self.speed_targets is not None:
            self._track("speed", always[: self.n], self.speed_targets)
        if self.estimator:
            for k, name in enumerate(self.edge_names):
                self.rec.send_columns(f"estimator/mu/{name}", indexes=tc,
                                      columns=rr.Scalars.columns(scalars=self.mu[k : k + 1]))
        if self.speed_targets is not None:
            for i in range(self.n):
                self.rec.send_columns(f"motion/speed_target/{i + 1}", indexes=tc,
                                      columns=rr.Scalars.columns(scalars=self.speed_targets[i : i + 1]))

    # -- the end ------------------------------------------------------------------------------

    def close(self, summary: Mapping[str, Any] | None) -> None:
        """Write the summary document and the references' last point, flush and finish the file."""
        if self.closed:
            return
        self.closed = True
        try:
            if self.t_last is not None and self.t_last != self.t_first:
                self._send_references(self.t_last)
            self.rec.log("summary", rr.TextDocument(summary_markdown(summary), media_type="text/markdown"),
                         static=True)
            if self.blueprint and self.samples:
                # the same layout, its plots' y axes fitted to the run after its initial transient
                layout = replace(self.layout, t_range=(self.t_first or 0.0, max(self.t_last or 0.0, 1e-9)),
                                 p0=self._p_last if self._p_last is not None else self.layout.p0,
                                 start=self.layout.p0, velocity=self._v_last,
                                 vehicles=self.layout.vehicles or bool(self._extras_styled))
                self.rec.send_blueprint(default_blueprint(layout, self.plot_ranges()),
                                        make_active=True, make_default=True)
            self.rec.flush()
        finally:
            self.rec.disconnect()  # finishes the file (footer with the chunk manifest)

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close(None)


# -- the default layout -------------------------------------------------------------------------


def _view_id(name: str) -> uuid.UUID:
    return uuid.uuid5(NAMESPACE, f"blueprint/{name}")


def _fixed_ids(container: Any, prefix: str = "root") -> None:
    """Deterministic blueprint ids (the SDK draws random ones), so two files of one run agree."""
    container.id = _view_id(prefix)
    for i, child in enumerate(getattr(container, "contents", None) or []):
        if hasattr(child, "id"):
            _fixed_ids(child, f"{prefix}/{i}")


def _side_view(velocity: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors (formation -> camera, backwards along the travel) for a moving formation:
    the camera beside and a little ahead, so that the trails recede across the view. At rest:
    oblique from above, and no "backwards"."""
    default = np.array([1.0, -1.3, 0.8]) / np.linalg.norm([1.0, -1.3, 0.8])
    if velocity is None or not np.isfinite(velocity).all():
        return default, np.zeros(3)
    v = _pad3(np.asarray(velocity, dtype=np.float64)).astype(np.float64)
    speed = float(np.linalg.norm(v))
    if speed < 1e-6:
        return default, np.zeros(3)
    u = v / speed
    side = np.cross(u, [0.0, 0.0, 1.0])
    if np.linalg.norm(side) < 0.3:  # travelling (nearly) vertically
        side = np.cross(u, [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    up = np.cross(side, u)
    d = side + 0.5 * u + 0.35 * up * np.sign(up[2] or 1.0)
    return d / np.linalg.norm(d), -u


def _eye(layout: _Layout) -> rrb.EyeControls3D | None:
    """A camera on the formation (from above for planar ones) that follows the agents.

    It frames the formation at ``layout.p0`` and, when they are not far away, the start positions
    too (a formation that travels far is framed alone; the trails lead off screen).
    """
    p = _pad3(np.asarray(layout.p0, dtype=np.float64)).astype(np.float64)
    if not np.isfinite(p).all():
        return None
    c = p.mean(axis=0)
    radius = max(float(np.linalg.norm(p - c, axis=1).max(initial=0.0)), 0.5 * layout.scale, 1e-9)
    if layout.start is not None:
        start = _pad3(np.asarray(layout.start, dtype=np.float64)).astype(np.float64)
        far = float(np.linalg.norm(start - c, axis=1).max(initial=0.0)) if np.isfinite(start).all() else np.inf
        if far < 4.0 * radius:
            radius = max(radius, far)
    target = c
    if layout.planar:
        offset = np.array([0.0, -0.05, 1.0]) * 2.6 * radius
    else:
        span = layout.t_range[1] - layout.t_range[0]
        v = layout.velocity
        travelling = v is not None and bool(np.isfinite(v).all()) and float(np.linalg.norm(v)) * span > 2.0 * radius
        side, behind = _side_view(v if travelling else None)
        moving = bool(np.any(behind))
        target = c + 4.0 * radius * behind  # the formation off centre, its trail across the view
        offset = side * (14.0 if moving else 3.5) * radius
    return rrb.EyeControls3D(position=(target + offset).tolist(), look_target=target.tolist(),
                             eye_up=[0.0, 0.0, 1.0], tracking_entity="world/agents")


def default_blueprint(layout: _Layout, ranges: Mapping[str, tuple[float, float]] | None = None) -> rrb.Blueprint:
    """The world view beside two columns of time series, with the text documents in tabs behind it.

    ``ranges`` fixes the y axis of a plot (by group: speed, squared, distance, estimator, energy,
    accel, gap); the recorder passes the ranges of the last 90 % of the run when it closes.
    """
    ranges = ranges or {}
    trails_range = rrb.VisibleTimeRanges(rrb.VisibleTimeRange(
        TIMELINE, start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.cursor_relative()))
    overrides: dict[str, Any] = {"world/trails": trails_range, "world/ideal/trails": trails_range}
    eye = _eye(layout)
    world = rrb.Spatial3DView(
        origin="world", name="world", overrides=overrides, eye_controls=eye,  # type: ignore[arg-type]
        background=rrb.Background(kind="GradientBright"),
    )
    white = rrb.archetypes.PlotBackground(color=[255, 255, 255], show_grid=True)
    legend = rrb.PlotLegend(visible=False)  # colours match the world view; hover a line for its name

    # the whole run on every plot's time axis (by default the viewer centres a window on the cursor)
    t0, t1 = layout.t_range
    axis_x = rrb.TimeAxis(view_range=rr.TimeRange(
        start=rrb.TimeRangeBoundary.absolute(seconds=t0), end=rrb.TimeRangeBoundary.absolute(seconds=t1)))

    def series(name: str, contents: str | list[str], group: str) -> rrb.TimeSeriesView:
        axis_y = rrb.ScalarAxis(range=ranges[group]) if group in ranges else None
        return rrb.TimeSeriesView(origin="/", contents=contents, name=name, background=white, plot_legend=legend,
                                  axis_x=axis_x, axis_y=axis_y)

    plots = [series("speeds" + (" (thin: predicted)" if layout.motion else ""), ["speed/**", "motion/**"], "speed"),
             series("squared errors e_k", "errors/squared/**", "squared")]
    if layout.estimator:
        plots.append(series("mu_hat (thin: mu)", "estimator/**", "estimator"))
    plots.append(series("distance errors ||z_k|| - d_k", "errors/distance/**", "distance"))
    if layout.energy:
        plots.append(series("Lyapunov function V", "energy/**", "energy"))
    if layout.second_order or layout.vehicles:
        if layout.per_agent:
            what = "desired (thin) and tracked" if layout.vehicles else "desired"
            plots.append(series(f"acceleration of agent 1: {what}", "accel/1/**", "accel"))
        else:
            plots.append(series("acceleration", "accel/**", "accel"))
    if layout.vehicles:
        plots.append(series("gap to the ideal twin", "tracking/**", "gap"))
    half = (len(plots) + 1) // 2
    grid = rrb.Horizontal(rrb.Vertical(*plots[:half]), rrb.Vertical(*plots[half:]), name="time series")
    docs = [rrb.TextDocumentView(origin=name, name=name) for name in ("summary", "analysis", "scenario")]
    left = rrb.Tabs(world, *docs, active_tab=0, name="world")
    root = rrb.Horizontal(left, grid, column_shares=[1.1, 1.0])
    _fixed_ids(root)
    for v in [world, *docs, *plots]:
        v.id = _view_id(f"view/{v.name}")
    return rrb.Blueprint(root, rrb.TimePanel(play_state="following", state="collapsed"), collapse_panels=True)


# -- reading a recording back -------------------------------------------------------------------


def _flat(col: pa.Array) -> np.ndarray:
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
        vals = np.concatenate([_flat(col) for _, col in self.temporal[entity][component]])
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


__all__ = [
    "PAPER_COLORS",
    "PER_AGENT_LIMIT",
    "Recorder",
    "RecordingData",
    "agent_colors",
    "application_id",
    "best_fit_shape",
    "default_blueprint",
    "error_colors",
    "read_recording",
    "recording_id",
]
