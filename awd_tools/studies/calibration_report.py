"""What ``awd calibrate`` leaves in its folder, made from the Optuna study at the end of every
invocation (each file written aside and moved into place, replacing the one the previous
invocation made from the same journal, as a sweep's table is):

* ``best_calibration.yaml``: the shipped calibration file with the best trial's values, as the
  trials ran it (run.write_calibration: its clutch-pack references made absolute, so that it
  loads from anywhere: ``awd run ... --calibration``);
* ``trials.parquet``: one row per trial — its values, state, objective, feasibility, the
  violation of each constraint, and each KPI of each case (``<case>:<kpi>``);
* ``history.png``: the objective per trial, infeasible and failed trials marked, the best
  feasible so far; ``importance.png``: Optuna's PED-ANOVA parameter importances (Watanabe et
  al. 2023: how much each parameter's distribution in the best 10 % of the trials differs from
  all trials'; fANOVA would need scikit-learn);
* ``report.md``: the objective, the best against the shipped calibration on the training and
  on the held-out cases (each KPI, and the difference absolute and in %), and the verdict.
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq

from .calibrate import Outcome, interrupted
from .calibration_file import CalibrationStudy, Case, own_constraints
from .objective import Evaluation, constraint_names, evaluate
from .results import table
from .run import write_calibration

BEST, TRIALS, HISTORY, IMPORTANCE, REPORT = ("best_calibration.yaml", "trials.parquet",
                                             "history.png", "importance.png", "report.md")


@dataclass
class Verdict:
    line: str  # "held-out: best beats shipped by X (Y %)" or "... does NOT beat ..."
    beats: bool
    shipped: Evaluation | None = None
    best: Evaluation | None = None


def _replace(path: Path, write: Callable[[Path], None]) -> Path:
    partial = path.with_name(path.name + ".partial")
    write(partial)
    partial.replace(path)
    return path


def _change(best: float, shipped: float) -> str:
    """``-1.23 (-4.5 %)``: best − shipped, and as a share of |shipped|."""
    diff = best - shipped
    pct = f" ({100.0 * diff / abs(shipped):+.2f} %)" if shipped else ""
    return f"{diff:+.4g}{pct}"


def verdict(cal: CalibrationStudy, outcome: Outcome) -> Verdict:
    """The held-out objective of the best against the shipped calibration's (the case
    weights and the objective of the training; the best must also be feasible there)."""
    if outcome.best is None:
        return Verdict("held-out: no feasible trial, nothing to check", False)
    weights = {c.name: c.weight for c in cal.held_out}
    own = own_constraints(cal.held_out)
    shipped = evaluate(cal.objective, outcome.held_out["shipped"], weights, own)
    best = evaluate(cal.objective, outcome.held_out["best"], weights, own)
    if shipped.value is None or best.value is None:
        why = best.reason or shipped.reason
        return Verdict(f"held-out: best does NOT beat shipped (objective undefined: {why})",
                       False, shipped, best)
    if best.feasible and best.value < shipped.value:
        gain = shipped.value - best.value
        pct = f" ({100.0 * gain / abs(shipped.value):.2f} %)" if shipped.value else ""
        return Verdict(f"held-out: best beats shipped by {gain:.4g}{pct} (objective "
                       f"{best.value:.4g} vs {shipped.value:.4g})", True, shipped, best)
    why = "infeasible there" if not best.feasible else \
        f"objective {best.value:.4g} vs {shipped.value:.4g}"
    return Verdict(f"held-out: best does NOT beat shipped ({why})", False, shipped, best)


def trial_rows(cal: CalibrationStudy, study: Any) -> list[dict[str, Any]]:
    names = constraint_names(cal.objective, cal.own_constraints)
    rows = []
    cut = interrupted(study)
    for t in study.get_trials(deepcopy=False):
        a = t.user_attrs
        row: dict[str, Any] = {"run_id": f"trial-{t.number}", "index": t.number,
                               **{p.path: t.params.get(p.path) for p in cal.parameters},
                               "status": t.state.name.lower(),
                               "error": a.get("reason") or ("interrupted" if
                                                            t.number in cut else None),
                               "objective": t.value, "feasible": bool(a.get("feasible")),
                               "baseline": bool(a.get("baseline"))}
        for name, v in zip(names, a.get("violations", []), strict=False):
            row[f"violation[{name}]"] = v
        for case, kpis in a.get("kpis", {}).items():
            row[f"{case}:objective"] = a.get("per_case", {}).get(case)
            for k, v in kpis.items():
                if k not in ("status", "error"):
                    row[f"{case}:{k}"] = v
        rows.append(row)
    return rows


def _plots(cal: CalibrationStudy, study: Any, out: Path) -> dict[str, float] | str:
    """history.png and importance.png; the importances, or why there are none."""
    import matplotlib  # noqa: PLC0415 - matplotlib only when reporting

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415
    import optuna  # noqa: PLC0415
    from optuna.trial import TrialState  # noqa: PLC0415

    trials = [t for t in study.get_trials(deepcopy=False) if t.state == TrialState.COMPLETE]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ok = [t for t in trials if t.user_attrs.get("feasible")]
    bad = [t for t in trials if not t.user_attrs.get("feasible")]
    ax.plot([t.number for t in ok], [t.value for t in ok], "o", color="tab:blue",
            label="feasible")
    ax.plot([t.number for t in bad], [t.value for t in bad], "x", color="tab:red",
            label="infeasible (never the best)")
    best, xs, ys = math.inf, [], []
    for t in sorted(ok, key=lambda t: t.number):
        best = min(best, t.value)
        xs.append(t.number)
        ys.append(best)
    if xs:
        ax.step(xs, ys, where="post", color="black", label="best feasible so far")
    for t in ok:
        if t.user_attrs.get("baseline"):
            ax.axhline(t.value, color="grey", ls=":", label="shipped calibration")
    cut = interrupted(study)
    failed = [t.number for t in study.get_trials(deepcopy=False)
              if t.state == TrialState.FAIL and t.number not in cut]
    for n in failed:
        ax.axvline(n, color="tab:red", alpha=0.2)
    ax.set(xlabel="trial", ylabel="objective (minimised)", title=f"{cal.name}: history")
    ax.legend(fontsize=8)
    fig.tight_layout()
    _replace(out / HISTORY, lambda p: fig.savefig(p, format="png", dpi=100))
    plt.close(fig)
    if len(trials) < 2:
        return f"{len(trials)} complete trial(s): the importances need at least 2"
    try:
        importance = optuna.importance.get_param_importances(
            study, evaluator=optuna.importance.PedAnovaImportanceEvaluator())
    except (ValueError, RuntimeError) as exc:
        return f"no importances: {' '.join(str(exc).split())}"
    fig, ax = plt.subplots(figsize=(7, 0.5 * len(importance) + 1.5))
    names = list(importance)[::-1]
    ax.barh(names, [importance[n] for n in names], color="tab:blue")
    ax.set(xlabel="importance (PED-ANOVA, normalised)",
           title=f"{cal.name}: parameter importance")
    fig.tight_layout()
    _replace(out / IMPORTANCE, lambda p: fig.savefig(p, format="png", dpi=100))
    plt.close(fig)
    return dict(importance)


def _best_file(cal: CalibrationStudy, best: Any, out: Path) -> Path:
    values = {p.inner: best.params[p.path] for p in cal.parameters}
    with tempfile.TemporaryDirectory(prefix="awd-calibrate-") as folder:
        text = Path(write_calibration(cal.calibration, values, Path(folder) / BEST)
                    ).read_text("utf-8")
    shown = ", ".join(f"{p.inner} = {best.params[p.path]:.6g} (shipped {p.shipped:g})"
                      for p in cal.parameters)
    header = (f"# awd calibrate {cal.name} (study {cal.file}): {cal.calibration} with the "
              f"best trial's\n# values (trial {best.number}, objective {best.value:.6g}): "
              f"{shown}.\n# Its clutch-pack references are absolute paths of this "
              f"checkout.\n")
    return _replace(out / BEST, lambda p: p.write_text(header + text, encoding="utf-8"))


def _number(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if value == "":  # a list KPI with no entry (ecu_fault_codes: none)
        return "none"
    return "—" if value is None else str(value)


def _comparison(cal: CalibrationStudy, cases: tuple[Case, ...],
                shipped: Mapping[str, Mapping[str, Any]], best: Mapping[str, Mapping[str, Any]],
                per_case: tuple[Mapping, Mapping]) -> list[str]:
    """A markdown table: per case (the study's order), each KPI and the case's objective,
    shipped vs best."""
    lines = ["| case | KPI | shipped | best | best − shipped |", "|---|---|---|---|---|"]
    for entry in cases:
        case = entry.name
        for kpi in dict.fromkeys((*cal.objective.kpis, *(c.kpi for c in entry.constraints),
                                  "objective")):
            a = per_case[0].get(case) if kpi == "objective" else shipped[case].get(kpi)
            b = per_case[1].get(case) if kpi == "objective" else best[case].get(kpi)
            both = all(isinstance(x, int | float) and not isinstance(x, bool) for x in (a, b))
            lines.append(f"| {case} | {kpi} | {_number(a)} | {_number(b)} | "
                         f"{_change(b, a) if both else '—'} |")
    return lines


def _markdown(cal: CalibrationStudy, outcome: Outcome, v: Verdict,
              importance: dict[str, float] | str) -> str:
    o, best, base = cal.objective, outcome.best, outcome.baseline
    cut = interrupted(outcome.study)
    finished = [t for t in outcome.study.get_trials(deepcopy=False) if t.number not in cut]
    lines = [f"# Calibration: {cal.name}", "", cal.description, "",
             f"Study file `{cal.file}`, shipped calibration `{cal.calibration}`.", "",
             "## Objective (minimised)", "",
             f"J = Σ_case w_case · ({o.text()})", "",
             "Constraints (every case): " + (", ".join(c.text() for c in o.constraints)
                                            or "none") + "; a failed run makes its trial "
             "failed.", "",
             *([("Constraints of one case: " + ", ".join(
                 f"{c.name}: {k.text()}" for c in (*cal.cases, *cal.held_out)
                 for k in c.constraints)), ""]
               if any(c.constraints for c in (*cal.cases, *cal.held_out)) else []),
             "Training cases: " + ", ".join(f"{c.name} (w {c.weight:g})" for c in cal.cases),
             "", "Held-out cases (never optimised on): "
             + ", ".join(f"{c.name} (w {c.weight:g})" for c in cal.held_out), "",
             "Parameters: " + ", ".join(
                 f"{p.path} ∈ [{p.low:g}, {p.high:g}]{' log' if p.log else ''} (shipped "
                 f"{p.shipped:g})" for p in cal.parameters), "",
             f"Trials: {len(finished)} (seed {cal.seed}; {outcome.ran} run now, with the "
             f"held-out check, in {outcome.wall:.1f} s), "
             f"{sum(1 for t in finished if t.user_attrs.get('feasible'))} feasible.", "",
             "## Result", "", f"**{v.line}**", ""]
    if best is None or base is None:
        lines.append("No feasible trial (or no baseline): nothing to compare.")
        return "\n".join(lines) + "\n"
    values = ", ".join(f"{p.path} = {best.params[p.path]:.6g}" for p in cal.parameters)
    lines += [f"Best: trial {best.number} ({values}), J = {best.value:.6g}; shipped (trial "
              f"{base.number}): J = {_number(base.value)}"
              + (f", best − shipped = {_change(best.value, base.value)}"
                 if base.value is not None else "") + ".", "",
              "### Training cases", ""]
    lines += _comparison(cal, cal.cases, base.user_attrs["kpis"], best.user_attrs["kpis"],
                         (base.user_attrs["per_case"], best.user_attrs["per_case"]))
    lines += ["", "### Held-out cases", ""]
    if v.shipped is not None and v.best is not None:
        lines += _comparison(cal, cal.held_out, outcome.held_out["shipped"],
                             outcome.held_out["best"],
                             (v.shipped.per_case, v.best.per_case))
        lines += ["", f"Held-out J: shipped {_number(v.shipped.value)}, best "
                      f"{_number(v.best.value)}; best feasible there: {v.best.feasible}."]
    lines += ["", "## Parameter importance", ""]
    if isinstance(importance, str):
        lines.append(importance)
    else:
        lines += ["| parameter | importance |", "|---|---|"]
        lines += [f"| {k} | {val:.3f} |" for k, val in importance.items()]
    lines += ["", f"Files: `{BEST}`, `{TRIALS}`, `{HISTORY}`"
              + (f", `{IMPORTANCE}`" if not isinstance(importance, str) else "")
              + ", the Optuna journal `optuna.journal`."]
    return "\n".join(lines) + "\n"


def write_outputs(cal: CalibrationStudy, outcome: Outcome, out: str | Path) -> Verdict:
    """Every file of the module docstring into ``out``; the verdict."""
    out = Path(out)
    v = verdict(cal, outcome)
    rows = trial_rows(cal, outcome.study)
    _replace(out / TRIALS, lambda p: pq.write_table(
        table(rows, [p.path for p in cal.parameters]), p))
    importance = _plots(cal, outcome.study, out)
    if outcome.best is not None:
        _best_file(cal, outcome.best, out)
    text = _markdown(cal, outcome, v, importance)
    _replace(out / REPORT, lambda p: p.write_text(text, encoding="utf-8"))
    return v
