"""A calibration's objective and constraints: the cost of a set of run rows, and whether it is
allowed.

The objective is minimised; over the cases (each with its weight w_c) and the objective's KPIs
(each with its weight w_k):

    J = Σ_c w_c · Σ_k w_k · x_{c,k}

with x_{c,k} the case's KPI value (a run row, run.py) — or, where the run gives none (a launch
that never reaches 100 km/h: ``time_0_100_kmh_s`` is None), the KPI's stated ``missing`` value.
A KPI without a stated ``missing`` value that a run leaves out makes J undefined (the trial
fails, its reason said), never silently 0.

A constraint holds in every case; its violation (> 0: violated, ≤ 0: met, as Optuna's
``constraints_func`` takes it) is the largest over the cases:

* ``none`` (a list KPI such as ``ecu_fault_codes``): the number of entries;
* ``{max: X}``: value − X; ``{min: X}``: X − value;
* a KPI the run leaves out: 1 (violated: a bound on a figure that is not there is not met).

A case may add its own constraints, which hold in that case alone (a guard case: ``tight_turn``
with ``clutch_slip_energy_kJ: {max: 1.5}`` and weight 0 keeps a launch calibration from winding
the coupling up in turns without scoring the turn); their violations follow the study's, case
by case, named ``<case>: <constraint>``.

A failed run (its row's ``status: failed``) adds the violation ``run_failed`` = 1 and no value:
its trial is infeasible.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Term:
    kpi: str
    weight: float
    missing: float | None = None  # the value a run without this KPI counts


@dataclass(frozen=True)
class Constraint:
    kpi: str
    kind: str  # none | max | min
    bound: float = 0.0

    def violation(self, value: Any) -> float:
        """> 0 violated, ≤ 0 met (module docstring)."""
        if self.kind == "none":
            if value is None or value == "":
                return 0.0
            items = value.split(",") if isinstance(value, str) else list(value)
            return float(len([i for i in items if str(i).strip()]))
        if not _is_number(value):
            return 1.0
        return float(value) - self.bound if self.kind == "max" else self.bound - float(value)

    def text(self) -> str:
        if self.kind == "none":
            return f"{self.kpi}: none"
        return f"{self.kpi} {'≤' if self.kind == 'max' else '≥'} {self.bound:g}"


@dataclass(frozen=True)
class Objective:
    terms: tuple[Term, ...]
    constraints: tuple[Constraint, ...] = ()

    @property
    def kpis(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys([t.kpi for t in self.terms]
                                   + [c.kpi for c in self.constraints]))

    def text(self) -> str:
        """J as a formula: ``1·time_0_100_kmh_s (missing: 30) + 0.1·clutch_slip_energy_kJ``."""
        parts = [f"{t.weight:g}·{t.kpi}" + (f" (missing: {t.missing:g})"
                                            if t.missing is not None else "")
                 for t in self.terms]
        return " + ".join(parts)


@dataclass
class Evaluation:
    """The objective of one set of cases: J (None when undefined), the violations (one per
    constraint, then ``run_failed``), and why J is undefined."""

    value: float | None
    violations: list[float]
    reason: str | None = None
    per_case: dict[str, float | None] = field(default_factory=dict)  # Σ_k w_k·x_{c,k}

    @property
    def feasible(self) -> bool:
        return self.value is not None and all(v <= 0.0 for v in self.violations)


def _is_number(value: Any) -> bool:
    return (isinstance(value, int | float) and not isinstance(value, bool)
            and math.isfinite(value))


def case_value(objective: Objective, row: Mapping[str, Any]) -> tuple[float | None, str | None]:
    """Σ_k w_k·x_k of one run row, or (None, why) when a KPI is missing without a stated
    ``missing`` value or the run failed."""
    if row.get("status") != "ok":
        return None, f"the run failed: {row.get('error')}"
    total = 0.0
    for term in objective.terms:
        value = row.get(term.kpi)
        if not _is_number(value):
            if term.missing is None:
                return None, f"{term.kpi} missing and the objective states no 'missing' value"
            value = term.missing
        total += term.weight * float(value)
    return total, None


CaseConstraints = Mapping[str, Sequence[Constraint]]  # {case: its own constraints}, in order


def evaluate(objective: Objective, rows: Mapping[str, Mapping[str, Any]],
             weights: Mapping[str, float], own: CaseConstraints | None = None) -> Evaluation:
    """The objective of the rows ``{case: row}`` with the case weights ``{case: w_c}`` and
    the cases' own constraints ``own`` (:func:`constraint_names` gives the violations'
    order)."""
    violations = [max(c.violation(row.get(c.kpi)) if row.get("status") == "ok" else 0.0
                      for row in rows.values()) if rows else 0.0
                  for c in objective.constraints]
    for case, constraints in (own or {}).items():
        row = rows.get(case, {})
        violations += [c.violation(row.get(c.kpi)) if row.get("status") == "ok" else 0.0
                       for c in constraints]
    failed = [case for case, row in rows.items() if row.get("status") != "ok"]
    violations.append(1.0 if failed else 0.0)
    per_case: dict[str, float | None] = {}
    reason = None
    total: float | None = 0.0
    for case, row in rows.items():
        value, why = case_value(objective, row)
        per_case[case] = value
        if value is None:
            reason = reason or f"{case}: {why}"
            total = None
        elif total is not None:
            total += weights[case] * value
    return Evaluation(total, violations, reason, per_case)


def constraint_names(objective: Objective, own: CaseConstraints | None = None
                     ) -> Sequence[str]:
    """The names of the violations :func:`evaluate` gives, in its order."""
    return ([c.text() for c in objective.constraints]
            + [f"{case}: {c.text()}" for case, cs in (own or {}).items() for c in cs]
            + ["run_failed"])
