"""Replacing a file atomically: a reader (or a CI job) sees the old file or the new one, never a
half-written one."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path


def replace_atomically(path: str | Path, data: bytes,
                       check: Callable[[Path], None] | None = None) -> Path:
    """Write ``data`` to a temporary file beside ``path`` (same directory, so the rename stays
    on one file system), call ``check(temp)`` (it raises to abandon the write), then rename it
    over ``path``. The temporary file never outlives a failure; the old file's permissions
    are kept."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    temp = Path(name)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())  # the data on disk before the name points at it
        if path.exists():
            os.chmod(temp, path.stat().st_mode & 0o7777)
        else:  # mkstemp's 0600 is for secrets: a report or golden file is read by others
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(temp, 0o666 & ~umask)
        if check is not None:
            check(temp)
        os.replace(temp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            temp.unlink()
        raise
    return path
