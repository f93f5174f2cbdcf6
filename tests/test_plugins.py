"""Extension points: laws, trackers and vehicles registered from Python and through entry points.

A registered name is used from YAML with its own typed parameters; a law whose exact type is not
built in runs on the numpy path (never silently as its parent's compiled kernel); the example
package under ``examples/plugins`` is installed (pip --target) and run as a user would.
"""

from __future__ import annotations

import dataclasses
import importlib
import json
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from pydantic import Field

import testbed
import tracking as tr
from guidance import shapes
from guidance.graph import FloatArray
from guidance.laws import Formation, GradientLaw
from guidance.views import perfect_view
from testbed.assemble.build import build
from testbed.config.model import scenario_model
from testbed.fields import PositiveFloat
from testbed.plants.ideal.kernels import kernel_law
from testbed.plants.ideal.plant import IdealPlant
from testbed.plugins import LAWS, TRACKERS

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "plugins"
TRIANGLE = {
    "name": "plugged", "dimension": 2,
    "formation": {"shape": {"triangle": {"side": 2.0}}},
    "initial": {"positions": {"around_shape": {"sigma": 0.2}}, "seed": 3},
    "sim": {"duration": 2.0, "dt": 0.01},
}


@dataclasses.dataclass(frozen=True, eq=False)
class StiffGradientLaw(GradientLaw):
    """A subclass that overrides ``rates``: the shape term scaled by ``gain`` (a different law)."""

    gain: float = 2.0

    def rates(self, p: FloatArray, v: FloatArray, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        u, ds = super().rates(p, v, s)
        return u + (self.gain - 1.0) * (u + self.c1 * v), ds


class StiffParams(testbed.LawParams):
    gain: PositiveFloat = Field(2.0, description="shape-term factor [1]")


@pytest.fixture
def stiff_law() -> Iterator[str]:
    def factory(formation: Formation, params: Any, context: testbed.LawContext) -> StiffGradientLaw:
        return StiffGradientLaw(formation, c1=params.c1, c2=params.c2, gain=params.gain)

    testbed.register_law("stiff-gradient", factory, params=StiffParams, order=2, description="a test law")
    try:
        yield "stiff-gradient"
    finally:
        LAWS.remove("stiff-gradient")


def test_a_subclass_that_overrides_rates_is_not_compiled_as_its_parent() -> None:
    t = shapes.tetrahedron(2.0)
    f = Formation(t.graph, t.points, np.zeros(6))
    rng = np.random.default_rng(0)
    p0, v0 = t.points + rng.normal(0, 0.3, (4, 3)), rng.normal(0, 0.2, (4, 3))
    sub = StiffGradientLaw(f, gain=2.0)
    assert kernel_law(GradientLaw(f)) is not None and kernel_law(sub) is None
    plant = IdealPlant(sub, p0, v0, 1e-3, "rk4", 1.0)
    assert plant.backend == "numpy"
    plant.advance_to(1000)
    # the override doubles c2: the same trajectory as the parent law with c2 = 2, compiled
    twin = IdealPlant(GradientLaw(f, c2=2.0), p0, v0, 1e-3, "rk4", 1.0)
    assert twin.backend == "compiled"
    twin.advance_to(1000)
    np.testing.assert_allclose(plant.p, twin.p, atol=1e-10)
    parent = IdealPlant(GradientLaw(f), p0, v0, 1e-3, "rk4", 1.0)
    parent.advance_to(1000)
    assert np.abs(plant.p - parent.p).max() > 1e-2  # it would be wrong to run the parent's kernel


def test_a_law_registered_in_python_is_used_from_yaml_with_its_own_params(stiff_law: str) -> None:
    scn = testbed.load({**TRIANGLE, "guidance": {"law": stiff_law, "c2": 0.5, "gain": 3.0}})
    assert scn.guidance.gain == 3.0  # type: ignore[attr-defined]
    result = testbed.run(scn, keep_samples=False)
    assert result.summary["law"] == stiff_law and result.summary["backend"] == "numpy"
    schema = json.dumps(scenario_model().model_json_schema())
    assert stiff_law in schema and "shape-term factor" in schema
    with pytest.raises(testbed.InputError, match=r"gain.*greater than 0"):
        testbed.load({**TRIANGLE, "guidance": {"law": stiff_law, "gain": -1}})
    with pytest.raises(testbed.InputError, match="unknown key 'gian'; did you mean 'gain'"):
        testbed.load({**TRIANGLE, "guidance": {"law": stiff_law, "gian": 1}})
    with pytest.raises(ValueError, match="already registered"):
        testbed.register_law(stiff_law, lambda *a: None)


def test_a_forgotten_law_is_no_longer_accepted(stiff_law: str) -> None:
    testbed.load({**TRIANGLE, "guidance": {"law": stiff_law}})
    LAWS.remove(stiff_law)
    try:
        with pytest.raises(testbed.InputError, match="unknown law"):
            testbed.load({**TRIANGLE, "guidance": {"law": stiff_law}})
    finally:
        testbed.register_law(stiff_law, lambda *a: None, params=StiffParams)


@dataclasses.dataclass(frozen=True)
class SoftGains:
    fraction: float = dataclasses.field(default=0.5, metadata={"doc": "share of the request", "unit": "1",
                                                               "gt": 0, "le": 1})


class SoftInversion(tr.PointMassInversion):
    """Model inversion of a fraction of the desired acceleration (a tracker with typed gains)."""

    def __init__(self, params: tr.PointMassParams, gains: SoftGains, options: testbed.TrackerOptions) -> None:
        super().__init__(params)
        self.fraction = gains.fraction

    def command(self, desired_accel: FloatArray, state: Any, desired_yaw: FloatArray | None = None) -> Any:
        return super().command(self.fraction * np.asarray(desired_accel), state, desired_yaw)


def test_a_tracker_registered_in_python_drives_a_vehicle_with_typed_gains() -> None:
    testbed.register_tracker("soft-inversion", SoftInversion, vehicles=("point-mass",), gains=SoftGains)
    try:
        base = {**TRIANGLE, "dimension": 3, "formation": {"shape": {"tetrahedron": {"side": 2.0}}},
                "initial": {"positions": {"around_shape": {"sigma": 0.1, "offset": [0, 0, 2]}}},
                "guidance": {"law": "gradient", "c1": 2.0, "c2": 0.5, "rate": 100}, "tracking": {"rate": 500},
                "sim": {"duration": 0.5, "dt": 0.002}}
        plant = {"vehicle": "point-mass", "tracker": "soft-inversion", "gains": {"fraction": 0.25}}
        result = testbed.run({**base, "plant": plant})
        assert result.summary["vehicles"][0]["tracker"] == "soft-inversion"
        tracker = result.built.fleet.groups[0].vehicle_tracker  # type: ignore[union-attr]
        assert isinstance(tracker, SoftInversion) and tracker.fraction == 0.25
        s = result.samples
        assert s is not None and s.tracked_acceleration is not None  # the vehicles followed a quarter
        with pytest.raises(testbed.InputError, match=r"plant\.gains\.fraction"):
            testbed.load({**base, "plant": {**plant, "gains": {"fraction": 2.0}}})
        with pytest.raises(testbed.InputError, match=r"plant\.tracker.*inversion, indi, soft-inversion"):
            testbed.load({**base, "plant": {"vehicle": "point-mass", "tracker": "soft"}})
    finally:
        TRACKERS.remove("soft-inversion")


@pytest.fixture
def example(monkeypatch: pytest.MonkeyPatch) -> Any:
    """The example package imported from its source tree (no install needed)."""
    monkeypatch.syspath_prepend(str(EXAMPLE / "src"))
    return importlib.import_module("formation_plugins_example.relative_damping")


@pytest.fixture
def relative_damping(example: Any) -> Iterator[Any]:
    testbed.register_law("relative-damping", example.relative_damping)
    try:
        yield example
    finally:
        LAWS.remove("relative-damping")


TETRA_MOVING = {
    "name": "damped", "dimension": 3, "formation": {"shape": {"tetrahedron": {"side": 2.0}}},
    "guidance": {"law": "relative-damping", "c1": 1.0, "c2": 0.5},
    "initial": {"positions": {"around_shape": {"sigma": 0.3}}, "seed": 2,
                "velocities": [[0.3, 0.1, 0.0], [0.1, -0.2, 0.1], [0.2, 0.0, -0.1], [0.0, 0.1, 0.2]]},
    "sim": {"duration": 30.0, "dt": 0.002},
}


@pytest.mark.parametrize("latency", [None, 0.0313])  # perfect; 15.65 ticks of 2 ms, both ends alike
def test_relative_damping_converges_and_never_damps_the_common_velocity(relative_damping: Any,
                                                                        latency: float | None) -> None:
    """u_i = -c1 Σ_j (v_i - v_j) - c2 (gradient): both terms cancel over the agents, so the centroid
    moves at the initial mean velocity, exactly (on the latency network too: the two ends of an edge
    measure the same z and ż, and the held-input integration keeps linear invariants); the shape
    converges; on a perfect network V = ½||v||² + c2/4 ||e||² never grows (dV/dt = -c1 Σ ||ż||²)."""
    data = {**TETRA_MOVING, **({} if latency is None else {"sensing": {"latency": latency}})}
    result = testbed.run(data)
    s, law = result.samples, result.built.law
    assert s is not None and result.summary["backend"] == "numpy"
    v0 = s.velocities[0]
    np.testing.assert_allclose(s.velocities.mean(axis=1), np.broadcast_to(v0.mean(axis=0), (len(s), 3)), atol=1e-12)
    centroid = s.positions[0].mean(axis=0) + s.time[:, None] * v0.mean(axis=0)
    np.testing.assert_allclose(s.positions.mean(axis=1), centroid, atol=1e-10)
    assert np.abs(s.distance_errors[0]).max() > 0.1 and result.summary["final"]["max_abs_distance_error"] < 1e-6
    relative = s.velocities - s.velocities.mean(axis=1, keepdims=True)
    assert np.abs(relative[-1]).max() < 1e-6  # the velocities reach consensus, not zero
    p, v = s.positions[len(s) // 3], s.velocities[len(s) // 3]
    graph = law.formation.graph
    np.testing.assert_allclose(law.rates_view(perfect_view(p, v, graph, True), np.zeros(0))[0],
                               law.rates(p, v, np.zeros(0))[0], atol=1e-12)
    if latency is None:
        assert np.diff(s.lyapunov).max() <= 1e-9 * s.lyapunov[0]
    else:
        assert result.summary["network"]["max_age"] == pytest.approx(latency)


def test_a_law_that_does_not_declare_relative_velocities_gets_none(example: Any) -> None:
    def factory(formation: Formation, params: Any, context: testbed.LawContext) -> Any:
        return dataclasses.replace(example.relative_damping(formation, params, context),
                                   uses_relative_velocity=False)

    testbed.register_law("relative-damping-undeclared", factory)
    try:
        with pytest.raises(testbed.InputError, match="needs the relative velocities"):
            build(testbed.load({**TETRA_MOVING, "guidance": {"law": "relative-damping-undeclared"},
                                "sensing": {"latency": 0.01}}))
    finally:
        LAWS.remove("relative-damping-undeclared")


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The example package installed into a directory of its own, as pip installs it."""
    target = tmp_path_factory.mktemp("site")
    source = tmp_path_factory.mktemp("src") / "plugins"  # a copy: building writes into the source tree
    shutil.copytree(EXAMPLE, source, ignore=shutil.ignore_patterns("build", "*.egg-info"))
    proc = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
                           "--target", str(target), str(source)], capture_output=True, text=True, timeout=300,
                          cwd=target)
    assert proc.returncode == 0, proc.stderr
    assert (target / "formation_plugins_example" / "omnibot.xml").is_file()
    return target


def _testbed(args: list[str], path: Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(path)}
    return subprocess.run([sys.executable, "-m", "testbed.cli", *args], capture_output=True, text=True,
                          timeout=600, env=env, cwd=cwd)


def test_the_example_package_plugs_a_law_a_vehicle_and_a_tracker(installed: Path, tmp_path: Path) -> None:
    scenario = EXAMPLE / "scenarios" / "omnibot-square.yaml"
    proc = _testbed(["validate", str(scenario)], installed, tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "ok" in proc.stdout and "saturated-gradient" in proc.stdout
    proc = _testbed(["run", str(scenario), "--out", str(tmp_path / "run"), "--check"], installed, tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["passed"] and summary["vehicles"] == [{"vehicle": "omnibot", "tracker": "omnibot-inversion",
                                                          "agents": [1, 2, 3, 4]}]
    damped = EXAMPLE / "scenarios" / "relative-damping-latency.yaml"  # a law reading relative velocities
    proc = _testbed(["run", str(damped), "--out", str(tmp_path / "damped"), "--no-record", "--check"], installed,
                    tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    schema = _testbed(["schema"], installed, tmp_path).stdout
    assert "omnibot" in schema and "bound on each agent's shape term [m/s^2]" in schema
    bad = tmp_path / "bad.yaml"
    bad.write_text(scenario.read_text().replace("max_accel: 1.5", "max_acel: 1.5"))
    proc = _testbed(["validate", str(bad)], installed, tmp_path)
    assert proc.returncode == 2 and "did you mean 'max_accel'" in proc.stderr and "Traceback" not in proc.stderr
    # without the package the names are unknown, with a clear message
    proc = _testbed(["validate", str(scenario)], tmp_path, tmp_path)
    assert proc.returncode == 2 and "unknown law" in proc.stderr and "unknown vehicle 'omnibot'" in proc.stderr


def test_a_broken_plugin_is_named_not_a_traceback(tmp_path: Path) -> None:
    dist = tmp_path / "broken_plugin-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: broken-plugin\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[formation_testbed.laws]\nbroken = no_such_module_here:law\n")
    proc = _testbed(["validate", "paper/tetra-motion"], tmp_path, tmp_path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "the law plugin 'broken' (no_such_module_here:law) could not be loaded" in proc.stderr
