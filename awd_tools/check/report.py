"""The text report of ``awd check``: one row per KPI (case, kpi, value, golden, tolerance,
status), then one line per failure and the totals."""

from __future__ import annotations

from .verdict import FAIL, PASS, Verdict, show, tolerance_text

HEADINGS = ("case", "kpi", "value", "golden", "tolerance", "status")


def table(verdicts: list[Verdict]) -> str:
    rows = [HEADINGS] + [(v.case, v.golden.name, "-" if v.value is None and v.status != PASS
                          else show(v.value), show(v.golden.value), tolerance_text(v.golden),
                          v.status.upper()) for v in verdicts]
    widths = [max(len(row[i]) for row in rows) for i in range(len(HEADINGS))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip()
             for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def summary(verdicts: list[Verdict], cases: int, wall: float) -> str:
    """The failure lines, then ``N KPIs of C cases: P passed, F failed, E errors (T s)``."""
    failed = sum(v.status == FAIL for v in verdicts)
    passed = sum(v.status == PASS for v in verdicts)
    lines = [f"{v.status.upper()} {v.message}" for v in verdicts if v.status != PASS]
    lines.append(f"{len(verdicts)} KPIs of {cases} case{'' if cases == 1 else 's'}: {passed} "
                 f"passed, {failed} failed, "
                 f"{len(verdicts) - passed - failed} errors ({wall:.1f} s)")
    return "\n".join(lines)
