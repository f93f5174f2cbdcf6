"""Stopping on SIGINT/SIGTERM without losing what was computed."""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Callable
from types import FrameType
from typing import Any


class StopOnSignal:
    """A context in which SIGINT/SIGTERM set a flag (``stop()`` is then true) instead of raising.

    Loops poll it and stop at their next sample, so that summaries and recordings are written. A
    second signal raises KeyboardInterrupt at once. ``signal`` tells which one arrived.
    """

    def __init__(self, *, immediate: bool = False) -> None:
        self.signal: int | None = None
        self.immediate = immediate  # while True, a signal raises KeyboardInterrupt (nothing to save yet)
        self._old: dict[int, Any] = {}

    def __enter__(self) -> StopOnSignal:
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._old[sig] = signal.signal(sig, self._handle)
        return self

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signal is not None or self.immediate:  # a second Ctrl-C, or nothing written yet: stop now
            self.signal = signum
            raise KeyboardInterrupt
        self.signal = signum

    def __call__(self) -> bool:
        return self.signal is not None

    def __exit__(self, *exc: object) -> None:
        for sig, old in self._old.items():
            signal.signal(sig, old)


def _quit_quietly(signum: int, frame: FrameType | None) -> None:
    sys.stderr.write("interrupted\n")
    os._exit(130)  # EXIT_INTERRUPTED (testbed.errors cannot be imported this early)


def quiet_interrupt_while_importing() -> Callable[[], None]:
    """Ctrl-C while the package imports (seconds on a cold machine) exits 130 without a traceback;
    call the result when the imports are done.

    Only where Python's own handler is in place (the main thread, no handler of the caller's);
    restored afterwards, so that a program importing the package keeps its KeyboardInterrupt."""
    if threading.current_thread() is not threading.main_thread() \
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        return lambda: None
    signal.signal(signal.SIGINT, _quit_quietly)

    def restore() -> None:
        if signal.getsignal(signal.SIGINT) is _quit_quietly:
            signal.signal(signal.SIGINT, signal.default_int_handler)

    return restore
