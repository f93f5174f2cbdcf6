"""``testbed run --live``: stream the recording to a Rerun viewer while the run goes.

The recorder tees its stream: the file sink (``recording.rrd``, unchanged) and a gRPC sink to a
viewer, with the same default layout (blueprint). ``--live`` spawns a viewer window (the
``rerun`` program, left open when the run ends); ``--connect ADDR`` streams to a viewer or
server that is already listening (``rerun`` opens one on port 9876; ``rerun --serve-grpc`` on a
machine without a display). Without a display ``--live`` says so and runs headless.
"""

from __future__ import annotations

import os
import socket
import subprocess
import time
from dataclasses import dataclass
from urllib.parse import urlsplit

from testbed.errors import InputError
from testbed.output.viewer import free_port, has_display, rerun_command

DEFAULT_PORT = 9876
STARTUP_S = 20.0  # how long a spawned viewer may take to listen


def grpc_url(address: str) -> str:
    """A viewer's address as Rerun 0.41 wants it: a port, ``host:port`` or a full ``rerun+http://.../proxy``."""
    a = address.strip()
    if a.isdigit():
        return f"rerun+http://127.0.0.1:{int(a)}/proxy"
    if a.startswith(("rerun://", "rerun+http://", "rerun+https://")):
        return a if a.rstrip("/").endswith("/proxy") else a.rstrip("/") + "/proxy"
    host, sep, port = a.rpartition(":")
    if sep and host and port.isdigit():
        return f"rerun+http://{host}:{int(port)}/proxy"
    raise InputError(f"not a viewer address: {address!r} (expected a port, host:port or rerun+http://host:port/proxy)",
                     field="--connect")


@dataclass(frozen=True)
class Live:
    """Where a run streams (``url``, None: nowhere) and what to tell the user about it."""

    url: str | None
    message: str


def reachable(url: str, timeout: float = 1.0) -> bool:
    """Whether something accepts connections at the URL's host and port (a viewer or a relay).

    Checked before a run streams to it: an address nobody listens at would otherwise cost the
    SDK's reconnection attempts (about 25 s) at the end of the run."""
    parts = urlsplit(url)
    if parts.hostname is None or parts.port is None:
        return False
    try:
        with socket.create_connection((parts.hostname, parts.port), timeout=timeout):
            return True
    except OSError:
        return False


def spawn_viewer(port: int) -> None:
    """Open a viewer window listening on ``port``; it stays open after the run (the user closes it)."""
    env = {**os.environ, "RERUN_APP_ONLY": "true"}
    subprocess.Popen([*rerun_command(), "--port", str(port), "--expect-data-soon"], env=env,
                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                     start_new_session=True)


def live_target(live: bool, connect: str | None) -> Live:
    """Decide where ``--live`` / ``--connect ADDR`` stream: a given address, a spawned viewer, or
    nowhere (no display: the run goes on headless and still writes its recording)."""
    if connect is not None:
        url = grpc_url(connect)
        if not reachable(url):
            return Live(None, f"nothing listens at {url}: running without the live view (start a viewer with "
                              "`rerun`, or `rerun --serve-grpc` without a display, then --connect to it)")
        return Live(url, f"streaming live to {url}")
    if not live:
        return Live(None, "")
    if not has_display():
        return Live(None, "no display (neither DISPLAY nor WAYLAND_DISPLAY is set): --live runs headless; "
                          "open the recording afterwards with testbed view, or stream to a viewer elsewhere "
                          "with --connect ADDR")
    port = free_port()
    spawn_viewer(port)
    url = grpc_url(str(port))
    deadline = time.monotonic() + STARTUP_S
    while not reachable(url, timeout=0.5):
        if time.monotonic() > deadline:
            return Live(None, f"the Rerun viewer did not open within {STARTUP_S:g} s: running without the live view")
        time.sleep(0.2)
    return Live(url, f"streaming live to a new Rerun viewer ({url})")
