"""Benchmark: the closed loop — plant, ECU and recorder — at 100 Hz ECU and 1 kHz physics.

Times `mu_transition` on the haldex layout with the fixed ECU for 10 s of sim time, recorded,
over the lockstep transport (three nodes in one process, real DDS) and the direct transport
(no DDS), interleaved round by round, and prints sim seconds per wall second and the ratio.
Run: `make bench` or `python bench/bench_closed_loop.py`.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")

from awd_plant.ros.lockstep import run_lockstep  # noqa: E402
from awd_plant.ros.recorder import BagRecorder  # noqa: E402
from awd_plant.runner.config import load_scenario  # noqa: E402
from awd_plant.runner.direct import run_direct  # noqa: E402
from bench.runs import interleaved, parse_rounds, print_table  # noqa: E402

DURATION = 10.0
ARGS = {"layout": "haldex", "ecu": "fixed", "commands": {"haldex": 3e5}, "duration": DURATION}


def lockstep() -> float:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_lockstep("mu_transition", out=Path(tmp) / "bag", **ARGS)
        return time.perf_counter() - t0


def direct() -> float:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_direct(load_scenario("mu_transition"), recorder=BagRecorder(Path(tmp) / "bag"),
                   **ARGS)
        return time.perf_counter() - t0


def main() -> int:
    rounds = parse_rounds(__doc__)
    samples = interleaved({"lockstep (recorded)": lockstep, "direct (recorded)": direct},
                          rounds)
    print(f"closed-loop benchmark: mu_transition, haldex, fixed ECU, {DURATION:g} s at 100 Hz "
          f"ECU / 1 kHz physics, {rounds} interleaved rounds (median)")
    print_table(samples, DURATION, "direct (recorded)", "transport")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
