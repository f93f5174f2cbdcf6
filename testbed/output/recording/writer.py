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

Colours, the arrow fast paths, the documents, the layout and the reader are the modules beside this one.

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
import os
from collections.abc import Mapping
from dataclasses import replace
from datetime import timedelta
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr
import yaml

from guidance.graph import FloatArray
from testbed.assemble.built import Built
from testbed.config.load import resolved_dict
from testbed.config.timing import sample_count
from testbed.loop import Block
from testbed.output.recording.arrow import (
    ARROW_ORIGINS,
    ARROW_VECTORS,
    BOX_CENTERS,
    BOX_QUATERNIONS,
    POSITIONS,
    QUATERNION,
    STRIP_COLORS,
    STRIPS,
    TIMELINE,
    TRANSLATION,
    Batches,
    pad3,
    strips,
    vec,
)
from testbed.output.recording.colors import (
    ERROR_RGBA,
    agent_colors,
    error_index,
)
from testbed.output.recording.documents import analysis_markdown, summary_markdown
from testbed.output.recording.frames import best_fit_shape, has_wind, in_formation_frame, label_offset, wind_at
from testbed.output.recording.layout import (
    PER_AGENT_LIMIT,
    RANGE_FROM,
    SEGMENT_BUDGET,
    TRAIL_BUDGET,
    Layout,
    application_id,
    default_blueprint,
    recording_id,
)
from testbed.output.recording.sensing import add_sensing, log_sensing_style
from testbed.output.recording.styles import Look, log_extra_style, log_static

# Chunks leave the batcher only at the explicit flushes below, never on a timer or a size: the
# file's chunk order is then the order of the calls, whatever the machine's load.
DETERMINISTIC_BATCHING = rr.ChunkBatcherConfig(flush_tick=timedelta(days=3650), flush_num_bytes=1 << 62,
                                               flush_num_rows=1 << 62)


class Recorder:
    """Writes ``recording.rrd`` as blocks arrive; ``close(summary)`` finishes the file.

    Cheap by construction: per block, arrays computed by numpy over the whole block (no Python
    loop over samples, a loop over entities only to name the columns) and one record batch sent.
    """

    def __init__(self, built: Built, path: str | Path, *, blueprint: bool = True, live: str | None = None):
        """``live``: also stream to the Rerun viewer at this gRPC URL (``testbed run --live``)."""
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
        self.second_order = law.order == 2
        self.estimator = law.has_estimator
        speeds = built.analysis.get("predicted_speeds")
        self.speed_targets = None if speeds is None else np.asarray(speeds, dtype=np.float64)
        self.vehicles = bool(scn.groups)
        self.trails = scn.record.trails
        self.label_offset = label_offset(self.m, float(self.d.max(initial=1.0)))
        self.wind = scn.wind if self.vehicles and has_wind(scn.wind) else None
        # the strongest wind of the run drawn 60 % of the largest desired distance long
        peak = 0.0 if self.wind is None else float(np.linalg.norm(self.wind.velocity)) + sum(
            float(np.linalg.norm(g.velocity)) for g in self.wind.gusts)
        self.wind_scale = 0.6 * float(self.d.max(initial=1.0)) / max(peak, 1e-9)
        expected = sample_count(scn)
        self.trail_stride = max(1, math.ceil(self.n * expected / TRAIL_BUDGET))
        self.world_stride = max(1, math.ceil(max(self.E, 1) * expected / SEGMENT_BUDGET))
        self.samples = 0  # samples received so far (the index of the next one)
        self.t_first: float | None = None
        self.t_last: float | None = None
        self._extras_styled: set[str] = set()
        self.sensed_agent = built.scenario.sensing.record_agent - 1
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
            send_properties=False, batcher_config=DETERMINISTIC_BATCHING,
        )
        self.rec.set_log_time_enabled(False)
        self.rec.set_log_tick_enabled(False)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        layout = Layout(
            planar=self.m == 2, estimator=self.estimator, motion=self.speed_targets is not None,
            second_order=self.second_order, vehicles=self.vehicles, per_agent=self.per_agent,
            energy=self._has_energy(), p0=np.asarray(built.p0, dtype=np.float64),
            scale=float(self.d.max(initial=1.0)), t_range=(0.0, float(scn.sim.duration)),
        )
        self.layout = layout
        self.blueprint = blueprint
        bp = default_blueprint(layout) if blueprint else None
        if live is None:
            self.rec.save(self.path, default_blueprint=bp)
        else:  # the same stream, and the same layout, to the file and to a viewer
            self.rec.set_sinks(rr.FileSink(self.path), rr.GrpcSink(live), default_blueprint=bp)
        self.rec.send_recording_name(f"{scn.name} (seed {scn.initial.seed})")
        media = [""] * self.n  # "air" or "sea" per agent: how its body is drawn
        for group in (built.fleet.groups if built.fleet is not None else ()):
            for a in np.asarray(group.agents).tolist():
                media[a] = str(group.world_kind.medium)
        self.look = Look(self.n, self.m, self.E, self.colors, self.edge_names, self.per_agent, self.trails,
                         self.estimator, self.second_order, self.speed_targets, float(self.d.max(initial=1.0)),
                         np.asarray(built.p0, dtype=np.float64), shape=self.shape, media=tuple(media),
                         wind=self.wind is not None, label_offset=self.label_offset,
                         edge_tails=tuple(self.tails.tolist()), edge_heads=tuple(self.heads.tolist()))
        log_static(self.rec, self.look, yaml.safe_dump(resolved_dict(scn), sort_keys=False), analysis_markdown(built))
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
        new = [key for key in block.extras if key not in self._extras_styled]
        for key in new:  # one blocking flush per key: the same order of style chunks in every file
            self._extras_styled.add(key)
            log_extra_style(self.rec, self.look, key)
            if key == "sensed_neighbours":
                log_sensing_style(self.rec)
            self.rec.flush()
        out = Batches(t)

        with np.errstate(all="ignore"):
            p = np.asarray(block.p, dtype=np.float64)
            P = pad3(p)
            full = np.ones(K, dtype=bool)
            out.add(full, "world/agents", POSITIONS, vec(P), n)
            if self.trails:
                self._add_trail(out, "world/trails", P, index)
            # edges coloured by relative distance error, and the desired shape at its best fit
            e = np.asarray(block.squared_errors, dtype=np.float64)
            d_err = np.sqrt(np.maximum(e + self.d * self.d, 0.0)) - self.d  # ||z_k|| - d_k from e_k
            wsel = index % self.world_stride == 0
            if wsel.any() and E:
                out.add(wsel, "world/edges", STRIPS, strips(self._segments(P[wsel])), E)
                if not self.per_agent:  # per-edge colours are static (those of the plots) up to 50 agents
                    cols = ERROR_RGBA[error_index(d_err[wsel] / np.maximum(self.d, 1e-300)).reshape(-1)]
                    out.add(wsel, "world/edges", STRIP_COLORS, pa.array(cols, type=pa.uint32()), E)
                ghost = pad3(best_fit_shape(self.shape, p[wsel]))
                out.add(wsel, "world/desired", STRIPS, strips(self._segments(ghost)), E)
            if wsel.any():
                self._add_frames(out, wsel, t, p, P)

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
            add_sensing(out, block, P, self.sensed_agent)
        out.send(self.rec)
        if self.samples == K:  # the first block: the constant references start here
            self._send_references(self.t_first)

    def _add_frames(self, out: Batches, wsel: np.ndarray, t: FloatArray, p: FloatArray, P: np.ndarray) -> None:
        """Labels beside the agents, the formation in its own frame, the wind arrow (world samples only)."""
        if self.per_agent:
            out.add(wsel, "world/labels", POSITIONS, vec(P[wsel] + self.label_offset), self.n)
        B = pad3(in_formation_frame(self.shape, p[wsel]))
        out.add(wsel, "formation/agents", POSITIONS, vec(B), self.n)
        if self.E:
            out.add(wsel, "formation/edges", STRIPS, strips(self._segments(B)), self.E)
        if self.wind is not None:
            K = int(wsel.sum())
            base = P[wsel].mean(axis=1) + self.label_offset * 1.5  # above the formation's centroid
            arrows = (wind_at(self.wind, t[wsel]) * self.wind_scale).astype(np.float32)
            out.add(wsel, "world/wind", ARROW_ORIGINS, vec(base.reshape(K, 3)), 1)
            out.add(wsel, "world/wind", ARROW_VECTORS, vec(arrows), 1)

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

    def _add_world_extras(self, out: Batches, block: Block, P: np.ndarray, index: np.ndarray) -> None:
        """The ideal twin and the vehicles' attitudes in the world view."""
        x = block.extras
        n, K = self.n, len(block)
        full = np.ones(K, dtype=bool)
        if "ideal_p" in x:
            Q = pad3(np.asarray(x["ideal_p"], dtype=np.float64).reshape(K, n, -1))
            out.add(full, "world/ideal/agents", POSITIONS, vec(Q), n)
            if self.trails:
                self._add_trail(out, "world/ideal/trails", Q, index)
        if "quat" in x:
            q = np.asarray(x["quat"], dtype=np.float64).reshape(K, n, 4)
            xyzw = np.concatenate([q[..., 1:], q[..., :1]], axis=-1).astype(np.float32)  # MuJoCo wxyz -> xyzw
            if self.per_agent:
                for i in range(n):
                    out.add(full, f"world/vehicles/{i + 1}", TRANSLATION, vec(P[:, i]), 1)
                    out.add(full, f"world/vehicles/{i + 1}", QUATERNION, vec(xyzw[:, i], 4), 1)
            else:
                out.add(full, "world/vehicles", BOX_CENTERS, vec(P), n)
                out.add(full, "world/vehicles", BOX_QUATERNIONS, vec(xyzw, 4), n)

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

    def _add_trail(self, out: Batches, entity: str, P: np.ndarray, index: np.ndarray) -> None:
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
        segments = np.stack([prev, pts], axis=2).reshape(-1, 2, 3)  # (K, n, 2, 3) -> (K n, 2, 3)
        out.add(sel, entity, STRIPS, strips(segments), pts.shape[1])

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

    def close(self, summary: Mapping[str, Any] | None) -> str | None:
        """Write the summary document and the references' last point, flush and finish the file.

        Returns None, or why the file could not be written (a full disk: Rerun's file writer
        stops, and flushing then fails), so that the run can say so in its summary."""
        if self.closed:
            return None
        self.closed = True
        try:
            self._finish(summary)
        except RuntimeError as exc:  # rerun raises RuntimeError when its writer thread is gone
            return write_problem(self.path, str(exc))
        return None

    def _finish(self, summary: Mapping[str, Any] | None) -> None:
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


def write_problem(path: Path, error: str) -> str:
    """Why writing ``path`` failed, in words: the disk's state where it explains the error."""
    try:
        st = os.statvfs(path.parent)
        full = st.f_bavail * st.f_frsize < 1 << 16
    except OSError:
        full = False
    cause = "no space left on the device" if full else "the file could not be written"
    return f"writing {path} failed ({cause}; Rerun: {error}); the recording is cut short"
