"""Validating a sweep's runs: fast for many runs, and the cached path agrees with validating each run alone."""

from __future__ import annotations

import json
import math
import random
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from testbed.cli.main import main
from testbed.errors import InputError
from testbed.studies.expand import Sweep, load_sweep, yaml_value
from testbed.studies.validate import assembled_runs, validate_runs

# A 2D or 3D random framework (Henneberg / tetrahedral insertion, seeded): runs that vary dimension
# and formation.shape.random.seed change the framework, the others do not.
RANDOM_BASE = """
name: random-base
dimension: 2
formation:
  shape: {random: {agents: 5, side: 10, seed: 0}}
guidance: {law: gradient}
initial:
  positions: {uniform: {low: 0, high: 20}}
  velocities: zero
sim: {duration: 1.0, dt: 0.01}
"""


def sweep_at(tmp_path: Path, text: str, name: str = "sweep.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


def view(sweep: Sweep, cached: bool) -> list[str]:
    """Each run's scenario, framework, mismatches, initial state and analysis, as text."""
    out = []
    for run, built in assembled_runs(sweep, cached=cached):
        f = built.formation
        out.append(json.dumps({
            "run": run.index, "scenario": built.scenario.model_dump(mode="json"), "shape": f.shape.tolist(),
            "edges": f.graph.edges, "mismatch": f.mismatch.tolist(), "p0": built.p0.tolist(),
            "v0": built.v0.tolist(), "analysis": built.analysis,
        }, sort_keys=True, default=repr))
    return out


@pytest.mark.parametrize("text", [
    # the framework changes (shape, mismatch through a scale) and does not (seeds, gains)
    "base: paper/tetra-estimator\nvary:\n  formation.shape.tetrahedron.side: [50, 70]\n  f: [0.5, 3]\n"
    "  initial.seed: [0, 1]\n  guidance.c1: [1, 2.5]\nscale: {formation.mismatch: f}\n"
    "set: {expect: []}\n",
    # the dimension and the random framework change, the seed and the gain do not
    "base: random-base.yaml\nvary:\n  dimension: [2, 3]\n  formation.shape.random.seed: [0, 1]\n"
    "  initial.seed: [0, 1]\n  guidance.c1: [1, 2]\n",
])
def test_cached_and_uncached_validation_agree_run_by_run(tmp_path: Path, text: str) -> None:
    sweep_at(tmp_path, RANDOM_BASE, "random-base.yaml")
    sweep = load_sweep(sweep_at(tmp_path, text))
    cached, alone = view(sweep, True), view(sweep, False)
    assert len(cached) == len(sweep.runs) == 16
    assert cached == alone
    frameworks = {json.dumps([json.loads(v)[k] for k in ("shape", "edges", "mismatch")]) for v in cached}
    assert len(frameworks) == 4  # the runs changed the framework as well as what does not


@pytest.mark.parametrize(("text", "index", "says"), [
    # one framework, a run whose mismatch count is wrong: the cached framework must not hide it
    ("base: paper/tetra-estimator\nvary:\n  formation.mismatch: [[1, 2, 3, 4, 5, 6], [1, 2, 3]]\n"
     "  initial.seed: [0, 1]\nset: {expect: []}\n", 2, "needs one value per edge (6), got 3"),
    # a framework that is not rigid, after runs of a rigid one
    ("base: paper/tetra-estimator\nvary:\n  formation.incidence:\n"
     "    - [[-1, 0, -1, 1, 0, 0], [1, 1, 0, 0, 0, 1], [0, -1, 1, 0, 1, 0], [0, 0, 0, -1, -1, -1]]\n"
     "    - [[-1, 0, -1, 1, 0], [1, 1, 0, 0, 0], [0, -1, 1, 0, 1], [0, 0, 0, -1, -1]]\n"
     "  initial.seed: [0, 1]\nset: {expect: [], formation.mismatch: null}\n", 2, "not infinitesimally rigid"),
    # a 2D random framework is fine, a 3D one of 3 agents is not
    ("base: random-base.yaml\nvary:\n  dimension: [2, 3]\n  initial.seed: [0, 1]\n"
     "set: {formation.shape.random.agents: 3}\n", 2, "at least 4 agents"),
])
def test_cached_and_uncached_validation_refuse_the_same_run_alike(tmp_path: Path, text: str, index: int,
                                                                  says: str) -> None:
    sweep_at(tmp_path, RANDOM_BASE, "random-base.yaml")
    sweep = load_sweep(sweep_at(tmp_path, text))
    messages = []
    for cached in (True, False):
        with pytest.raises(InputError) as exc:
            validate_runs(sweep, cached=cached)
        messages.append(str(exc.value))
    assert messages[0] == messages[1]
    assert f"run {index} of {len(sweep.runs)}" in messages[0] and says in messages[0], messages[0]


def test_a_40000_run_sweep_is_expanded_and_validated_fast_and_its_bad_run_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """40,000 runs (gains x seeds on the paper's tetrahedron with mismatches), those from index 10,000
    with a negative gain: exit 2 naming run 10000, the field and the value, within 2 ms of CPU per
    validated run, the expansion of all 40,000 runs included (0.8 ms measured on a loaded machine;
    by the figures measured before the change, about 6 ms). The full 40,000-run validation is
    measured in docs/robustness.md; this test stays under about 10 s."""
    seeds = ", ".join(str(i) for i in range(10_000))
    p = sweep_at(tmp_path, f"base: paper/tetra-estimator\nvary:\n  guidance.c1: [1, -1, 2, 3]\n"
                 f"  initial.seed: [{seeds}]\nset: {{sim.duration: 40, expect: []}}\n"
                 "metrics: [final.mu_hat_error]\n")
    start = time.process_time()
    code = main(["sweep", str(p), "--out", str(tmp_path / "out")])
    cpu = time.process_time() - start
    err = capsys.readouterr().err
    assert code == 2, err
    assert f"{p}:3: vary.guidance.c1: run 10000 of 40000 (guidance.c1=-1, initial.seed=0) is invalid" in err, err
    assert "guidance.c1" in err and "greater than 0" in err, err
    assert not (tmp_path / "out").exists()
    assert cpu < 2e-3 * 10_000, f"{cpu:.1f} s of CPU for 10,000 validated runs of 40,000"


@pytest.mark.parametrize("seed", [0, 1])
def test_numbers_are_written_as_the_yaml_emitter_writes_them(seed: int) -> None:
    rng = random.Random(seed)
    values: list[Any] = [0, -3, 10**20, 0.0, -0.0, 1e-5, 1.5e-5, 1e16, 1.5e16, math.inf, -math.inf, 0.1, 2.5]
    values += [rng.uniform(-1e3, 1e3) for _ in range(200)] + [10 ** rng.uniform(-30, 30) for _ in range(200)]
    values += [float(x) for x in np.random.default_rng(seed).standard_normal(100)]
    for v in values:
        text = yaml_value(v)
        back = yaml.safe_load(text)
        assert type(back) is type(v) and back == v, (v, text)
        emitted = yaml.safe_dump(v, default_flow_style=True).removesuffix("\n...\n").strip()
        assert text == emitted, (v, text, emitted)
