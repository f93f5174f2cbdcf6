"""Headless screenshots show the whole recording: the time cursor on its last sample, or an error."""

from __future__ import annotations

from pathlib import Path

import pytest

from testbed.api import run as run_scenario
from testbed.output import viewer
from testbed.output.recording.reader import time_range
from tests.display import needs_viewer

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"




@pytest.fixture(scope="module")
def fleet(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The largest shipped recording, vehicles/mixed-fleet (8.8 MB over 150 s), made cheaper with the
    same number of samples: 20 s at a guidance rate of 125 Hz record 2000 samples, about 6 MB."""
    out = tmp_path_factory.mktemp("fleet") / "run"
    return run_scenario("vehicles/mixed-fleet", overrides=["sim.duration=20", "guidance.rate=125"], out=str(out),
                        force=True).out_dir


def test_time_range_is_the_first_and_last_sample(fleet: Path) -> None:
    import json

    span = time_range(fleet / "recording.rrd")
    final = json.loads((fleet / "summary.json").read_text())["final"]["time"]
    assert span is not None and span[0] == 0 and span[1] == round(final * 1e9)


@needs_viewer
def test_screenshot_of_a_large_recording_has_the_cursor_at_its_end(fleet: Path, tmp_path: Path) -> None:
    rrd = fleet / "recording.rrd"
    assert rrd.stat().st_size > 4_000_000  # several MB: what used to be shot before it had loaded
    png = tmp_path / "fleet.png"
    shot = viewer.take_screenshot(rrd, png, "800x450")
    span = time_range(rrd)
    assert span is not None
    assert shot.cursor_s == shot.end_s == pytest.approx(span[1] * 1e-9, abs=1e-9)
    assert shot.end_s == pytest.approx(20.0, abs=0.01)
    assert png.read_bytes()[:8] == PNG_MAGIC and png.stat().st_size > 10_000


@needs_viewer
def test_a_recording_that_never_finishes_loading_fails_loudly(fleet: Path, tmp_path: Path,
                                                               monkeypatch: pytest.MonkeyPatch) -> None:
    rrd = fleet / "recording.rrd"
    span = time_range(rrd)
    assert span is not None
    # as if the file went on beyond what the viewer can load: it must not take a partial picture
    monkeypatch.setattr(viewer, "time_range", lambda path: (span[0], span[1] + 10**9))
    png = tmp_path / "partial.png"
    with pytest.raises(viewer.ScreenshotError, match="no screenshot taken"):
        viewer.take_screenshot(rrd, png, "640x360", timeout=15.0)
    assert not png.exists()
