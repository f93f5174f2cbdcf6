"""SIGINT and SIGTERM stop a run cleanly: status interrupted, summary and recording written."""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

RERUN = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_stops_the_run_and_keeps_its_results(tmp_path: Path, sig: signal.Signals, code: int) -> None:
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "testbed.cli", "run", "paper/tetra-estimator", "--out", str(out), "--quiet",
         "--set", "sim.duration=100000", "--set", "sim.backend=numpy", "--set", "record.every=200"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    deadline = time.monotonic() + 60
    # the recording is opened just before the loop starts (after rerun is imported, which can take
    # seconds on a cold machine); then give the loop time to record something
    while not (out / "recording.rrd").exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(2.0)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    assert "Traceback" not in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["passed"] is False
    assert 0 < summary["final"]["time"] < 100000
    assert summary["steps"] == round(summary["final"]["time"] / 0.001)
    rrd = out / "recording.rrd"
    assert rrd.stat().st_size > 0
    if Path(RERUN).exists():
        verify = subprocess.run([RERUN, "rrd", "verify", str(rrd)], capture_output=True, text=True)
        assert verify.returncode == 0, verify.stderr
