"""The golden file of ``awd check``: cases (a scenario on a layout with an ECU strategy and its
calibration) and, for each, the golden value of some KPIs and how far a run may be from it.

The format (YAML, read by the project's bounded reader, awd_plant.physics.yaml_io)::

    # a header comment, kept by `awd check --update`
    cases:
      - name: haldex_mu_transition        # letters, digits and _.+- (the JUnit classname)
        scenario: mu_transition           # a scenario name (config/scenarios)
        layout: haldex                    # a layout name (config/drivelines)
        ecu: haldex                       # an installed strategy (awd.strategies)
        calibration: my_haldex.yaml       # optional, relative to this file (default:
                                          #   config/ecu/<ecu>.yaml)
        commands: {haldex: 3 MPa}         # optional, --ecu fixed only (actuator: value)
        duration: 8                       # optional, s (default: the scenario's)
        kpis:
          peak_front_slip: {value: 2.9616, tolerance: 0.0001}
          ecu_fault_codes: {value: []}

A KPI passes when ``|run − value| ≤ tolerance + rel_tolerance·|value|`` (both default 0:
exact); booleans, null and lists (fault codes) are compared exactly; booleans and lists take no
tolerance (a null's applies once --update gives the KPI a number).
Every error is one line naming the file, the case (and KPI) and the field
(:class:`~awd_plant.physics.yaml_io.ConfigError`).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

from awd_plant.physics.driveline import units as u
from awd_plant.physics.driveline.layout import Fields
from awd_plant.physics.yaml_io import ConfigError, read_yaml
from awd_plant.runner.build import command_problem, run_actuators
from awd_plant.runner.config import MAX_DURATION, MIN_DURATION, load_scenario, scenario_names
from awd_plant.runner.paths import layout_names
from awd_plant.runner.plugins import strategy_names

from .atomic import replace_atomically

_CASE_NAME = re.compile(r"^[A-Za-z0-9_.+-]{1,80}$")

# a golden value: a number, a yes/no, null (a KPI the run does not have, e.g. no 0-100 km/h),
# or the list of fault codes
Value = float | int | bool | None | tuple[str, ...]


@dataclass(frozen=True)
class GoldenKpi:
    name: str
    value: Value
    tolerance: float = 0.0  # absolute, in the KPI's own unit
    rel_tolerance: float = 0.0  # a fraction of |value|

    @property
    def numeric(self) -> bool:
        return is_number(self.value)

    @property
    def allowed(self) -> float:
        """The largest |run − golden| that passes (0 for an exact KPI)."""
        if not self.numeric:
            return 0.0
        return self.tolerance + self.rel_tolerance * abs(float(self.value))  # type: ignore[arg-type]


@dataclass(frozen=True)
class GoldenCase:
    name: str
    scenario: str
    layout: str
    ecu: str
    kpis: tuple[GoldenKpi, ...]
    calibration: str | None = None  # as written in the file (relative to it)
    calibration_path: Path | None = None  # resolved
    commands: dict[str, float] = field(default_factory=dict)
    commands_text: dict[str, object] = field(default_factory=dict)  # as written
    duration: float | None = None


@dataclass(frozen=True)
class GoldenFile:
    path: Path
    header: str  # the leading comment lines, kept on --update
    cases: tuple[GoldenCase, ...]


def is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def read_golden(path: str | Path) -> GoldenFile:
    """The golden file ``path``, checked through: every case's scenario, layout, strategy,
    calibration file, commands and KPI entries (the KPI names are checked against a run's,
    :func:`check_kpi_names`)."""
    path = Path(path)
    source = str(path)
    top = Fields(read_yaml(path), source, None, "a golden file")
    cases = top.raw("cases")
    top.finish()
    if not isinstance(cases, list) or not cases:
        raise ConfigError(source, f"expected a non-empty list of cases, got "
                                  f"{u.short(cases)}", None, "cases")
    seen: set[str] = set()
    out = []
    for i, item in enumerate(cases):
        case = _case(Fields(item, source, f"cases[{i}]", "a golden case"), path)
        if case.name in seen:
            raise ConfigError(source, "a second case of this name: expected unique names",
                              f"cases[{i}]", "name")
        seen.add(case.name)
        out.append(case)
    return GoldenFile(path, _header(path), tuple(out))


def _header(path: Path) -> str:
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.strip() and not line.lstrip().startswith("#"):
            break
        lines.append(line)
    return "\n".join(lines).strip("\n")


def _case(f: Fields, path: Path) -> GoldenCase:
    name = f.text("name")
    if not _CASE_NAME.match(name):
        raise f.error("name", f"expected 1 to 80 letters, digits or _.+-, got {u.short(name)}")
    f.element = name  # errors from here on name the case
    scenario = f.text("scenario", choices=tuple(scenario_names()))
    layout = f.text("layout", choices=tuple(layout_names()))
    ecu = f.text("ecu", choices=tuple(strategy_names()))
    calibration = f.text("calibration") if f.has("calibration") else None
    resolved = None
    if calibration is not None:
        resolved = path.parent / calibration
        if not resolved.is_file():
            raise f.error("calibration", f"expected a calibration file (relative to the golden "
                                         f"file), got {calibration!r}: no file {resolved}")
    commands_text = f.names("commands", "actuator commands")
    if commands_text and ecu != "fixed":
        raise f.error("commands", f"commands are what the fixed ECU commands: expected ecu "
                                  f"fixed, got ecu {ecu!r}")
    commands = _commands(Fields(commands_text, f.source, f"{name}.commands", "the commands"),
                         scenario, layout)
    duration = (f.number("duration", u.TIME, lo=MIN_DURATION, hi=MAX_DURATION)
                if f.has("duration") else None)
    kpis_raw = f.names("kpis", "golden KPIs")
    if not kpis_raw:
        raise f.error("kpis", "expected a mapping of at least one KPI: {value: ..., "
                              "tolerance: ...}")
    kpis = tuple(_kpi(Fields(entry, f.source, f"{name}.kpis.{kpi}", "a golden KPI"), kpi)
                 for kpi, entry in kpis_raw.items())
    f.finish()
    return GoldenCase(name, scenario, layout, ecu, kpis, calibration, resolved, commands,
                      commands_text, duration)


def _commands(f: Fields, scenario: str, layout: str) -> dict[str, float]:
    if not f.data:
        return {}
    actuators = run_actuators(load_scenario(scenario), layout)
    out = {}
    for name in list(f.data):
        unit = {"torque": u.TORQUE, "force": u.FORCE}.get(getattr(actuators.get(name), "kind",
                                                                  None), u.PRESSURE)
        value = f.number(name, unit)
        problem = command_problem(name, value, actuators)
        if problem:
            raise f.error(name, problem)
        out[name] = value
    f.finish()
    return out


def _kpi(f: Fields, name: str) -> GoldenKpi:
    raw = f.raw("value")
    value: Value
    if raw is None or isinstance(raw, bool):
        value = raw
    elif isinstance(raw, list) and all(isinstance(x, str) for x in raw):
        value = tuple(raw)
    else:
        try:  # YAML 1.1 reads 1e-06 (no dot) as text: a number all the same
            value = raw if is_number(raw) else float(raw)
        except (TypeError, ValueError):
            value = math.nan
        if not math.isfinite(value):  # type: ignore[arg-type]
            raise f.error("value", f"expected a finite number, true/false, null or a list of "
                                   f"fault codes (texts), got {u.short(raw)}")
    if not is_number(value) and value is not None:  # null: kept for when it has a number
        given = [k for k in ("tolerance", "rel_tolerance") if f.has(k)]
        if given:
            raise f.error(given[0], f"a tolerance needs a numeric value: {_scalar(value)} is "
                                    f"compared exactly")
    tolerance = f.number("tolerance", u.DIMENSIONLESS, 0.0, lo=0.0)
    rel = f.number("rel_tolerance", u.DIMENSIONLESS, 0.0, lo=0.0, hi=1.0)
    f.finish()
    return GoldenKpi(name, value, tolerance, rel)


def check_kpi_names(golden: GoldenFile, case: GoldenCase, available: list[str]) -> None:
    """Every KPI the case lists is one a run reports (``available``); else a one-line
    ConfigError naming the file, the case and the KPI."""
    for kpi in case.kpis:
        if kpi.name not in available:
            raise ConfigError(str(golden.path), f"unknown KPI: expected one of "
                                                f"{', '.join(sorted(available))}",
                              f"{case.name}.kpis", kpi.name)


def with_values(golden: GoldenFile, values: dict[tuple[str, str], Value]) -> GoldenFile:
    """``golden`` with the KPI values ``values[(case, kpi)]`` in place of the old ones (the
    tolerances kept)."""
    cases = []
    for case in golden.cases:
        kpis = tuple(replace(k, value=values.get((case.name, k.name), k.value))
                     for k in case.kpis)
        cases.append(replace(case, kpis=kpis))
    return replace(golden, cases=tuple(cases))


def dump_golden(golden: GoldenFile) -> str:
    """The YAML text of ``golden``: its header comment, then the cases, one KPI a line."""
    lines = [golden.header] if golden.header else []
    lines.append("cases:")
    for case in golden.cases:
        lines.append(f"  - name: {case.name}")
        lines += [f"    {key}: {value}" for key, value in (
            ("scenario", case.scenario), ("layout", case.layout), ("ecu", case.ecu))]
        if case.calibration is not None:
            lines.append(f"    calibration: {json.dumps(case.calibration)}")
        if case.commands_text:
            items = ", ".join(f"{k}: {_scalar(v)}" for k, v in case.commands_text.items())
            lines.append(f"    commands: {{{items}}}")
        if case.duration is not None:
            lines.append(f"    duration: {_scalar(case.duration)}")
        lines.append("    kpis:")
        for kpi in case.kpis:
            parts = [f"value: {_scalar(kpi.value)}"]
            if kpi.tolerance:
                parts.append(f"tolerance: {_scalar(kpi.tolerance)}")
            if kpi.rel_tolerance:
                parts.append(f"rel_tolerance: {_scalar(kpi.rel_tolerance)}")
            lines.append(f"      {kpi.name}: {{{', '.join(parts)}}}")
    return "\n".join(lines) + "\n"


def _scalar(value: object) -> str:
    """One value as YAML that reads back as the same value."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        text = repr(value)  # the shortest text that reads back as the same float
        mantissa, e, exponent = text.partition("e")
        if e and "." not in mantissa:  # YAML 1.1 needs the dot: 1e-06 would be text
            text = f"{mantissa}.0e{exponent}"
        return text
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_scalar(x) for x in value) + "]"
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a YAML string
    return str(value)


def write_golden(golden: GoldenFile) -> None:
    """Replace the golden file atomically with ``golden``, after reading the new text back
    (through :func:`read_golden`) and finding every value and tolerance as intended."""
    def same(temp: Path) -> None:
        try:
            back = read_golden(temp)
        except ConfigError as exc:
            raise ConfigError(str(golden.path), f"the rewritten file would not read back "
                                                f"({exc.message}): nothing replaced",
                              exc.element, exc.field) from None
        if [c.kpis for c in back.cases] != [c.kpis for c in golden.cases]:
            raise ConfigError(str(golden.path), "the rewritten file does not read back as "
                                                "written: nothing replaced")

    replace_atomically(golden.path, dump_golden(golden).encode("utf-8"), same)
