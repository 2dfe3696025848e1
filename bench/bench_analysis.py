"""Benchmark: `awd analyze` of a 60 s recorded run.

Records `mu_transition` on the haldex layout with the haldex ECU for 60 s (direct transport),
then times, interleaved round by round, the full analysis (read, decode, align, KPIs) and a
reference in the same process: decoding every message of the same MCAP with mcap-ros2-support
and doing nothing else, the floor any analysis of this file has. Prints wall seconds, messages
read per second and the ratio. Run: `make bench` or `python bench/bench_analysis.py`.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from awd_plant.ros.recorder import BagRecorder  # noqa: E402
from awd_plant.runner.config import load_scenario  # noqa: E402
from awd_plant.runner.direct import run_direct  # noqa: E402
from awd_tools.bags.analysis import analyze  # noqa: E402
from awd_tools.bags.info import read_info  # noqa: E402
from awd_tools.bags.reading import bag_files  # noqa: E402
from bench.runs import interleaved, parse_rounds  # noqa: E402

DURATION = 60.0


def decode_only(bag: Path) -> None:
    from mcap.reader import NonSeekingReader  # noqa: PLC0415
    from mcap_ros2.decoder import DecoderFactory  # noqa: PLC0415

    with bag_files(bag)[0].open("rb") as stream:
        for _ in NonSeekingReader(stream, decoder_factories=[DecoderFactory()]
                                  ).iter_decoded_messages(log_time_order=False):
            pass


def timed(run: Callable[[Path], object], bag: Path) -> Callable[[], float]:
    def case() -> float:
        t0 = time.perf_counter()
        run(bag)
        return time.perf_counter() - t0
    return case


def main() -> int:
    rounds = parse_rounds(__doc__)
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "bag"
        run_direct(load_scenario("mu_transition"), layout="haldex", ecu="haldex",
                   duration=DURATION, recorder=BagRecorder(bag))
        messages = read_info(bag).messages
        samples = interleaved({"awd analyze": timed(analyze, bag),
                               "decode only (reference)": timed(decode_only, bag)},
                              rounds)
    ref = statistics.median(samples["decode only (reference)"])
    print(f"analysis benchmark: {DURATION:g} s mu_transition bag, {messages} messages, "
          f"{rounds} interleaved rounds (median)")
    print(f"{'case':<26} {'wall s':>8} {'messages/s':>12} {'vs reference':>13}")
    for name, values in samples.items():
        wall = statistics.median(values)
        print(f"{name:<26} {wall:8.3f} {messages / wall:12.0f} {wall / ref:13.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
