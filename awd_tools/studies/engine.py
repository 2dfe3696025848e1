"""Running a study on Dask distributed: every run a task (``Client.submit`` with the study's
retries), results taken as they complete (``as_completed``) and journalled at once.

Dask does the scheduling, the retries and the result transport; a worker that dies has its
tasks rescheduled on the others by the scheduler (distributed's resilience), so a lost worker
costs its runs' time, never a row. By default a local cluster of one single-threaded worker
process per core is started (the runs are CPU-bound Python: processes, not threads); with an
address the study joins a running ``dask scheduler`` unchanged.

The study's folder (``--out``): new, it is claimed for the study (``study.json``: its name,
file and digest, and a copy of the study file); holding the same study, the study resumes —
runs with a row of status ok are skipped; holding another, it is refused.
"""

from __future__ import annotations

import contextlib
import gc
import json
import logging
import math
import os
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from awd_tools.outputs import OutputError, check_directory, create_new

from .results import Journal, finished, write_table
from .run import failed_row, run_one
from .study import Study

CLAIM = "study.json"


@dataclass
class Summary:
    total: int  # the study's runs
    skipped: int  # finished before (a resume)
    ran: int  # made now
    failed: int  # of those made now
    wall: float  # s
    table: Path | None = None


def claim(out: str | Path, study: Study) -> bool:
    """Claim ``out`` for ``study``; True when it already holds it (a resume). OutputError
    for a folder that holds another study, or anything but a study."""
    return claim_folder(Path(out), CLAIM, "study", study.name, study.digest, Path(study.file),
                        "study.yaml", runs=len(study.runs), varied=list(study.varied))


def claim_folder(out: Path, marker_name: str, kind: str, name: str, digest: str, file: Path,
                 copy: str, **about: Any) -> bool:
    """Claim the output folder ``out`` for the ``kind`` (a study, a calibration) ``name`` of
    ``digest``: new, it gets the marker ``marker_name`` (name, file, digest and ``about``)
    and a copy of ``file`` named ``copy``, True; holding the same digest, a resume, False;
    holding anything else, OutputError naming both."""
    marker = out / marker_name
    if out.exists():
        if not marker.is_file():
            raise OutputError(f"--out {out}: exists and holds no {kind} ({marker_name}): "
                              f"refusing to write into it")
        try:
            held = json.loads(marker.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise OutputError(f"--out {out}: unreadable {marker_name} ({exc})") from None
        if held.get("digest") != digest:
            raise OutputError(f"--out {out}: holds another {kind} ({held.get('name')!r}, "
                              f"digest {held.get('digest')}; this is {name!r}, digest "
                              f"{digest}): give a new folder")
        return True
    check_directory(out, "--out")
    text = json.dumps({"name": name, "file": str(file.resolve()), "digest": digest, **about},
                      indent=1)
    create_new(marker, lambda f: f.write(text.encode()), "--out")
    create_new(out / copy, lambda f: f.write(file.read_bytes()), "--out")
    return False


def local_client(workers: int | None = None) -> Any:
    """A Dask client of a new local cluster: ``workers`` single-threaded worker processes
    (default one per core), its HTTP server on a free port, no profiler, quiet logs."""
    import dask  # noqa: PLC0415 - dask: sweeps only
    from dask.distributed import Client, LocalCluster  # noqa: PLC0415

    # the workers' statistical profiler samples every thread's stack each 10 ms: ~5 % of a
    # run's CPU time, for a dashboard nobody looks at here (the nannies pass the setting on)
    with dask.config.set({"distributed.worker.profile.enabled": False}):
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                               processes=True, dashboard_address=":0",
                               silence_logs=logging.ERROR)
    return Client(cluster)


def connect(address: str | None, workers: int | None = None) -> Any:
    """The client of the cluster at ``address`` (``tcp://host:8786``), else of a local one."""
    if address is None:
        return local_client(workers)
    from dask.distributed import Client  # noqa: PLC0415

    try:
        return Client(address, timeout="10s")
    except (OSError, ValueError, TypeError) as exc:  # a malformed or unreachable address
        raise ConnectionError(f"--address {address}: {' '.join(str(exc).split())} (expected "
                              f"a running Dask scheduler, e.g. tcp://HOST:8786)") from None


# the loggers of the teardown's messages: distributed's own (a comm closed under a heartbeat or
# a report stream), tornado's callbacks and asyncio's "Task exception was never retrieved"
TEARDOWN_LOGGERS = ("distributed", "tornado", "asyncio")
RELEASE_WAIT = 2.0  # s, chosen: a future is released within ms of its last reference


@contextlib.contextmanager
def quiet_teardown() -> Iterator[None]:
    """The teardown loggers of this process silenced (above CRITICAL) while the block runs, and
    restored after: a run's or a study's own errors are rows, never these loggers; what a
    cluster prints while it closes is not the study's news."""
    loggers = _teardown_loggers()
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        # a task that died with a closed comm logs its "exception was never retrieved" when it
        # is collected: collect now, while quiet, not at some later moment
        gc.collect()
        for logger, level in zip(loggers, levels, strict=True):
            logger.setLevel(level)


def _teardown_loggers() -> list[logging.Logger]:
    """The TEARDOWN_LOGGERS and their descendants that exist (a child given its own level,
    as distributed's configuration gives ``tornado.application``, ignores its parent's)."""
    names = [name for name in logging.root.manager.loggerDict
             if any(name == root or name.startswith(f"{root}.") for root in TEARDOWN_LOGGERS)]
    return [logging.getLogger(name) for name in sorted({*TEARDOWN_LOGGERS, *names})]


def _quiet_worker() -> None:
    """On a worker of our own local cluster, before it is closed: its teardown loggers
    silenced (its stderr is ours)."""
    for logger in _teardown_loggers():
        logger.setLevel(logging.CRITICAL + 1)


def close(client: Any) -> None:
    """Close ``client``, then the local cluster it started (a joined cluster runs on), in
    order and quietly: the futures it holds released first (waited for up to RELEASE_WAIT),
    the workers' and this process's teardown loggers silenced (:func:`quiet_teardown`), the
    client closed before its cluster (a cluster closed under a live client leaves the
    client's report stream on a closed comm: CommClosedError), and the cluster closed even if
    the client's close failed (else the interpreter's exit closes it, noisily)."""
    cluster = client.cluster
    with quiet_teardown():
        try:
            if cluster is not None:
                with contextlib.suppress(Exception):  # a worker already gone: nothing to quiet
                    client.run(_quiet_worker)
            _release(client)
            client.close()
        finally:
            if cluster is not None:
                cluster.close()


def _release(client: Any) -> None:
    """Wait (up to RELEASE_WAIT) until ``client`` holds no future: each future whose last
    reference is dropped is released on the client's loop, which tells the scheduler. The
    callers drop theirs; a cycle (an ``as_completed``, a traceback) may hold one: collected."""
    gc.collect()
    deadline = time.monotonic() + RELEASE_WAIT
    while client.futures and time.monotonic() < deadline:
        time.sleep(0.01)


class Progress:
    """One line, redrawn on a terminal: done/total, failed, ETA; elsewhere the final line
    only (a log is not a terminal)."""

    def __init__(self, name: str, total: int, skipped: int, stream: IO[str] | None = None
                 ) -> None:
        self.name, self.total, self.done, self.failed = name, total, skipped, 0
        self.skipped = skipped
        self.stream = stream or sys.stderr
        self.start = time.monotonic()
        self.live = self.stream.isatty()

    def update(self, row: dict[str, Any]) -> None:
        self.done += 1
        self.failed += row.get("status") != "ok"
        if self.live:
            made = self.done - self.skipped
            left = self.total - self.done
            eta = (time.monotonic() - self.start) / made * left if made else math.nan
            shown = f"{eta:.0f} s" if math.isfinite(eta) else "?"
            self.stream.write(f"\r{self.name}: {self.done}/{self.total} runs, {self.failed} "
                              f"failed, ETA {shown}  ")
            self.stream.flush()

    def finish(self, summary: Summary) -> None:
        end = "\n" if self.live else ""
        self.stream.write(f"{end}{self.name}: {summary.skipped + summary.ran}/{summary.total} "
                          f"runs ({summary.skipped} done before), {summary.failed} failed, "
                          f"{summary.wall:.1f} s\n")


def run_study(study: Study, out: str | Path, client: Any = None, *, serial: bool = False,
              on_row: Callable[[dict[str, Any]], None] | None = None) -> Summary:
    """Run ``study`` into the folder ``out`` (claimed or resumed: :func:`claim`) on
    ``client``'s cluster, or in this process when ``serial``; each row journalled as it
    arrives (``on_row`` called after), the table written at the end, also on Ctrl-C (the
    remaining tasks cancelled)."""
    out = Path(out).resolve()
    claim(out, study)
    journal = Journal(out)
    done = finished(journal.rows())
    todo = [dict(spec) for spec in study.runs if spec["run_id"] not in done]
    if study.record:
        for spec in todo:
            spec["bag"] = str(out / "bags" / f"{spec['index']:05d}-{spec['run_id']}")
    start = time.perf_counter()
    summary = Summary(len(study.runs), len(study.runs) - len(todo), 0, 0, 0.0)

    def take(row: dict[str, Any]) -> None:
        journal.append(row)
        summary.ran += 1
        summary.failed += row.get("status") != "ok"
        if on_row is not None:
            on_row(row)

    futures: list[Any] = []
    try:
        if serial or not todo:
            for spec in todo:
                take(run_one(spec))
        else:
            from dask.distributed import as_completed  # noqa: PLC0415

            specs = {}
            for spec in todo:
                future = client.submit(run_one, spec, key=f"awd-run-{spec['run_id']}",
                                       retries=study.retries, pure=False)
                specs[future.key] = spec
                futures.append(future)
            for future in as_completed(futures):
                if future.status == "finished":
                    row = future.result()
                else:  # the engine gave up on it (its workers kept dying): a row all the same
                    exc = future.exception()
                    row = failed_row(specs[future.key], f"{type(exc).__name__}: "
                                                        f"{' '.join(str(exc).split())}")
                future.release()
                take(row)
    finally:
        if futures:
            client.cancel([f for f in futures if not f.done()])
            futures.clear()  # released now, not when this frame goes (close waits for it)
        summary.wall = time.perf_counter() - start
        summary.table = write_table(out, journal.rows(), study.varied)
    return summary
