"""``testbed view PATH``: open a run's recording in the Rerun viewer, or screenshot it headless.

The viewer is the ``rerun`` program that rerun-sdk installs, run as a subprocess. Without a
display (Linux with neither DISPLAY nor WAYLAND_DISPLAY) the command says so and prints the
headless screenshot command; ``--screenshot PNG`` runs it.

A screenshot waits for the whole recording: a headless viewer is started with its control
server (Rerun 0.41's ``rerun.experimental.ViewerClient``), told to open the file, and polled until
it reports nothing left to load and its ``time`` timeline reaches the file's last time (read from
the file itself); the time cursor is then put on that last time and checked before and after the
picture. Otherwise it fails loudly (``ScreenshotError``), never a partial picture. (``rerun
--screenshot-to`` alone takes the picture when the window first settles, often before a large
file has arrived.)
"""

from __future__ import annotations

import importlib.util
import os
import shlex
import signal
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from testbed.errors import InputError
from testbed.output.recording.arrow import TIMELINE
from testbed.output.recording.reader import time_range

RECORDING = "recording.rrd"
DEFAULT_WINDOW = "1280x720"
SCREENSHOT_TIMEOUT_S = 180.0


def resolve_recording(path: str) -> Path:
    """A run directory (its recording.rrd) or an .rrd file; InputError if there is none."""
    p = Path(path)
    if not p.exists():
        raise InputError("no such run directory or recording", file=path)
    if p.is_dir():
        rrd = p / RECORDING
        if not rrd.is_file():
            raise InputError(f"no {RECORDING} in this directory (was it run with --no-record?)", file=path)
        return rrd
    if p.suffix != ".rrd":
        raise InputError("not a recording (expected a run directory or an .rrd file)", file=path)
    return p


def rerun_command() -> list[str]:
    """The ``rerun`` program of this environment (next to this Python), else ``python -m rerun_cli``."""
    name = "rerun.exe" if os.name == "nt" else "rerun"
    exe = Path(sys.executable).parent / name
    if exe.is_file():
        return [str(exe)]
    spec = importlib.util.find_spec("rerun_cli")  # the binary itself, so that stopping it stops the viewer
    if spec is not None and spec.origin is not None and (Path(spec.origin).parent / name).is_file():
        return [str(Path(spec.origin).parent / name)]
    return [sys.executable, "-m", "rerun_cli"]


def has_display(env: dict[str, str] | os._Environ[str] | None = None) -> bool:
    """Whether a viewer window can open: on Linux it needs DISPLAY or WAYLAND_DISPLAY."""
    env = os.environ if env is None else env
    if not sys.platform.startswith("linux"):
        return True
    return bool(env.get("DISPLAY") or env.get("WAYLAND_DISPLAY"))


def screenshot_args(png: str | Path, window: str = DEFAULT_WINDOW) -> list[str]:
    """Arguments of the plain headless viewer that renders the recording on stdin to ``png`` and quits
    (printed for reference: it does not wait for a large file; ``testbed view --screenshot`` does)."""
    return ["--headless", "--bind", "127.0.0.1", "--port", "auto", "--window-size", window,
            "--screenshot-to", str(png), "-"]


def screenshot_command(rrd: Path, png: str | Path, window: str = DEFAULT_WINDOW) -> str:
    """The one-line shell command of a plain headless screenshot (see :func:`screenshot_args`)."""
    cmd = shlex.join([*rerun_command(), *screenshot_args(png, window)])
    return f"{cmd} < {shlex.quote(str(rrd))}"


class ScreenshotError(RuntimeError):
    """The headless viewer did not show the whole recording (or did not start): no picture is kept."""


@dataclass(frozen=True)
class Shot:
    """A screenshot taken: the PNG, the time cursor and the recording's last time (s), load time (s)."""

    png: Path
    cursor_s: float
    end_s: float
    load_s: float


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


def viewer_recording(state: Any) -> Any | None:
    """The (data) recording the viewer has open, from ``ViewerClient.get_state()``."""
    recs = [r for r in state.recordings if str(r.store_id).startswith("Recording:")]
    return recs[0] if recs else None


def cursor_at(state: Any) -> int | None:
    """Where the viewer's time cursor is (ns), if it has a recording open."""
    rec = viewer_recording(state)
    return None if rec is None or rec.current_time is None else int(rec.current_time)


def loaded_end(state: Any) -> int | None:
    """The last time (ns) the viewer holds on the ``time`` timeline, if it has finished loading."""
    rec = viewer_recording(state)
    if state.loading or rec is None:
        return None
    ends = [tl.end for tl in rec.timelines if tl.name == TIMELINE and tl.end is not None]
    return int(ends[0]) if ends else None


def stop(proc: subprocess.Popen[Any]) -> None:
    """Stop a viewer this module started (its own process group: a wrapper's child goes too)."""
    if proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        proc.kill()
        proc.wait()


def take_screenshot(rrd: Path, png: Path, window: str = DEFAULT_WINDOW,
                    timeout: float = SCREENSHOT_TIMEOUT_S) -> Shot:
    """Render the whole recording headless to ``png`` with the time cursor on its last sample.

    Needs Vulkan (e.g. Mesa's lavapipe) on Linux. Raises :class:`ScreenshotError` if the viewer
    does not start, does not load everything before ``timeout`` s, or moves the cursor.
    """
    from rerun.experimental import ViewerClient

    png.parent.mkdir(parents=True, exist_ok=True)
    png.unlink(missing_ok=True)
    span = time_range(rrd)
    if span is None:
        raise ScreenshotError(f"{rrd}: the recording holds no samples on the '{TIMELINE}' timeline")
    end = span[1]
    port = free_port()
    env = {**os.environ, "RUST_LOG": os.environ.get("RUST_LOG", "error"), "RERUN_APP_ONLY": "true"}
    cmd = [*rerun_command(), "--headless", "--bind", "127.0.0.1", "--port", str(port), "--window-size", window,
           "--hide-welcome-screen"]
    t0 = time.monotonic()
    deadline = t0 + timeout
    with tempfile.TemporaryFile("w+") as log:
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=log, env=env,
                                start_new_session=True)

        def fail(why: str) -> ScreenshotError:
            log.seek(0)
            tail = "\n".join(log.read().strip().splitlines()[-5:])
            hint = ("" if "adapter" not in tail.lower() else
                    "\n(no graphics adapter: on Debian/Ubuntu `apt-get install libvulkan1 mesa-vulkan-drivers`)")
            return ScreenshotError(f"{why}{hint}" + (f"\n{tail}" if tail else ""))

        try:
            client = None
            while client is None:
                if proc.poll() is not None:
                    raise fail(f"the headless viewer exited with {proc.returncode} before it could be reached")
                if time.monotonic() > deadline:
                    raise fail(f"the headless viewer did not answer within {timeout:g} s")
                try:
                    candidate = ViewerClient(f"rerun+http://127.0.0.1:{port}/proxy")
                    candidate.get_state()
                    client = candidate
                except Exception:  # not listening yet
                    time.sleep(0.2)
            client.open(str(rrd.resolve()))
            seen: int | None = None
            while seen is None or seen < end:
                if proc.poll() is not None:
                    raise fail(f"the headless viewer exited with {proc.returncode} while loading {rrd}")
                if time.monotonic() > deadline:
                    got = "nothing" if seen is None else f"up to t = {seen * 1e-9:.3f} s"
                    raise fail(f"{rrd}: the viewer had loaded {got} of {end * 1e-9:.3f} s after {timeout:g} s; "
                               "no screenshot taken")
                time.sleep(0.1)
                seen = loaded_end(client.get_state())
            load_s = time.monotonic() - t0
            client.set_time(TIMELINE, duration=np.timedelta64(end, "ns"), play_state="paused")
            cursor = cursor_at(client.get_state())
            image = client.take_screenshot()
            after = cursor_at(client.get_state())
            if cursor != end or after != end or not image:
                raise fail(f"the time cursor is at {cursor} ns (then {after} ns), not at the last sample {end} ns")
            png.write_bytes(image)
            return Shot(png, end * 1e-9, end * 1e-9, load_s)
        finally:
            stop(proc)
