"""``testbed run --live`` / ``--connect ADDR``: the run streams to a viewer, or says why not."""

from __future__ import annotations

import socket
import subprocess
import time
from pathlib import Path

import pytest

from testbed.cli.main import main
from testbed.output import live, viewer
from testbed.output.recording.reader import time_range
from tests.display import needs_viewer, without_display

RUN = ["run", "paper/tetra-motion", "--set", "sim.duration=1", "--quiet", "--force"]


@pytest.mark.parametrize(("address", "url"), [
    ("9876", "rerun+http://127.0.0.1:9876/proxy"),
    ("10.0.0.5:9000", "rerun+http://10.0.0.5:9000/proxy"),
    ("rerun+http://host:9877", "rerun+http://host:9877/proxy"),
    ("rerun+http://host:9877/proxy", "rerun+http://host:9877/proxy"),
])
def test_viewer_addresses(address: str, url: str) -> None:
    assert live.grpc_url(address) == url


def test_a_bad_address_is_an_input_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*RUN, "--out", str(tmp_path / "r"), "--connect", "not an address"]) == 2
    assert "--connect" in capsys.readouterr().err


def test_without_a_display_live_runs_headless_and_says_so(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    without_display(monkeypatch, live)
    out = tmp_path / "r"
    assert main([*RUN, "--out", str(out), "--live"]) in (0, 1)  # 1 s is too short for the expectations
    assert "no display" in capsys.readouterr().err
    span = time_range(out / "recording.rrd")
    assert span is not None and span[1] == 1_000_000_000


def test_live_needs_a_recording(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with socket.socket() as listening:  # something listens: the address is accepted
        listening.bind(("127.0.0.1", 0))
        listening.listen()
        port = listening.getsockname()[1]
        assert main([*RUN, "--out", str(tmp_path / "r"), "--no-record", "--connect", str(port)]) == 2
    assert "no-record" in capsys.readouterr().err


@needs_viewer
def test_connect_streams_the_run_and_its_layout_to_a_viewer(tmp_path: Path) -> None:
    from rerun.experimental import ViewerClient

    port = viewer.free_port()
    proc = subprocess.Popen([*viewer.rerun_command(), "--headless", "--bind", "127.0.0.1", "--port", str(port),
                             "--hide-welcome-screen"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        client = None
        for _ in range(150):
            try:
                client = ViewerClient(f"rerun+http://127.0.0.1:{port}/proxy")
                client.get_state()
                break
            except Exception:
                client = None
                time.sleep(0.2)
        assert client is not None, "the headless viewer did not start"
        assert main([*RUN, "--out", str(tmp_path / "r"), "--connect", str(port)]) in (0, 1)
        end = None
        for _ in range(100):
            state = client.get_state()
            end = viewer.loaded_end(state)
            if end == 1_000_000_000:
                break
            time.sleep(0.1)
        assert end == 1_000_000_000  # every sample of the 1 s run reached the viewer
        names = {v.name for v in state.views}
        assert "formation frame (centroid, best-fit rotation)" in names and "world" in names  # the same layout
        span = time_range(tmp_path / "r" / "recording.rrd")
        assert span is not None and span[1] == end  # and the file is written as usual
    finally:
        viewer.stop(proc)


def test_nobody_listening_runs_without_the_live_view_at_once(tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    port = viewer.free_port()  # free: nothing listens there
    started = time.monotonic()
    assert main([*RUN, "--out", str(tmp_path / "r"), "--connect", str(port)]) in (0, 1)
    assert time.monotonic() - started < 20.0  # not the SDK's reconnection attempts
    assert "nothing listens" in capsys.readouterr().err
    span = time_range(tmp_path / "r" / "recording.rrd")
    assert span is not None and span[1] == 1_000_000_000


def test_live_with_a_display_spawns_a_viewer_and_streams_to_it(monkeypatch: pytest.MonkeyPatch) -> None:
    spawned: list[list[str]] = []
    monkeypatch.setattr(live, "has_display", lambda: True)
    monkeypatch.setattr(live, "spawn_viewer", lambda port: spawned.append([str(port)]))
    monkeypatch.setattr(live, "reachable", lambda url, timeout=1.0: True)
    target = live.live_target(True, None)
    assert len(spawned) == 1 and target.url == f"rerun+http://127.0.0.1:{spawned[0][0]}/proxy"
