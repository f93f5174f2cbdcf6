"""docs/examples/tour.py, the notebook-style tour of the Python API, runs (short) and makes its files."""

from __future__ import annotations

import runpy
from pathlib import Path

import pytest

TOUR = Path(__file__).resolve().parents[1] / "docs" / "examples" / "tour.py"


def test_the_tour_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("matplotlib")
    monkeypatch.setenv("TOUR_QUICK", "1")
    monkeypatch.setenv("TOUR_OUT", str(tmp_path))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    cells = TOUR.read_text().count("# %%")
    assert cells >= 8  # percent-cell form: markdown and code cells
    ns = runpy.run_path(str(TOUR), run_name="__main__")
    out = capsys.readouterr().out
    assert (tmp_path / "tetra-estimator-errors.png").stat().st_size > 10_000
    assert len(ns["sweep"].table) == 6 and ns["sweep"].complete
    # on this tetrahedron c1 = 2 reaches 1 % error sooner than c1 = 1 (measured 4.2 s against 7.8 s, seed 0)
    t1 = {(r["guidance.c1"], r["initial.seed"]): r["final.time_to_1pct"] for r in ns["sweep"].table}
    assert all(t1[(2.0, seed)] < t1[(1.0, seed)] for seed in (0, 1))
    indi, inversion = ns["comparison"].values("tracking.max_gap_to_ideal")
    assert inversion > 10 * indi
    assert {p.name for p in ns["comparison"].figures} == {"errors.png", "speeds.png", "gap_to_ideal.png"}
    assert "max gap to the twin" in out
