"""Comparing runs (``testbed compare``, ``testbed.compare``) and the gap to the twin in shape."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import testbed
from testbed.cli.main import main
from testbed.metrics.shape import align, shape_gap, twin_gaps


def _shape_gap_reference(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Per-agent residuals after the best proper rigid motion of q onto p, one sample at a time
    (scipy's Rotation.align_vectors on the centred points: a separate implementation)."""
    out = np.empty(p.shape[:-1])
    for k in range(p.shape[0]):
        pc, qc = p[k] - p[k].mean(axis=0), q[k] - q[k].mean(axis=0)
        rot, _ = Rotation.align_vectors(pc, qc)
        out[k] = np.linalg.norm(pc - rot.apply(qc), axis=1)
    return out


def test_shape_gap_matches_a_slow_reference_and_removes_rigid_motion() -> None:
    rng = np.random.default_rng(3)
    p = rng.normal(size=(50, 7, 3)) * 5.0
    rot = Rotation.random(50, random_state=4)
    moved = np.stack([rot[k].apply(p[k]) for k in range(50)]) + rng.normal(size=(50, 1, 3)) * 100.0
    # a rigid motion alone: position gap of metres to hundreds of metres, shape gap zero
    assert np.linalg.norm(p - moved, axis=2).max() > 10.0
    assert shape_gap(p, moved).max() < 1e-9
    np.testing.assert_allclose(align(moved, p), p, atol=1e-9)
    q = moved + rng.normal(size=moved.shape) * 0.3  # plus a distortion
    fast = shape_gap(p, q)
    np.testing.assert_allclose(fast, _shape_gap_reference(p, q), atol=1e-9)
    # the fit minimises the squared residuals: never more than without moving (rms), nor than the noise
    rms = np.sqrt((fast**2).mean(axis=1))
    assert (rms <= np.sqrt((np.linalg.norm(p - q, axis=2) ** 2).mean(axis=1)) + 1e-12).all()


def test_shape_gap_allows_no_reflection() -> None:
    p = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    mirrored = p * np.array([1.0, 1.0, -1.0])  # a chiral tetrahedron and its mirror image
    assert shape_gap(p, mirrored).max() > 0.1
    gaps = twin_gaps(p, mirrored + 50.0)
    assert gaps["final_gap_to_ideal"] == pytest.approx(50.0 * np.sqrt(3.0))  # agent 1 at the origin
    assert 0.1 < gaps["shape_gap_to_ideal"] < 1.0
    assert twin_gaps(p, np.full_like(p, np.nan))["shape_gap_to_ideal"] is None


# The README's pairs, short: the gust starts at 2 s, so 4 s shows it
PAIRS = [
    ("vehicles/gust-indi", "vehicles/gust-inversion", {"sim.duration": 4.0}),
    ("vehicles/order-second", "vehicles/order-first", {"sim.duration": 1.0}),
    ("faults/range-bias", "faults/range-bias-estimator", {"sim.duration": 2.0}),
]


@pytest.fixture(scope="module")
def pair_runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("pairs")
    out = {}
    for k, (a, b, short) in enumerate(PAIRS):
        for name in (a, b):
            d = root / name.replace("/", "_")
            testbed.run(name, overrides={**short, "expect": []}, out=d, record=k == 0, keep_samples=False)
            out[name] = d
    return out


def test_compare_the_readme_pairs(pair_runs: dict[str, Path], tmp_path: Path) -> None:
    for a, b, _ in PAIRS:
        c = testbed.compare([pair_runs[a], pair_runs[b]], figures=False)
        sa, sb = (json.loads((pair_runs[x] / "summary.json").read_text()) for x in (a, b))
        # the table holds what the summaries hold, per run, in order
        assert c.values("final.max_abs_distance_error") == [sa["final"]["max_abs_distance_error"],
                                                              sb["final"]["max_abs_distance_error"]]
        assert c.values("tracking.saturated_fraction") == [max(sa["tracking"]["saturated_fraction"]),
                                                            max(sb["tracking"]["saturated_fraction"])]
        gaps = c.values("tracking.max_gap_to_ideal")
        row = c.row("tracking.max_gap_to_ideal")
        assert row.best == int(np.argmin(gaps))
        for s in (sa, sb):  # the shape gap is never more than the position gap at the end (by the fit)
            assert s["tracking"]["shape_gap_rms"] <= s["tracking"]["final_gap_to_ideal"] + 1e-12
    gust = testbed.compare([pair_runs["vehicles/gust-indi"], pair_runs["vehicles/gust-inversion"]],
                           out=tmp_path / "gust")
    # INDI cancels the gust's drag, plain inversion is pushed away and distorted
    indi, inv = gust.values("tracking.max_gap_to_ideal")
    assert inv > 10 * indi
    shape_indi, shape_inv = gust.values("tracking.shape_gap_to_ideal")
    assert shape_inv > shape_indi
    assert sorted(p.name for p in gust.figures) == ["errors.png", "gap_to_ideal.png", "speeds.png"]
    assert all(p.stat().st_size > 10_000 for p in gust.figures)


def test_compare_cli_table_and_missing_summary(pair_runs: dict[str, Path], tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    a, b = pair_runs["faults/range-bias"], pair_runs["faults/range-bias-estimator"]
    assert main(["compare", str(a), str(b), "--no-figures"]) == 0
    out = capsys.readouterr().out
    assert "range-bias-estimator" in out and "final gap to the twin in shape (m)" in out
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["compare", str(a), str(empty), str(tmp_path / "nowhere")]) == 2
    err = capsys.readouterr().err
    assert f"{empty}: no summary.json here" in err and f"{tmp_path / 'nowhere'}: no such run directory" in err
    assert "Traceback" not in err
