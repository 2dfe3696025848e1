"""A ROS 2 domain of its own for each run started by ``awd run``, so that concurrent runs on
one machine (a CI job, a parameter study) never see each other's topics.

DDS isolates participants by domain id: two runs on different domains share no topic, whatever
the topic names. A run reserves a free domain by holding an exclusive ``flock`` on
``<lock dir>/<id>.lock`` for as long as it runs; the kernel releases the lock when the process
ends, however it ends (no stale reservations after a SIGKILL). The ids are tried from 101 down
to 1 (101 is the highest id whose Fast DDS ports stay below Linux's ephemeral port range), so
the low ids that people pick by hand are taken last, and the environment's ``ROS_DOMAIN_ID``
(the user's own nodes) is never taken. A user who wants to watch a run with their own tools
names the domain (``awd run --domain N``): it is reserved the same way, so a second run on it
is refused rather than mixed into the first.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

HIGHEST = 101  # 7400 + 250·101 + the participants' offsets stays below port 32768


def lock_dir() -> Path:
    """Where the reservations live: ``$AWD_DOMAIN_LOCK_DIR``, else ``<tmp>/awd-ros-domains``
    (one folder for every user of the machine, sticky like /tmp)."""
    env = os.environ.get("AWD_DOMAIN_LOCK_DIR")
    path = Path(env) if env else Path(tempfile.gettempdir()) / "awd-ros-domains"
    if not path.is_dir():
        path.mkdir(parents=True, exist_ok=True)
        with contextlib.suppress(OSError):  # another user's folder: leave its mode alone
            path.chmod(0o1777)
    return path


@contextlib.contextmanager
def reserved_domain(explicit: int | None = None) -> Iterator[int]:
    """Yield a domain id that no other ``awd run`` on this machine holds while the block runs:
    the first free one, or ``explicit`` (the user's choice, to watch the run with their own
    nodes — refused while another run holds it, so two runs never share a domain)."""
    if explicit is not None and not 0 <= explicit <= 232:
        raise ValueError(f"domain {explicit}: expected a ROS domain id in [0, 232]")
    taken = os.environ.get("ROS_DOMAIN_ID", "0").strip()
    folder = lock_dir()
    candidates = [explicit] if explicit is not None else [
        d for d in range(HIGHEST, 0, -1) if str(d) != taken]
    for domain in candidates:
        fd = _lock(folder / f"{domain}.lock")
        if fd is None:
            continue
        try:
            yield domain
        finally:
            os.close(fd)  # releases the lock
        return
    if explicit is not None:
        raise ValueError(f"domain {explicit}: another awd run holds it now (locks in {folder})")
    raise RuntimeError(f"no free ROS domain: ids 1…{HIGHEST} are all held by other runs "
                       f"(locks in {folder})")


def _lock(path: Path) -> int | None:
    """An open descriptor holding the exclusive lock on ``path``, or None: held elsewhere
    (or another user's file we may not open)."""
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return None
    return fd
