"""Time spent compiling (numba JIT, or loading its cache) while a run goes, so that the real-time
factor can leave it out: it is paid once per process and kernel, not per simulated second."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

try:
    from numba.core import event as numba_event

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only without the dependency
    HAVE_NUMBA = False


@dataclass
class CompileClock:
    """``seconds``: wall time spent holding numba's compiler lock inside the ``with`` block."""

    seconds: float = 0.0


@contextmanager
def compile_clock() -> Iterator[CompileClock]:
    """Measure the numba compilation (and cache loading) done inside the block (0 without numba)."""
    clock = CompileClock()
    if not HAVE_NUMBA:
        yield clock
        return

    def done(seconds: float) -> None:
        clock.seconds = float(seconds)

    with numba_event.install_timer("numba:compiler_lock", done):
        yield clock
