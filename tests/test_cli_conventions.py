"""What `testbed` says: run's warnings, --check lines, interrupted runs, timing; mistyped names,
shipped sweeps, validate on sweeps, `testbed list`, and a description and unit on every schema field."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest

import testbed
from testbed.cli.main import main
from testbed.cli.report import check_lines, run_warnings
from testbed.config.model import scenario_model


def test_a_paper_scenario_on_quadrotors_says_every_vehicle_saturated(tmp_path: Path,
                                                                     capsys: pytest.CaptureFixture[str]) -> None:
    sets = ["--set", "plant={vehicle: quadrotor, tracker: geometric}", "--set", "sim.duration=1",
            "--set", "sim.dt=0.002"]
    code = main(["run", "paper/tetra-motion", "--out", str(tmp_path / "q"), "--no-record", "--check", *sets])
    out = capsys.readouterr().out
    assert code == 1
    assert "WARNING tetra-motion: every vehicle was saturated for all of the tracking ticks" in out
    assert "exceeds what a quadrotor sustains" in out  # validation's warning, repeated by run
    # each line gives the condition beside the value
    line = next(x for x in out.splitlines() if x.startswith("tetra-motion: final.speeds[3] = "))
    assert re.fullmatch(r"tetra-motion: final\.speeds\[3\] = [0-9.e+-]+, near 9\.186 ± 0\.005: FAIL", line), line


def test_table_of_a_vehicle_run_shows_saturation_tracking_and_shape_gap(tmp_path: Path,
                                                                        capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", "vehicles/gust-indi", "--out", str(tmp_path / "g"), "--no-record",
                 "--set", "sim.duration=0.5", "--set", "expect=[]"])
    out = capsys.readouterr().out
    assert code == 0
    for row in ("saturated (per agent)", "accel tracking error", "gap to ideal twin",
                "in shape (rigid motion removed)", "not counted"):
        assert row in out, row


def test_an_interrupted_run_shows_no_pass(tmp_path: Path) -> None:
    polls = iter(range(1000))
    result = testbed.run("paper/tetra-motion", overrides={"sim.duration": 5.0}, out=tmp_path / "i", record=False,
                         should_stop=lambda: next(polls) > 3)
    s = result.summary
    assert s["status"] == "interrupted" and s["expect"]
    lines = check_lines(s, str(tmp_path / "i"))
    assert lines and not any(x.endswith(": PASS") for x in lines)
    assert all(x.endswith("NOT CHECKED (interrupted)") for x in lines[: len(s["expect"])])
    assert lines[-1].startswith("INTERRUPTED tetra-motion: not checked")


def test_realtime_factor_leaves_compilation_out() -> None:
    s = testbed.run("paper/tetra-motion", overrides={"sim.duration": 2.0}).summary
    t = s["timing"]
    assert 0.0 <= t["compile_s"] <= t["wall_s"] and t["setup_s"] >= t["setup_compile_s"] >= 0.0
    assert t["realtime_factor"] == pytest.approx(s["final"]["time"] / (t["wall_s"] - t["compile_s"]), rel=1e-9)


def test_run_warnings_reads_saturation_per_agent() -> None:
    base: dict[str, Any] = {"analysis": {"warnings": []}, "tracking": {"saturated_fraction": [0.9, 0.1, 0.0]}}
    assert run_warnings(base) == ["saturated for most of the run: agent 1 (90%)"]
    base["tracking"]["saturated_fraction"] = [0.1, 0.2, 0.0]
    assert run_warnings(base) == []


def test_a_mistyped_name_suggests_the_nearest(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "tetra-moton"]) == 2
    err = capsys.readouterr().err
    assert "did you mean paper/tetra-motion" in err and "testbed list" in err
    assert main(["sweep", "sweeps/mismatch-regon", "--dry-run"]) == 2
    assert "did you mean sweeps/mismatch-region" in capsys.readouterr().err


def test_sweeps_are_shipped_names_and_validate_as_sweeps(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sweep", "sweeps/quadrotor-guidance-rate", "--dry-run"]) == 0
    assert len(capsys.readouterr().out.strip().splitlines()) == 61  # a header and 60 runs
    assert main(["validate", "sweeps/quadrotor-guidance-rate"]) == 0
    assert "sweep quadrotor-guidance-rate, 60 runs of" in capsys.readouterr().out
    assert main(["run", "sweeps/quadrotor-guidance-rate"]) == 2
    assert "run it with `testbed sweep sweeps/quadrotor-guidance-rate`" in capsys.readouterr().err


def test_list_is_a_table_with_a_filter(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["list", "vessel"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == ["scenario", "plant", "agents", "duration", "description"]
    rows = {line.split()[0]: line.split()[1:4] for line in out[1:] if line.startswith("vehicles/")}
    assert rows["vehicles/triangle-vessels-est2"] == ["vessel", "3", "120"]
    assert "vehicles/gust-indi" not in rows and "vehicles/mixed-fleet" in rows


def _fields(node: Any, where: str) -> list[tuple[str, dict[str, Any]]]:
    return [(f"{where}.{name}", prop) for name, prop in (node.get("properties") or {}).items()]


def _numeric(node: Any) -> bool:
    if not isinstance(node, dict) or "$ref" in node:
        return False
    if node.get("type") == "number":
        return True
    if node.get("type") == "array":
        return _numeric(node.get("items")) or any(_numeric(x) for x in node.get("prefixItems", []))
    return any(_numeric(x) for x in node.get("anyOf", []))


def test_every_schema_field_has_a_description_and_numbers_a_unit() -> None:
    schema = scenario_model().model_json_schema()
    defs = schema.get("$defs", {})
    fields = _fields(schema, "Scenario")
    for name, d in defs.items():
        fields += _fields(d, name)
    assert len(fields) > 100  # the walk reaches the vehicles' and trackers' parameters
    undocumented = [f for f, prop in fields if not prop.get("description")]
    assert not undocumented, f"fields without a description: {undocumented}"
    no_unit = [f for f, prop in fields if _numeric(prop) and not re.search(r"\[[^\]]+\]", prop["description"])]
    assert not no_unit, f"number fields without a [unit] in their description: {no_unit}"
