"""awd calibrate: the calibration study file's refusals, the objective and constraint arithmetic
against hand computation, the trials (an infeasible one never the best, the best the lowest
feasible objective, reproducible with a seed, resumed without re-running finished trials),
the outputs (best_calibration.yaml reproduces its trial's objective), one run on a 2-worker
cluster, and the command line.

The runs are 3 s of the dry launch on the haldex layout (0.2 s each): max_torque is the lever
there — 100 N·m leaves the car short of 50 km/h in 3 s (its time is missing), 2500 N·m gets
there in 2.15 s with the hottest pack."""

from __future__ import annotations

import math
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml

from awd_tools.cli import main
from awd_tools.studies.calibrate import calibrate, claim, finished_trials, interrupted, open_study
from awd_tools.studies.calibration_file import CalibrationError, load_calibration_study
from awd_tools.studies.calibration_report import verdict, write_outputs
from awd_tools.studies.objective import Constraint, Objective, Term, constraint_names, evaluate
from awd_tools.studies.run import run_one

STUDY = {
    "name": "test_calibration",
    "layout": "haldex",
    "ecu": "haldex",
    "duration": 3.0,
    "trials": 6,
    "seed": 7,
    "parameters": {"calibration.max_torque": [100, 2500],
                   "calibration.kp": {"low": 10, "high": 300, "log": True}},
    "scenarios": [{"scenario": "launch", "name": "dry"}],
    "held_out": [{"scenario": "launch", "set": {"road.default": "wet"}, "name": "wet"}],
    "objective": {"time_0_50_kmh_s": {"weight": 1.0, "missing": 10.0},
                  "clutch_slip_energy_kJ": 0.1},
    "constraints": {"ecu_fault_codes": "none"},
}


def write(folder: Path, changes: dict | None = None, drop: tuple[str, ...] = ()) -> Path:
    data = {**STUDY, **(changes or {})}
    for key in drop:
        data.pop(key)
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def refused(tmp_path: Path, changes: dict) -> CalibrationError:
    with pytest.raises(CalibrationError) as info:
        load_calibration_study(write(tmp_path, changes))
    text = str(info.value)
    assert "\n" not in text and str(tmp_path / "study.yaml") in text
    return info.value


# --- the file's refusals ------------------------------------------------------------------

@pytest.mark.parametrize(("parameters", "field", "words"), [
    ({"calibration.kpp": [1, 2]}, "calibration.kpp", "not a field of the shipped"),
    ({"vehicle.mass": [1000, 2000]}, "vehicle.mass", "calibration.<field>"),
    ({"calibration.kp": ["a", "b"]}, "calibration.kp", "finite number"),
    ({"calibration.kp": [5, 5]}, "calibration.kp", "empty range"),
    ({"calibration.kp": [100, 10]}, "calibration.kp", "empty range"),
    ({"calibration.kp": [80, 100]}, "calibration.kp", "leaves out the shipped value 60"),
    ({"calibration.kp": {"low": 0, "high": 100, "log": True}}, "calibration.kp", "log"),
    ({"calibration.feedforward": [0, 1]}, "calibration.feedforward", "expected a number"),
    # the ECU's own reader: max_torque is at most 1e4 N·m (awd_ecu/control/hang_on.py)
    ({"calibration.max_torque": [100, 20000]}, "calibration.max_torque", "20000"),
    ({}, "parameters", "at least one"),
    # the strategy's fixed fields (hang_on.py): which axle the coupling feeds is the car's
    ({"calibration.primary_front": [0, 1]}, "calibration.primary_front", "hardware"),
    ({"calibration.torque_ratio": [0.5, 2]}, "calibration.torque_ratio", "hardware"),
])
def test_a_bad_parameter_is_refused_naming_its_field(tmp_path, parameters, field, words):
    exc = refused(tmp_path, {"parameters": parameters})
    assert exc.field == field
    assert words in str(exc)


def test_a_held_out_case_that_is_a_training_case_is_refused(tmp_path):
    exc = refused(tmp_path, {"held_out": [{"scenario": "launch", "name": "again"}]})
    assert (exc.element, exc.field) == ("held_out[0]", "set")
    assert "same run as scenarios[0]" in str(exc)
    # the same scenario with another start surface is another run: accepted
    load_calibration_study(write(tmp_path, {"held_out": [
        {"scenario": "launch", "set": {"road.default": "snow"}, "name": "snow"}]}))
    # a 'set' restating the scenario's own surface (launch is dry) is the training run again
    exc = refused(tmp_path, {"held_out": [
        {"scenario": "launch", "set": {"road.default": "dry"}, "name": "dry_again"}]})
    assert exc.element == "held_out[0]" and "same run as scenarios[0]" in str(exc)
    # two held-out cases that are one run
    exc = refused(tmp_path, {"held_out": [
        {"scenario": "launch", "set": {"road.default": "snow"}, "name": "snow"},
        {"scenario": "launch", "set": {"road.default": "snow"}, "name": "snow2"}]})
    assert exc.element == "held_out[1]" and "same run as held_out[0]" in str(exc)


@pytest.mark.parametrize(("changes", "element", "field"), [
    ({"scenarios": [{"scenario": "launch", "set": {"calibration.kp": 10}}]},
     "scenarios[0].set", "calibration.kp"),
    ({"scenarios": [{"scenario": "launch", "set": {"road.default": "lava"}}]},
     "scenarios[0]", "set"),
    ({"scenarios": []}, None, "scenarios"),
    ({"objective": {"time_0_50_kmh_s": 0}}, "objective", "time_0_50_kmh_s"),
    ({"constraints": {"ecu_fault_codes": {"below": 3}}}, "constraints", "ecu_fault_codes"),
    ({"trials": 0}, None, "trials"),
])
def test_a_bad_case_or_objective_is_refused(tmp_path, changes, element, field):
    exc = refused(tmp_path, changes)
    assert (exc.element, exc.field) == (element, field)


def test_an_unknown_kpi_is_refused_before_any_trial(tmp_path, capsys):
    path = write(tmp_path, {"objective": {"time_to_heaven_s": 1.0}})
    assert main(["calibrate", str(path), "--out", str(tmp_path / "out"), "--serial"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    assert "field 'time_to_heaven_s': unknown KPI: expected one of" in err
    assert "clutch_slip_energy_kJ" in err
    assert not (tmp_path / "out" / "optuna.journal").exists()


# --- the arithmetic -----------------------------------------------------------------------

def test_objective_and_constraints_against_hand_computation():
    objective = Objective(
        (Term("t", 1.0, missing=30.0), Term("e", 0.05)),
        (Constraint("codes", "none"), Constraint("temp", "max", 120.0),
         Constraint("speed", "min", 10.0)))
    rows = {"a": {"status": "ok", "t": 13.0, "e": 5.0, "codes": "", "temp": 118.0,
                  "speed": 12.0},
            "b": {"status": "ok", "t": None, "e": 8.0, "codes": "E101,E203", "temp": 125.5,
                  "speed": None}}
    ev = evaluate(objective, rows, {"a": 1.0, "b": 2.0})
    # a: 13 + 0.05·5 = 13.25; b: the missing time counts 30: 30 + 0.05·8 = 30.4
    assert ev.per_case == pytest.approx({"a": 13.25, "b": 30.4})
    assert ev.value == pytest.approx(13.25 + 2.0 * 30.4)
    # 2 codes; 125.5 − 120; a missing speed violates its bound (1); no run failed
    assert ev.violations == pytest.approx([2.0, 5.5, 1.0, 0.0])
    assert not ev.feasible
    met = evaluate(objective, {"a": rows["a"]}, {"a": 1.0})
    assert met.violations == pytest.approx([0.0, -2.0, -2.0, 0.0]) and met.feasible


def test_a_missing_kpi_without_a_stated_cost_and_a_failed_run_leave_no_value():
    objective = Objective((Term("t", 1.0),), ())
    ev = evaluate(objective, {"a": {"status": "ok", "t": None}}, {"a": 1.0})
    assert ev.value is None and "t missing" in ev.reason and not ev.feasible
    ev = evaluate(objective, {"a": {"status": "failed", "error": "boom", "t": 1.0}},
                  {"a": 1.0})
    assert ev.value is None and "boom" in ev.reason and ev.violations == [1.0]


# --- the trials ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def constrained(tmp_path_factory):
    """8 serial trials under a coupling torque bound that the shipped calibration (and every
    max_torque above about 950 N·m, those that get the car to 50 km/h soonest) breaks: the
    lowest objectives are infeasible."""
    folder = tmp_path_factory.mktemp("constrained")
    cal = load_calibration_study(write(folder, {"trials": 8, "constraints": {
        "ecu_fault_codes": "none", "peak_coupling_torque_Nm": {"max": 1000}}}))
    outcome = calibrate(cal, folder / "out")
    return cal, outcome, write_outputs(cal, outcome, folder / "out"), folder / "out"


def test_an_infeasible_trial_is_never_the_best(constrained):
    _, outcome, _, _ = constrained
    trials = finished_trials(outcome.study)
    assert len(trials) == 8
    base = trials[0]
    assert base.user_attrs["baseline"] and not base.user_attrs["feasible"]
    assert base.params == {"calibration.max_torque": 1200.0, "calibration.kp": 60.0}
    best = outcome.best
    assert best is not None and best.user_attrs["feasible"]
    assert best.user_attrs["kpis"]["dry"]["peak_coupling_torque_Nm"] <= 1000
    # the constraint decided it: an infeasible trial has a lower objective than the best
    infeasible = [t.value for t in trials if not t.user_attrs["feasible"]]
    assert min(infeasible) < best.value
    # the best is the lowest objective among the feasible trials (the sense: minimised)
    assert best.value == min(t.value for t in trials if t.user_attrs["feasible"])
    # the sampler was told the violations (Trial.set_constraint), not only the report
    assert base.constraints["peak_coupling_torque_Nm ≤ 1000"] > 0.0


def test_outputs_exist_and_the_best_calibration_reproduces_its_trial(constrained):
    cal, outcome, v, out = constrained
    for name in ("best_calibration.yaml", "trials.parquet", "history.png", "importance.png",
                 "report.md"):
        assert (out / name).is_file(), name
    rows = pq.read_table(out / "trials.parquet").to_pylist()
    assert [r["index"] for r in rows] == list(range(8))
    assert sum(r["feasible"] for r in rows) == sum(
        t.user_attrs["feasible"] for t in finished_trials(outcome.study))
    assert rows[outcome.best.number]["objective"] == outcome.best.value
    report = (out / "report.md").read_text()
    assert v.line in report and "Held-out cases" in report
    # the file as `awd run --calibration` reads it, with no overrides: the same objective
    best = out / "best_calibration.yaml"
    assert yaml.safe_load(best.read_text())["max_torque"] == pytest.approx(
        outcome.best.params["calibration.max_torque"])
    spec = {"run_id": "again", "index": 0, "scenario": "launch", "layout": "haldex",
            "ecu": "haldex", "calibration": str(best), "duration": 3.0}
    row = run_one(spec)
    assert row["status"] == "ok"
    again = evaluate(cal.objective, {"dry": row}, cal.weights)
    assert again.value == pytest.approx(outcome.best.value, abs=1e-12)


def test_the_verdict_compares_the_held_out_objectives(constrained):
    cal, outcome, v, _ = constrained
    weights = {c.name: c.weight for c in cal.held_out}
    shipped = evaluate(cal.objective, outcome.held_out["shipped"], weights).value
    best = evaluate(cal.objective, outcome.held_out["best"], weights).value
    assert shipped is not None and best is not None and best != shipped
    assert v.beats == (best < shipped and v.best.feasible)
    assert v.line.startswith("held-out: best beats shipped by" if v.beats else
                             "held-out: best does NOT beat shipped")
    if v.beats:
        assert f"{shipped - best:.4g}" in v.line


def sequence(folder: Path, seed: int) -> list[dict[str, float]]:
    cal = load_calibration_study(write(folder, {"seed": seed, "trials": 5}))
    outcome = calibrate(cal, folder / "out")
    return [t.params for t in finished_trials(outcome.study)]


def test_a_seed_gives_the_same_trials(tmp_path):
    for name in ("a", "b", "c"):
        (tmp_path / name).mkdir()
    first, second = sequence(tmp_path / "a", 3), sequence(tmp_path / "b", 3)
    assert first == second
    assert sequence(tmp_path / "c", 4)[1:] != first[1:]  # another seed, other trials


def test_a_resume_keeps_the_finished_trials_and_reruns_a_cut_one(tmp_path):
    cal = load_calibration_study(write(tmp_path, {"trials": 3}))
    out = tmp_path / "out"
    first = calibrate(cal, out)
    assert first.ran == 3
    kept = [(t.number, t.params, t.value) for t in finished_trials(first.study)]
    # a trial cut short (asked, never told: the process was killed while it ran)
    study = open_study(out, cal, 1)
    cut = study.ask()
    cut_values = {"calibration.max_torque": cut.suggest_float("calibration.max_torque", 100,
                                                                2500),
                  "calibration.kp": cut.suggest_float("calibration.kp", 10, 300, log=True)}
    second = calibrate(cal, out, trials=5)
    assert second.ran == 2
    trials = finished_trials(second.study)
    assert [(t.number, t.params, t.value) for t in trials[:3]] == kept
    assert len(trials) == 5
    assert trials[3].params == pytest.approx(cut_values)  # asked for again, same values
    # the resumed sampler does not draw its first random trials again
    assert len({tuple(sorted(t.params.items())) for t in trials}) == 5
    assert interrupted(second.study) == {cut.number}


def test_a_resume_after_a_kill_9_fails_the_stale_trials_and_reports_them(tmp_path, capsys):
    """kill -9 leaves trials RUNNING in the journal: here the baseline cut while Optuna's ask
    sampled its parameters one by one (only max_torque drawn) and a second trial fully
    sampled, both in flight. The same command again fails both, names them on stdout, keeps
    them in the study's ``interrupted`` attribute, asks for them again — the baseline with
    every shipped value, not the one drawn before the kill — and finishes the total."""
    path = write(tmp_path, {"trials": 3})
    cal = load_calibration_study(path)
    out = tmp_path / "out"
    claim(out, cal)
    study = open_study(out, cal, 2)
    base = study.ask()  # trial 0, the enqueued shipped calibration: killed mid-sampling
    base.suggest_float("calibration.max_torque", 100, 2500)
    other = study.ask()
    other_values = {"calibration.max_torque": other.suggest_float("calibration.max_torque",
                                                                  100, 2500),
                    "calibration.kp": other.suggest_float("calibration.kp", 10, 300, log=True)}
    del study, base, other  # the process is gone: nothing told
    assert main(["calibrate", str(path), "--out", str(out), "--serial"]) == 0
    stdout = capsys.readouterr().out
    assert [line for line in stdout.splitlines() if "cut short" in line] == [
        f"resumed {out}: trials 0, 1 were running when the calibration stopped (cut short): "
        f"marked failed, asked for again"]
    resumed = open_study(out, cal, 1)
    assert interrupted(resumed) == {0, 1}
    trials = finished_trials(resumed)
    assert len(trials) == 3 and {t.number for t in trials}.isdisjoint({0, 1})
    assert all(set(t.params) == set(cal.shipped) for t in trials)  # none partly sampled
    baselines = [t for t in trials if t.user_attrs.get("baseline")]
    assert len(baselines) == 1 and baselines[0].params == pytest.approx(cal.shipped)
    assert [t.params for t in trials if t.params == pytest.approx(other_values)]
    rows = {r["index"]: r for r in pq.read_table(out / "trials.parquet").to_pylist()}
    assert [(rows[n]["status"], rows[n]["error"]) for n in (0, 1)] == [("fail", "interrupted")] * 2
    # a second resume finds nothing stale and runs nothing more
    again = calibrate(cal, out, trials=3)
    assert again.ran == 0 and again.cut == []


def test_failing_cut_trials_stopped_halfway_is_finished_once_next_time():
    """A stop inside fail_cut_trials itself (the retry enqueued, the FAIL not yet told): the
    next call fails the trial without enqueueing it a second time."""
    import optuna  # noqa: PLC0415
    from optuna.trial import TrialState  # noqa: PLC0415

    from awd_tools.studies.calibrate import RETRY_OF, fail_cut_trials  # noqa: PLC0415

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study()
    cut = study.ask()
    cut.suggest_float("x", 0, 1)
    study.enqueue_trial(cut.params, user_attrs={RETRY_OF: cut.number})  # then the stop
    assert fail_cut_trials(study) == [cut.number]
    assert interrupted(study) == {cut.number}
    states = [t.state for t in study.get_trials(deepcopy=False)]
    assert states == [TrialState.FAIL, TrialState.WAITING]
    assert fail_cut_trials(study) == []


def test_a_folder_holding_something_else_is_refused(tmp_path, capsys):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "mine.txt").write_text("keep me")
    path = write(tmp_path)
    assert main(["calibrate", str(path), "--out", str(tmp_path / "out"), "--serial"]) == 2
    assert "holds no calibration" in capsys.readouterr().err
    assert (tmp_path / "out" / "mine.txt").read_text() == "keep me"


def test_on_a_two_worker_cluster_from_the_command_line(tmp_path, capsys):
    """The command: 4 trials, 2 in flight on 2 local workers; the verdict on stdout."""
    path = write(tmp_path, {"trials": 4})
    assert main(["calibrate", str(path), "--out", str(tmp_path / "out"), "--workers", "2"]) == 0
    out = capsys.readouterr().out
    assert "held-out: best" in out.splitlines()[-1]
    rows = pq.read_table(tmp_path / "out" / "trials.parquet").to_pylist()
    assert len(rows) == 4 and all(r["status"] == "complete" for r in rows)
    assert all(math.isfinite(r["objective"]) for r in rows)
    # the verdict printed is the one the folder's report holds
    cal = load_calibration_study(path)
    assert out.splitlines()[-1] in (tmp_path / "out" / "report.md").read_text()
    assert cal.digest in (tmp_path / "out" / "calibration.json").read_text()


def test_verdict_without_a_feasible_trial():
    from awd_tools.studies.calibrate import Outcome  # noqa: PLC0415

    v = verdict(None, Outcome(study=None, ran=0, wall=0.0, best=None, baseline=None))
    assert not v.beats and "no feasible trial" in v.line


def test_one_trial_is_the_shipped_calibration_and_has_no_importances(tmp_path):
    cal = load_calibration_study(write(tmp_path, {"trials": 1}))
    outcome = calibrate(cal, tmp_path / "out")
    v = write_outputs(cal, outcome, tmp_path / "out")
    assert outcome.best.number == 0 and outcome.best.user_attrs["baseline"]
    assert not v.beats and "does NOT beat shipped" in v.line  # the same calibration
    report = (tmp_path / "out" / "report.md").read_text()
    assert "1 complete trial(s): the importances need at least 2" in report
    assert not (tmp_path / "out" / "importance.png").exists()
    assert (tmp_path / "out" / "history.png").is_file()


# --- a case's own constraints (a guard case) ------------------------------------------------

def test_a_cases_own_constraints_hold_in_that_case_alone():
    objective = Objective((Term("t", 1.0, missing=30.0),), (Constraint("codes", "none"),))
    rows = {"a": {"status": "ok", "t": 13.0, "codes": "", "temp": 130.0},
            "guard": {"status": "ok", "t": None, "codes": "", "temp": 118.0}}
    own = {"guard": (Constraint("temp", "max", 120.0),)}
    ev = evaluate(objective, rows, {"a": 1.0, "guard": 0.0}, own)
    # a's 130 °C is not the guard's business; the guard's 118 meets its bound; weight 0: the
    # guard's missing time (30) costs nothing
    assert ev.violations == pytest.approx([0.0, -2.0, 0.0]) and ev.feasible
    assert ev.value == pytest.approx(13.0)
    hot = evaluate(objective, {**rows, "guard": {**rows["guard"], "temp": 126.0}},
                   {"a": 1.0, "guard": 0.0}, own)
    assert hot.violations == pytest.approx([0.0, 6.0, 0.0]) and not hot.feasible
    assert constraint_names(objective, own) == ["codes: none", "guard: temp ≤ 120",
                                                "run_failed"]


def test_guard_cases_are_checked_like_the_studys_constraints(tmp_path, capsys):
    guard = {"scenario": "launch", "duration": 2.5, "weight": 0, "name": "guard",
             "constraints": {"peak_coupling_torque_Nm": {"max": 1000}}}
    cal = load_calibration_study(write(tmp_path, {"scenarios": [*STUDY["scenarios"], guard]}))
    assert cal.own_constraints == {"guard": (Constraint("peak_coupling_torque_Nm", "max",
                                                        1000.0),)}
    assert "peak_coupling_torque_Nm" in cal.kpis
    exc = refused(tmp_path, {"scenarios": [{**guard, "name": "only"}]})
    assert exc.field == "scenarios" and "every case weighs 0" in str(exc)
    exc = refused(tmp_path, {"scenarios": [*STUDY["scenarios"], {
        **guard, "constraints": {"peak_coupling_torque_Nm": {"above": 3}}}]})
    assert (exc.element, exc.field) == ("scenarios[1].constraints", "peak_coupling_torque_Nm")
    path = write(tmp_path, {"scenarios": [*STUDY["scenarios"], {
        **guard, "constraints": {"torque_of_doom": {"max": 1}}}]})
    assert main(["calibrate", str(path), "--out", str(tmp_path / "out"), "--serial"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "scenarios[1].constraints" in err and "torque_of_doom" in err


def test_a_guard_case_decides_feasibility_without_scoring(tmp_path):
    """The constrained study's torque bound moved into a weight-0 guard case (the dry launch
    for 2.5 s): the same verdict on feasibility, and J is the scored case's alone."""
    guard = {"scenario": "launch", "duration": 2.5, "weight": 0, "name": "guard",
             "constraints": {"peak_coupling_torque_Nm": {"max": 1000}}}
    cal = load_calibration_study(write(tmp_path, {"trials": 6, "scenarios": [
        *STUDY["scenarios"], guard]}))
    outcome = calibrate(cal, tmp_path / "out")
    trials = finished_trials(outcome.study)
    base = trials[0]
    assert base.constraints["guard: peak_coupling_torque_Nm ≤ 1000"] > 0.0
    assert not base.user_attrs["feasible"]
    for t in trials:
        kpis = t.user_attrs["kpis"]
        assert t.user_attrs["feasible"] == (kpis["guard"]["peak_coupling_torque_Nm"] <= 1000)
        assert t.value == pytest.approx(t.user_attrs["per_case"]["dry"])
    best = outcome.best
    assert best is not None and best.user_attrs["kpis"]["guard"]["peak_coupling_torque_Nm"] \
        <= 1000


@pytest.mark.parametrize(("changes", "section", "kpi", "words"), [
    ({"objective": {"ecu_fault_codes": 1.0}}, "objective", "ecu_fault_codes", "not a number"),
    ({"objective": {"finite": 1.0}}, "objective", "finite", "not a number (a flag)"),
    ({"objective": {"wall_time_s": 1.0}}, "objective", "wall_time_s", "unknown KPI"),
    ({"constraints": {"final_speed_mps": "none"}}, "constraints", "final_speed_mps",
     "'none' bounds a list KPI"),
    ({"constraints": {"ecu_fault_codes": {"max": 0}}}, "constraints", "ecu_fault_codes",
     "bounded by 'none'"),
])
def test_a_kpi_that_cannot_be_scored_is_refused(tmp_path, capsys, changes, section, kpi,
                                                words):
    """The machine's columns (wall time: noise, not the calibration's doing) are no KPIs, a
    list or a flag is no number, and 'none' bounds lists only."""
    path = write(tmp_path, changes)
    assert main(["calibrate", str(path), "--out", str(tmp_path / "out"), "--serial"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"element '{section}': field '{kpi}': " in err and words in err
    assert "wall_time_s" not in err.split("expected one of")[-1]
