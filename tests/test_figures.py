"""Figures read as figures: sweep heat maps over the varied conditions (seeds aggregated), and
`testbed plot`'s envelopes, units and snapshots."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from testbed.config.describe import field_unit
from testbed.config.schema import Scenario
from testbed.studies.expand import load_sweep
from testbed.studies.figure import axis_label, figure_axes

REPO = Path(__file__).resolve().parents[1]


def test_seeds_are_aggregated_never_an_axis_of_the_shipped_studies() -> None:
    for name in ("mismatch-region", "quadrotor-guidance-rate"):
        sweep = load_sweep(REPO / "scenarios" / "sweeps" / f"{name}.yaml")
        assert "initial.seed" in sweep.params
        x, y = figure_axes(sweep)
        assert x != "initial.seed" and y is None, (name, x, y)


def test_two_conditions_and_a_seed_give_a_heat_map_over_the_conditions(tmp_path: Path) -> None:
    p = tmp_path / "s.yaml"
    p.write_text("base: paper/tetra-estimator\nvary:\n  initial.seed: [0, 1]\n  guidance.c1: [1, 2]\n"
                 "  guidance.c2: [1, 3]\nset: {sim.duration: 0.5, expect: []}\n")
    sweep = load_sweep(p)
    assert figure_axes(sweep) == ("guidance.c1", "guidance.c2")


def test_envelope_keeps_the_extremes_of_a_fast_oscillation_and_a_slow_curve_as_it_is() -> None:

    from testbed.output.plots import ENVELOPE_BINS, envelope

    t = np.linspace(0.0, 10.0, 40_001)
    v = np.exp(-t) * np.sin(2 * np.pi * 50.0 * t)  # 500 periods: a solid block if drawn point by point
    tb, lo, hi, mid = envelope(t, v)
    assert tb.shape == lo.shape == hi.shape == mid.shape == (ENVELOPE_BINS,)
    edges = np.linspace(0, t.size, ENVELOPE_BINS + 1).astype(int)
    for b in (0, 1, 250, ENVELOPE_BINS - 1):
        seg = v[edges[b]:edges[b + 1]]
        assert lo[b] == seg.min() and hi[b] == seg.max() and mid[b] == pytest.approx(seg.mean())
    assert hi[0] > 0.9 and lo[0] < -0.9  # the first bins hold whole periods: the band spans them
    short = np.linspace(0, 1, 300)
    same = envelope(short, short**2)
    assert same[0] is short and np.array_equal(same[1], short**2)


def test_trajectories_show_the_shape_along_the_path_and_every_axis_has_a_unit(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    from testbed.api import run as run_scenario
    from testbed.output import plots

    out = run_scenario("paper/tetra-motion", overrides=["sim.duration=40"], out=str(tmp_path / "r"), force=True)
    run = plots.FigureData(plots.read_recording(out.out_dir / "recording.rrd"))
    snaps = plots.edge_snapshots(run)
    assert len(snaps) == plots.SNAPSHOTS and all(len(s) == 6 for s in snaps)
    # each snapshot is the formation at that time: side 25 once converged (the last two, from 32 s)
    for segs in snaps[-2:]:
        assert np.allclose([np.linalg.norm(a - b) for a, b in segs], 25.0, atol=1e-3)
    Figure, _ = plots.load_matplotlib()
    for name, make in plots.FIGURES.items():
        fig = make(run, Figure)
        if fig is None:
            continue
        for ax in fig.axes:
            labels = [ax.get_xlabel(), ax.get_ylabel(), *([ax.get_zlabel()] if hasattr(ax, "get_zlabel") else [])]
            assert all("[" in lab for lab in labels if lab), (name, labels)
            assert len(ax.get_xticks()) <= 8, name


def test_sweep_axes_carry_the_schema_units_of_the_swept_fields() -> None:
    assert field_unit(Scenario, "guidance.rate") == "Hz"
    assert field_unit(Scenario, "sensing.latency") == "s"  # its first bracket, not the {uniform: [lo, hi]} form
    assert field_unit(Scenario, "guidance.c1") == "1/s"  # found through the guidance union's branches
    assert field_unit(Scenario, "no.such.field") is None
    assert axis_label("guidance.rate") == "guidance.rate [Hz]"
    assert axis_label("initial.seed") == "initial.seed"  # a count: no unit stated
    for name in ("mismatch-region", "quadrotor-guidance-rate", "latency-margin"):
        sweep = load_sweep(REPO / "scenarios" / "sweeps" / f"{name}.yaml")
        x, _ = figure_axes(sweep)
        assert x in sweep.factors or "[" in axis_label(x), (name, x)  # a factor is a pure number
