"""``awd calibrate``: Optuna's trials, each a set of headless runs on Dask, told back as they
finish; then the best calibration checked on the held-out cases.

Ask and tell (Optuna's interface for an external executor): ``parallel`` trials are asked for
at a time, each trial's runs (one per training case, run.run_one) submitted to the Dask client
(Dask does the scheduling, the retries and the transport: ``submit(..., retries=)`` and
``as_completed``), and a trial is told as soon as its last run is back, the next one asked for
at once. The sampler is TPE (Watanabe 2023) with ``constant_liar`` when trials are in flight
together (so it does not ask twice for the same point); each trial is told with its constraint
violations (``Trial.set_constraint``, Optuna 5's successor of ``constraints_func``; one per
constraint, objective.py), so an infeasible trial is known to the sampler as such (it is put
among the worst), and it is never the best. Trial 0 is the shipped calibration (enqueued).

The Optuna study lives in the output folder (``optuna.journal``, Optuna's JournalStorage on a
file): a calibration stopped at any point (Ctrl-C, or kill -9 while runs were out or while
Optuna's ask drew a trial's parameters one by one) resumes with the same command — finished
trials are kept, a trial cut short (left RUNNING in the journal: :func:`fail_cut_trials`) is
marked failed, listed in the study's user attribute ``interrupted`` (:func:`interrupted`) and
asked for again with the values it had, and the sampler is seeded from the seed and the
trials held (a resumed calibration is reproducible for the same interruption, not identical
to an uninterrupted one). The folder is claimed for its study (``calibration.json``) as a
sweep's is: another study's folder, or one that holds something else, is refused.

With ``serial`` (no Dask) and a fixed seed the sequence of trials is reproducible; on a
cluster the order in which trials finish, and so what the sampler has seen when it asks, is
the machines'.
"""

from __future__ import annotations

import hashlib
import math
import sys
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from .calibration_file import CalibrationError, CalibrationStudy, Parameter
from .engine import claim_folder
from .objective import Evaluation, constraint_names, evaluate
from .results import NOT_KPIS
from .run import failed_row, run_one

CLAIM, JOURNAL = "calibration.json", "optuna.journal"
STUDY_NAME = "calibration"


@dataclass
class Pending:
    """A trial asked for, its runs out."""

    trial: Any  # optuna.Trial
    values: dict[str, float]
    specs: list[dict[str, Any]]
    rows: dict[str, dict[str, Any]] = field(default_factory=dict)


@dataclass
class Outcome:
    study: Any  # optuna.Study
    ran: int  # trials made now
    wall: float  # s
    best: Any | None  # the best feasible FrozenTrial, None if none
    baseline: Any | None  # trial 0, the shipped calibration
    cut: list[int] = field(default_factory=list)  # trials found cut short now, marked failed
    held_out: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)  # which→case→row


def claim(out: str | Path, study: CalibrationStudy) -> bool:
    """Claim ``out`` for ``study``; True when it already holds it (a resume). OutputError for
    a folder that holds another calibration, or anything else."""
    return claim_folder(Path(out), CLAIM, "calibration", study.name, study.digest,
                        Path(study.file), "calibration_study.yaml",
                        parameters=[p.path for p in study.parameters])


def open_study(out: Path, cal: CalibrationStudy, parallel: int) -> Any:
    """The Optuna study of ``out`` (new: trial 0 the shipped calibration, enqueued), its
    sampler seeded for the trials it holds (:func:`sampler_seed`)."""
    import optuna  # noqa: PLC0415 - awd calibrate only
    from optuna.storages import JournalStorage  # noqa: PLC0415
    from optuna.storages.journal import JournalFileBackend  # noqa: PLC0415

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = JournalStorage(JournalFileBackend(str(out / JOURNAL)))
    held = len(optuna.create_study(study_name=STUDY_NAME, storage=storage,
                                   direction="minimize", load_if_exists=True).trials)
    sampler = optuna.samplers.TPESampler(seed=sampler_seed(cal.seed, held),
                                         constant_liar=parallel > 1)
    study = optuna.load_study(study_name=STUDY_NAME, storage=storage, sampler=sampler)
    if not study.trials:
        study.enqueue_trial(_typed(cal.parameters, cal.shipped), user_attrs={"baseline": True})
    return study


RETRY_OF = "retry_of"  # an enqueued trial's user attribute: the cut trial it asks for again


def fail_cut_trials(study: Any) -> list[int]:
    """Fail the trials cut short and ask for them again; their numbers (none: []).

    A trial still RUNNING when a calibration starts was left so by a process that stopped
    without telling it: Ctrl-C, or kill -9 while its runs were out, while its constraints and
    KPIs were being recorded, or while Optuna's ask drew its parameters one by one (a trial
    with some parameters only). Each is told FAIL (so never complete, never the best, never
    counted among the finished trials: :func:`finished_trials`), added to ``interrupted``, and
    enqueued again with the values it had: the fixed ones it was enqueued with (the shipped
    calibration's, for the baseline) and those drawn before the stop; the sampler draws the
    rest. Safe to stop at any point itself: ``interrupted`` is written first, the retry is
    enqueued once (``retry_of``), the FAIL last, so a stop in between is finished next time."""
    from optuna.trial import TrialState  # noqa: PLC0415

    cut = study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
    if not cut:
        return []
    numbers = [t.number for t in cut]
    study.set_user_attr(INTERRUPTED, sorted(interrupted(study) | set(numbers)))
    asked_again = {t.user_attrs.get(RETRY_OF) for t in study.get_trials(deepcopy=False)}
    for frozen in cut:
        if frozen.number not in asked_again:
            # an enqueued trial holds its values as fixed params until each is suggested
            values = {**frozen.system_attrs.get("fixed_params", {}), **frozen.params}
            study.enqueue_trial(values, user_attrs={
                RETRY_OF: frozen.number,
                **{k: v for k, v in frozen.user_attrs.items() if k == "baseline"}})
        study.tell(frozen.number, state=TrialState.FAIL)
    return numbers


def sampler_seed(seed: int, held: int) -> int:
    """The sampler's seed for a study that holds ``held`` trials: the study's own when new; on
    a resume one drawn from both (a sampler seeded afresh with the study's seed would draw its
    first random trials again)."""
    if held == 0:
        return seed
    return int(hashlib.sha256(f"{seed}:{held}".encode()).hexdigest()[:8], 16)


def _typed(parameters: tuple[Parameter, ...], values: dict[str, float]) -> dict[str, Any]:
    return {p.path: round(values[p.path]) if p.integer else values[p.path]
            for p in parameters}


INTERRUPTED = "interrupted"  # the study's user attribute: the numbers of the trials cut short


def interrupted(study: Any) -> set[int]:
    """The numbers of the trials cut short (by Ctrl-C or a kill), asked for again since."""
    return set(study.user_attrs.get(INTERRUPTED, ()))


def finished_trials(study: Any) -> list[Any]:
    """The trials that count: complete, or failed by their runs (not cut short)."""
    from optuna.trial import TrialState  # noqa: PLC0415

    cut = interrupted(study)
    return [t for t in study.get_trials(deepcopy=False)
            if t.state == TrialState.COMPLETE
            or (t.state == TrialState.FAIL and t.number not in cut)]


def best_trial(study: Any) -> Any | None:
    """The feasible complete trial of the lowest objective (the earliest of equals), or None."""
    from optuna.trial import TrialState  # noqa: PLC0415

    feasible = [t for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
                if t.user_attrs.get("feasible")]
    return min(feasible, key=lambda t: (t.value, t.number)) if feasible else None


def baseline_trial(study: Any) -> Any | None:
    for t in finished_trials(study):
        if t.user_attrs.get("baseline"):
            return t
    return None


def _suggest(trial: Any, p: Parameter) -> float:
    if p.integer:
        return float(trial.suggest_int(p.path, int(p.low), int(p.high), log=p.log))
    return float(trial.suggest_float(p.path, p.low, p.high, log=p.log))


def record(trial: Any, ev: Evaluation, rows: dict[str, dict[str, Any]], names: list[str],
           kpis: tuple[str, ...]) -> None:
    """What the trial is told with: its constraint violations (the sampler's), and in its user
    attributes the same, its feasibility and its KPIs per case (the report's)."""
    for name, value in zip(names, ev.violations, strict=True):
        trial.set_constraint(name, value)
    trial.set_user_attr("violations", ev.violations)
    trial.set_user_attr("feasible", ev.feasible)
    trial.set_user_attr("per_case", ev.per_case)
    trial.set_user_attr("kpis", {case: {k: row.get(k) for k in ("status", "error", *kpis)}
                                 for case, row in rows.items()})
    if ev.reason:
        trial.set_user_attr("reason", ev.reason)


class Progress:
    """One line per finished trial (redrawn on a terminal): done/total, this trial's
    objective, the best so far, ETA."""

    def __init__(self, name: str, total: int, done: int, stream: IO[str] | None = None) -> None:
        self.name, self.total, self.done, self.before = name, total, done, done
        self.stream = stream or sys.stderr
        self.start = time.monotonic()
        self.live = self.stream.isatty()

    def update(self, number: int, ev: Evaluation, best: Any | None) -> None:
        self.done += 1
        made = self.done - self.before
        eta = (time.monotonic() - self.start) / made * (self.total - self.done)
        value = "failed" if ev.value is None else f"{ev.value:.4g}"
        if ev.value is not None and not ev.feasible:
            value += " infeasible"
        shown = f"best {best.value:.4g} (trial {best.number})" if best else "no feasible yet"
        left = f"{eta:.0f} s" if math.isfinite(eta) else "?"
        line = (f"{self.name}: {self.done}/{self.total} trials, trial {number} {value}, "
                f"{shown}, ETA {left}")
        self.stream.write(f"\r{line}  " if self.live else f"{line}\n")
        self.stream.flush()

    def finish(self) -> None:
        if self.live:
            self.stream.write("\n")


def _row_of(future: Any, spec: dict[str, Any]) -> dict[str, Any]:
    """A finished future's row; the engine's giving up on it (its workers kept dying) is a
    failed row all the same."""
    if future.status == "finished":
        return future.result()
    exc = future.exception()
    return failed_row(spec, f"{type(exc).__name__}: {' '.join(str(exc).split())}")


def run_all(specs: list[dict[str, Any]], client: Any, retries: int) -> list[dict[str, Any]]:
    """The rows of ``specs`` in their order: on ``client``'s cluster, else in this process."""
    if client is None:
        return [run_one(spec) for spec in specs]
    from dask.distributed import wait  # noqa: PLC0415

    futures = [client.submit(run_one, spec, key=f"awd-cal-{uuid.uuid4().hex}", retries=retries,
                             pure=False) for spec in specs]
    try:
        wait(futures)
        return [_row_of(f, s) for f, s in zip(futures, specs, strict=True)]
    finally:
        client.cancel([f for f in futures if not f.done()])


def optimise(cal: CalibrationStudy, study: Any, client: Any, trials: int, parallel: int,
             progress: Progress | None = None) -> int:
    """Run trials until ``trials`` have finished; returns how many ran now."""
    from optuna.trial import TrialState  # noqa: PLC0415

    remaining = trials - len(finished_trials(study))
    kpis = cal.kpis
    names = list(constraint_names(cal.objective, cal.own_constraints))

    def launch() -> Pending:
        trial = study.ask()
        values = {p.path: _suggest(trial, p) for p in cal.parameters}
        specs = [cal.spec(case, values, trial.number, f"trial{trial.number}")
                 for case in cal.cases]
        return Pending(trial, values, specs)

    def finish(p: Pending) -> None:
        ev = evaluate(cal.objective, p.rows, cal.weights, cal.own_constraints)
        record(p.trial, ev, p.rows, names, kpis)
        if ev.value is None:
            study.tell(p.trial, state=TrialState.FAIL)
        else:
            study.tell(p.trial, ev.value)
        if progress is not None:
            progress.update(p.trial.number, ev, best_trial(study))

    ran = 0
    if client is None:
        while ran < remaining:
            batch = [launch() for _ in range(min(parallel, remaining - ran))]
            for p in batch:
                for spec in p.specs:
                    p.rows[spec["varied"]["case"]] = run_one(spec)
                finish(p)
                ran += 1
        return ran
    from dask.distributed import as_completed  # noqa: PLC0415

    queue = as_completed()
    owner: dict[str, tuple[Pending, dict[str, Any]]] = {}
    futures: list[Any] = []
    launched = 0

    def submit() -> None:
        nonlocal launched
        p = launch()
        launched += 1
        for spec in p.specs:
            future = client.submit(run_one, spec, key=f"awd-cal-{uuid.uuid4().hex}",
                                   retries=cal.retries, pure=False)
            owner[future.key] = (p, spec)
            futures.append(future)
            queue.add(future)

    try:
        while launched < min(parallel, remaining):
            submit()
        for future in queue:
            p, spec = owner.pop(future.key)
            p.rows[spec["varied"]["case"]] = _row_of(future, spec)
            future.release()
            if len(p.rows) == len(p.specs):
                finish(p)
                ran += 1
                if launched < remaining:
                    submit()
    finally:
        client.cancel([f for f in futures if not f.done()])
        futures.clear()  # released now, not when this frame goes (engine.close waits for it)
        owner.clear()
    return ran


def held_out_check(cal: CalibrationStudy, best: Any, client: Any
                   ) -> dict[str, dict[str, dict[str, Any]]]:
    """The shipped and the best calibration on every held-out case: {which: {case: row}}."""
    which = {"shipped": cal.shipped, "best": {p.path: float(best.params[p.path])
                                              for p in cal.parameters}}
    specs = [cal.spec(case, values, -1, f"heldout-{name}")
             for name, values in which.items() for case in cal.held_out]
    rows = run_all(specs, client, cal.retries)
    out: dict[str, dict[str, dict[str, Any]]] = {name: {} for name in which}
    for spec, row in zip(specs, rows, strict=True):
        out[spec["run_id"].split("-", 2)[1]][spec["varied"]["case"]] = row
    return out


def check_kpis(cal: CalibrationStudy) -> None:
    """The objective's and the constraints' KPIs are the run's (a one-frame run of the first
    case says which it gives: one source of truth, the row itself)."""
    spec = cal.spec(cal.cases[0], cal.shipped, -1, "probe")
    spec["duration"] = 0.01  # one control period: the row's columns, not its values
    row = run_one(spec)
    if row.get("status") != "ok":
        raise CalibrationError(cal.file, f"the first case does not run: {row.get('error')}",
                               "scenarios[0]")
    not_kpis = {*NOT_KPIS, "case", *cal.shipped}
    known = sorted(k for k in row if k not in not_kpis)
    own = [(f"{section}[{i}].constraints", case.constraints)
           for section, cases in (("scenarios", cal.cases), ("held_out", cal.held_out))
           for i, case in enumerate(cases)]
    for section, wanted in (("objective", [(t.kpi, "number") for t in cal.objective.terms]),
                            *((where, [(c.kpi, c.kind) for c in constraints]) for where,
                              constraints in (("constraints", cal.objective.constraints),
                                              *own))):
        for kpi, kind in wanted:
            if kpi not in row or kpi in not_kpis:
                raise CalibrationError(cal.file, f"unknown KPI: expected one of "
                                                 f"{', '.join(known)}", section, kpi)
            problem = _kind_problem(kind, row[kpi])
            if problem:
                raise CalibrationError(cal.file, problem, section, kpi)


def _kind_problem(kind: str, value: Any) -> str | None:
    """Why a KPI of the probe row's ``value`` cannot be scored as ``kind`` (number: an
    objective term, max or min: a bound; none: a list such as the fault codes), or None. A
    number may be None in a one-frame run (a time not reached yet)."""
    listed = isinstance(value, str)  # a list KPI, comma-joined in the row (run.flatten)
    number = value is None or (isinstance(value, int | float) and not isinstance(value, bool))
    if kind == "none" and not listed:
        return "'none' bounds a list KPI (e.g. ecu_fault_codes): this one is a number or a flag"
    if kind != "none" and not number:
        return (f"not a number ({'a list' if listed else 'a flag'}): expected a numeric KPI "
                f"for {'an objective term' if kind == 'number' else 'a bound'}"
                + (" (a list is bounded by 'none')" if listed else ""))
    return None


def calibrate(cal: CalibrationStudy, out: str | Path, client: Any = None, *,
              trials: int | None = None, parallel: int | None = None,
              progress: Callable[[int, int], Progress] | None = None) -> Outcome:
    """Calibrate into ``out`` (claimed or resumed: the trials cut short failed and asked for
    again, :func:`fail_cut_trials`) on ``client``'s cluster, or in this process when None: the
    trials, then the held-out check of the best."""
    out = Path(out).resolve()
    claim(out, cal)
    check_kpis(cal)
    total = trials or cal.trials
    in_flight = parallel or cal.parallel or 1
    study = open_study(out, cal, in_flight)
    cut = fail_cut_trials(study)
    start = time.perf_counter()
    shown = progress(total, len(finished_trials(study))) if progress else None
    ran = optimise(cal, study, client, total, in_flight, shown)
    if shown is not None:
        shown.finish()
    best = best_trial(study)
    held = held_out_check(cal, best, client) if best is not None else {}
    return Outcome(study, ran, time.perf_counter() - start, best, baseline_trial(study), cut,
                   held)
