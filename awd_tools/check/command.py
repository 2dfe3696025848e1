"""``awd check GOLDEN.yaml``: run the golden cases, print the KPI table, write the JUnit report,
exit 0 when every KPI is within its tolerance and 1 on any regression or failed run; with
``update``, rewrite the golden values from the runs instead (tolerances and header kept).
A golden file or option that cannot be used raises a one-line ConfigError or OutputError (the
command line's exit 2) before anything runs."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import TextIO

from awd_plant.physics.yaml_io import ConfigError

from ..outputs import OutputError, check_directory
from .golden import (
    GoldenFile,
    Value,
    check_kpi_names,
    is_number,
    read_golden,
    with_values,
    write_golden,
)
from .junit import write_junit
from .report import summary, table
from .verdict import PASS, CaseRun, judge, run_cases, show


def check(path: str | Path, *, junit: str | Path | None = None, update: bool = False,
          only: list[str] | None = None, out: TextIO | None = None,
          err: TextIO | None = None) -> int:
    out = out or sys.stdout
    err = err or sys.stderr
    golden = read_golden(path)
    cases = _selected(golden, only)
    if junit is not None:
        _check_junit(Path(junit), golden.path)
    from awd_plant.physics.vehicle_kernel import FIRST_RUN_NOTE, kernels_cached  # noqa: PLC0415

    if not kernels_cached():
        print(FIRST_RUN_NOTE, file=err)
    start = time.perf_counter()

    def progress(i: int, n: int, name: str) -> None:
        if err.isatty():
            print(f"\rcheck {i + 1}/{n}: {name:<40}", end="", file=err, flush=True)

    runs = run_cases(cases, progress)
    if err.isatty():
        print(file=err)
    for run in runs:  # a misspelt KPI is the file's error, not a regression
        if run.error is None:
            check_kpi_names(golden, run.case, list(run.kpis))
    wall = time.perf_counter() - start
    verdicts = [v for run in runs for v in judge(run)]
    if update:
        return _update(golden, runs, out)
    print(table(verdicts), file=out)
    print(summary(verdicts, len(cases), wall), file=out)
    if junit is not None:
        write_junit(junit, str(path), verdicts, wall)
        print(f"junit: {junit}", file=out)
    return 0 if all(v.status == PASS for v in verdicts) else 1


def _selected(golden: GoldenFile, only: list[str] | None) -> tuple:
    if not only:
        return golden.cases
    names = [c.name for c in golden.cases]
    for name in only:
        if name not in names:
            raise ConfigError(str(golden.path), f"--only: unknown case {name!r}: expected one "
                                                f"of {', '.join(names)}")
    return tuple(c for c in golden.cases if c.name in only)


def _check_junit(junit: Path, golden: Path) -> None:
    if junit.is_dir():
        raise OutputError(f"--junit {junit}: a directory: expected a file name")
    if junit.exists() and junit.resolve() == golden.resolve():
        raise OutputError(f"--junit {junit}: the golden file itself: expected another file")
    check_directory(junit.parent, "--junit", junit)


def _update(golden: GoldenFile, runs: list[CaseRun], out: TextIO) -> int:
    """Rewrite the golden values from ``runs``; nothing written if a run failed or a value is
    not finite (exit 1)."""
    values: dict[tuple[str, str], Value] = {}
    problems = []
    for run in runs:
        if run.error is not None or run.kpis.get("finite") is False:
            problems.append(f"{run.case.name}: {run.error or 'the run went non-finite'}")
            continue
        for kpi in run.case.kpis:
            value = run.kpis[kpi.name]
            if isinstance(value, float) and not math.isfinite(value):
                problems.append(f"{run.case.name} {kpi.name}: value {value} is not finite")
            values[(run.case.name, kpi.name)] = tuple(value) if isinstance(value, list) \
                else value  # type: ignore[assignment]
    if problems:
        for line in problems:
            print(f"ERROR {line}", file=out)
        print(f"{golden.path}: not updated", file=out)
        return 1
    changed = 0
    for case in golden.cases:
        for kpi in case.kpis:
            new = values.get((case.name, kpi.name), kpi.value)
            both_numbers = is_number(new) and is_number(kpi.value)
            if new != kpi.value or (not both_numbers and type(new) is not type(kpi.value)):
                changed += 1
                print(f"{case.name} {kpi.name}: {show(kpi.value)} -> {show(new)}", file=out)
    if changed:
        write_golden(with_values(golden, values))
    print(f"{golden.path}: {changed} golden value(s) updated", file=out)
    return 0
