"""Benchmark: a 40-run study (`awd sweep`) made serially in one process, then on a local Dask
cluster of 2 worker processes, and the same KPIs from both (determinism).

The study: haldex on mu_transition, 5 coupling torque limits × 4 launch surfaces × 2
sensor-noise seeds, the whole 20 s scenario each; serial and cluster interleaved round by
round (``--rounds``).
Prints both median wall times (the cluster's with its start-up), their ratio (the issue's
acceptance: below 0.65 on 2 cores), whether every KPI agreed, and the machine's own 2-process
speed-up on pure Python (on a shared machine, the ratio cannot beat its inverse).
Run: `python bench/bench_sweep.py [--rounds N]`.
"""

from __future__ import annotations

import multiprocessing
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import pyarrow.parquet as pq  # noqa: E402

from awd_tools.studies.engine import close, local_client, run_study  # noqa: E402
from awd_tools.studies.run import MACHINE_COLUMNS  # noqa: E402
from awd_tools.studies.study import load_study  # noqa: E402
from bench.runs import interleaved, parse_rounds  # noqa: E402

DURATION = 20.0  # s of each run: mu_transition whole

STUDY = """\
scenario: mu_transition
layout: haldex
ecu: haldex
duration: {duration}
grid:
  calibration.max_torque: [300, 450, 600, 900, 1200]
  road.default: [ice, snow, wet, dry]
seeds: [1, 2]
"""


def _burn(n: int) -> float:
    x = 0
    for i in range(n):
        x += i
    return x


def machine_speedup(n: int = 10_000_000) -> float:
    """What 2 processes give over 1 on this machine for pure-Python work (4 equal loops):
    the ceiling of any 2-worker ratio here (below 2 on a shared or throttled machine)."""
    times = []
    for procs in (1, 2):
        with multiprocessing.get_context("spawn").Pool(procs) as pool:
            pool.map(_burn, [1] * procs)
            t0 = time.perf_counter()
            pool.map(_burn, [n] * 4, chunksize=1)
            times.append(time.perf_counter() - t0)
    return times[0] / times[1]


def kpis(out: Path) -> list[dict]:
    return [{k: v for k, v in row.items() if k not in MACHINE_COLUMNS}
            for row in pq.read_table(out / "results.parquet").to_pylist()]


def main() -> None:
    rounds = parse_rounds(__doc__)
    starts: list[float] = []
    tables: dict[str, list[list[dict]]] = {"serial": [], "cluster": []}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "study.yaml").write_text(STUDY.format(duration=DURATION), encoding="utf-8")
        study = load_study(folder / "study.yaml")

        def serial() -> float:
            out = folder / f"serial{len(tables['serial'])}"
            t0 = time.perf_counter()
            run_study(study, out, serial=True)
            wall = time.perf_counter() - t0
            tables["serial"].append(kpis(out))
            return wall

        def cluster() -> float:
            out = folder / f"cluster{len(tables['cluster'])}"
            t0 = time.perf_counter()
            client = local_client(2)
            starts.append(time.perf_counter() - t0)
            try:
                run_study(study, out, client)
            finally:
                close(client)
            wall = time.perf_counter() - t0
            tables["cluster"].append(kpis(out))
            return wall

        samples = interleaved({"serial": serial, "2-worker cluster": cluster}, rounds)
    t_serial = statistics.median(samples["serial"])
    t_cluster = statistics.median(samples["2-worker cluster"])
    t_start = statistics.median(starts)
    reference = tables["serial"][0]
    same = all(t == reference for t in tables["serial"] + tables["cluster"])
    failed = sum(r["status"] != "ok" for t in tables["serial"] + tables["cluster"] for r in t)
    print(f"{len(study.runs)} runs of {DURATION:g} s (haldex, mu_transition), {failed} failed "
          f"rows, median of {rounds} interleaved rounds")
    print(f"serial:            {t_serial:7.2f} s   {_shown(samples['serial'])}")
    print(f"2-worker cluster:  {t_cluster:7.2f} s   {_shown(samples['2-worker cluster'])}  "
          f"(cluster start-up {t_start:.2f} s)")
    print(f"ratio:             {t_cluster / t_serial:7.3f}  (without start-up "
          f"{(t_cluster - t_start) / t_serial:.3f}; acceptance < 0.65)")
    print(f"KPIs identical:    {same} (every round, serial and cluster)")
    gain = machine_speedup()
    print(f"this machine's 2-process speed-up on pure Python: {gain:.2f} x (the best ratio "
          f"it allows: {1 / gain:.2f})")


def _shown(values: list[float]) -> str:
    return "[" + ", ".join(f"{v:.2f}" for v in values) + "]"


if __name__ == "__main__":
    main()
