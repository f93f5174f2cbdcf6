"""A sweep's figure (success.png): success rate or metrics against a parameter, or heat maps."""

from __future__ import annotations

import itertools
import json
import math
import textwrap
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from testbed.config.describe import field_unit
from testbed.config.schema import Expectation, Scenario
from testbed.files import atomic_path
from testbed.studies.expand import Sweep, format_value
from testbed.studies.spec import LogUniformDraw, UniformDraw, figure_metrics, parse_metric

# --- grouping and the figure ---------------------------------------------------------------------


@dataclass
class Axis:
    key: str
    labels: list[str]  # one per group
    positions: list[float]  # numeric positions (or 0..n-1 for a categorical axis)
    numeric: bool
    log: bool
    group_of: Callable[[Any], int | None]


def is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def make_axis(sweep: Sweep, key: str, values: Sequence[Any], log: bool | None, bins: int) -> Axis:
    """Groups of a parameter: its distinct values, or bins for a sampled continuous parameter."""
    spec = sweep.spec.vary[key]
    numeric = all(is_number(v) for v in values)
    if not numeric:
        labels: list[str] = []
        for v in values:
            s = format_value(v)
            if s not in labels:
                labels.append(s)
        return Axis(key, labels, list(range(len(labels))), False, False,
                    lambda v: labels.index(format_value(v)) if format_value(v) in labels else None)
    xs = np.asarray(values, dtype=float)
    if log is None:
        log = bool(isinstance(spec, LogUniformDraw) or (xs.min() > 0 and xs.max() / xs.min() >= 20))
    log = bool(log and xs.min() > 0)
    distinct = sorted(set(values))
    if isinstance(spec, UniformDraw | LogUniformDraw) and len(distinct) > bins:
        lo, hi = float(xs.min()), float(xs.max())
        edges = np.geomspace(lo, hi, bins + 1) if log else np.linspace(lo, hi, bins + 1)
        centres = np.sqrt(edges[:-1] * edges[1:]) if log else (edges[:-1] + edges[1:]) / 2
        labels = [f"{a:.3g}-{b:.3g}" for a, b in itertools.pairwise(edges)]

        def group(v: Any) -> int | None:
            if not is_number(v):
                return None
            return min(bins - 1, max(0, int(np.searchsorted(edges, float(v), side="right")) - 1))

        return Axis(key, labels, [float(c) for c in centres], True, log, group)
    index = {float(v): i for i, v in enumerate(distinct)}
    return Axis(key, [format_value(v) for v in distinct], [float(v) for v in distinct], True, log,
                lambda v: index.get(float(v)) if is_number(v) else None)


def group_rows(axis: Axis, table: Sequence[Mapping[str, Any]]) -> list[list[Mapping[str, Any]]]:
    groups: list[list[Mapping[str, Any]]] = [[] for _ in axis.labels]
    for r in table:
        g = axis.group_of(param_value(r[axis.key]))
        if g is not None:
            groups[g].append(r)
    return groups


def param_value(v: Any) -> Any:
    """A table cell back to the parameter (vectors are JSON text in the table)."""
    if isinstance(v, str) and v[:1] in "[{":
        try:
            return json.loads(v)
        except json.JSONDecodeError:
            return v
    return v


def numeric_metric(rows: Sequence[Mapping[str, Any]], metric: str) -> list[float]:
    """The metric's numbers over the completed runs (a diverged run's final state says little)."""
    return [float(r[metric]) for r in rows if r.get("status") == "completed" and is_number(r.get(metric))]


STATISTICS: dict[str, Callable[[Sequence[float]], float]] = {
    "median": lambda a: float(np.median(a)), "mean": lambda a: float(np.mean(a)),
    "max": lambda a: float(np.max(a)), "min": lambda a: float(np.min(a)),
}


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a success rate k/n (95 % by default)."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def is_seed(key: str) -> bool:
    """A seed parameter (``initial.seed``, ``formation.shape.random.seed``, ...): repeats, not a condition."""
    return key == "seed" or key.endswith(".seed") or key.endswith("_seed")


def figure_axes(sweep: Sweep) -> tuple[str, str | None]:
    """The figure's x (and y for a heat map) among the varied parameters that are not seeds.

    Seeds are repetitions: they are aggregated (rates, medians over them), never an axis, unless
    the sweep file asks for one explicitly.
    """
    fig = sweep.spec.figure
    meaningful = [k for k in sweep.params if not is_seed(k)] or list(sweep.params)
    x = fig.x or meaningful[0]
    if "y" in fig.model_fields_set:
        return x, fig.y
    others = [k for k in meaningful if k != x]
    return x, (others[0] if len(others) == 1 else None)


def make_figure(sweep: Sweep, table: Sequence[Mapping[str, Any]], path: Path) -> tuple[Path | None, str | None]:
    """``success.png``: rate (or metrics) against x, or heat maps over x and y; (None, why) if skipped."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        return None, "success.png skipped: matplotlib is not installed (the optional extra 'plot': " \
                     "pip install 'formation-testbed[plot]')"
    import matplotlib as mpl

    spec = sweep.spec.figure
    xkey, ykey = figure_axes(sweep)
    metrics = figure_metrics(sweep.spec)
    xaxis = make_axis(sweep, xkey, [param_value(r[xkey]) for r in table], spec.log_x, spec.bins)
    yaxis = (None if ykey is None
             else make_axis(sweep, ykey, [param_value(r[ykey]) for r in table], spec.log_y, spec.bins))
    style = {"font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9, "legend.fontsize": 7, "axes.grid": True,
             "grid.alpha": 0.35, "grid.linewidth": 0.5, "savefig.bbox": "tight"}
    with mpl.rc_context(style):  # type: ignore[arg-type]
        n = len(metrics)
        cols = 1 if n <= 2 else 2
        nrows = math.ceil(n / cols)
        if yaxis is None:
            fig = Figure(figsize=(6.0 if cols == 1 else 5.0 * cols, 2.9 * nrows + 0.7), layout="constrained")
            for i, metric in enumerate(metrics):
                ax = fig.add_subplot(nrows, cols, i + 1)
                _curve(ax, xaxis, table, metric, spec.statistic, log_y=spec.log_y,
                       thresholds=[c for c in sweep.spec.conditions if c.metric == metric],
                       table_conditions=sweep.spec.conditions)
        else:
            fig = Figure(figsize=(5.2 * cols, 4.0 * nrows + 0.5), layout="constrained")
            for i, metric in enumerate(metrics):
                _heatmap(fig, fig.add_subplot(nrows, cols, i + 1), xaxis, yaxis, table, metric, spec.statistic)
        done = len(table)
        title = spec.title or sweep.name
        if done < len(sweep.runs):
            title += f" ({done} of {len(sweep.runs)} runs)"
        fig.suptitle("\n".join(textwrap.wrap(title, 60 * cols)), fontsize=10)
        FigureCanvasAgg(fig)
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=150, format="png")
    return path, None


def _curve(ax: Any, axis: Axis, table: Sequence[Mapping[str, Any]], metric: str, statistic: str,
           log_y: bool | None, thresholds: Sequence[Expectation] = (),
           table_conditions: Sequence[Expectation] = ()) -> None:
    groups = group_rows(axis, table)
    keep = [i for i, g in enumerate(groups) if g]
    xs = [axis.positions[i] for i in keep]
    if metric == "success":
        ks = [sum(bool(r["success"]) for r in groups[i]) for i in keep]
        ns = [len(groups[i]) for i in keep]
        rates = [k / n for k, n in zip(ks, ns, strict=True)]
        lo_hi = [wilson(k, n) for k, n in zip(ks, ns, strict=True)]
        ax.fill_between(xs, [a for a, _ in lo_hi], [b for _, b in lo_hi], color="tab:blue", alpha=0.18, lw=0,
                        label="95 % interval (Wilson)")
        ax.plot(xs, rates, "o-", color="tab:blue", ms=4, label="success rate")
        bad = [sum(r["status"] != "completed" for r in groups[i]) / len(groups[i]) for i in keep]
        if any(bad):
            ax.plot(xs, bad, "x--", color="tab:red", ms=4, lw=0.8, label="diverged / failed")
        ax.set_ylim(-0.03, 1.03)
        ax.set_ylabel("success rate")
        ax.set_title("success: " + success_text(table_conditions), fontsize=8)
        ax.legend(loc="best")
    else:
        stat = STATISTICS[statistic]
        vals = [numeric_metric(groups[i], metric) for i in keep]
        pts = [(x, v) for x, v in zip(xs, vals, strict=True) if v]
        if pts:
            px = [x for x, _ in pts]
            ax.fill_between(px, [min(v) for _, v in pts], [max(v) for _, v in pts], color="tab:green", alpha=0.18,
                            lw=0, label="min to max")
            ax.plot(px, [stat(v) for _, v in pts], "o-", color="tab:green", ms=4,
                    label=f"{statistic} (completed runs)")
            every = [float(v) for _, vs in pts for v in vs]
            for cond in thresholds:
                for word in ("below", "above"):
                    level = getattr(cond, word)
                    if level is not None:
                        ax.axhline(level, color="tab:gray", ls="--", lw=0.8, label=f"success: {word} {level:g}")
                        every.append(float(level))
            positive = min(every) > 0
            if log_y or (log_y is None and positive and max(every) / min(every) >= 100):
                ax.set_yscale("log")
            ax.legend(loc="best")
        ax.set_ylabel(short_metric(metric))
        ax.set_title(metric, fontsize=8)
    ax.set_xlabel(axis_label(axis.key))
    if axis.log:
        ax.set_xscale("log")
    if not axis.numeric:
        ax.set_xticks(axis.positions, axis.labels, rotation=30 if max(map(len, axis.labels)) > 6 else 0)
    elif len(axis.positions) <= 12 and "-" not in "".join(axis.labels[1:]):  # a short grid: tick its values
        ax.set_xticks(axis.positions, axis.labels)
        ax.minorticks_off()


def success_text(conditions: Sequence[Expectation]) -> str:
    """``final.x < 0.01 and status completed`` (the default: the scenario's expectations pass)."""
    if not conditions:
        return "the scenario's expectations pass (summary passed)"
    parts = []
    for c in conditions:
        for word, sym in (("below", "<"), ("above", ">")):
            if getattr(c, word) is not None:
                parts.append(f"{c.metric} {sym} {getattr(c, word):g}")
        if c.near is not None:
            parts.append(f"|{c.metric} - {c.near:g}| <= {c.tol:g}")
        if c.equals is not None:
            parts.append(f"{c.metric} = {str(c.equals).lower()}")
    return " and ".join(parts)


def _heatmap(fig: Any, ax: Any, xaxis: Axis, yaxis: Axis, table: Sequence[Mapping[str, Any]], metric: str,
             statistic: str) -> None:
    from matplotlib.colors import LogNorm

    grid = np.full((len(yaxis.labels), len(xaxis.labels)), np.nan)
    counts = np.zeros_like(grid)
    cells: dict[tuple[int, int], list[Mapping[str, Any]]] = {}
    for r in table:
        gx, gy = xaxis.group_of(param_value(r[xaxis.key])), yaxis.group_of(param_value(r[yaxis.key]))
        if gx is not None and gy is not None:
            cells.setdefault((gy, gx), []).append(r)
    for (gy, gx), rs in cells.items():
        counts[gy, gx] = len(rs)
        if metric == "success":
            grid[gy, gx] = sum(bool(r["success"]) for r in rs) / len(rs)
        else:
            v = numeric_metric(rs, metric)
            if v:
                grid[gy, gx] = STATISTICS[statistic](v)
    finite = grid[np.isfinite(grid)]
    norm = None
    if metric == "success":
        cmap, vmin, vmax = "RdYlGn", 0.0, 1.0
    else:
        cmap, vmin, vmax = "viridis", None, None
        if finite.size and finite.min() > 0 and finite.max() / finite.min() >= 100:
            norm = LogNorm(finite.min(), finite.max())
    im = ax.imshow(grid, origin="lower", aspect="auto", cmap=cmap, vmin=None if norm else vmin,
                   vmax=None if norm else vmax, norm=norm, interpolation="nearest")
    fig.colorbar(im, ax=ax, label="success rate" if metric == "success" else f"{statistic} of {metric}")
    if grid.size <= 400:
        for (gy, gx), _ in cells.items():
            v = grid[gy, gx]
            if np.isfinite(v):
                text = f"{v:.0%}" if metric == "success" else f"{v:.2g}"
                ax.text(gx, gy, text, ha="center", va="center", fontsize=6,
                        color="black" if metric == "success" else "white")
    for setter, axis in ((ax.set_xticks, xaxis), (ax.set_yticks, yaxis)):
        step = max(1, len(axis.labels) // 12)
        ticks = list(range(0, len(axis.labels), step))
        setter(ticks, [axis.labels[i] for i in ticks])
    ax.set_xlabel(axis_label(xaxis.key))
    ax.set_ylabel(axis_label(yaxis.key))
    ax.grid(False)
    ax.set_title("success rate" if metric == "success" else metric)


def axis_label(key: str) -> str:
    """A swept field with its unit from the schema (``guidance.rate [Hz]``); factors and paths
    without a stated unit stay bare."""
    unit = field_unit(Scenario, key)
    return f"{key} [{unit}]" if unit else key


def short_metric(m: str) -> str:
    """``final.max_abs_squared_error`` -> ``max_abs_squared_error``; ``max(tracking.x)`` -> ``max(x)``."""
    reducer, path = parse_metric(m)
    leaf = path.rsplit(".", 1)[-1]
    return f"{reducer}({leaf})" if reducer else leaf
