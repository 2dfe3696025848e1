"""Where the tools write: checked before the work starts, created exclusively, never overwritten.

Every artefact a command writes (``analyze --csv DIR`` → ``DIR/series.csv``, ``analyze --plots
DIR`` and ``compare --plots DIR`` → ``DIR/*.png``, ``rig --plot FILE``, the summary plot inside
a run's bag) goes through here: :func:`check_new_files` refuses, before any work, a name that
exists or a place that cannot be written (a missing or read-only parent, a file where a folder
is expected), and :func:`create_new` opens the file with ``O_EXCL``, so a file that appeared
meanwhile is not overwritten either. Every refusal is an :class:`OutputError`, one line naming
the option, the path and the problem. Generated names (the default bag name) are made safe by
:func:`safe_name`.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import IO

_UNSAFE = re.compile(r"[^A-Za-z0-9_+=.-]+")


class OutputError(ValueError):
    """An output that cannot be written without overwriting or failing; one line."""


def safe_name(text: str, limit: int = 64) -> str:
    """``text`` as one path component: letters, digits and ``_+=.-`` only (anything else, path
    separators and control characters included, becomes ``_``), no ``..``, not starting with
    ``.`` or ``-``, at most ``limit`` characters; ``_`` if nothing is left."""
    name = _UNSAFE.sub("_", text)
    name = re.sub(r"\.{2,}", "_", name).lstrip(".-")[:limit]
    return name or "_"


def _nearest_existing(path: Path) -> Path:
    """``path`` or its closest ancestor that exists."""
    path = Path(os.path.abspath(path))
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def check_directory(directory: str | Path, option: str, target: str | Path | None = None
                    ) -> Path:
    """``directory`` is a directory this process can write into, or can be created (its nearest
    existing ancestor a writable directory); else :class:`OutputError` naming ``option`` and
    ``target`` (default: the directory)."""
    directory = Path(directory)
    shown = f"{option} {target if target is not None else directory}"
    base = _nearest_existing(directory)
    if not base.is_dir():
        raise OutputError(f"{shown}: {base} is not a directory")
    if not os.access(base, os.W_OK | os.X_OK):
        raise OutputError(f"{shown}: {base} is not writable (permission denied)")
    return directory


def check_new_files(paths: Iterable[str | Path], option: str) -> list[Path]:
    """Each path is new and its directory writable (or creatable); else :class:`OutputError`
    naming every path that exists."""
    paths = [Path(p) for p in paths]
    taken = [str(p) for p in paths if p.exists() or p.is_symlink()]
    if taken:
        raise OutputError(f"{option}: {', '.join(taken)} exist(s): refusing to overwrite")
    for path in paths:
        check_directory(path.parent, option, path)
    return paths


def create_new(path: str | Path, write: Callable[[IO[bytes]], None], option: str = "") -> Path:
    """Create ``path`` (its parents as needed) exclusively and fill it with ``write(file)``;
    :class:`OutputError` if it exists by now or cannot be written (a partial file of ours is
    removed)."""
    path = Path(path)
    label = f"{option}: " if option else ""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        f = path.open("xb")
    except FileExistsError:
        raise OutputError(f"{label}{path} exists: refusing to overwrite") from None
    except OSError as exc:
        raise OutputError(f"{label}{path}: cannot be written "
                          f"({exc.strerror or type(exc).__name__})") from None
    try:
        with f:
            write(f)
    except BaseException:
        path.unlink(missing_ok=True)
        raise
    return path
