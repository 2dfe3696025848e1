"""Running the plant node from an rclpy executor: the lockstep and realtime tick loops, the
SIGINT/SIGTERM flag they check, and the EventsExecutor that serves them.

rclpy traps (DESIGN.md §5): ``spin_once`` loops on an EventsExecutor (its ``spin_once`` is
fast, where the single-threaded executor rebuilds its wait set every call, and its ``spin()``
hangs); signals are turned into a flag checked between spins, so nothing is raised inside
rclpy's C++ calls. Used by the ``plant`` executable (node.py), the in-process lockstep run
(lockstep.py) and the bag replay (awd_tools).
"""

from __future__ import annotations

import contextlib
import gc
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from typing import Any, Protocol

from rclpy.context import Context
from rclpy.executors import Executor
from rclpy.experimental import EventsExecutor


class TickedPlant(Protocol):
    """What the tick loops need of the plant node (node.PlantNode)."""

    ticks: int
    duration: float
    control_period: float

    def tick(self) -> float: ...

    def answered(self, tick: int) -> bool: ...

    def report_timeout(self, stamp: float) -> None: ...


def events_executor(context: Context | None = None) -> EventsExecutor:
    """An EventsExecutor. It enables faulthandler on sys.stderr, which needs a real file
    descriptor: under a captured stderr (pytest, a GUI) lend it the process's own."""
    saved = sys.stderr
    try:
        try:
            sys.stderr.fileno()
        except (AttributeError, OSError, ValueError):
            sys.stderr = sys.__stderr__
        return EventsExecutor(context=context)
    finally:
        sys.stderr = saved


def init_error(exc: Exception) -> str:
    """The first line of rclpy's start-up error (an RCLError quoting a malformed --ros-args,
    params file or ROS_* variable over several lines), for a one-line refusal."""
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    return lines[0] if lines else type(exc).__name__


class LockstepTimeoutError(RuntimeError):
    """The ECU did not answer a frame in time."""


_INTERRUPTED = threading.Event()


def _on_signal(signum: int, frame: object) -> None:
    _INTERRUPTED.set()


def catch_signals() -> dict[int, Any]:
    """SIGINT and SIGTERM set a flag that the tick loops turn into KeyboardInterrupt, so
    nothing is raised inside rclpy's C++ calls; returns the previous handlers."""
    _INTERRUPTED.clear()
    return {sig: signal.signal(sig, _on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}


def check_interrupted() -> None:
    """Raise KeyboardInterrupt when SIGINT or SIGTERM arrived since :func:`catch_signals`."""
    if _INTERRUPTED.is_set():
        raise KeyboardInterrupt


@contextlib.contextmanager
def frozen_heap() -> Iterator[None]:
    """The objects that exist now left out of the cyclic collector's passes while the block
    runs (gc.freeze): a full collection during the tick loop would traverse every object of
    the process (some 145 000 once a run is set up: rclpy, numba, the typestore), about 90 ms
    at a time; frozen, it traverses what the loop made. Nothing is collected otherwise: a
    frozen object that becomes garbage meanwhile is collected after the block."""
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


def drive_realtime(executor: Executor, plant: TickedPlant,
                   progress: Callable[[float, float], None] | None = None) -> None:
    """Tick the plant on the wall clock, one control period per period; the ECU answers on its
    own timer and its commands apply from the first tick after they arrive."""
    with frozen_heap():
        start = time.monotonic()
        for k in range(1, plant.ticks + 1):
            due = start + k * plant.control_period
            while (left := due - time.monotonic()) > 0.0:
                executor.spin_once(timeout_sec=min(left, 0.005))
                check_interrupted()
            stamp = plant.tick()
            executor.spin_once(timeout_sec=0.0)
            if progress is not None and (k % 100 == 0 or k == plant.ticks):
                progress(stamp, plant.duration)


def drive_lockstep(executor: Executor, plant: TickedPlant, timeout: float,
                   progress: Callable[[float, float], None] | None = None) -> None:
    """Tick the plant to the end of its run, waiting after each frame for the ECU's answer."""
    with frozen_heap():
        for k in range(1, plant.ticks + 1):
            check_interrupted()
            stamp = plant.tick()
            deadline = time.monotonic() + timeout
            while not plant.answered(k):
                executor.spin_once(timeout_sec=0.01)
                check_interrupted()
                if time.monotonic() > deadline:
                    plant.report_timeout(stamp)
                    raise LockstepTimeoutError(
                        f"lockstep: the ECU did not answer the frame at t = {stamp:.3f} s "
                        f"within {timeout:g} s (is an ECU node running with this plant?)")
            if progress is not None and (k % 100 == 0 or k == plant.ticks):
                progress(stamp, plant.duration)
