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

Two cars on one domain: runs in different namespaces (``awd run --domain N --namespace car1``
and ``--namespace car2``) share no topic either (every name is relative, node.py), so a named
domain is reserved per (domain, namespace): a shared ``flock`` on ``<id>.lock`` (runs that name
the domain may join it; no run picking a free domain takes it) and an exclusive one on
``<id>-ns[-<token>...].lock`` (one run per namespace: the same namespace twice is refused).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path

HIGHEST = 101  # 7400 + 250·101 + the participants' offsets stays below port 32768
ROOT = "/"
_NAMESPACE = re.compile(r"/?([A-Za-z_][A-Za-z0-9_]*)(/[A-Za-z_][A-Za-z0-9_]*)*")
_NAMESPACE_LENGTH = 200  # characters: below ROS's 253, so the lock file's name fits


def ros_namespace(text: str) -> str:
    """The absolute ROS namespace of ``car1``, ``/car1`` or ``/fleet/car1`` (``/``: the root):
    tokens of letters, digits and ``_`` not starting with a digit, separated by single ``/``
    (rmw's rules); anything else is a one-line ValueError."""
    if text != ROOT and (not _NAMESPACE.fullmatch(text) or len(text) > _NAMESPACE_LENGTH):
        raise ValueError(f"expected a ROS namespace (tokens of letters, digits and _, not "
                         f"starting with a digit, separated by /, at most "
                         f"{_NAMESPACE_LENGTH} characters: car1, /fleet/car1), got {text!r}")
    return text if text.startswith("/") else f"/{text}"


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
def reserved_domain(explicit: int | None = None, namespace: str = ROOT) -> Iterator[int]:
    """Yield a domain id that no other ``awd run`` on this machine holds while the block runs:
    the first free one, or ``explicit`` (the user's choice, to watch the run with their own
    nodes — refused while another run holds it in the same ``namespace``, or holds it as the
    free domain it picked; runs in other namespaces share it)."""
    if explicit is not None and not 0 <= explicit <= 232:
        raise ValueError(f"domain {explicit}: expected a ROS domain id in [0, 232]")
    folder = lock_dir()
    if explicit is not None:
        fds = _lock_shared(folder, explicit, ros_namespace(namespace))
        try:
            yield explicit
        finally:
            for fd in fds:
                os.close(fd)  # releases the locks
        return
    taken = os.environ.get("ROS_DOMAIN_ID", "0").strip()
    for domain in (d for d in range(HIGHEST, 0, -1) if str(d) != taken):
        fd = _lock(folder / f"{domain}.lock")
        if fd is None:
            continue
        try:
            yield domain
        finally:
            os.close(fd)  # releases the lock
        return
    raise RuntimeError(f"no free ROS domain: ids 1…{HIGHEST} are all held by other runs "
                       f"(locks in {folder})")


def _lock_shared(folder: Path, domain: int, namespace: str) -> list[int]:
    """The descriptors holding the domain's shared lock and the namespace's exclusive one,
    or a one-line ValueError naming who holds what (nothing held then)."""
    shared = _lock(folder / f"{domain}.lock", shared=True)
    if shared is None:
        raise ValueError(f"domain {domain}: another awd run holds it now (locks in {folder})")
    tokens = [token for token in namespace.split("/") if token]  # no '-' in a token
    own = _lock(folder / f"{domain}-{'-'.join(['ns', *tokens])}.lock")
    if own is None:
        os.close(shared)
        raise ValueError(f"domain {domain}: another awd run holds it now in the namespace "
                         f"{namespace} (locks in {folder})")
    return [shared, own]


def _lock(path: Path, shared: bool = False) -> int | None:
    """An open descriptor holding the exclusive (or ``shared``) lock on ``path``, or None:
    held elsewhere (or another user's file we may not open)."""
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError:
        return None
    try:
        fcntl.flock(fd, (fcntl.LOCK_SH if shared else fcntl.LOCK_EX) | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return None
    return fd
