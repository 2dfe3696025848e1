"""A golden case run on the direct transport (headless, unrecorded, deterministic) and each of its
KPIs judged against the golden value: pass, fail (a regression) or error (the run failed).

The runs are :func:`awd_plant.runner.direct.run_direct`, the numbers of ``awd run --transport
direct --json``; the KPIs are its summary with the energy ledger flattened to
``energy.<book>`` and without what is not the car's behaviour (the case's own names, the wall
clock, the bag path).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import run_direct

from ..calibration_layout import check_files
from .golden import GoldenCase, GoldenKpi, Value, is_number

# not KPIs: the run's inputs (the case names them) and the machine's (wall time, the bag)
NOT_KPIS = frozenset({"scenario", "layout", "ecu", "sensors", "wall_time", "real_time_factor",
                      "bag"})

PASS, FAIL, ERROR = "pass", "fail", "error"


@dataclass(frozen=True)
class Verdict:
    case: str
    golden: GoldenKpi
    value: object  # the run's (None after a run error)
    status: str  # PASS | FAIL | ERROR
    message: str = ""  # why it failed, one line naming the KPI, value, golden and tolerance
    time: float = 0.0  # s of wall time: the case's run, shared among its KPIs


@dataclass(frozen=True)
class CaseRun:
    case: GoldenCase
    kpis: dict[str, object]  # the run's KPIs (empty after an error)
    error: str | None  # the run's exception, one line
    wall: float  # s


def run_case(case: GoldenCase) -> CaseRun:
    """The case's run; an exception of the run is kept as its error (every KPI then an
    error), not raised, so one broken case does not hide the others' results."""
    start = time.perf_counter()
    calibration = str(case.calibration_path) if case.calibration_path is not None else None
    try:
        scenario = load_scenario(case.scenario)
        # a calibration made for another driveline is the case's error, as in `awd run`
        check_files(case.ecu, scenario, case.layout, calibration=calibration)
        kpis = run_direct(scenario, layout=case.layout, ecu=case.ecu,
                          duration=case.duration, commands=case.commands or None,
                          calibration=calibration)
    except Exception as exc:  # the run's failure is the check's result, reported per KPI
        return CaseRun(case, {}, f"{type(exc).__name__}: {' '.join(str(exc).split())}",
                       time.perf_counter() - start)
    return CaseRun(case, run_kpis(kpis), None, time.perf_counter() - start)


def run_kpis(summary: dict[str, object]) -> dict[str, object]:
    """The KPIs of a run summary: the nested energy ledger as ``energy.<book>`` entries."""
    out: dict[str, object] = {}
    for key, value in summary.items():
        if key in NOT_KPIS:
            continue
        if isinstance(value, dict):
            out.update({f"{key}.{k}": v for k, v in value.items()})
        else:
            out[key] = value
    return out


def judge(run: CaseRun) -> list[Verdict]:
    """Each golden KPI of the case against the run."""
    share = run.wall / max(len(run.case.kpis), 1)
    if run.error is not None:
        return [Verdict(run.case.name, kpi, None, ERROR,
                        f"{run.case.name} {kpi.name}: the run failed: {run.error}", share)
                for kpi in run.case.kpis]
    finite = run.kpis.get("finite", True)
    out = []
    for kpi in run.case.kpis:
        value = run.kpis[kpi.name]
        problem = compare(kpi, value)
        if problem is None and finite is False:
            problem = (f"the run went non-finite (stopped at sim time "
                       f"{run.kpis.get('sim_time')} s)")
        status = PASS if problem is None else FAIL
        message = "" if problem is None else f"{run.case.name} {kpi.name}: {problem}"
        out.append(Verdict(run.case.name, kpi, value, status, message, share))
    return out


def compare(kpi: GoldenKpi, value: object) -> str | None:
    """Why ``value`` fails ``kpi`` (naming the value, the golden value and the tolerance), or
    None when it passes."""
    golden = kpi.value
    if isinstance(value, float) and not math.isfinite(value):
        return f"value {value} is not finite (golden {show(golden)})"
    if kpi.numeric:
        if not is_number(value):
            return f"value {show(value)}, golden {show(golden)}: expected a number"
        difference = abs(float(value) - float(golden))  # type: ignore[arg-type]
        if difference <= kpi.allowed:
            return None
        return (f"value {show(value)}, golden {show(golden)}, tolerance {tolerance_text(kpi)}: "
                f"|difference| {difference:.6g} > {kpi.allowed:.6g}")
    if _same(golden, value):
        return None
    return f"value {show(value)}, golden {show(golden)}, tolerance exact"


def _same(golden: Value, value: object) -> bool:
    if isinstance(golden, tuple):
        return isinstance(value, list | tuple) and tuple(value) == golden
    if isinstance(golden, bool) or golden is None:
        return value is golden  # True is not 1, None is not 0
    return False


def show(value: object) -> str:
    if isinstance(value, list | tuple):
        return "[" + ", ".join(map(str, value)) + "]"
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    return f"{value:.10g}" if isinstance(value, float) else str(value)


def tolerance_text(kpi: GoldenKpi) -> str:
    """``±0.0001``, ``±1e-06·|golden|``, ``±0.0001 + 1e-06·|golden|``, or ``exact``."""
    parts = []
    if kpi.tolerance:
        parts.append(f"{kpi.tolerance:g}")
    if kpi.rel_tolerance:
        parts.append(f"{kpi.rel_tolerance:g}·|golden|")
    return "±" + " + ".join(parts) if parts else "exact"


def run_cases(cases: tuple[GoldenCase, ...],
              progress: Callable[[int, int, str], None] | None = None) -> list[CaseRun]:
    runs = []
    for i, case in enumerate(cases):
        if progress is not None:
            progress(i, len(cases), case.name)
        runs.append(run_case(case))
    return runs
