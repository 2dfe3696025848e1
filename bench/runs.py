"""Shared by the run benchmarks: interleaved rounds and the result table."""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections.abc import Callable

DT = 1e-3  # s, the physics step of every run benchmark


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number ≥ 1, got {text!r}")
    return value


def bench_parser(doc: str | None) -> argparse.ArgumentParser:
    """The ``--rounds`` option every benchmark takes (its help: the module's first
    paragraph); a benchmark adds its own options."""
    parser = argparse.ArgumentParser(description=(doc or "").split("\n\n")[0])
    parser.add_argument("--rounds", type=_positive, default=3, help="interleaved rounds (≥ 1)")
    return parser


def parse_rounds(doc: str | None) -> int:
    """The ``--rounds`` of a benchmark with no options of its own."""
    return bench_parser(doc).parse_args().rounds


def interleaved(cases: dict[str, Callable[[], float]], rounds: int) -> dict[str, list[float]]:
    """Wall seconds of every case, ``rounds`` times, one case after the other in each round,
    so that the machine's slow spells spread over all of them."""
    samples: dict[str, list[float]] = {name: [] for name in cases}
    for k in range(rounds):
        for name, run in cases.items():
            samples[name].append(run())
        print(f"round {k + 1}/{rounds} done", file=sys.stderr)
    return samples


def print_table(samples: dict[str, list[float]], sim_seconds: float, reference: str,
                label: str) -> None:
    """Median wall time, × real time (median, and the fastest round's: on a machine whose
    speed changes within a minute, the figure of its quiet spells), and speed relative to the
    ``reference`` case (the medians')."""
    ref = statistics.median(samples[reference])
    width = max(len(n) for n in samples) + 2
    head = f"vs {reference}"
    print(f"{label:<{width}} {'wall s':>8} {'× real time':>12} {'best':>6} "
          f"{head:>{len(head) + 2}}")
    for name, values in samples.items():
        wall = statistics.median(values)
        print(f"{name:<{width}} {wall:8.3f} {sim_seconds / wall:12.1f} "
              f"{sim_seconds / min(values):6.1f} {ref / wall:>{len(head) + 2}.2f}")


def commonroad_mb(duration: float) -> float:
    """Wall seconds for CommonRoad's multi-body model (commonroad-vehicle-models, bench-only:
    BMW 320i parameters, explicit Euler at 1 ms, pure Python) over ``duration`` s of an
    80 km/h run with a 0.04 rad steering step at 1 s (the step steer)."""
    from vehiclemodels.init_mb import init_mb  # noqa: PLC0415 - bench-only dependency
    from vehiclemodels.parameters_vehicle2 import parameters_vehicle2  # noqa: PLC0415
    from vehiclemodels.vehicle_dynamics_mb import vehicle_dynamics_mb  # noqa: PLC0415

    p = parameters_vehicle2()
    x = init_mb([0.0, 0.0, 0.0, 80 / 3.6, 0.0, 0.0, 0.0], p)
    steps = round(duration / DT)
    t0 = time.perf_counter()
    for k in range(steps):
        t = k * DT
        steer_rate = 0.04 / 0.15 if 1.0 <= t < 1.15 else 0.0  # the same 0.04 rad step
        f = vehicle_dynamics_mb(x, [steer_rate, 0.0], p)
        x = [xi + DT * fi for xi, fi in zip(x, f, strict=True)]
    elapsed = time.perf_counter() - t0
    if not all(math.isfinite(v) for v in x):
        raise RuntimeError("the CommonRoad model diverged")
    return elapsed
