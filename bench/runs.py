"""Shared by the run benchmarks: interleaved rounds and the result table."""

from __future__ import annotations

import argparse
import statistics
import sys
from collections.abc import Callable


def parse_rounds(doc: str | None) -> int:
    """The ``--rounds`` option every benchmark takes (its help: the module's first paragraph)."""
    parser = argparse.ArgumentParser(description=(doc or "").split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds")
    return parser.parse_args().rounds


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
    """Median wall time, × real time, and speed relative to the ``reference`` case."""
    ref = statistics.median(samples[reference])
    width = max(len(n) for n in samples) + 2
    head = f"vs {reference}"
    print(f"{label:<{width}} {'wall s':>8} {'× real time':>12} {head:>{len(head) + 2}}")
    for name, values in samples.items():
        wall = statistics.median(values)
        print(f"{name:<{width}} {wall:8.3f} {sim_seconds / wall:12.1f} "
              f"{ref / wall:>{len(head) + 2}.2f}")
