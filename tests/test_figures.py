"""Figures read as figures: sweep heat maps over the varied conditions (seeds aggregated), and
`testbed plot`'s envelopes, units and snapshots."""

from __future__ import annotations

from pathlib import Path

from testbed.studies.expand import load_sweep
from testbed.studies.figure import figure_axes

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
