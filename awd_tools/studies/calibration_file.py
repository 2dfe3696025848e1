"""Calibration study files (``config/studies/*_calibration.yaml``): what ``awd calibrate``
optimises, on which cases, against which objective.

A calibration study names the run settings as a study does (``scenario``, ``layout``,
``vehicle``, ``ecu``, ``calibration``, ``sensors``, ``duration``: study.py), and:

* ``parameters``: ``{calibration.<field>: [low, high] | {low, high, log: bool, int: bool}}``,
  the calibration fields the trials vary (only ``calibration.*`` paths). Each must be a number
  in the shipped calibration file, inside its range (the shipped calibration is trial 0), and
  both ends of its range are checked by the ECU's own reader (its ranges, its known keys);
* ``scenarios``: the training cases, a list of ``{scenario, set: {path: value}, weight, name,
  duration, constraints}`` (or a scenario name alone): the scenario (default the study's),
  fixed overrides of the scenario or vehicle (never ``calibration.*``: that is what is
  optimised), the case's weight in the objective (default 1; 0: a guard case, run with every
  trial for its constraints only; at least one case weighs more), a label, its duration
  (default the study's) and constraints of its own (the form of ``constraints`` below, held in
  this case alone);
* ``held_out``: cases of the same form that the optimisation never sees, each a different run
  from every training case: the check of the result;
* ``objective``: ``{kpi: weight | {weight, missing}}`` and ``constraints``: ``{kpi: none |
  {max: X} | {min: X}}`` (objective.py says what they compute);
* ``trials`` (default 30), ``seed`` (default 0), ``parallel`` (trials in flight, default one
  per worker), ``retries`` (of a run whose worker died, default 2).

Every refusal is one line naming the file, its section and field (:class:`CalibrationError`).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from awd_ecu.control.registry import strategy_class
from awd_plant.physics.driveline import units as u
from awd_plant.physics.driveline.layout import Fields
from awd_plant.physics.yaml_io import ConfigError, read_yaml
from awd_plant.runner.config import MAX_DURATION, MIN_DURATION
from awd_plant.runner.paths import named_file

from . import overrides
from .objective import Constraint, Objective, Term
from .run import RUN_HASH, files_hashes, resolved
from .study import SETTINGS, check_path, read_settings, run_id, run_spec

ROOT = "calibration."
DEFAULT_TRIALS = 30  # chosen: TPE's 10 random start-up trials and 20 guided ones


class CalibrationError(ConfigError):
    """A calibration study that cannot be run: one line naming the file, section and field."""


@dataclass(frozen=True)
class Parameter:
    path: str  # calibration.<field>
    low: float
    high: float
    shipped: float  # its value in the shipped calibration file
    log: bool = False
    integer: bool = False

    @property
    def inner(self) -> str:
        """The path inside the calibration file."""
        return self.path[len(ROOT):]


@dataclass(frozen=True)
class Case:
    name: str
    weight: float
    spec: dict[str, Any]  # the run without the trial's values (run.py), its overrides checked
    constraints: tuple[Constraint, ...] = ()  # held in this case alone


@dataclass(frozen=True)
class CalibrationStudy:
    name: str
    file: str
    parameters: tuple[Parameter, ...]
    cases: tuple[Case, ...]
    held_out: tuple[Case, ...]
    objective: Objective
    calibration: str  # the shipped calibration file (absolute)
    trials: int = DEFAULT_TRIALS
    seed: int = 0
    parallel: int | None = None
    retries: int = 2
    description: str = ""
    digest: str = field(default="")  # what the trials depend on: which study a folder holds

    @property
    def shipped(self) -> dict[str, float]:
        return {p.path: p.shipped for p in self.parameters}

    @property
    def weights(self) -> dict[str, float]:
        return {c.name: c.weight for c in self.cases}

    @property
    def own_constraints(self) -> dict[str, tuple[Constraint, ...]]:
        """The training cases' own constraints, {case: constraints} (objective.evaluate)."""
        return own_constraints(self.cases)

    @property
    def kpis(self) -> tuple[str, ...]:
        """Every KPI a trial reads: the objective's, its constraints' and the cases' own."""
        return tuple(dict.fromkeys([*self.objective.kpis, *(
            c.kpi for case in (*self.cases, *self.held_out) for c in case.constraints)]))

    def spec(self, case: Case, values: dict[str, float], index: int, tag: str
             ) -> dict[str, Any]:
        """The run of ``case`` with the calibration ``values`` ({path: value}); ``tag`` and
        ``index`` make its id (a trial's number, or the held-out check's)."""
        spec = json.loads(json.dumps(case.spec))  # a deep copy of plain data
        spec["overrides"]["calibration"] = {k[len(ROOT):]: v for k, v in values.items()}
        spec["varied"] = {"case": case.name, **values}
        spec["index"] = index
        spec["run_id"] = f"{tag}-{case.name}"
        return spec


def own_constraints(cases: tuple[Case, ...]) -> dict[str, tuple[Constraint, ...]]:
    """{case: its own constraints} for the cases that have some, in the cases' order."""
    return {c.name: c.constraints for c in cases if c.constraints}


def _number(f: Fields, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise f.error(key, f"expected a finite number, got {u.short(value)}")
    return float(value)


def _shipped_value(f: Fields, key: str, calibration: str) -> float:
    """The value at ``key`` (calibration.<path>) in the shipped calibration file."""
    node: Any = read_yaml(calibration)
    for token in overrides.tokens(key[len(ROOT):]):
        inside = (isinstance(token, int) and isinstance(node, list) and token < len(node)) or \
                 (isinstance(token, str) and isinstance(node, dict) and token in node)
        if not inside:
            raise f.error(key, f"not a field of the shipped calibration {calibration}: expected "
                               f"one of its numeric fields (the trials start from its value)")
        node = node[token]
    if isinstance(node, bool) or not isinstance(node, int | float):
        raise f.error(key, f"the shipped calibration {calibration} holds {u.short(node)} "
                           f"there: expected a number field")
    return float(node)


def _parameter(f: Fields, key: str, calibration: str, hardware: tuple[str, ...]) -> Parameter:
    if not key.startswith(ROOT) or key == ROOT:
        raise f.error(key, "expected a calibration.<field> path (the ECU calibration's field: "
                           "what awd calibrate varies)")
    check_path(f, key)
    if key[len(ROOT):] in hardware:  # the strategy's fixed_fields: what the car is, not tuned
        raise f.error(key, f"describes the hardware (the strategy's fixed fields: "
                           f"{', '.join(hardware)}), not a calibration: expected one of the "
                           f"tunable fields")
    spec = f.raw(key)
    log = integer = False
    if isinstance(spec, dict):
        r = Fields(spec, f.source, f"{f.element}.{key}", "a parameter range")
        low, high = _number(r, "low", r.raw("low")), _number(r, "high", r.raw("high"))
        log, integer = r.flag("log", False), r.flag("int", False)
        r.finish()
    elif isinstance(spec, list) and len(spec) == 2:
        low, high = _number(f, key, spec[0]), _number(f, key, spec[1])
    else:
        raise f.error(key, f"expected [low, high] or {{low, high, log, int}}, got "
                           f"{u.short(spec)}")
    if not low < high:
        raise f.error(key, f"empty range: expected low < high, got [{low:g}, {high:g}]")
    if log and low <= 0.0:
        raise f.error(key, f"a log range needs low > 0, got {low:g}")
    if integer and (low != int(low) or high != int(high)):
        raise f.error(key, f"an int range needs integer ends, got [{low:g}, {high:g}]")
    shipped = _shipped_value(f, key, calibration)
    if not low <= shipped <= high:
        raise f.error(key, f"the range [{low:g}, {high:g}] leaves out the shipped value "
                           f"{shipped:g}: expected it inside (the shipped calibration is "
                           f"trial 0)")
    return Parameter(key, low, high, shipped, log, integer)


def _case(entry: Any, index: int, section: str, source: str, settings: dict[str, Any],
          study_dir: Path) -> Case:
    element = f"{section}[{index}]"
    if isinstance(entry, str):
        entry = {"scenario": entry}
    c = Fields(entry, source, element, "a case")
    case_settings = dict(settings)
    if c.has("scenario") or "scenario" not in settings:
        case_settings["scenario"] = c.text("scenario")
    if c.has("duration"):
        case_settings["duration"] = c.number("duration", u.TIME, lo=MIN_DURATION,
                                             hi=MAX_DURATION)
    weight = c.number("weight", u.DIMENSIONLESS, 1.0, lo=0.0)
    constraints = _constraints(c)
    s = c.section("set", "the case's overrides")
    for key in s.data:
        if key in SETTINGS:
            raise s.error(key, "a setting: give it at the top of the case, not in 'set'")
        check_path(s, key)
        if overrides.split_root(key)[0] == "calibration":
            raise s.error(key, "a calibration field: the calibration is what is optimised "
                               "(give it in 'parameters', or in the calibration file)")
    fixed = dict(s.data)
    shown = ",".join(f"{k}={v}" for k, v in fixed.items())
    name = c.text("name", f"{case_settings['scenario']}" + (f"[{shown}]" if shown else ""))
    c.finish()
    try:
        spec = run_spec(case_settings, fixed, {}, study_dir)
        # every override checked by its file's reader, the ECU built; a worker whose files
        # differ fails its runs (run.py)
        spec["config_hash"], spec[RUN_HASH] = files_hashes(spec)
    except (ValueError, KeyError, TypeError) as exc:
        raise CalibrationError(source, str(exc), element, "set" if fixed else "scenario"
                               ) from None
    return Case(name, weight, spec, constraints)


def _cases(f: Fields, key: str, settings: dict[str, Any], study_dir: Path) -> list[Case]:
    entries = f.raw(key)
    if not isinstance(entries, list) or not entries:
        raise f.error(key, f"expected a list of at least one case ({{scenario, set, weight}} "
                           f"or a scenario name), got {u.short(entries)}")
    cases = [_case(e, i, key, f.source, settings, study_dir) for i, e in enumerate(entries)]
    if not any(c.weight > 0.0 for c in cases):
        raise f.error(key, "every case weighs 0 (guards only): expected at least one case "
                           "with a weight > 0, for the objective")
    names = [c.name for c in cases]
    for i, name in enumerate(names):
        if name in names[:i]:
            raise f.error(key, f"two cases named {name!r}: give each a distinct 'name'")
    return cases


def _identity(case: Case) -> str:
    return run_id({k: v for k, v in case.spec.items() if k != "varied"})


def _same_run(case: Case) -> str:
    """What the case runs, as loaded: the scenario and vehicle after the case's overrides
    (so ``road.default: ice`` on a scenario that starts on ice is the scenario itself), the
    layout, the ECU, the duration and the sensors; its digest."""
    with resolved(case.spec, check_ecu=False) as run:
        scenario = replace(run.scenario, digest="")
        return hashlib.sha256(repr((scenario, run.vehicle.params, run.layout,
                                    case.spec.get("ecu"), case.spec.get("duration"),
                                    case.spec.get("sensors"))).encode()).hexdigest()[:16]


def _objective(f: Fields) -> Objective:
    o = f.section("objective", "the objective")
    if not o.data:
        raise f.error("objective", "expected {kpi: weight | {weight, missing}}, at least one")
    terms = []
    for kpi in o.data:
        spec = o.raw(kpi)
        if isinstance(spec, dict):
            t = Fields(spec, f.source, f"objective.{kpi}", "an objective term")
            weight = _number(t, "weight", t.raw("weight"))
            missing = _number(t, "missing", t.raw("missing")) if t.has("missing") else None
            t.finish()
        else:
            weight, missing = _number(o, kpi, spec), None
        if weight == 0.0:
            raise o.error(kpi, "a weight of 0: expected a nonzero weight (or leave it out)")
        terms.append(Term(kpi, weight, missing))
    return Objective(tuple(terms), _constraints(f))


def _constraints(f: Fields) -> tuple[Constraint, ...]:
    """``constraints: {kpi: none | {max: X} | {min: X}}`` of a study or of one case."""
    c = f.section("constraints", "the constraints")
    constraints = []
    for kpi in c.data:
        spec = c.raw(kpi)
        if spec == "none":
            constraints.append(Constraint(kpi, "none"))
            continue
        if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in (
                "max", "min"):
            raise c.error(kpi, f"expected none, {{max: X}} or {{min: X}}, got {u.short(spec)}")
        kind, bound = next(iter(spec.items()))
        constraints.append(Constraint(kpi, kind, _number(c, kpi, bound)))
    return tuple(constraints)


def load_calibration_study(path: str | Path) -> CalibrationStudy:
    """The calibration study in ``path``, every case and parameter checked
    (CalibrationError otherwise)."""
    path = Path(path)
    source = str(path)
    try:
        f = Fields(read_yaml(path), source, None, "a calibration study")
        name = f.text("name", path.stem)
        description = f.text("description", "")
        settings = read_settings(f, scenario=False)
        study_dir = path.resolve().parent
        trials = f.integer("trials", DEFAULT_TRIALS, lo=1)
        seed = f.integer("seed", 0, lo=0)
        parallel = f.integer("parallel", None, lo=1) if f.has("parallel") else None
        retries = f.integer("retries", 2, lo=0)
        objective = _objective(f)
        cases = _cases(f, "scenarios", settings, study_dir)
        held_out = _cases(f, "held_out", settings, study_dir)
        seen: dict[str, str] = {}  # the run a case makes → the first case making it
        for section, group in (("scenarios", cases), ("held_out", held_out)):
            for i, case in enumerate(group):
                run = _same_run(case)
                if run in seen:
                    where = seen[run]
                    rule = ("a held-out case must differ from every training case"
                            if where.startswith("scenarios") and section == "held_out"
                            else "each case must be a run of its own")
                    raise CalibrationError(
                        source, f"the same run as {where}: {rule} (its scenario, 'set' or "
                                f"duration; a 'set' that restates the scenario's own value "
                                f"changes nothing)", f"{section}[{i}]", "set")
                seen.setdefault(run, f"{section}[{i}]")
        if any(c.name in {t.name for t in cases} for c in held_out):
            raise f.error("held_out", "a case named as a training case: give it its own "
                                      "'name'")
        calibration = cases[0].spec.get("calibration")
        if calibration is None:
            raise f.error("calibration", f"the ECU {settings['ecu']!r} has no calibration "
                                         f"file: expected one to optimise")
        calibration = str(Path(named_file(calibration, "calibration", "ecu")).resolve())
        p = f.section("parameters", "the calibrated fields")
        if not p.data:
            raise f.error("parameters", "expected {calibration.<field>: [low, high]}, at "
                                        "least one")
        hardware = tuple(getattr(strategy_class(settings["ecu"]), "fixed_fields", ()))
        parameters = tuple(_parameter(p, key, calibration, hardware) for key in p.data)
        f.finish()
        for param in parameters:  # both ends of each range as the ECU's reader checks them
            for value in (param.low, param.high):
                spec = json.loads(json.dumps(cases[0].spec))
                spec["overrides"]["calibration"] = {param.inner: value}
                try:
                    with resolved(spec):
                        pass
                except (ValueError, KeyError, TypeError) as exc:
                    raise CalibrationError(source, f"{value:g}: {exc}", "parameters",
                                           param.path) from None
    except CalibrationError:
        raise
    except ConfigError as exc:  # a field of this file, as its reader words it
        raise CalibrationError(exc.source, exc.message, exc.element, exc.field) from None
    digest = hashlib.sha256(json.dumps({
        "parameters": [vars(p) for p in parameters],
        "cases": [[c.name, c.weight, _identity(c), repr(c.constraints)] for c in cases],
        "held_out": [[c.name, c.weight, _identity(c), repr(c.constraints)]
                     for c in held_out],
        "objective": repr(objective), "seed": seed, "calibration": calibration},
        sort_keys=True).encode()).hexdigest()[:16]
    study = CalibrationStudy(name, source, parameters, tuple(cases), tuple(held_out), objective,
                             calibration, trials, seed, parallel, retries, description)
    return replace(study, digest=digest)
