"""``testbed plot DIR``: figures of a run in the paper's style, read from its recording.

Writes into ``DIR/plots/``: ``trajectories`` (3D or 2D: paths, start crosses, end dots and the
final formation in the agents' colours), ``speeds`` (dashed: the predicted steady speeds of the
motion laws), ``squared_errors``, ``distance_errors``, ``estimator`` (mu_hat against dashed mu,
estimator laws), ``accelerations`` (desired against tracked, when the recording has tracked
accelerations) and ``gap_to_ideal`` (vehicles). Matplotlib is the optional extra ``plot``.

The data come from ``recording.rrd`` (:func:`testbed.output.recording.reader.read_recording`), so any recording
can be plotted, including one cut short; large formations (summary series only) get the
summaries. Matplotlib is imported when the figures are made (it is an optional extra).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from testbed.errors import InputError
from testbed.files import atomic_path
from testbed.output.recording.colors import AXES, agent_colors, edge_colors
from testbed.output.recording.layout import RANGE_FROM
from testbed.output.recording.reader import RecordingData, read_recording
from testbed.output.viewer import resolve_recording

FORMATS = ("png", "pdf", "svg")
STYLE: dict[str, Any] = {
    "font.family": "serif",
    "font.size": 9,
    "axes.titlesize": 9,
    "axes.labelsize": 9,
    "legend.fontsize": 7,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.5,
    "lines.linewidth": 1.0,
    "axes.linewidth": 0.6,
    "legend.frameon": False,
    "savefig.bbox": "tight",
}


class MissingMatplotlib(RuntimeError):
    pass


def load_matplotlib() -> tuple[Any, Any]:
    try:
        import matplotlib
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise MissingMatplotlib(
            "testbed plot needs matplotlib, the optional extra 'plot': pip install -e '.[plot]' "
            "(or pip install matplotlib)"
        ) from exc
    del matplotlib
    return Figure, FigureCanvasAgg


def _rgb(colors: np.ndarray) -> list[tuple[float, float, float]]:
    return [tuple(float(c) / 255.0 for c in row[:3]) for row in colors]  # type: ignore[misc]


ENVELOPE_BINS = 500  # a series with more samples is drawn as its min-max envelope per bin


def envelope(t: np.ndarray, v: np.ndarray, bins: int = ENVELOPE_BINS) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                                               np.ndarray]:
    """(t_bin, lo, hi, mid) of a series decimated to ``bins`` bins of consecutive samples (K,) -> (bins,).

    An oscillation faster than the figure's pixels then shows as a pale band between its extremes
    with its mean through it, instead of a solid block of zigzags; a smooth curve stays a line.
    """
    K = t.shape[0]
    if K <= 2 * bins:
        return t, v, v, v
    edges = np.linspace(0, K, bins + 1).astype(np.intp)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN bins of a diverged run
        lo = np.fmin.reduceat(v, edges[:-1])
        hi = np.fmax.reduceat(v, edges[:-1])
        counts = np.diff(edges)
        mid = np.add.reduceat(np.nan_to_num(v), edges[:-1]) / counts
    tb = t[(edges[:-1] + edges[1:]) // 2]
    return tb, lo, hi, mid


def plot_series(ax: Any, t: np.ndarray, v: np.ndarray, **kw: Any) -> None:
    """A time series, decimated to its envelope when it has more samples than the figure can show."""
    tb, lo, hi, mid = envelope(np.asarray(t), np.asarray(v, dtype=np.float64))
    if tb is t:
        ax.plot(t, v, **kw)
        return
    ax.fill_between(tb, lo, hi, color=kw.get("color"), alpha=0.25, lw=0)
    ax.plot(tb, mid, **kw)


def few_ticks(ax: Any, n: int = 5) -> None:
    """At most ``n`` ticks per axis (3D axes crowd their labels otherwise)."""
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, *([ax.zaxis] if hasattr(ax, "zaxis") else [])):
        axis.set_major_locator(MaxNLocator(n))


class FigureData:
    """What the figures need from a recording."""

    def __init__(self, data: RecordingData):
        self.data = data
        scenario = yaml.safe_load(data.text("scenario") or "") or {}
        self.name = str(scenario.get("name", "run"))
        self.dimension = int(scenario.get("dimension", 3))
        self.law = str((scenario.get("guidance") or {}).get("law", ""))
        self.t: np.ndarray = np.zeros(0)
        self.p: np.ndarray = np.zeros((0, 0, 3))
        if data.has("world/agents", "Points3D:positions"):
            self.t, self.p = data.positions("world/agents")
        self.n = self.p.shape[1]
        self.colors = _rgb(agent_colors(self.n))

    def series(self, prefix: str) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """The scalar entities under ``prefix/`` as (name, t, values), in numeric order."""
        names = [e[len(prefix) + 1:] for e in self.data.temporal if e.startswith(prefix + "/")
                 and self.data.has(e)]
        return [(nm, *self.data.scalars(f"{prefix}/{nm}")) for nm in sorted(names, key=_natural)]

    def agent_series(self, prefix: str) -> list[tuple[int, np.ndarray, np.ndarray]]:
        """Per-agent entities ``prefix/<i>`` (1-based i) as (i, t, values)."""
        return [(int(nm), t, v) for nm, t, v in self.series(prefix) if nm.isdigit()]


def _natural(name: str) -> tuple[Any, ...]:
    return tuple(int(x) if x.isdigit() else x for x in name.replace("-", " - ").split())


def _save(fig: Any, canvas_cls: Any, path: Path, dpi: int) -> Path:
    """Write the figure atomically (temporary file, then rename)."""
    canvas_cls(fig)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip("."))
    return path


def _fit_tail(ax: Any, curves: Sequence[tuple[np.ndarray, np.ndarray]], extra: Sequence[float] = ()) -> None:
    """y limits fitted to the run after its first 10 % (the start often dwarfs the rest); says so if clipped."""
    if not curves:
        return
    t_end = max(float(t[-1]) for t, _ in curves if t.size)
    t_start = min(float(t[0]) for t, _ in curves if t.size)
    cut = t_start + RANGE_FROM * (t_end - t_start)
    late = [np.asarray(v)[t >= cut] for t, v in curves]
    vals = np.concatenate([x.ravel() for x in late] + [np.asarray(extra, dtype=np.float64)])
    vals = vals[np.isfinite(vals)]
    every = np.concatenate([np.asarray(v).ravel() for _, v in curves])
    every = every[np.isfinite(every)]
    if vals.size == 0 or every.size == 0:
        return
    lo, hi = float(vals.min()), float(vals.max())
    pad = max(0.08 * (hi - lo), 1e-9 * max(abs(lo), abs(hi)), 1e-12)
    lo, hi = lo - pad, hi + pad
    if every.min() < lo or every.max() > hi:
        ax.set_ylim(lo, hi)
        ax.set_title(ax.get_title() + f" (y fitted to t > {cut:.3g} s)")


def _time_axes(Figure: Any, title: str, ylabel: str) -> tuple[Any, Any]:
    fig = Figure(figsize=(5.0, 3.0))
    ax = fig.add_subplot()
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    few_ticks(ax, 6)
    return fig, ax


def fig_trajectories(run: FigureData, Figure: Any) -> Any | None:
    if run.n == 0:
        return None
    planar = run.dimension == 2
    fig = Figure(figsize=(5.0, 4.2))
    ax = fig.add_subplot(projection=None if planar else "3d")
    p = run.p
    finite = np.isfinite(p).all(axis=(1, 2))
    p = p[finite] if finite.any() else p
    stride = max(1, p.shape[0] * run.n // 400_000)
    for i in range(run.n):
        c = run.colors[i]
        path = p[::stride, i]
        if planar:
            ax.plot(path[:, 0], path[:, 1], color=c, lw=0.8)
        else:
            ax.plot(path[:, 0], path[:, 1], path[:, 2], color=c, lw=0.8)
    start, end = p[0], p[-1]
    coords = (lambda a: (a[:, 0], a[:, 1])) if planar else (lambda a: (a[:, 0], a[:, 1], a[:, 2]))
    extra = {} if planar else {"depthshade": False}
    ax.scatter(*coords(start), marker="x", c=run.colors, s=30, linewidths=1.2, label="start", **extra)
    ax.scatter(*coords(end), marker="o", c=run.colors, s=16, label="end", **extra)
    snapshots = edge_snapshots(run)
    for k, segments in enumerate(snapshots):  # the formation along its path, then at the end
        last = k == len(snapshots) - 1
        for a, b in segments:
            ax.plot(*coords(np.stack([a, b])), color="0.35" if last else "0.6", lw=0.7 if last else 0.5)
    if run.n <= 12:
        for i in range(run.n):
            ax.text(*(float(x) for x in end[i, : 2 if planar else 3]), f" {i + 1}", color=run.colors[i],
                    fontsize=8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    few_ticks(ax, 4 if not planar else 6)
    if planar:
        ax.set_aspect("equal", adjustable="datalim")
    else:
        ax.set_zlabel("z [m]")
        lo, hi = p.reshape(-1, 3).min(axis=0), p.reshape(-1, 3).max(axis=0)
        ax.set_box_aspect(np.maximum(hi - lo, 1e-9 * max(float((hi - lo).max()), 1.0)))
    ax.set_title(f"{run.name}: trajectories (x start, o end, grey: the shape along the path)")
    return fig


SNAPSHOTS = 6  # shapes drawn along the path (after the first 10 % of the run), the last at the end


def edge_snapshots(run: FigureData) -> list[list[tuple[np.ndarray, np.ndarray]]]:
    """The recorded edges at SNAPSHOTS times from 10 % of the run to its end: lists of (tail, head) (3,)."""
    parts = run.data.temporal.get("world/edges", {}).get("LineStrips3D:strips")
    if not parts:
        return []
    times = np.concatenate([t for t, _ in parts])
    if times.size == 0:
        return []
    t0, t1 = float(times[0]), float(times[-1])
    wanted = np.linspace(t0 + RANGE_FROM * (t1 - t0), t1, SNAPSHOTS) if t1 > t0 else np.array([t1])
    rows = sorted({int(np.argmin(np.abs(times - w))) for w in wanted})
    starts = np.cumsum([0] + [len(col) for _, col in parts])
    out = []
    for r in rows:
        j = int(np.searchsorted(starts, r, side="right")) - 1
        strips = parts[j][1][r - int(starts[j])].as_py() or []
        segs = []
        for strip in strips:
            pts = np.asarray(strip, dtype=np.float64)
            if pts.shape == (2, 3) and np.isfinite(pts).all():
                segs.append((pts[0], pts[1]))
        out.append(segs)
    return out


def _agent_lines(run: FigureData, Figure: Any, prefix: str, title: str, ylabel: str, summary_label: str) -> Any:
    """A time plot of ``prefix/<i>`` per agent (or its summaries, e.g. ``prefix/max``, for large
    fleets): (fig, ax, per_agent, summaries), or None when the recording has neither."""
    per_agent = run.agent_series(prefix)
    summaries = [s for s in run.series(prefix) if not s[0].isdigit()]
    if not per_agent and not summaries:
        return None
    fig, ax = _time_axes(Figure, f"{run.name}: {title}", ylabel)
    for i, t, v in per_agent:
        plot_series(ax, t, v, color=run.colors[i - 1], label=f"agent {i}" if len(per_agent) <= 10 else None)
    for k, (name, t, v) in enumerate(summaries):
        plot_series(ax, t, v, color=f"C{k}", label=summary_label.format(name=name))
    return fig, ax, per_agent, summaries


def fig_speeds(run: FigureData, Figure: Any) -> Any | None:
    drawn = _agent_lines(run, Figure, "speed", "speeds", "||v_i|| [m/s]", "{name} over agents")
    if drawn is None:
        return None
    fig, ax, per_agent, summaries = drawn
    targets = [float(v[-1]) for _, _, v in run.agent_series("motion/speed_target")]
    for i, _t, v in run.agent_series("motion/speed_target"):
        ax.axhline(float(v[-1]), color=run.colors[i - 1], ls="--", lw=0.8, alpha=0.8)
    if targets:
        ax.set_title(ax.get_title() + " (dashed: predicted)")
    _fit_tail(ax, [(t, v) for _, t, v in per_agent] + [(t, v) for _, t, v in summaries], targets)
    ax.legend(loc="best", ncols=2)
    return fig


def _edge_figure(run: FigureData, Figure: Any, prefix: str, title: str, ylabel: str) -> Any | None:
    """Per-edge errors (or their summaries): linear over the whole run above, |.| on a log scale below."""
    items = run.series(prefix)
    if not items:
        return None
    fig = Figure(figsize=(5.0, 4.4))
    top, bottom = fig.subplots(2, 1, sharex=True)
    cols = _rgb(edge_colors(len(items)))
    for k, (name, t, v) in enumerate(items):
        label = name if len(items) <= 12 else None
        plot_series(top, t, v, color=cols[k], label=label)
        with np.errstate(divide="ignore"):
            plot_series(bottom, t, np.abs(v), color=cols[k], lw=0.8)
    top.set_title(f"{run.name}: {title}")
    top.set_ylabel(ylabel)
    bottom.set_yscale("log")
    unit = ylabel[ylabel.rfind(" ["):] if " [" in ylabel else ""
    bottom.set_ylabel(f"|{ylabel.split(' = ')[0].replace(unit, '')}|{unit}")
    few_ticks(top, 6)
    bottom.xaxis.set_major_locator(top.xaxis.get_major_locator())
    bottom.set_xlabel("t [s]")
    if len(items) <= 12:
        top.legend(loc="best", ncols=3)
    return fig


def fig_squared_errors(run: FigureData, Figure: Any) -> Any | None:
    return _edge_figure(run, Figure, "errors/squared", "squared errors", "e_k = ||z_k||² - d_k² [m²]")


def fig_distance_errors(run: FigureData, Figure: Any) -> Any | None:
    return _edge_figure(run, Figure, "errors/distance", "distance errors", "||z_k|| - d_k [m]")


def fig_estimator(run: FigureData, Figure: Any) -> Any | None:
    est = run.series("estimator/mu_hat")
    summary = run.series("estimator/mu_hat_error")
    if not est and not summary:
        return None
    fig, ax = _time_axes(Figure, f"{run.name}: estimates (dashed: mu)", "mu_hat_k [m²]")
    cols = _rgb(edge_colors(max(len(est), 1)))
    ref = {name: v for name, _, v in run.series("estimator/mu")}
    for k, (name, t, v) in enumerate(est):
        plot_series(ax, t, v, color=cols[k], label=name if len(est) <= 12 else None)
        if name in ref:
            ax.axhline(float(ref[name][-1]), color=cols[k], ls="--", lw=0.8)
    for _name, t, v in summary:
        ax.plot(t, v, label="max |mu_hat - mu|")
        ax.set_ylabel("max_k |mu_hat_k - mu_k| [m²]")
    _fit_tail(ax, [(t, v) for _, t, v in est], [float(v[-1]) for v in ref.values()])
    if 0 < len(est) <= 12 or summary:
        ax.legend(loc="best", ncols=3)
    return fig


def fig_accelerations(run: FigureData, Figure: Any) -> Any | None:
    agents = sorted({int(e.split("/")[1]) for e in run.data.temporal
                     if e.startswith("accel/") and e.endswith("/tracked") and e.split("/")[1].isdigit()})
    if not agents:
        summary = run.series("accel/tracking_error")
        if not summary:
            return None
        fig, ax = _time_axes(Figure, f"{run.name}: tracking of the desired accelerations",
                             "max_i ||a_tracked - a_desired|| [m/s²]")
        for _, t, v in summary:
            ax.plot(t, v, color="k")
        return fig
    shown = agents[:4]
    fig = Figure(figsize=(5.0, 1.6 * len(shown) + 0.6))
    axes = fig.subplots(len(shown), 1, sharex=True, squeeze=False)[:, 0]
    for ax, i in zip(axes, shown, strict=True):
        for kind, style in (("desired", "--"), ("tracked", "-")):
            entity = f"accel/{i}/{kind}"
            if not run.data.has(entity):
                continue
            t, a = run.data.scalars(entity)
            a = a.reshape(t.shape[0], -1)
            for j in range(a.shape[1]):
                plot_series(ax, t, a[:, j], ls=style, color=f"C{j}", lw=0.9 if kind == "tracked" else 0.8,
                            label=f"{AXES[j]} {kind}" if i == shown[0] else None)
        ax.set_ylabel(f"a_{i} [m/s²]")
        few_ticks(ax, 6)
        curves = [run.data.scalars(f"accel/{i}/{kind}") for kind in ("desired", "tracked")
                  if run.data.has(f"accel/{i}/{kind}")]
        _fit_tail(ax, curves)
        ax.set_title("")
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{run.name}: accelerations (dashed: desired, solid: tracked)")
    axes[0].legend(loc="best", ncols=3)
    return fig


def fig_gap(run: FigureData, Figure: Any) -> Any | None:
    drawn = _agent_lines(run, Figure, "tracking/gap_to_ideal", "gap to the ideal twin", "||p_i - p_i^ideal|| [m]",
                         "{name}")
    if drawn is None:
        return None
    fig, ax = drawn[:2]
    ax.legend(loc="best", ncols=2)
    return fig


FIGURES: dict[str, Callable[[FigureData, Any], Any | None]] = {
    "trajectories": fig_trajectories,
    "speeds": fig_speeds,
    "squared_errors": fig_squared_errors,
    "distance_errors": fig_distance_errors,
    "estimator": fig_estimator,
    "accelerations": fig_accelerations,
    "gap_to_ideal": fig_gap,
}


def make_plots(path: str | Path, out: str | Path | None = None, *, fmt: str = "png", dpi: int = 200) -> list[Path]:
    """Write the figures of a run (directory or .rrd) and return their paths."""
    rrd = resolve_recording(str(path))
    Figure, Canvas = load_matplotlib()
    from matplotlib import rc_context

    out_dir = Path(out) if out is not None else rrd.parent / "plots"
    out_dir.mkdir(parents=True, exist_ok=True)
    try:
        run = FigureData(read_recording(rrd))
    except (ValueError, OSError) as exc:
        raise InputError(f"cannot read the recording: {exc}", file=str(rrd)) from None
    written = []
    with rc_context(STYLE):  # type: ignore[arg-type]
        for name, make in FIGURES.items():
            fig = make(run, Figure)
            if fig is not None:
                written.append(_save(fig, Canvas, out_dir / f"{name}.{fmt}", dpi))
    return written
