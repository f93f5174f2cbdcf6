"""Comparing runs: the key metrics of several run directories side by side (``testbed compare``).

Each run directory holds the ``summary.json`` that ``testbed run`` wrote; :func:`compare_runs`
reads them, picks the metrics of :data:`METRICS` that at least one run has, and (with ``figures``)
writes overlaid time plots from the runs' recordings (:mod:`testbed.output.compare_plots`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from testbed.errors import InputError, collected
from testbed.metrics.expect import MetricError, lookup
from testbed.output.compare_plots import write_figures


@dataclass(frozen=True)
class Metric:
    """A row of the comparison: a dotted summary path, its label and unit ("" when none)."""

    path: str
    label: str
    unit: str = ""
    better: str = ""  # "lower" or "higher": which run the table marks as best ("" for none)
    worst_agent: bool = False  # a per-agent list in the summary, compared by its largest value


METRICS: tuple[Metric, ...] = (
    Metric("status", "status"),
    Metric("law", "law"),
    Metric("plant", "plant"),
    Metric("agents", "agents"),
    Metric("final.time", "simulated", "s"),
    Metric("final.max_abs_distance_error", "final max |distance error|", "m", "lower"),
    Metric("final.max_abs_squared_error", "final max |squared error|", "m²", "lower"),
    Metric("final.max_error_norm", "max ||e|| over the run", "m²", "lower"),
    Metric("final.time_to_1pct", "time to 1 % error", "s", "lower"),
    Metric("final.mu_hat_error", "final max |mu_hat - mu|", "m²", "lower"),
    Metric("final.max_speed", "final max speed", "m/s"),
    Metric("final.centroid_speed", "final centroid speed", "m/s"),
    Metric("final.angular_speed", "final angular speed", "rad/s"),
    Metric("final.rigid_motion_residual", "rigid-motion residual", "m/s", "lower"),
    Metric("tracking.saturated_fraction", "saturated (fraction of ticks, worst agent)", "", "lower", True),
    Metric("tracking.accel_rms_error", "accel tracking error rms (worst agent)", "m/s²", "lower", True),
    Metric("tracking.accel_max_error", "accel tracking error max (worst agent)", "m/s²", "lower", True),
    Metric("tracking.max_gap_to_ideal", "max gap to the twin", "m", "lower"),
    Metric("tracking.final_gap_to_ideal", "final gap to the twin", "m", "lower"),
    Metric("tracking.shape_gap_to_ideal", "final gap to the twin in shape", "m", "lower"),
    Metric("timing.realtime_factor", "real-time factor", "x", "higher"),
    Metric("passed", "expectations hold"),
)


@dataclass(frozen=True)
class ComparedRun:
    """One run directory and its summary.json contents."""

    directory: Path
    summary: dict[str, Any]

    @property
    def name(self) -> str:
        return str(self.summary.get("name", self.directory.name))

    @property
    def recording(self) -> Path | None:
        rec = self.directory / "recording.rrd"
        return rec if self.summary.get("recording") and rec.is_file() else None


@dataclass(frozen=True)
class MetricRow:
    """A metric's value in each run (None where a run does not have it); ``best`` the index of the
    best run for metrics with a direction (None when there is no single best)."""

    metric: Metric
    values: list[Any]
    best: int | None


@dataclass(frozen=True)
class Comparison:
    """What :func:`testbed.compare` gives: the runs, one row per metric that some run has, and the
    figures written (empty without ``out``)."""

    runs: list[ComparedRun]
    rows: list[MetricRow]
    figures: list[Path] = field(default_factory=list)
    figure_message: str | None = None

    def row(self, path: str) -> MetricRow:
        """The row of a metric path (``final.time_to_1pct``); KeyError if no run has it."""
        for r in self.rows:
            if r.metric.path == path:
                return r
        raise KeyError(path)

    def values(self, path: str) -> list[Any]:
        return self.row(path).values


def read_run(ref: str | Path) -> ComparedRun:
    """A run directory (or its summary.json); InputError naming it when there is no summary."""
    p = Path(ref)
    directory = p.parent if p.name == "summary.json" else p
    file = directory / "summary.json"
    if not directory.exists():
        raise InputError("no such run directory", file=str(ref))
    if not file.is_file():
        raise InputError("no summary.json here: a run directory is what `testbed run --out DIR` writes",
                         file=str(ref))
    try:
        summary = json.loads(file.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"summary.json is not valid JSON ({exc})", file=str(file)) from None
    if not isinstance(summary, dict) or "final" not in summary:
        raise InputError("summary.json does not hold a run summary (no 'final' block)", file=str(file))
    return ComparedRun(directory, summary)


def _value(summary: dict[str, Any], m: Metric) -> Any:
    try:
        value = lookup(summary, m.path)
    except MetricError:
        return None
    if m.worst_agent and isinstance(value, list):
        nums = [float(v) for v in value if isinstance(v, int | float)]
        return max(nums) if nums else None
    return value


def _best(values: Sequence[Any], better: str) -> int | None:
    nums = [(i, float(v)) for i, v in enumerate(values)
            if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(float(v))]
    if not better or len(nums) < 2:
        return None
    pick = min if better == "lower" else max
    i, x = pick(nums, key=lambda item: item[1])
    return None if sum(1 for _, y in nums if y == x) > 1 else i


def metric_rows(runs: Sequence[ComparedRun], metrics: Sequence[Metric] = METRICS) -> list[MetricRow]:
    """One row per metric that at least one run has."""
    rows = []
    for m in metrics:
        values = [_value(r.summary, m) for r in runs]
        if all(v is None for v in values):
            continue
        rows.append(MetricRow(m, values, _best(values, m.better)))
    return rows


def compare_runs(dirs: Sequence[str | Path], *, out: str | Path | None = None, figures: bool = True,
                 fmt: str = "png", dpi: int = 150) -> Comparison:
    """Compare run directories: their metrics and, with ``out`` and ``figures``, overlaid figures
    written into ``out`` (errors, speeds, gap to the twin; from the recordings). Every directory
    without a summary is reported at once (InputError)."""
    if not dirs:
        raise InputError("give at least one run directory")
    runs: list[ComparedRun] = []
    errors: list[InputError] = []
    for d in dirs:
        try:
            runs.append(read_run(d))
        except InputError as exc:
            errors.append(exc)
    if errors:
        raise collected(errors)
    rows = metric_rows(runs)
    if out is None or not figures:
        return Comparison(runs, rows)
    labels = run_labels(runs)
    recorded = [(label, r.recording) for r, label in zip(runs, labels, strict=True) if r.recording is not None]
    try:
        written, message = write_figures(recorded, Path(out), fmt=fmt, dpi=dpi)
    except (ValueError, OSError) as exc:
        raise InputError(f"cannot read a recording: {exc}") from None
    missing = [str(r.directory) for r in runs if r.recording is None]
    if missing:
        message = "; ".join(filter(None, [message, f"no recording.rrd, not in the figures: {', '.join(missing)}"]))
    return Comparison(runs, rows, written, message)


def run_labels(runs: Sequence[ComparedRun]) -> list[str]:
    """Run names, with the directory where two runs share a name."""
    names = [r.name for r in runs]
    return [f"{n} ({r.directory})" if names.count(n) > 1 else n for n, r in zip(names, runs, strict=True)]
