"""The static styles of a recording's entities (logged once, before the samples)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import rerun as rr

from guidance.graph import FloatArray
from testbed.output.recording.arrow import pad3, ui
from testbed.output.recording.colors import AXES, AXIS_COLORS, GHOST, edge_colors


@dataclass(frozen=True)
class Look:
    """What the styles depend on: n agents, m dimensions, E edges, colours (n, 3) uint8, edge names,
    whether per-agent series are drawn, trails, an estimator, second order, the predicted speeds
    (n,) m/s or None, the largest desired distance (m), the start positions p0 (n, m) m, and the
    extras of :mod:`testbed.output.recording.frames`."""

    n: int
    m: int
    E: int
    colors: np.ndarray
    edge_names: list[str]
    per_agent: bool
    trails: bool
    estimator: bool
    second_order: bool
    speed_targets: FloatArray | None
    scale: float
    p0: FloatArray
    shape: FloatArray | None = None  # the desired shape (n, m), drawn fixed in the formation's frame
    media: tuple[str, ...] = ()  # per agent "air", "sea" or "" (ideal): how its body is drawn
    wind: bool = False
    label_offset: FloatArray | None = None  # (3,) from an agent to its label
    edge_tails: tuple[int, ...] = ()  # 0-based, per edge
    edge_heads: tuple[int, ...] = ()


# the constant references (predicted speeds, mu) are wide pale bands: the series runs inside them,
# visible where it has converged onto them instead of hidden under it
BAND_ALPHA, BAND_WIDTH = 70, 7.0
WIND_COLOR = (30, 144, 255)


def log_static(rec: rr.RecordingStream, look: Look, scenario_yaml: str, analysis_md: str) -> None:
    """The static entities: documents, the world's styles, the series' styles, the start crosses."""
    n, m = look.n, look.m
    labels = [str(i + 1) for i in range(n)]
    rec.log("scenario", rr.TextDocument(scenario_yaml, media_type="text/plain"), static=True)
    rec.log("analysis", rr.TextDocument(analysis_md, media_type="text/markdown"), static=True)
    radius = ui(5.0 if n <= 20 else 3.0 if n <= 200 else 1.5)
    # labels (hover) without drawing them over the points; up to 50 agents they sit beside them
    rec.log("world/agents", rr.Points3D.from_fields(colors=look.colors, labels=labels, radii=radius,
                                                    show_labels=False), static=True)
    ecol = edge_colors(look.E)
    if look.per_agent:
        # white numbers (the label boxes are dark grey; the agent's colour is the point's)
        rec.log("world/labels", rr.Points3D.from_fields(colors=[(255, 255, 255)], labels=labels, radii=ui(0.5),
                                                        show_labels=True), static=True)
    if look.trails:
        rec.log("world/trails", rr.LineStrips3D.from_fields(colors=look.colors, radii=ui(0.75)), static=True)
    width = ui(2.0 if look.E <= 200 else 0.6)
    # up to 50 agents each edge keeps the colour of its plots; beyond, the colour shows its error
    rec.log("world/edges", rr.LineStrips3D.from_fields(radii=width, colors=ecol if look.per_agent else None),
            static=True)
    rec.log("world/desired", rr.LineStrips3D.from_fields(colors=[GHOST], radii=ui(0.75)), static=True)
    log_formation_frame(rec, look, radius, width, ecol)
    if look.wind:
        rec.log("world/wind", rr.Arrows3D.from_fields(colors=[WIND_COLOR], labels=["wind"], radii=ui(2.5),
                                                      show_labels=True), static=True)
    # start: a cross per agent, arms along each axis, 3 % of the largest desired distance
    p0 = pad3(np.asarray(look.p0, dtype=np.float64))
    arm = 0.03 * float(look.scale)
    eye = np.eye(3, dtype=np.float32)[:m] * arm
    strips = np.stack([p0[:, None, :] - eye[None], p0[:, None, :] + eye[None]], axis=2).reshape(n * m, 2, 3)
    rec.log("world/start", rr.LineStrips3D(strips, colors=np.repeat(look.colors, m, axis=0), radii=ui(1.0)),
            static=True)
    if look.per_agent:
        for k, name in enumerate(look.edge_names):
            c = ecol[k]
            rec.log(f"errors/squared/{name}", rr.SeriesLines(colors=c, names=f"e {name} [m²]", widths=1.5), static=True)
            rec.log(f"errors/distance/{name}", rr.SeriesLines(colors=c, names=f"|z|-d {name} [m]", widths=1.5),
                    static=True)
            if look.estimator:
                rec.log(f"estimator/mu_hat/{name}", rr.SeriesLines(colors=c, names=f"mu_hat {name} [m²]", widths=2.0),
                        static=True)
                rec.log(f"estimator/mu/{name}", rr.SeriesLines(colors=[*c, BAND_ALPHA], names=f"mu {name} [m²]",
                                                                widths=BAND_WIDTH), static=True)
        for i in range(n):
            c = look.colors[i]
            rec.log(f"speed/{i + 1}", rr.SeriesLines(colors=c, names=f"speed {i + 1} [m/s]", widths=1.5), static=True)
            if look.speed_targets is not None:
                rec.log(f"motion/speed_target/{i + 1}",
                        rr.SeriesLines(colors=[*c, BAND_ALPHA], names=f"predicted {i + 1} [m/s]",
                                       widths=BAND_WIDTH), static=True)
            if look.second_order:
                rec.log(f"accel/{i + 1}/desired", rr.SeriesLines(
                    colors=list(AXIS_COLORS[:m]), names=[f"a_{i + 1} {a} desired [m/s²]" for a in AXES[:m]],
                    widths=[1.0] * m), static=True)
    else:
        summaries = {
            "speed/max": ((220, 0, 0), "max speed [m/s]"), "speed/mean": ((0, 0, 0), "mean speed [m/s]"),
            "speed/min": ((0, 0, 230), "min speed [m/s]"),
            "errors/squared/max_abs": ((220, 0, 0), "max |e_k| [m²]"),
            "errors/distance/max_abs": ((220, 0, 0), "max ||z_k|| - d_k| [m]"),
            "errors/distance/rms": ((0, 0, 230), "rms (||z_k|| - d_k) [m]"),
        }
        if look.estimator:
            summaries["estimator/mu_hat_error/max_abs"] = ((148, 103, 189), "max |mu_hat_k - mu_k| [m²]")
        if look.second_order:
            summaries["accel/desired/max_norm"] = ((0, 0, 0), "max ||a_desired|| [m/s²]")
        for path, (c, name) in summaries.items():
            rec.log(path, rr.SeriesLines(colors=c, names=name, widths=1.5), static=True)
    rec.log("energy/V", rr.SeriesLines(colors=(0, 0, 0), names="V (Lyapunov)", widths=1.5), static=True)


def log_extra_style(rec: rr.RecordingStream, look: Look, key: str) -> None:
    """The static style of a vehicle entity (the first time its key shows up)."""
    n, m = look.n, look.m
    if key == "accel_tracked" and look.per_agent:
        for i in range(n):
            rec.log(f"accel/{i + 1}/tracked", rr.SeriesLines(
                colors=list(AXIS_COLORS[:m]), names=[f"a_{i + 1} {a} tracked [m/s²]" for a in AXES[:m]],
                widths=[2.0] * m), static=True)
    elif key == "accel_tracked":
        rec.log("accel/tracking_error/max_norm", rr.SeriesLines(
            colors=(220, 0, 0), names="max ||a_tracked - a_desired|| [m/s²]", widths=1.5), static=True)
    elif key == "gap" and look.per_agent:
        for i in range(n):
            rec.log(f"tracking/gap_to_ideal/{i + 1}", rr.SeriesLines(
                colors=look.colors[i], names=f"gap {i + 1} [m]", widths=1.5), static=True)
    elif key == "gap":
        rec.log("tracking/gap_to_ideal/max", rr.SeriesLines(colors=(220, 0, 0), names="max gap [m]"), static=True)
        rec.log("tracking/gap_to_ideal/mean", rr.SeriesLines(colors=(0, 0, 0), names="mean gap [m]"), static=True)
    elif key == "saturated":
        rec.log("tracking/saturated", rr.SeriesLines(colors=(148, 103, 189), names="saturated agents",
                                                     widths=1.0), static=True)
    elif key == "accel_desired" and look.per_agent and not look.second_order:
        for i in range(n):
            rec.log(f"accel/{i + 1}/desired", rr.SeriesLines(
                colors=list(AXIS_COLORS[:m]), names=[f"a_{i + 1} {a} desired [m/s²]" for a in AXES[:m]],
                widths=[1.0] * m), static=True)
    elif key == "accel_desired" and not look.second_order:
        rec.log("accel/desired/max_norm", rr.SeriesLines(colors=(0, 0, 0), names="max ||a_desired|| [m/s²]",
                                                         widths=1.5), static=True)
    elif key == "ideal_p":
        rec.log("world/ideal/agents", rr.Points3D.from_fields(
            colors=np.concatenate([look.colors, np.full((n, 1), 110, np.uint8)], axis=1),
            radii=ui(3.5)), static=True)
        if look.trails:
            rec.log("world/ideal/trails", rr.LineStrips3D.from_fields(
                colors=np.concatenate([look.colors, np.full((n, 1), 90, np.uint8)], axis=1),
                radii=ui(0.5)), static=True)
    elif key == "quat":
        # a body 3 % of the largest desired distance across, translucent, so that the
        # agent's point and label show through
        size = 0.015 * float(look.scale)
        body = np.concatenate([look.colors, np.full((n, 1), 150, np.uint8)], axis=1)
        if look.per_agent:
            for i in range(n):  # static styles, once per agent
                rec.log(f"world/vehicles/{i + 1}", rr.TransformAxes3D(3.0 * size), static=True)
                if i < len(look.media) and look.media[i] == "sea":  # a hull: long, narrow, low
                    rec.log(f"world/vehicles/{i + 1}/body", rr.Boxes3D(
                        half_sizes=[2.2 * size, 0.8 * size, 0.5 * size], colors=body[i], fill_mode="solid"),
                        static=True)
                else:  # a flying vehicle: a flat disc across its rotors
                    rec.log(f"world/vehicles/{i + 1}/body", rr.Ellipsoids3D(
                        half_sizes=[1.6 * size, 1.6 * size, 0.25 * size], colors=body[i], fill_mode="solid"),
                        static=True)
        else:
            rec.log("world/vehicles", rr.Boxes3D.from_fields(
                half_sizes=[[size, size, 0.3 * size]], colors=body, fill_mode="solid"), static=True)


def log_formation_frame(rec: rr.RecordingStream, look: Look, radius: float, width: float, ecol: np.ndarray) -> None:
    """The styles of ``formation/*`` (the formation in its own frame) and its fixed desired shape
    (thin grey, inside the coloured edges once the shape is reached, beside them where it is not)."""
    rec.log("formation/agents", rr.Points3D.from_fields(colors=look.colors, labels=[str(i + 1) for i in range(look.n)],
                                                        radii=radius, show_labels=False), static=True)
    rec.log("formation/edges", rr.LineStrips3D.from_fields(radii=width, colors=ecol if look.per_agent else None),
            static=True)
    if look.shape is not None and look.E:
        s0 = pad3(np.asarray(look.shape, dtype=np.float64) - np.asarray(look.shape).mean(axis=0))
        tails, heads = np.asarray(look.edge_tails), np.asarray(look.edge_heads)
        rec.log("formation/desired", rr.LineStrips3D(np.stack([s0[tails], s0[heads]], axis=1), colors=[GHOST],
                                                     radii=ui(1.0)), static=True)
