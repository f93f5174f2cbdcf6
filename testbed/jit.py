"""Whether the compiled kernels are available: numba is a runtime dependency, but every kernel
has a numpy reference, so the package imports (and its references run) without it."""

from __future__ import annotations

from collections.abc import Callable

try:
    import numba  # noqa: F401  (imported for its presence)

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only without the dependency
    HAVE_NUMBA = False



def needs_numba(what: str) -> Callable[..., None]:
    """The stand-in for a compiled kernel where numba is missing: calling it says what needs numba."""

    def missing(*args: object) -> None:
        raise RuntimeError(f"{what}: numba is not installed")

    return missing


__all__ = ["HAVE_NUMBA", "needs_numba"]
