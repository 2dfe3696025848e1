"""Benchmark: headless full-AWD vehicle runs at 1 kHz physics, against real time and against
commonroad-vehicle-models' multi-body model (PyPI, bench-only) on the same 5 s step steer.

Prints, for the `step_steer` scenario (80 km/h, 0.04 rad step) on the haldex and open_ideal
layouts: sim seconds per wall second with and without recording (the reference car with
everything on: automatic gearbox, compliant driveline, suspension, brakes; and the thesis's
one-gear, rigid car beside it), and the CommonRoad
multi-body model (BMW 320i parameters, explicit Euler at 1 ms, the same 5 s) run in the same
process, and the ratio between the two. Run: `make bench` or `python bench/bench_vehicle.py`.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from awd_plant.ros.recorder import BagRecorder  # noqa: E402
from awd_plant.runner.config import load_scenario  # noqa: E402
from awd_plant.runner.direct import run_direct  # noqa: E402
from bench.runs import DT, commonroad_mb, interleaved, parse_rounds, print_table  # noqa: E402

DURATION = 5.0


def ours(layout: str, record: bool, ecu: str = "passive", vehicle: str | None = None) -> float:
    """Wall seconds for a 5 s step steer (the ECU in the loop: ``ecu``; the scenario's
    vehicle, the reference car, unless ``vehicle``)."""
    scenario = load_scenario("step_steer")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bag" if record else None
        t0 = time.perf_counter()
        run_direct(scenario, layout=layout, duration=DURATION, ecu=ecu, vehicle=vehicle,
                   recorder=BagRecorder(out) if out is not None else None)
        return time.perf_counter() - t0


def main() -> int:
    rounds = parse_rounds(__doc__)
    cases = {"haldex (no bag)": lambda: ours("haldex", False),
             "haldex, one gear, rigid (no bag)": lambda: ours("haldex", False,
                                                              vehicle="thesis_one_gear"),
             "haldex + haldex ECU (no bag)": lambda: ours("haldex", False, "haldex"),
             "haldex (recorded)": lambda: ours("haldex", True),
             "open_ideal (no bag)": lambda: ours("open_ideal", False),
             "commonroad MB": lambda: commonroad_mb(DURATION)}
    samples = interleaved(cases, rounds)
    print(f"vehicle benchmark: {DURATION:g} s step steer at {DT * 1e3:g} ms physics, "
          f"{rounds} interleaved rounds (median)")
    print_table(samples, DURATION, "commonroad MB", "run")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
