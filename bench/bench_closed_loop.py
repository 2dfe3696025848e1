"""Benchmark: the closed loop — plant, ECU and recorder — at 100 Hz ECU and 1 kHz physics.

Times `mu_transition` on the haldex layout for 10 s of sim time: headless with the haldex ECU
(direct transport, no bag), the same recorded over the lockstep transport (three nodes in one
process, real DDS), and the fixed ECU recorded over lockstep and direct (the figures this
benchmark printed before), interleaved round by round with CommonRoad's multi-body model over
10 s (bench/runs.py) in the same process. Prints sim seconds per wall second, the ratio to
CommonRoad's model, and the issue-15 targets and the previous figures as the same ratios.
Run: `make bench` or `python bench/bench_closed_loop.py`.
"""

from __future__ import annotations

import os
import statistics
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
from bench.runs import bench_parser, commonroad_mb, interleaved, print_table  # noqa: E402

DURATION = 10.0
FIXED = {"layout": "haldex", "ecu": "fixed", "commands": {"haldex": 3e5}, "duration": DURATION}
HALDEX = {"layout": "haldex", "ecu": "haldex", "duration": DURATION}
REFERENCE = "commonroad MB"
# (what, × real time it must reach, CommonRoad's × real time it was set against: the README's
# latest figure on this machine, 42.3×)
TARGETS = [("headless, haldex ECU (no bag)", 100.0, 42.3),
           ("lockstep, haldex ECU (recorded)", 15.0, 42.3)]
# the README's figures before issue 15: (what, × real time, CommonRoad's × real time it is
# set against: in the same run for the first, the README's 42.3× for the others, timed in a
# run without the model; the row of this run that times the same, if any: the step steer's
# is bench_vehicle.py's "haldex + haldex ECU (no bag)")
PREVIOUS: list[tuple[str, float, float, str | None]] = [
    ("haldex + haldex ECU (no bag), 5 s step steer", 30.1, 42.3, None),
    ("lockstep (recorded), fixed ECU", 3.2, 42.3, "lockstep (recorded), fixed ECU"),
    ("direct (recorded), fixed ECU", 8.5, 42.3, "direct (recorded), fixed ECU"),
    # the previous stop's (stop 21) figures of this benchmark, against its 13.7× CommonRoad
    ("stop 21: headless, haldex ECU (no bag)", 16.3, 13.7, "headless, haldex ECU (no bag)"),
    ("stop 21: direct, haldex ECU (recorded)", 7.8, 13.7, "direct, haldex ECU (recorded)"),
    ("stop 21: lockstep, haldex ECU (recorded)", 3.2, 13.7, "lockstep, haldex ECU (recorded)"),
    # this benchmark at the start of stop 23 (5 rounds, before its kernel changes), against its
    # 51.6× CommonRoad: a fast day (the same code made 1.88 × CommonRoad on a day it ran 8.6×)
    ("stop 23 start: headless, haldex ECU (no bag)", 63.8, 51.6, "headless, haldex ECU (no bag)"),
    ("stop 23 start: direct, haldex ECU (recorded)", 25.5, 51.6, "direct, haldex ECU (recorded)"),
    ("stop 23 start: lockstep, haldex ECU (recorded)", 7.9, 51.6,
     "lockstep, haldex ECU (recorded)"),
    # at the end of stop 23 (3 rounds), against its 51.4× CommonRoad: before the plant's own
    # controllers (TCU, EDL, pack temperatures) ran inside the compiled step
    ("stop 23 end: headless, haldex ECU (no bag)", 93.4, 51.4, "headless, haldex ECU (no bag)"),
    ("stop 23 end: direct, haldex ECU (recorded)", 39.6, 51.4, "direct, haldex ECU (recorded)"),
    ("stop 23 end: lockstep, haldex ECU (recorded)", 17.3, 51.4,
     "lockstep, haldex ECU (recorded)")]


def lockstep(args: dict[str, object]) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_lockstep("mu_transition", out=Path(tmp) / "bag", **args)
        return time.perf_counter() - t0


def direct(args: dict[str, object], record: bool) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        recorder = BagRecorder(Path(tmp) / "bag") if record else None
        t0 = time.perf_counter()
        run_direct(load_scenario("mu_transition"), recorder=recorder, **args)
        return time.perf_counter() - t0


def main() -> int:
    parser = bench_parser(__doc__)
    parser.add_argument("--headless", action="store_true",
                        help="time only the headless run and CommonRoad's (a round takes about "
                             "0.5 s: many rounds find the machine's quiet spells)")
    options = parser.parse_args()
    rounds = options.rounds
    # the compiled kernels load from numba's cache on the first run: not part of any round
    direct({**HALDEX, "duration": 0.5}, False)
    cases = {
        "headless, haldex ECU (no bag)": lambda: direct(HALDEX, False),
        "direct, haldex ECU (recorded)": lambda: direct(HALDEX, True),
        "lockstep, haldex ECU (recorded)": lambda: lockstep(HALDEX),
        "lockstep (recorded), fixed ECU": lambda: lockstep(FIXED),
        "direct (recorded), fixed ECU": lambda: direct(FIXED, True),
        REFERENCE: lambda: commonroad_mb(DURATION)}
    if options.headless:
        cases = {k: v for k, v in cases.items() if k in (TARGETS[0][0], REFERENCE)}
    samples = interleaved(cases, rounds)
    print(f"closed-loop benchmark: mu_transition, haldex, {DURATION:g} s at 100 Hz ECU / 1 kHz "
          f"physics, {rounds} interleaved rounds (median)")
    print_table(samples, DURATION, REFERENCE, "run")
    ours = DURATION / statistics.median(samples[REFERENCE])
    print(f"\ntargets and previous figures, as × CommonRoad MB (now {ours:.1f}× real time)")
    print(f"{'':<54} {'× real time':>12} {'vs commonroad MB':>18} {'now':>7} "
          f"{'× real time now (median, best)':>31}")
    for name, factor, theirs in TARGETS:
        if name not in samples:
            continue
        now = DURATION / statistics.median(samples[name]) / ours
        median, best = DURATION / statistics.median(samples[name]), DURATION / min(samples[name])
        print(f"{'target: ' + name:<54} {factor:12.1f} {factor / theirs:18.2f} {now:7.2f} "
              f"{median:24.1f}, {best:5.1f}")
    for name, factor, theirs, key in PREVIOUS:
        now = (f"{DURATION / statistics.median(samples[key]) / ours:7.2f}" if key in samples
               else "-")
        print(f"{'before: ' + name:<54} {factor:12.1f} {factor / theirs:18.2f} {now:>7}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
