"""The ``awd calibrate`` command: a calibration study's trials (awd_tools.studies.calibrate),
its report and verdict."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from ..outputs import safe_name
from .options import UsageError
from .studies import Interrupts, add_cluster_options, check_workers, cluster


def register(sub: Any) -> None:
    """Add ``awd calibrate`` to the ``awd`` subparsers ``sub``."""
    p = sub.add_parser(
        "calibrate", help="optimise calibration fields against an objective (Optuna trials "
                          "on Dask), checked on held-out cases",
        description="Read CALIBRATION_STUDY.yaml (config/studies/*_calibration.yaml: the "
                    "calibration fields and their ranges, the training and held-out cases, "
                    "the weighted KPIs to minimise and the constraints), run Optuna's TPE "
                    "trials (trial 0: the shipped calibration), each one headless run per "
                    "training case on a local Dask cluster of one worker per core or on the "
                    "cluster at --address, then run the shipped and the best calibration on "
                    "the held-out cases. Writes OUT/best_calibration.yaml, trials.parquet, "
                    "history.png, importance.png and report.md, and prints the verdict. Run "
                    "the same command again to resume (finished trials are kept; a larger "
                    "--trials adds trials).")
    p.add_argument("study", metavar="CALIBRATION_STUDY", help="a calibration study file "
                                                              "(.yaml)")
    p.add_argument("--out", metavar="DIR",
                   help="the calibration's folder: new, or holding this calibration to "
                        "resume it (default studies/<name>)")
    p.add_argument("--trials", type=int, metavar="N",
                   help="the trials to finish (default the study's 'trials')")
    add_cluster_options(p, " (reproducible: the same seed gives the same trials)")
    p.set_defaults(func=cmd_calibrate)


def cmd_calibrate(args: argparse.Namespace) -> int:
    # optuna, dask and numba load here only: the other commands start without them
    from ..studies.calibrate import Progress, calibrate, claim  # noqa: PLC0415
    from ..studies.calibration_file import load_calibration_study  # noqa: PLC0415
    from ..studies.calibration_report import write_outputs  # noqa: PLC0415
    from ..studies.engine import close  # noqa: PLC0415

    interrupts = Interrupts()
    check_workers(args)
    if args.trials is not None and args.trials < 1:
        raise UsageError(f"--trials {args.trials}: expected a count ≥ 1")
    cal = load_calibration_study(args.study)
    out = Path(args.out or Path("studies") / safe_name(cal.name))
    if claim(out, cal):
        print(f"resuming {out}", file=sys.stderr)
    client = cluster(args, interrupts)
    try:
        interrupts.raise_held()
        parallel = cal.parallel or (1 if client is None else
                                    max(1, len(client.scheduler_info()["workers"])))
        outcome = calibrate(cal, out, client, trials=args.trials, parallel=parallel,
                            progress=lambda total, done: Progress(cal.name, total, done))
    except KeyboardInterrupt:
        print(f"\ninterrupted: the finished trials are kept in {out}; the same command "
              f"resumes", file=sys.stderr)
        return 130
    finally:
        if client is not None:
            close(client)
    if outcome.cut:
        print(f"resumed {out}: {cut_short(outcome.cut)} running when the calibration stopped "
              f"(cut short): marked failed, asked for again")
    verdict = write_outputs(cal, outcome, out)
    print(f"report: {out / 'report.md'}")
    print(verdict.line)
    return 0


def cut_short(numbers: list[int]) -> str:
    """'trial 3 was' or 'trials 3, 4 were'."""
    if len(numbers) == 1:
        return f"trial {numbers[0]} was"
    return f"trials {', '.join(map(str, numbers))} were"
