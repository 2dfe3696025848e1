"""The study commands: ``awd check`` (golden KPIs for CI), ``awd sweep`` (a study on Dask) and
``awd report`` (its tables and figures)."""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path
from typing import Any

from ..outputs import safe_name
from .options import UsageError


def register(sub: Any) -> None:
    """Add this module's commands to the ``awd`` subparsers ``sub``."""
    p = sub.add_parser(
        "check", help="run the golden cases and compare their KPIs (CI regression)",
        description="Run each case of a golden file (a scenario, layout, ECU strategy and "
                    "calibration) on the direct transport, unrecorded, and compare its KPIs "
                    "with the golden values and their tolerances: a table, then one line per "
                    "regression naming the KPI, its value, the golden value and the "
                    "tolerance. Exit 0 when all pass, 1 on a regression or a failed run, 2 on "
                    "a golden file or option that cannot be used.")
    p.add_argument("golden", metavar="GOLDEN.yaml",
                   help="the golden file (e.g. config/golden/strategies.yaml)")
    p.add_argument("--junit", metavar="FILE",
                   help="also write the results as JUnit XML (one testcase per KPI), "
                        "replacing FILE atomically")
    p.add_argument("--update", action="store_true",
                   help="rewrite the golden values from the runs (tolerances and the header "
                        "comment kept; nothing written if a run fails) and print what changed")
    p.add_argument("--only", nargs="+", metavar="CASE", help="only these cases")
    p.set_defaults(func=cmd_check)
    p = sub.add_parser(
        "sweep", help="run a study: many headless runs on Dask, one Parquet table",
        description="Expand STUDY.yaml (config/studies/: grids, random and Latin-hypercube "
                    "samples, sensor-noise seeds, overrides by dotted path), check every run, "
                    "and run them headless (direct transport) on a local Dask cluster of one "
                    "worker per core, or on the cluster at --address. One row per run goes "
                    "to OUT/results.parquet; run the same command again to resume (finished "
                    "runs are skipped).")
    p.add_argument("study", metavar="STUDY", help="a study file (.yaml)")
    p.add_argument("--out", metavar="DIR",
                   help="the study's folder: new, or holding this study to resume it "
                        "(default studies/<name>)")
    add_cluster_options(p)
    p.set_defaults(func=cmd_sweep)
    p = sub.add_parser(
        "report", help="a study's summary table and figures (KPI vs parameter, histograms, "
                       "Pareto front)",
        description="Read STUDY_DIR/results.parquet (awd sweep --out): print per numeric KPI "
                    "the count of ok runs, mean, std, min, median and max, and the failed "
                    "runs with their errors; write summary.csv and the figures into a new "
                    "folder (STUDY_DIR/report, else report-2, ...).")
    p.add_argument("study_dir", metavar="STUDY_DIR", help="a study's folder (awd sweep --out)")
    p.add_argument("--kpis", nargs="+", metavar="K",
                   help="the KPIs to tabulate and plot (default: every numeric KPI in the "
                        "table, those that vary in the figures)")
    p.add_argument("--pareto", nargs=2, metavar=("A[:min|max]", "B[:min|max]"),
                   help="two numeric KPIs and their senses (default min): print and plot "
                        "their Pareto front")
    p.add_argument("--out", metavar="DIR",
                   help="the report's folder: new (default STUDY_DIR/report, numbered if "
                        "taken)")
    p.set_defaults(func=cmd_report)


def cmd_check(args: argparse.Namespace) -> int:
    from ..check.command import check  # noqa: PLC0415 - the runner only when checking

    if args.update and args.junit:
        raise UsageError("--junit reports a check, --update rewrites the golden values: give "
                         "one")
    return check(args.golden, junit=args.junit, update=args.update, only=args.only)

def cmd_sweep(args: argparse.Namespace) -> int:
    # dask and numba load here only: the other commands start without them
    from ..studies.engine import Progress, claim, close, run_study  # noqa: PLC0415
    from ..studies.results import Journal, finished  # noqa: PLC0415
    from ..studies.study import load_study  # noqa: PLC0415

    interrupts = Interrupts()
    check_workers(args)
    study = load_study(args.study)
    out = Path(args.out or Path("studies") / safe_name(study.name))
    if claim(out, study):
        print(f"resuming {out}", file=sys.stderr)
    done = finished(Journal(out).rows()) & {spec["run_id"] for spec in study.runs}
    progress = Progress(study.name, len(study.runs), len(done))
    client = cluster(args, interrupts)
    try:
        interrupts.raise_held()
        summary = run_study(study, out, client, serial=args.serial, on_row=progress.update)
    except KeyboardInterrupt:
        print(f"\ninterrupted: the finished runs are kept in {out}; the same command "
              f"resumes", file=sys.stderr)
        return 130
    finally:
        if client is not None:
            close(client)
    progress.finish(summary)
    print(f"results: {summary.table}")
    return 0

def add_cluster_options(p: argparse.ArgumentParser, serial_note: str = "") -> None:
    """--address, --workers and --serial: where a study's runs go (cluster below)."""
    p.add_argument("--address", metavar="tcp://HOST:PORT",
                   help="join the running Dask scheduler there instead of starting a local "
                        "cluster")
    p.add_argument("--workers", type=int, metavar="N",
                   help="the local cluster's worker processes (default one per core)")
    p.add_argument("--serial", action="store_true",
                   help="run in this process, one run after another, without Dask"
                        + serial_note)


class Interrupts:
    """SIGINT and SIGTERM as KeyboardInterrupt (SIGINT too: a background job ignores it), so
    that a study stops, cancels its tasks and keeps what finished (resumable) — but held while
    a Dask cluster starts (distributed cannot close a half-started one) and raised after."""

    def __init__(self) -> None:
        self.starting = self.held = False
        for sig in (signal.SIGTERM, signal.SIGINT):
            signal.signal(sig, self._on_signal)

    def _on_signal(self, signum: int, frame: object) -> None:
        if self.starting:
            self.held = True
            return
        raise KeyboardInterrupt

    def raise_held(self) -> None:
        """A signal that came while the cluster started, now."""
        if self.held:
            raise KeyboardInterrupt


def check_workers(args: argparse.Namespace) -> None:
    """``--workers`` is a count of local workers: not with --address or --serial."""
    if args.workers is not None and (args.workers < 1 or args.address or args.serial):
        raise UsageError(f"--workers {args.workers}: expected a count ≥ 1 of local workers "
                         f"(not with --address or --serial)")


def cluster(args: argparse.Namespace, interrupts: Interrupts) -> Any:
    """The Dask client the options ask for: None with --serial, else the cluster at
    --address or a new local one of --workers (its start shielded by ``interrupts``)."""
    from ..studies.engine import connect  # noqa: PLC0415 - dask here only

    if args.serial:
        return None
    interrupts.starting = True
    try:
        return connect(args.address, args.workers)
    except ConnectionError as exc:
        raise UsageError(str(exc)) from None
    finally:
        interrupts.starting = False


def cmd_report(args: argparse.Namespace) -> int:
    from ..studies.report import ReportError, report  # noqa: PLC0415 - pyarrow here only

    try:
        report(args.study_dir, args.out, args.kpis, args.pareto)
    except ReportError as exc:
        raise UsageError(str(exc)) from None
    return 0
