"""`awd check`: the shipped golden file passes, a changed gain fails naming the KPI, its value,
the golden value and the tolerance, the JUnit XML has what the Jenkins JUnit schema requires,
`--update` rewrites the values atomically, and a golden file that cannot be used is refused in
one line (exit 2)."""

from __future__ import annotations

import io
import math
import re
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import pytest

from awd_plant.physics.yaml_io import read_yaml
from awd_plant.runner.paths import config_dir
from awd_plant.runner.plugins import strategy_names
from awd_tools.check import atomic
from awd_tools.check.command import check
from awd_tools.check.golden import GoldenKpi, dump_golden, read_golden
from awd_tools.check.verdict import compare, show, tolerance_text
from awd_tools.cli import main

SHIPPED = Path(__file__).resolve().parents[1] / "config" / "golden" / "strategies.yaml"
CASE = "haldex_tight_turn"  # the case the gain tests re-run (1 s here)

# The Jenkins JUnit schema (junit-4.xsd, as JUnit 5 keeps it to test its own reports:
# junit-team/junit5 platform-tests/src/test/resources/jenkins-junit.xsd), transcribed: per
# element, the attributes it requires, the ones it allows, and its children in their order.
# The check asks for more than the schema requires: a testcase's classname (the case) and a
# failure's message (the detail) are always written.
REQUIRED = {"testsuite": {"name", "tests"}, "testcase": {"name"}, "failure": set(),
            "error": set()}
ALLOWED = {
    "testsuites": {"name", "time", "tests", "failures", "disabled", "errors"},
    "testsuite": {"name", "tests", "failures", "errors", "time", "disabled", "skipped",
                  "timestamp", "hostname", "id", "package"},
    "testcase": {"name", "assertions", "time", "classname", "status"},
    "failure": {"type", "message"}, "error": {"type", "message"},
}
CHILDREN = {"testsuites": ["testsuite"],
            "testsuite": ["properties", "testcase", "system-out", "system-err"],
            "testcase": ["skipped", "error", "failure", "system-out", "system-err"],
            "failure": [], "error": []}


def junit_problems(path: Path) -> list[str]:
    """What in the report at ``path`` breaks the transcribed schema (empty: nothing)."""
    root = ET.parse(path).getroot()
    problems = []
    if root.tag != "testsuites":
        problems.append(f"root {root.tag}")

    def visit(el: ET.Element) -> None:
        if el.tag not in ALLOWED:
            problems.append(f"unknown element {el.tag}")
            return
        missing = REQUIRED.get(el.tag, set()) - set(el.attrib)
        extra = set(el.attrib) - ALLOWED[el.tag]
        if missing or extra:
            problems.append(f"{el.tag}: missing {missing}, not allowed {extra}")
        order = [CHILDREN[el.tag].index(c.tag) if c.tag in CHILDREN[el.tag] else -1
                 for c in el]
        if -1 in order or order != sorted(order):
            problems.append(f"{el.tag}: children {[c.tag for c in el]}")
        for child in el:
            visit(child)

    visit(root)
    return problems


@pytest.fixture(scope="module")
def shipped(tmp_path_factory) -> tuple[int, str, Path]:
    """The shipped golden file checked once (exit code, table, JUnit report)."""
    junit = tmp_path_factory.mktemp("junit") / "golden.xml"
    out = io.StringIO()
    code = check(SHIPPED, junit=junit, out=out, err=io.StringIO())
    return code, out.getvalue(), junit


def test_the_shipped_golden_file_passes_and_covers_every_shipped_strategy(shipped):
    code, text, _ = shipped
    golden = read_golden(SHIPPED)
    assert code == 0, text
    rows = [line.split() for line in text.splitlines()[2:] if line.split()
            and line.split()[0] in {c.name for c in golden.cases}]
    assert len(rows) == sum(len(c.kpis) for c in golden.cases)
    assert {row[-1] for row in rows} == {"PASS"}
    assert {c.ecu for c in golden.cases} == set(strategy_names())
    assert re.search(rf"{len(rows)} KPIs of {len(golden.cases)} cases: {len(rows)} passed, "
                     r"0 failed, 0 errors", text)


def test_the_shipped_report_has_what_the_junit_schema_requires(shipped):
    _, _, junit = shipped
    assert junit_problems(junit) == []
    golden = read_golden(SHIPPED)
    suite = ET.parse(junit).getroot().find("testsuite")
    assert suite is not None and suite.get("name") == str(SHIPPED)
    assert suite.get("tests") == str(sum(len(c.kpis) for c in golden.cases))
    assert (suite.get("failures"), suite.get("errors")) == ("0", "0")
    cases = suite.findall("testcase")
    assert [(c.get("classname"), c.get("name")) for c in cases] == [
        (case.name, kpi.name) for case in golden.cases for kpi in case.kpis]
    assert all(c.find("failure") is None and float(c.get("time")) >= 0 for c in cases)


def calibration(tmp_path: Path, name: str = "haldex", **values: float) -> Path:
    """A copy of config/ecu/<name>.yaml with ``values`` in place of the file's own (its
    relative paths made absolute: the copy lives elsewhere)."""
    text = (config_dir() / "ecu" / f"{name}.yaml").read_text(encoding="utf-8")
    text = text.replace("../drivelines/", f"{config_dir() / 'drivelines'}/")
    for key, value in values.items():
        text, n = re.subn(rf"^{key}:\s*\S+", f"{key}: {value!r}", text, flags=re.M)
        assert n == 1, key
    path = tmp_path / f"{name}_{'_'.join(values) or 'copy'}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def golden_copy(tmp_path: Path, case: str = CASE, header: str = "", **changes) -> Path:
    """A golden file ``tmp_path/golden.yaml`` holding the shipped ``case`` with ``changes``."""
    golden = read_golden(SHIPPED)
    (chosen,) = [replace(c, **changes) for c in golden.cases if c.name == case]
    path = tmp_path / "golden.yaml"
    path.write_text(dump_golden(replace(golden, path=path, header=header, cases=(chosen,))),
                    encoding="utf-8")
    return path


def with_calibration(tmp_path: Path, cal: Path) -> Path:
    return golden_copy(tmp_path, calibration=cal.name, calibration_path=cal)


def test_a_changed_gain_fails_naming_the_kpi_value_golden_value_and_tolerance(tmp_path,
                                                                            capsys):
    kp = read_yaml(config_dir() / "ecu" / "haldex.yaml")["kp"]
    # the copy itself, unchanged, passes: only the gain makes the difference below
    assert main(["check", str(with_calibration(tmp_path, calibration(tmp_path)))]) == 0
    capsys.readouterr()
    golden = with_calibration(tmp_path, calibration(tmp_path, kp=2.0 * kp))
    junit = tmp_path / "junit.xml"
    assert main(["check", str(golden), "--junit", str(junit)]) == 1
    out = capsys.readouterr().out
    failures = [line for line in out.splitlines() if line.startswith("FAIL ")]
    assert failures, out
    kpis = {k.name: k for k in read_golden(golden).cases[0].kpis}
    for line in failures:
        m = re.fullmatch(rf"FAIL {CASE} (\S+): value (\S+), golden (\S+), tolerance (.+): "
                         r"\|difference\| (\S+) > (\S+)", line)
        assert m, line
        kpi = kpis[m[1]]
        assert m[3] == show(kpi.value) and m[4] == tolerance_text(kpi)
        assert abs(float(m[2]) - float(kpi.value)) > kpi.allowed  # the value is the run's
    # the coupling's peak torque follows its controller's gain: it is among them
    assert any(" peak_coupling_torque_Nm: " in line for line in failures)
    assert junit_problems(junit) == []
    suite = ET.parse(junit).getroot().find("testsuite")
    failed = [c for c in suite.findall("testcase") if c.find("failure") is not None]
    assert suite.get("failures") == str(len(failures)) == str(len(failed))
    for case in failed:
        failure = case.find("failure")
        assert failure.get("type") == "regression"
        assert f"FAIL {failure.get('message')}" in failures
        assert case.get("classname") == CASE and case.get("name") in failure.get("message")


def test_a_failed_run_is_an_error_of_each_kpi_and_update_writes_nothing(tmp_path, capsys):
    cal = calibration(tmp_path, kp=60.0)
    cal.write_text(cal.read_text().replace("kp: 60.0", "kp: [not a number]"))
    golden = with_calibration(tmp_path, cal)
    before = golden.read_bytes()
    junit = tmp_path / "junit.xml"
    assert main(["check", str(golden), "--junit", str(junit)]) == 1
    out = capsys.readouterr().out
    errors = [line for line in out.splitlines() if line.startswith("ERROR ")]
    assert len(errors) == len(read_golden(golden).cases[0].kpis)
    assert all("the run failed" in line and "kp" in line for line in errors)
    suite = ET.parse(junit).getroot().find("testsuite")
    assert suite.get("errors") == str(len(errors)) and suite.get("failures") == "0"
    assert junit_problems(junit) == []
    assert main(["check", str(golden), "--update"]) == 1
    assert "not updated" in capsys.readouterr().out
    assert golden.read_bytes() == before


def test_a_calibration_for_another_layout_is_the_cases_error(tmp_path, capsys):
    """As `awd run` does, the check refuses a calibration made for another driveline (here
    the haldex case given a calibration for a coupling 4 × geared down, torque_ratio 4):
    every KPI of the case an error naming the calibration's field, the run never made."""
    golden = with_calibration(tmp_path, calibration(tmp_path, torque_ratio=4.0))
    assert main(["check", str(golden)]) == 1
    errors = [line for line in capsys.readouterr().out.splitlines()
              if line.startswith("ERROR ")]
    assert len(errors) == len(read_golden(golden).cases[0].kpis)
    assert all("field 'torque_ratio'" in line and "'haldex'" in line for line in errors), \
        errors[0]


def test_update_rewrites_the_values_atomically_and_the_next_check_passes(tmp_path, capsys,
                                                                         monkeypatch):
    shipped = {c.name: c for c in read_golden(SHIPPED).cases}[CASE]
    # every number 100 tolerances off (and wrong exact values), a header comment and a KPI
    # that the run has as null
    def off(k: GoldenKpi) -> GoldenKpi:
        if isinstance(k.value, float):
            return replace(k, value=k.value + 100 * k.tolerance + 1)
        return replace(k, value=("X1",)) if isinstance(k.value, tuple) else k

    kpis = (*map(off, shipped.kpis), GoldenKpi("time_0_100_kmh_s", 9.0, 0.01))
    golden = golden_copy(tmp_path, header="# a header kept\n\n# over two lines", kpis=kpis)
    assert main(["check", str(golden)]) == 1
    capsys.readouterr()
    # a write that fails leaves the old file, and no temporary file
    before = golden.read_bytes()

    def broken(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "replace", broken)
    assert main(["check", str(golden), "--update"]) == 2
    assert golden.read_bytes() == before and sorted(tmp_path.iterdir()) == [golden]
    monkeypatch.undo()
    capsys.readouterr()
    assert main(["check", str(golden), "--update"]) == 0
    out = capsys.readouterr().out
    changed = [k for k in kpis if isinstance(k.value, float | tuple)]
    assert f"{len(changed)} golden value(s) updated" in out
    assert f"{CASE} time_0_100_kmh_s: 9 -> null" in out
    assert golden.read_text().startswith("# a header kept\n\n# over two lines\ncases:\n")
    assert sorted(tmp_path.iterdir()) == [golden]
    new = {k.name: k for k in read_golden(golden).cases[0].kpis}
    assert new.pop("time_0_100_kmh_s") == GoldenKpi("time_0_100_kmh_s", None, 0.01)
    assert new == {k.name: k for k in shipped.kpis}  # the tolerances kept, the values the run's
    assert main(["check", str(golden)]) == 0
    assert main(["check", str(golden), "--update"]) == 0
    assert "0 golden value(s) updated" in capsys.readouterr().out


def test_compare_exact_and_tolerant_kpis():
    kpi = GoldenKpi("x", 2.0, 0.001, 0.01)  # allowed 0.001 + 0.02
    assert compare(kpi, 2.021) is None and compare(kpi, 1.979) is None
    assert "value 2.0211, golden 2, tolerance ±0.001 + 0.01·|golden|" in compare(kpi, 2.0211)
    assert "not finite" in compare(kpi, math.nan) and "not finite" in compare(kpi, math.inf)
    assert "expected a number" in compare(kpi, None)
    assert compare(GoldenKpi("spun", False), False) is None
    assert compare(GoldenKpi("spun", False), 0) is not None  # a count is no yes/no
    assert compare(GoldenKpi("t", None), None) is None and compare(GoldenKpi("t", None), 0.0)
    assert compare(GoldenKpi("codes", ("A",)), ["A"]) is None
    assert "tolerance exact" in compare(GoldenKpi("codes", ()), ["A"])
    assert compare(GoldenKpi("n", 0), 0) is None and compare(GoldenKpi("n", 0), 1) is not None


CASE_TEXT = """cases:
  - name: c
    scenario: tight_turn
    layout: haldex
    ecu: haldex
    duration: 0.05
    kpis:
      final_speed_mps: {value: 1.0, tolerance: 0.001}
"""


@pytest.mark.parametrize(("edit", "expected"), [
    (("scenario: tight_turn", "scenario: nowhere"),
     "element 'c': field 'scenario': expected one of"),
    (("ecu: haldex", "ecu: hal"), "element 'c': field 'ecu': expected one of"),
    (("layout: haldex", "layout: [haldex]"), "field 'layout': expected a text value"),
    (("tolerance: 0.001", "tolerance: -0.001"),
     "element 'c.kpis.final_speed_mps': field 'tolerance': expected a value in [0, inf]"),
    (("tolerance: 0.001", "tolerance: .nan"), "field 'tolerance'"),
    (("{value: 1.0, ", "{"), "element 'c.kpis.final_speed_mps': field 'value': missing"),
    (("value: 1.0, tolerance: 0.001", "value: [A], tolerance: 0.001"),
     "field 'tolerance': a tolerance needs a numeric value"),
    (("value: 1.0", "value: .inf"), "field 'value': expected a finite number"),
    (("value: 1.0, tolerance", "value: 1.0, tolerence"), "field 'tolerence': unknown key"),
    (("final_speed_mps", "final_sped_mps"),
     "element 'c.kpis': field 'final_sped_mps': unknown KPI: expected one of"),
    (("duration: 0.05", "duration: 0"), "field 'duration': expected a value in [0.01, 3600]"),
    (("    duration: 0.05\n", "    commands: {haldex: 1 MPa}\n"),
     "field 'commands': commands are what the fixed ECU commands"),
    (("ecu: haldex", "ecu: fixed\n    commands: {haldex: 1 GPa}"),
     "element 'c.commands': field 'haldex'"),
    (("    duration: 0.05\n", "    calibration: missing.yaml\n"),
     "field 'calibration': expected a calibration file"),
    (("name: c", "name: c d"), "field 'name': expected 1 to 80 letters"),
    (("    kpis:\n      final_speed_mps: {value: 1.0, tolerance: 0.001}\n", "    kpis: {}\n"),
     "field 'kpis': expected a mapping of at least one KPI"),
    (("cases:\n", "cases: []\nother:\n"), "field 'other': unknown key in a golden file"),
    (("cases:\n", "kases:\n"), "field 'cases': missing"),
    (("cases:\n", "cases: [\n"), "not valid YAML"),
])
def test_a_bad_golden_file_is_refused_in_one_line(tmp_path, capsys, edit, expected):
    path = tmp_path / "bad.yaml"
    old, new = edit
    assert old in CASE_TEXT
    path.write_text(CASE_TEXT.replace(old, new, 1))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"error: {path}: ")
    assert expected in err, err


def test_the_case_text_itself_is_good_and_duplicates_and_options_are_refused(tmp_path, capsys):
    path = tmp_path / "good.yaml"
    path.write_text(CASE_TEXT.replace("value: 1.0", "value: 0.5"))  # a 0.05 s run
    assert main(["check", str(path)]) in (0, 1)  # parsed and run (the value is a guess)
    twice = tmp_path / "twice.yaml"
    twice.write_text(CASE_TEXT + CASE_TEXT.split("cases:\n")[1])
    for args, expected in [
        ([str(twice)], "element 'cases[1]': field 'name': a second case of this name"),
        ([str(path), "--only", "nope"], "--only: unknown case 'nope': expected one of c"),
        ([str(path), "--update", "--junit", str(tmp_path / "j.xml")], "give one"),
        ([str(path), "--junit", str(tmp_path)], "a directory"),
        ([str(path), "--junit", str(path)], "the golden file itself"),
    ]:
        capsys.readouterr()
        assert main(["check", *args]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and expected in err, err
