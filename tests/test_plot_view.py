"""`testbed plot` and `testbed view`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from testbed.api import run as run_scenario
from testbed.cli.main import main
from testbed.output import viewer
from tests.display import needs_viewer, without_display

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp("runs")
    out = {}
    for name, ref in (("motion", "paper/tetra-motion"), ("estimator", "paper/hexagon-est2")):
        out[name] = run_scenario(ref, overrides=["sim.duration=2"], out=str(base / name), force=True).out_dir
    return out


def _png(path: Path) -> bool:
    return path.is_file() and path.stat().st_size > 1000 and path.read_bytes()[:8] == PNG_MAGIC


def test_plot_writes_the_figures(runs: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("matplotlib")
    assert main(["plot", str(runs["motion"])]) == 0
    plots = runs["motion"] / "plots"
    for name in ("trajectories", "speeds", "squared_errors", "distance_errors"):
        assert _png(plots / f"{name}.png"), name
    assert not (plots / "estimator.png").exists()  # not an estimator law
    assert not (plots / "accelerations.png").exists()  # no tracked accelerations on the ideal plant
    assert str(plots / "speeds.png") in capsys.readouterr().out
    assert not list(plots.glob(".*"))  # no temporary files left behind


def test_plot_estimator_and_planar(runs: dict[str, Path], tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    assert main(["plot", str(runs["estimator"] / "recording.rrd"), "--out", str(tmp_path), "--dpi", "80"]) == 0
    for name in ("trajectories", "speeds", "squared_errors", "estimator"):
        assert _png(tmp_path / f"{name}.png"), name


def test_plot_missing_path(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "nope"
    assert main(["plot", str(missing)]) == 2
    assert str(missing) in capsys.readouterr().err


def test_plot_without_matplotlib(runs: dict[str, Path], monkeypatch: pytest.MonkeyPatch,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    import builtins

    real_import = builtins.__import__

    def no_matplotlib(name: str, *args: Any, **kwargs: Any) -> Any:
        if name == "matplotlib" or name.startswith("matplotlib."):
            raise ImportError("No module named 'matplotlib'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    assert main(["plot", str(runs["motion"])]) == 2
    assert "matplotlib" in capsys.readouterr().err


def test_view_without_display_prints_the_headless_command(runs: dict[str, Path], monkeypatch: pytest.MonkeyPatch,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    without_display(monkeypatch, viewer)
    assert main(["view", str(runs["motion"])]) == 0
    out = capsys.readouterr().out
    assert "No display" in out
    assert "--headless" in out and "--screenshot-to" in out and str(runs["motion"] / "recording.rrd") in out
    assert "--screenshot" in out


def test_view_with_display_spawns_the_viewer(runs: dict[str, Path], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(viewer.sys, "platform", "linux")
    monkeypatch.setenv("DISPLAY", ":0")
    started: list[list[str]] = []

    class FakeViewer:
        def __init__(self, cmd: list[str]) -> None:
            started.append(cmd)

        def wait(self) -> int:
            return 0

    monkeypatch.setattr(viewer.subprocess, "Popen", FakeViewer)
    assert main(["view", str(runs["motion"] / "recording.rrd")]) == 0
    assert started and started[0][-1] == str(runs["motion"] / "recording.rrd")


@pytest.mark.parametrize("kind", ["missing", "no-recording", "not-rrd"])
def test_view_bad_path(kind: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    if kind == "missing":
        path = tmp_path / "nope"
    elif kind == "no-recording":
        path = tmp_path
    else:
        path = tmp_path / "summary.json"
        path.write_text("{}")
    assert main(["view", str(path)]) == 2
    err = capsys.readouterr().err
    assert "error" in err and str(path) in err


@needs_viewer
def test_view_screenshot(runs: dict[str, Path], tmp_path: Path) -> None:
    png = tmp_path / "shot.png"
    assert main(["view", str(runs["motion"]), "--screenshot", str(png), "--window-size", "640x360"]) == 0
    assert _png(png)
