"""Overlaid figures of several runs (``testbed compare DIR... --out FIG_DIR``), from their recordings.

``errors``: max over edges of |distance error| (m, log scale); ``speeds``: the agents' mean speed
(m/s) with its range over agents as a thin band; ``gap_to_ideal`` (runs on vehicles): the largest
gap to the ideal twin (m) as a solid line and the same in shape (the twin moved onto the vehicles
by the best rigid motion, :func:`testbed.metrics.shape.shape_gap`) dashed. One colour per run.
Matplotlib (the optional extra ``plot``) is imported when the figures are made.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from testbed.files import atomic_path
from testbed.metrics.shape import shape_gap
from testbed.output.plots import STYLE
from testbed.output.recording.reader import RecordingData, read_recording

Curve = tuple[np.ndarray, np.ndarray]


@dataclass(frozen=True)
class RunCurves:
    """The time series of one run that the figures overlay (None where the recording lacks them)."""

    label: str
    distance_error: Curve | None  # (t (K,) s, max_k |d_err_k| (K,) m)
    speed: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None  # t, mean, min, max (m/s)
    gap: Curve | None  # max_i ||p_i - q_i|| (m)
    shape_gap: Curve | None  # max_i of the same after the rigid motion is removed (m)


def _stack(data: RecordingData, prefix: str) -> tuple[np.ndarray, np.ndarray] | None:
    """(t (K,), values (K, k)) of the numbered or named scalar series under ``prefix/`` with a
    common time line (per agent or per edge), or None."""
    names = sorted(e for e in data.temporal if e.startswith(prefix + "/") and e.count("/") == prefix.count("/") + 1
                   and data.has(e))
    if not names:
        return None
    series = [data.scalars(e) for e in names]
    t = series[0][0]
    if any(s[0].shape != t.shape for s in series):
        return None
    return t, np.stack([np.asarray(v, dtype=np.float64).reshape(t.shape[0]) for _, v in series], axis=1)


def run_curves(data: RecordingData, label: str) -> RunCurves:
    """The overlaid series of one recording: per-edge and per-agent series where recorded, else the
    summaries that large formations record (``errors/distance/max_abs``, ``speed/max``, ...)."""
    d_err: Curve | None = None
    if data.has("errors/distance/max_abs"):
        d_err = data.scalars("errors/distance/max_abs")
    elif (edges := _stack(data, "errors/distance")) is not None:
        d_err = (edges[0], np.abs(edges[1]).max(axis=1))
    speed = None
    if all(data.has(f"speed/{k}") for k in ("mean", "min", "max")):
        t, mean = data.scalars("speed/mean")
        speed = (t, mean, data.scalars("speed/min")[1], data.scalars("speed/max")[1])
    elif (agents := _stack(data, "speed")) is not None:
        t, v = agents
        speed = (t, v.mean(axis=1), v.min(axis=1), v.max(axis=1))
    gap: Curve | None = None
    shape: Curve | None = None
    if data.has("world/agents", "Points3D:positions") and data.has("world/ideal/agents", "Points3D:positions"):
        t, p = data.positions("world/agents")
        tq, q = data.positions("world/ideal/agents")
        if t.shape == tq.shape and p.shape == q.shape:
            ok = np.isfinite(p).all(axis=(1, 2)) & np.isfinite(q).all(axis=(1, 2))
            gap = (t[ok], np.linalg.norm(p[ok] - q[ok], axis=2).max(axis=1))
            shape = (t[ok], shape_gap(p[ok], q[ok]).max(axis=1))
    return RunCurves(label, d_err, speed, gap, shape)


def _figure(Figure: Any, title: str, ylabel: str) -> tuple[Any, Any]:
    fig = Figure(figsize=(6.0, 3.4))
    ax = fig.add_subplot()
    ax.set_title(title)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    return fig, ax


def _save(fig: Any, canvas_cls: Any, path: Path, dpi: int) -> Path:
    canvas_cls(fig)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip("."))
    return path


def _draw(curves: Sequence[RunCurves], Figure: Any) -> dict[str, Any]:
    figs: dict[str, Any] = {}
    colors = [f"C{i % 10}" for i in range(len(curves))]
    if any(c.distance_error is not None for c in curves):
        fig, ax = _figure(Figure, "max over edges of |distance error|", "max_k | ||z_k|| - d_k | (m)")
        for c, col in zip(curves, colors, strict=True):
            if c.distance_error is not None:
                t, v = c.distance_error
                ax.plot(t, np.where(v > 0, v, np.nan), color=col, label=c.label)
        ax.set_yscale("log")
        top = max((float(np.nanmax(c.distance_error[1], initial=0.0)) for c in curves if c.distance_error is not None),
                  default=0.0)
        if top > 0:  # the instant a run leaves an exact shape would stretch the axis to 1e-16
            ax.set_ylim(bottom=max(ax.get_ylim()[0], top * 1e-8))
        ax.legend(loc="best")
        figs["errors"] = fig
    if any(c.speed is not None for c in curves):
        fig, ax = _figure(Figure, "speeds: mean over agents (band: min to max)", "||v_i|| (m/s)")
        for c, col in zip(curves, colors, strict=True):
            if c.speed is not None:
                t, mean, lo, hi = c.speed
                ax.plot(t, mean, color=col, label=c.label)
                ax.fill_between(t, lo, hi, color=col, alpha=0.15, lw=0)
        ax.legend(loc="best")
        figs["speeds"] = fig
    if any(c.gap is not None for c in curves):
        fig, ax = _figure(Figure, "gap to the ideal twin (solid: position, dashed: shape)",
                          "max_i gap (m)")
        for c, col in zip(curves, colors, strict=True):
            if c.gap is not None and c.shape_gap is not None:
                ax.plot(*c.gap, color=col, label=c.label)
                ax.plot(*c.shape_gap, color=col, ls="--", lw=0.9)
        ax.legend(loc="best")
        figs["gap_to_ideal"] = fig
    return figs


def write_figures(recordings: Sequence[tuple[str, Path]], out: Path, *, fmt: str = "png",
                  dpi: int = 150) -> tuple[list[Path], str | None]:
    """The overlaid figures of the (label, recording.rrd) pairs written into ``out``, and why there
    are none (no matplotlib) or None."""
    try:
        from matplotlib import rc_context
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        return [], "no figures: they need matplotlib, the optional extra 'plot' (pip install matplotlib)"
    if not recordings:
        return [], None
    curves = [run_curves(read_recording(rec), label) for label, rec in recordings]
    out.mkdir(parents=True, exist_ok=True)
    written = []
    with rc_context(STYLE):  # type: ignore[arg-type]
        for name, fig in _draw(curves, Figure).items():
            written.append(_save(fig, FigureCanvasAgg, out / f"{name}.{fmt}", dpi))
    return written, None
