"""The command line and the scenario -> summary.json contract."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from testbed.cli.main import main

ISSUE_EXAMPLE = """
name: tetra-motion
description: Theorem rec, tetrahedron side 25 translating while its base spins
dimension: 3
formation:
  shape: {tetrahedron: {side: 25}}     # or {polygon: {sides: 6, side: 50}} or {points: [[x, y, z], ...]}
  incidence:                           # or edges: [[tail, head], ...] with agents numbered from 1
    - [-1,  0, -1,  1,  0,  0]
    - [ 1,  1,  0,  0,  0,  1]
    - [ 0, -1,  1,  0,  1,  0]
    - [ 0,  0,  0, -1, -1, -1]
  mismatch: [0, 0, 0, 0, 0, 0]         # optional mu per edge
guidance:
  law: motion                          # gradient | estimator-velocity | estimator-gain | motion
  c1: 1.0
  c2: 1.0
  motion:                              # explicit ...
    mu:       [0.40, -0.10, -0.10, -0.45, -0.45, -0.45]
    mu_tilde: [0.10, -0.40, -0.40, -0.15, -0.15, -0.15]
    # ... or designed: velocity: [0, 0, 9.186]  angular_velocity: [0, 0, 0.433]  (2D: a scalar)
initial:
  positions: {uniform: {low: 0, high: 50}}     # or [[x, y, z], ...] or {around_shape: {sigma: 2.0}}
  velocities: {random: {max_speed: 2.0}}       # or [[...], ...] or zero
  seed: 0
plant: ideal
sim: {duration: 100.0, dt: 0.001, integrator: rk4}
expect:
  - {metric: final.speeds[3], near: 9.186, tol: 0.01}
  - {metric: final.max_abs_distance_error, below: 1.0e-4}
"""

SUMMARY_KEYS = {"name", "law", "plant", "dimension", "agents", "edges", "status", "steps", "timing", "final",
                "analysis", "expect", "passed"}
FINAL_KEYS = {"time", "positions", "velocities", "speeds", "max_speed", "distances", "distance_errors",
              "squared_errors", "max_abs_distance_error", "max_abs_squared_error", "mu", "mu_hat", "mu_hat_error",
              "centroid_velocity", "angular_velocity", "centroid_speed", "angular_speed", "time_to_1pct"}


@pytest.fixture
def example(tmp_path: Path) -> Path:
    p = tmp_path / "example.yaml"
    p.write_text(ISSUE_EXAMPLE)
    return p


def _run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_issue_example_runs_to_the_contract(example: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    code, _, err = _run(["run", str(example), "--out", str(out), "--no-record", "--quiet",
                         "--set", "sim.duration=60"], capsys)
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(s)
    assert FINAL_KEYS <= set(s["final"])
    assert {"wall_s", "realtime_factor"} <= set(s["timing"])
    assert {"rigid", "rigidity_rank", "assumption1", "predicted_speeds"} <= set(s["analysis"])
    assert s["status"] == "completed" and s["passed"] is True
    assert s["steps"] == 60000
    assert s["agents"] == 4 and s["edges"][0] == [2, 1]  # column 1 of B: +1 at agent 2 (tail), -1 at agent 1
    assert s["final"]["speeds"][3] == pytest.approx(9.18559, abs=1e-3)
    assert s["final"]["mu_hat"] is None
    assert s["analysis"]["predicted_speeds"] == pytest.approx([11.11024, 11.11024, 11.11024, 9.18559], abs=1e-4)
    assert [e["passed"] for e in s["expect"]] == [True, True]


def test_failed_expectation_exits_1(example: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(["run", str(example), "--out", str(tmp_path / "o"), "--no-record", "--check",
                         "--set", "sim.duration=1", "--set", "expect=[{metric: final.max_speed, below: 0}]"], capsys)
    assert code == 1
    line = next(x for x in out.splitlines() if "final.max_speed" in x)
    value = float(line.split(" = ")[1].split(",")[0])
    assert value > 0 and line == f"tetra-motion: final.max_speed = {value:.6g}, below 0: FAIL"


def test_invalid_input_exits_2_naming_file_field_and_line(example: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = example.read_text().replace("  c2: 1.0\n", "  c2: 1.0\n  kapa: 2\n")
    example.write_text(text)
    code, _, err = _run(["run", str(example), "--no-record"], capsys)
    assert code == 2
    assert str(example) in err and "guidance.kapa" in err and "did you mean 'kappa'" in err
    line = text.splitlines().index("  kapa: 2") + 1
    assert f"{example}:{line}" in err
    assert "Traceback" not in err


def test_wrong_count_is_reported_with_the_field(example: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = _run(["validate", str(example), "--set", "formation.mismatch=[0, 0]"], capsys)
    assert code == 2 and "formation.mismatch" in err and "one value per edge (6)" in err


def test_set_override_is_validated(example: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = _run(["validate", str(example), "--set", "sim.dt=-1"], capsys)
    assert code == 2 and "sim.dt" in err and "greater than 0" in err


def test_diverged_run_exits_3_and_keeps_a_summary(example: Path, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "d"
    code, _, err = _run(["run", str(example), "--out", str(out), "--no-record", "--quiet",
                         "--set", "sim.max_speed=5", "--set", "sim.duration=30"], capsys)
    assert code == 3
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "diverged" and s["passed"] is False
    assert s["failure"]["agent"] in (1, 2, 3, 4) and "sim.max_speed" in s["failure"]["reason"]
    assert 0 < s["failure"]["time"] < 30 and "run failed" in err


def test_existing_output_needs_force(example: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o"
    args = ["run", str(example), "--out", str(out), "--no-record", "--quiet", "--set", "sim.duration=0.01",
            "--set", "expect=[]"]
    assert _run(args, capsys)[0] == 0
    code, _, err = _run(args, capsys)
    assert code == 2 and "--force" in err
    assert _run([*args, "--force"], capsys)[0] == 0


def test_validate_prints_the_analysis(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(["validate", "paper/hexagon-est2-printed", "paper/tetra-motion"], capsys)
    assert code == 0
    assert "Assumption 1: FAILS" in out and "predicted steady speeds: 11.1102, 11.1102, 11.1102, 9.1856" in out


def test_list_and_schema(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(["list"], capsys)
    assert code == 0 and "paper/tetra-motion" in out
    code, out, _ = _run(["schema"], capsys)
    schema = json.loads(out)
    assert code == 0 and schema["additionalProperties"] is False
    assert {"name", "dimension", "formation", "guidance", "initial", "sim"} <= set(schema["required"])


def test_console_script_has_no_traceback_on_bad_yaml(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nformation: [1, 2\n")
    proc = subprocess.run([sys.executable, "-m", "testbed.cli", "run", str(bad)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert f"{bad}:" in proc.stderr and "invalid YAML" in proc.stderr and "Traceback" not in proc.stderr


def test_validate_rejects_what_run_rejects(capsys: pytest.CaptureFixture[str]) -> None:
    """A wind velocity is a world 3-vector: both reject a 2-vector at load (the plant is never built)."""
    for command in (["validate", "paper/tetra-motion"], ["run", "paper/tetra-motion", "--no-record", "--quiet"]):
        assert main([*command, "--set", "wind.velocity=[1, 2]"]) == 2
        _, err = capsys.readouterr()
        assert "--set" in err or "wind.velocity" in err
