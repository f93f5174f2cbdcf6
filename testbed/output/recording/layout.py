"""The default layout (a Rerun blueprint) and the recording's identity.

The world view beside two columns of time series, the text documents in tabs behind the world.
Blueprint ids are derived from names (the SDK draws random ones), so two files of one run agree.
"""

from __future__ import annotations

import re
import uuid
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from testbed.output.recording.arrow import TIMELINE, pad3

APPLICATION_ID = "formation-testbed"
PER_AGENT_LIMIT = 50  # above this many agents: summary series instead of one per agent/edge
TRAIL_BUDGET = 250_000  # trail points over the whole run (decimated in time beyond it)
SEGMENT_BUDGET = 250_000  # edge and ghost segments over the whole run (decimated beyond it)
RANGE_FROM = 0.1  # plots' y ranges fit the samples after this fraction of the duration
NAMESPACE = uuid.UUID("3f9a4c52-4a43-5b0e-9d1b-6f7e1c0a2b11")  # fixed: recording ids from name + seed

def application_id(name: str) -> str:
    """``formation-testbed-<scenario>`` (Rerun 0.41 wants letters, digits, - and _ only)."""
    return f"{APPLICATION_ID}-" + re.sub(r"[^A-Za-z0-9_-]", "_", name)


def recording_id(name: str, seed: int) -> uuid.UUID:
    """The recording id of a run: the same scenario name and seed give the same id."""
    return uuid.uuid5(NAMESPACE, f"{name}/seed={seed}")


@dataclass
class Layout:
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


# -- the default layout -------------------------------------------------------------------------


def view_id(name: str) -> uuid.UUID:
    return uuid.uuid5(NAMESPACE, f"blueprint/{name}")


def fixed_ids(container: Any, prefix: str = "root") -> None:
    """Deterministic blueprint ids (the SDK draws random ones), so two files of one run agree."""
    container.id = view_id(prefix)
    for i, child in enumerate(getattr(container, "contents", None) or []):
        if hasattr(child, "id"):
            fixed_ids(child, f"{prefix}/{i}")


def side_view(velocity: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors (formation -> camera, backwards along the travel) for a moving formation:
    the camera beside and a little ahead, so that the trails recede across the view. At rest:
    oblique from above, and no "backwards"."""
    default = np.array([1.0, -1.3, 0.8]) / np.linalg.norm([1.0, -1.3, 0.8])
    if velocity is None or not np.isfinite(velocity).all():
        return default, np.zeros(3)
    v = pad3(np.asarray(velocity, dtype=np.float64)).astype(np.float64)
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


def camera(layout: Layout) -> rrb.EyeControls3D | None:
    """A camera on the formation (from above for planar ones) that follows the agents.

    It frames the formation at ``layout.p0`` and, when they are not far away, the start positions
    too (a formation that travels far is framed alone; the trails lead off screen).
    """
    p = pad3(np.asarray(layout.p0, dtype=np.float64)).astype(np.float64)
    if not np.isfinite(p).all():
        return None
    c = p.mean(axis=0)
    radius = max(float(np.linalg.norm(p - c, axis=1).max(initial=0.0)), 0.5 * layout.scale, 1e-9)
    if layout.start is not None:
        start = pad3(np.asarray(layout.start, dtype=np.float64)).astype(np.float64)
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
        side, behind = side_view(v if travelling else None)
        moving = bool(np.any(behind))
        target = c + 4.0 * radius * behind  # the formation off centre, its trail across the view
        offset = side * (14.0 if moving else 3.5) * radius
    return rrb.EyeControls3D(position=(target + offset).tolist(), look_target=target.tolist(),
                             eye_up=[0.0, 0.0, 1.0], tracking_entity="world/agents")


def formation_view(layout: Layout) -> rrb.Spatial3DView:
    """The formation in its own frame (centroid, best-fit rotation onto the desired shape): the shape
    and its distortion, fixed on screen however far the formation travels; the desired shape is the
    thin grey ghost."""
    r = max(float(layout.scale), 1e-9)
    position = [0.0, -0.05 * r, 1.9 * r] if layout.planar else [1.05 * r, -1.4 * r, 0.8 * r]
    eye = rrb.EyeControls3D(position=position, look_target=[0.0, 0.0, 0.0], eye_up=[0.0, 0.0, 1.0])
    return rrb.Spatial3DView(origin="formation", name="formation frame (centroid, best-fit rotation)",
                             eye_controls=eye, background=rrb.Background(kind="SolidColor", color=[250, 250, 250]))


def default_blueprint(layout: Layout, ranges: Mapping[str, tuple[float, float]] | None = None) -> rrb.Blueprint:
    """The world view beside two columns of time series, with the text documents in tabs behind it.

    ``ranges`` fixes the y axis of a plot (by group: speed, squared, distance, estimator, energy,
    accel, gap); the recorder passes the ranges of the last 90 % of the run when it closes.
    """
    ranges = ranges or {}
    trails_range = rrb.VisibleTimeRanges(rrb.VisibleTimeRange(
        TIMELINE, start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.cursor_relative()))
    overrides: dict[str, Any] = {"world/trails": trails_range, "world/ideal/trails": trails_range}
    eye = camera(layout)
    world = rrb.Spatial3DView(
        origin="world", name="world", overrides=overrides, eye_controls=eye,  # type: ignore[arg-type]
        background=rrb.Background(kind="GradientBright"),
    )
    white = rrb.archetypes.PlotBackground(color=[255, 255, 255], show_grid=True)
    # legends name the lines (with their units); above 50 agents the few summary lines need them too
    legend = rrb.PlotLegend(corner="RightTop", visible=True)

    # the whole run on every plot's time axis (by default the viewer centres a window on the cursor)
    t0, t1 = layout.t_range
    axis_x = rrb.TimeAxis(view_range=rr.TimeRange(
        start=rrb.TimeRangeBoundary.absolute(seconds=t0), end=rrb.TimeRangeBoundary.absolute(seconds=t1)))

    def series(name: str, contents: str | list[str], group: str) -> rrb.TimeSeriesView:
        axis_y = rrb.ScalarAxis(range=ranges[group]) if group in ranges else None
        return rrb.TimeSeriesView(origin="/", contents=contents, name=name, background=white, plot_legend=legend,
                                  axis_x=axis_x, axis_y=axis_y)

    # short titles (a panel is about 300 points wide), each with its unit
    plots = [series("speed [m/s]" + (", band: predicted" if layout.motion else ""), ["speed/**", "motion/**"],
                    "speed"),
             series("e_k = |z_k|² - d_k² [m²]", "errors/squared/**", "squared")]
    if layout.estimator:
        plots.append(series("mu_hat [m²], band: mu", "estimator/**", "estimator"))
    plots.append(series("|z_k| - d_k [m]", "errors/distance/**", "distance"))
    if layout.energy:
        plots.append(series("Lyapunov function V", "energy/**", "energy"))
    if layout.second_order or layout.vehicles:
        if layout.per_agent:
            what = ", thin: desired" if layout.vehicles else " desired"
            plots.append(series(f"a_1 [m/s²]{what}", "accel/1/**", "accel"))
        else:
            plots.append(series("acceleration [m/s²]", "accel/**", "accel"))
    if layout.vehicles:
        plots.append(series("gap to ideal twin [m]", "tracking/**", "gap"))
    half = (len(plots) + 1) // 2
    grid = rrb.Horizontal(rrb.Vertical(*plots[:half]), rrb.Vertical(*plots[half:]), name="time series")
    docs = [rrb.TextDocumentView(origin=name, name=name) for name in ("summary", "analysis", "scenario")]
    left_top = rrb.Tabs(world, *docs, active_tab=0, name="world")
    body = formation_view(layout)
    left = rrb.Vertical(left_top, body, row_shares=[2.0, 1.0], name="left")
    root = rrb.Horizontal(left, grid, column_shares=[1.1, 1.0])
    fixed_ids(root)
    for v in [world, body, *docs, *plots]:
        v.id = view_id(f"view/{v.name}")
    return rrb.Blueprint(root, rrb.TimePanel(play_state="following", state="collapsed"), collapse_panels=True)
