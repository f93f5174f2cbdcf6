"""Writing result files atomically (a reader sees the old file or the new one, never half of one), and
locking the directory a run or sweep writes to."""

from __future__ import annotations

import fcntl
import json
import os
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to; renamed onto ``path`` when the block succeeds,
    removed when it raises. The file is made readable by all (0644), as an ordinary file would be."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


MARKER = "in-progress.json"
"""The file a run or sweep keeps in its directory while it writes there (gone once it finished)."""


class DirectoryBusy(Exception):
    """Another process holds the directory's lock; ``pid`` is the holder's (None when unknown)."""

    def __init__(self, directory: Path, pid: int | None):
        super().__init__(str(directory))
        self.directory = directory
        self.pid = pid


class DirectoryLock:
    """An exclusive ``flock`` on a directory for as long as a run or sweep writes there.

    Taking it writes :data:`MARKER` (the holder's pid and what it does) and, with ``reserve``
    bytes, pads it so that removing it frees room for the last files on a full disk (see
    :meth:`release_reserve`). The lock is the kernel's: it goes when the process dies, however it
    dies, while the marker stays behind and tells a reader the directory is incomplete.
    """

    def __init__(self, directory: Path, what: str, reserve: int = 0):
        self.directory = directory
        self.what = what
        self.reserve = reserve
        self.fd: int | None = None

    def acquire(self) -> DirectoryLock:
        self.directory.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.directory, os.O_RDONLY | os.O_DIRECTORY)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise DirectoryBusy(self.directory, holder_pid(self.directory)) from None
        self.fd = fd
        info = json.dumps({"pid": os.getpid(), "what": self.what, "started": time.time()})
        pad = max(0, self.reserve - len(info) - 1)
        try:
            write_atomic(self.directory / MARKER, info + "\n" + " " * pad)
        except OSError:
            write_atomic(self.directory / MARKER, info + "\n")  # no room for the reserve: the marker only
        return self

    def release_reserve(self) -> None:
        """Shrink the marker to its first line (the disk room it held is free again)."""
        marker = self.directory / MARKER
        try:
            with marker.open("r+", encoding="utf-8") as f:
                first = f.readline()
                f.seek(0)
                f.truncate(len(first.encode("utf-8")))
        except OSError:
            pass

    def finish(self) -> None:
        """The directory is complete: remove the marker."""
        (self.directory / MARKER).unlink(missing_ok=True)

    def release(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None

    def __enter__(self) -> DirectoryLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


def holder_pid(directory: Path) -> int | None:
    """The pid written in the directory's marker, if it can be read."""
    try:
        first = (directory / MARKER).read_text(encoding="utf-8").splitlines()[0]
        pid = json.loads(first)["pid"]
    except (OSError, IndexError, ValueError, KeyError, TypeError):
        return None
    return pid if isinstance(pid, int) else None
