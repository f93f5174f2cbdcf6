"""Stopping on SIGINT/SIGTERM without losing what was computed."""

from __future__ import annotations

import signal
from types import FrameType
from typing import Any


class StopOnSignal:
    """A context in which SIGINT/SIGTERM set a flag (``stop()`` is then true) instead of raising.

    Loops poll it and stop at their next sample, so that summaries and recordings are written. A
    second signal raises KeyboardInterrupt at once. ``signal`` tells which one arrived.
    """

    def __init__(self) -> None:
        self.signal: int | None = None
        self._old: dict[int, Any] = {}

    def __enter__(self) -> StopOnSignal:
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._old[sig] = signal.signal(sig, self._handle)
        return self

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signal is not None:  # a second Ctrl-C: stop now
            raise KeyboardInterrupt
        self.signal = signum

    def __call__(self) -> bool:
        return self.signal is not None

    def __exit__(self, *exc: object) -> None:
        for sig, old in self._old.items():
            signal.signal(sig, old)
