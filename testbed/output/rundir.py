"""The output directory of a run: ``--out`` as given, or a fresh ``runs/<name>[-k]``; and taking it.

While a run writes there, the directory is locked (``flock``) and holds ``in-progress.json``
(the writer's pid); the old ``summary.json`` is removed first, so a directory without
``summary.json`` or with the marker is an incomplete run, whatever killed it.
"""

from __future__ import annotations

import errno
from pathlib import Path

from testbed.errors import InputError, RunError
from testbed.files import DirectoryBusy, DirectoryLock


def output_dir(name: str, out: str | Path | None, force: bool) -> Path:
    """``out`` as given (an existing run there needs ``force``), else a fresh runs/<name>[-k]."""
    if out is not None:
        d = Path(out)
        check_output_path(d)
        if d.is_dir() and any(d.iterdir()) and not force:
            raise InputError("the output directory already holds files; pass --force to overwrite them", file=str(d))
        return d
    base = Path("runs") / name
    d, k = base, 1
    while d.is_dir() and any(d.iterdir()):
        k += 1
        d = base.with_name(f"{name}-{k}")
    check_output_path(d)
    return d


def check_output_path(d: Path) -> None:
    """InputError (naming ``d``) when ``d`` cannot become a directory: a file, a dangling link, below a file."""
    try:
        _check_kind(d)
    except OSError as exc:  # a name too long, a loop of links, a directory that cannot be read
        raise InputError(f"cannot use this output directory: {exc.strerror or exc}", file=str(d)) from None


def _check_kind(d: Path) -> None:
    if d.is_symlink() and not d.exists():
        raise InputError("is a symbolic link to nothing; expected a directory for the results", file=str(d))
    if d.exists() and not d.is_dir():
        raise InputError("is a file; expected a directory for the results", file=str(d))
    for parent in d.parents:
        if parent.exists() and not parent.is_dir():
            raise InputError(f"{parent} is a file, so nothing can be written below it", file=str(d))


def take_directory(d: Path, what: str, reserve: int = 0) -> DirectoryLock:
    """Create and lock ``d`` for a ``what`` ("run", "sweep"); InputError naming ``d`` when it cannot be
    created or written, or when another process holds it (its pid named)."""
    try:
        return DirectoryLock(d, what, reserve).acquire()
    except DirectoryBusy as exc:
        holder = f"process {exc.pid}" if exc.pid is not None else "another process"
        raise InputError(f"{holder} is writing a {what} here (the directory is locked); wait for it to finish "
                         "or choose another --out", file=str(d)) from None
    except OSError as exc:
        raise directory_error(exc, d) from None


def directory_error(exc: OSError, d: Path) -> Exception:
    """An OSError met while preparing ``d``: the path's fault (read-only, not permitted, a name too
    long: InputError, exit 2) or the machine's (no space, I/O: RunError, exit 3); both name ``d``."""
    if exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EIO, errno.EFBIG):
        return RunError(f"{d}: cannot write the results: {exc.strerror or exc}")
    return InputError(f"cannot write the results here: {exc.strerror or exc}", file=str(d))
