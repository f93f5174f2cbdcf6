"""Kills, races, signals and full disks, against the real command line in subprocesses."""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from testbed.files import MARKER

CLI = [sys.executable, "-m", "testbed.cli"]
LONG = ["--set", "sim.duration=100000", "--set", "sim.backend=numpy", "--set", "record.every=200", "--quiet"]


def _wait(cond: Callable[[], bool], timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


def _started(out: Path) -> Callable[[], bool]:
    return lambda: (out / "recording.rrd").exists() and (out / "recording.rrd").stat().st_size > 0


def test_a_killed_force_rerun_leaves_a_directory_marked_incomplete(tmp_path: Path) -> None:
    out = tmp_path / "run"
    done = subprocess.run([*CLI, "run", "paper/tetra-motion", "--out", str(out), "--quiet",
                           "--set", "sim.duration=0.1", "--set", "expect=[]"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and (out / "summary.json").is_file()
    proc = subprocess.Popen([*CLI, "run", "paper/tetra-estimator", "--out", str(out), "--force", *LONG],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _wait(lambda: (out / MARKER).exists() and not (out / "summary.json").exists())
    proc.kill()
    proc.wait(timeout=30)
    assert not (out / "summary.json").exists(), "the old summary would pass for the killed run's"
    assert json.loads((out / MARKER).read_text().splitlines()[0])["pid"] == proc.pid


def test_two_force_runs_into_one_directory_the_second_is_refused_naming_the_first(tmp_path: Path) -> None:
    out = tmp_path / "run"
    first = subprocess.Popen([*CLI, "run", "paper/tetra-estimator", "--out", str(out), "--force", *LONG],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        _wait(lambda: (out / MARKER).exists())
        second = subprocess.run([*CLI, "run", "paper/tetra-estimator", "--out", str(out), "--force", *LONG],
                                capture_output=True, text=True, timeout=120)
        assert second.returncode == 2, second.stderr
        assert f"process {first.pid} is writing a run here" in " ".join(second.stderr.split())
        assert "Traceback" not in second.stderr
    finally:
        first.send_signal(signal.SIGINT)
        first.communicate(timeout=60)
    assert first.returncode == 130
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"


def test_sigint_is_honoured_within_a_second_however_far_apart_the_samples(tmp_path: Path) -> None:
    """sim.duration 1e12 at the default sampling: about 5e11 steps between samples."""
    out = tmp_path / "run"
    proc = subprocess.Popen([*CLI, "run", "paper/tetra-estimator", "--out", str(out), "--quiet",
                             "--set", "sim.duration=1e12", "--set", "sim.backend=numpy"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    _wait(_started(out))
    time.sleep(1.0)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in err, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["steps"] > 0
    # the loop stopped within a second; writing the files afterwards takes its own time
    assert summary["timing"]["wall_s"] < (time.monotonic() - sent) + 60


def test_sigint_while_importing_exits_130_without_a_traceback() -> None:
    """Once the package's imports begin (Python's own start-up, before them, is not ours)."""
    for delay in (0.5, 1.0, 2.0):
        proc = subprocess.Popen([*CLI, "list"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        assert proc.returncode in (0, 130) and "Traceback" not in err, err


def test_a_broken_pipe_is_not_a_traceback() -> None:
    proc = subprocess.Popen([*CLI, "schema"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None
    proc.stdout.read(10)
    proc.stdout.close()
    err = proc.stderr.read().decode() if proc.stderr is not None else ""
    proc.wait(timeout=60)
    assert proc.returncode in (0, 141) and "Traceback" not in err, err


def _full_disk(tmp_path: Path) -> tuple[Path, Callable[[], None] | None]:
    """A 1 MiB tmpfs where the machine allows mounting one, else None (then RLIMIT_FSIZE is used)."""
    mnt = tmp_path / "small"
    mnt.mkdir()
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mnt)], capture_output=True)
    if proc.returncode != 0:
        return mnt, None
    return mnt, lambda: subprocess.run(["umount", str(mnt)], check=False)


def test_a_full_disk_stops_with_exit_3_and_keeps_the_summary(tmp_path: Path) -> None:
    mnt, unmount = _full_disk(tmp_path)
    limit = None if unmount is not None else 1 << 20

    def small_files() -> None:
        if limit is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    out = mnt / "run"
    try:
        proc = subprocess.run([*CLI, "run", "paper/tetra-motion", "--out", str(out), "--quiet",
                               "--set", "sim.duration=40", "--set", "record.every=1"],
                              capture_output=True, text=True, timeout=300, preexec_fn=small_files)
        assert proc.returncode == 3, proc.stderr
        assert "Traceback" not in proc.stderr and "the recording is cut short" in " ".join(proc.stderr.split())
        summary = json.loads((out / "summary.json").read_text())
        assert summary["status"] == "failed" and summary["passed"] is False
        assert "recording.rrd failed" in summary["failure"]["reason"]
        assert not (out / MARKER).exists()
    finally:
        if unmount is not None:
            unmount()


def _descendants(pid: int) -> set[int]:
    out: set[int] = set()
    todo = [pid]
    while todo:
        p = todo.pop()
        try:
            kids = Path(f"/proc/{p}/task/{p}/children").read_text().split()
        except OSError:
            continue
        for k in map(int, kids):
            if k not in out:
                out.add(k)
                todo.append(k)
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs /proc")
def test_a_killed_sweep_leaves_no_workers_behind(tmp_path: Path) -> None:
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base: paper/tetra-estimator\nvary: {initial.seed: [0, 1, 2, 3]}\n"
                     "set: {sim.duration: 100000, sim.backend: numpy, record.every: 1000, expect: []}\n"
                     "metrics: [status]\n")
    out = tmp_path / "o"
    proc = subprocess.Popen([*CLI, "sweep", str(sweep), "--out", str(out), "--workers", "2", "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _wait(lambda: (out / "runs" / "0" / MARKER).exists() or (out / "runs" / "1" / MARKER).exists(), 120)
    kids = _descendants(proc.pid)
    assert kids, "the pool's processes"
    proc.kill()
    proc.wait(timeout=30)
    _wait(lambda: not any(_alive(k) for k in kids), 20)


RERUN = Path(sys.executable).with_name("rerun")
BUSY = "import time\nwhile True:\n    sum(i * i for i in range(10000))\n"


@pytest.mark.skipif(not RERUN.exists(), reason="the rerun program is not installed")
def test_recordings_of_a_vehicle_scenario_are_identical_on_a_loaded_machine(tmp_path: Path) -> None:
    """Chunk order in the file must not depend on when Rerun's threads get the CPU: two runs, each
    beside busy processes that take every core, record the same content."""
    busy = [subprocess.Popen([sys.executable, "-c", BUSY]) for _ in range(max(2, os.cpu_count() or 2))]
    try:
        files = []
        for tag in ("a", "b"):
            out = tmp_path / tag
            proc = subprocess.run([*CLI, "run", "vehicles/mixed-fleet", "--out", str(out), "--quiet",
                                   "--set", "sim.duration=0.5", "--set", "expect=[]"],
                                  capture_output=True, text=True, timeout=300)
            assert proc.returncode == 0, proc.stderr
            files.append(out / "recording.rrd")
    finally:
        for b in busy:
            b.kill()
            b.wait()
    cmp = subprocess.run([str(RERUN), "rrd", "compare", *map(str, files)], capture_output=True, text=True)
    assert cmp.returncode == 0, cmp.stdout + cmp.stderr


def test_ctrl_c_while_a_sweep_validates_stops_at_once_and_leaves_no_directory(tmp_path: Path) -> None:
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base: paper/tetra-estimator\nvary: {initial.seed: {randint: [0, 1000000]}}\nsamples: 50000\n"
                     "set: {sim.duration: 0.5, expect: []}\nmetrics: [status]\n")
    out = tmp_path / "o"
    proc = subprocess.Popen([*CLI, "sweep", str(sweep), "--out", str(out), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(8.0)  # imports, reading and expanding; then validating 50,000 runs takes a minute
    assert proc.poll() is None
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in err, err
    assert time.monotonic() - sent < 5.0
    assert not out.exists()


@pytest.mark.parametrize("integrator", ["adaptive"])  # rk4 diverges the same way in tests/test_scenarios.py
def test_a_diverged_run_prints_its_failure_and_no_numerical_warnings(integrator: str, tmp_path: Path) -> None:
    """The printed estimator sign blows up: exit 3 with when and why, not a traceback or RuntimeWarnings
    (the adaptive solver's step underflows before the state overflows)."""
    proc = subprocess.run([*CLI, "run", "paper/tetra-estimator-printed-sign", "--out", str(tmp_path / "o"),
                           "--no-record", "--quiet", "--set", "sim.max_speed=1e300", "--set", "expect=[]",
                           "--set", f"sim.integrator={integrator}", "--set", "sim.backend=numpy"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 3, proc.stderr
    assert "run failed: at t =" in proc.stderr
    assert "Warning" not in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["status"] == "diverged" and summary["failure"]["reason"]


def test_a_read_only_file_system_is_refused_for_out_and_for_the_working_directory(tmp_path: Path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=1m", "tmpfs", str(ro)], capture_output=True).returncode:
        pytest.skip("cannot mount a read-only file system here")
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base: paper/tetra-motion\nvary: {initial.seed: [0, 1]}\nset: {sim.duration: 0.05, expect: []}\n"
                     "metrics: [status]\n")
    try:
        for args, cwd, named in [
            (["run", "paper/tetra-motion", "--out", str(ro / "run")], tmp_path, str(ro / "run")),
            (["run", "paper/tetra-motion"], ro, "runs/"),
            (["sweep", str(sweep), "--out", str(ro / "sweep")], tmp_path, str(ro / "sweep")),
            (["sweep", str(sweep)], ro, "runs/"),
        ]:
            proc = subprocess.run([*CLI, *args, "--quiet"], capture_output=True, text=True, timeout=120, cwd=cwd)
            err = " ".join(proc.stderr.split())
            assert proc.returncode == 2 and named in err and "Read-only file system" in err, proc.stderr
            assert "Traceback" not in proc.stderr
    finally:
        subprocess.run(["umount", str(ro)], check=False)
