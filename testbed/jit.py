"""Whether the compiled kernels are available: numba is a runtime dependency, but every kernel
has a numpy reference, so the package imports (and its references run) without it."""

from __future__ import annotations

try:
    import numba  # noqa: F401  (imported for its presence)

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only without the dependency
    HAVE_NUMBA = False

__all__ = ["HAVE_NUMBA"]
