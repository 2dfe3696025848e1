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
    p.add_argument("--address", metavar="tcp://HOST:PORT",
                   help="join the running Dask scheduler there instead of starting a local "
                        "cluster")
    p.add_argument("--workers", type=int, metavar="N",
                   help="the local cluster's worker processes (default one per core)")
    p.add_argument("--serial", action="store_true",
                   help="run in this process, one run after another, without Dask")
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
    from ..studies.engine import Progress, claim, close, connect, run_study  # noqa: PLC0415
    from ..studies.results import Journal, finished  # noqa: PLC0415
    from ..studies.study import load_study  # noqa: PLC0415

    starting = {"now": False, "stopped": False}

    def on_signal(signum: int, frame: object) -> None:
        if starting["now"]:  # distributed cannot close a half-started cluster: stop after
            starting["stopped"] = True
            return
        raise KeyboardInterrupt  # Ctrl-C or a kill: stop, cancel, keep the rows (resumable)

    for sig in (signal.SIGTERM, signal.SIGINT):  # SIGINT too: a background job ignores it
        signal.signal(sig, on_signal)
    if args.workers is not None and (args.workers < 1 or args.address or args.serial):
        raise UsageError(f"--workers {args.workers}: expected a count ≥ 1 of local workers "
                         f"(not with --address or --serial)")
    study = load_study(args.study)
    out = Path(args.out or Path("studies") / safe_name(study.name))
    if claim(out, study):
        print(f"resuming {out}", file=sys.stderr)
    done = finished(Journal(out).rows()) & {spec["run_id"] for spec in study.runs}
    progress = Progress(study.name, len(study.runs), len(done))
    starting["now"] = True
    try:
        client = None if args.serial else connect(args.address, args.workers)
    except ConnectionError as exc:
        raise UsageError(str(exc)) from None
    starting["now"] = False
    try:
        if starting["stopped"]:
            raise KeyboardInterrupt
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

def cmd_report(args: argparse.Namespace) -> int:
    from ..studies.report import ReportError, report  # noqa: PLC0415 - pyarrow here only

    try:
        report(args.study_dir, args.out, args.kpis, args.pareto)
    except ReportError as exc:
        raise UsageError(str(exc)) from None
    return 0
