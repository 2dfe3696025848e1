"""Acceptance: bad layouts are refused with the file, element and field named."""

from __future__ import annotations

import copy
import math
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml

from awd_ecu.control.calibration import load_calibration
from awd_plant.physics.driveline import LayoutError, Network, layout_from_dict, load_layout
from conftest import LAYOUTS, ROOT

NAN = math.nan


def _base():
    return yaml.safe_load((LAYOUTS / "open_real.yaml").read_text())


def _write(tmp_path, data, name="broken.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _error(tmp_path, data) -> LayoutError:
    path = _write(tmp_path, data)
    with pytest.raises(LayoutError) as info:
        Network(load_layout(path))
    assert str(path) in str(info.value)
    return info.value


def test_over_constrained_layout_names_the_redundant_elements(tmp_path):
    data = _base()
    # a second gear path between input and carrier: a loop that repeats centre_pinion
    data["shafts"]["idler"] = {"inertia": 0.01}
    data["elements"]["path_1"] = {"type": "gear", "mesh": "bevel", "a": "input", "b": "idler",
                                  "ratio": 2.0}
    data["elements"]["path_2"] = {"type": "gear", "mesh": "bevel", "a": "idler",
                                  "b": "carrier", "ratio": 0.665}
    err = _error(tmp_path, data)
    text = str(err)
    assert "over-constrained" in text
    assert "path_2" in text and "centre_pinion" in text and "path_1" in text


def test_speed_source_on_a_fixed_shaft_is_over_constrained():
    data = _base()
    data["elements"]["hold_front"] = {"type": "speed_source", "shaft": "front"}
    data["elements"]["hold_rear"] = {"type": "speed_source", "shaft": "rear"}
    data["elements"]["hold_input"] = {"type": "speed_source", "shaft": "input"}
    with pytest.raises(LayoutError, match=r"element 'hold_input'.*over-constrained"):
        Network(layout_from_dict(data))


@pytest.mark.parametrize(("mutate", "element", "field", "words"), [
    (lambda d: d["elements"]["centre_diff"].update(efficency=0.9),
     "centre_diff", "efficency", "unknown key"),
    (lambda d: d["shafts"]["carrier"].pop("inertia"), "carrier", "inertia", "missing"),
    (lambda d: d["elements"]["centre_pinion"].update(ratio=-1.33),
     "centre_pinion", "ratio", "expected a value in (0"),
    (lambda d: d["elements"]["centre_diff"].update(a="frnot"),
     "centre_diff", "a", "unknown shaft 'frnot'"),
    (lambda d: d["shafts"]["carrier"].update(inertia="0.05 Pa"),
     "carrier", "inertia", "not a inertia"),
    (lambda d: d["shafts"]["carrier"].update(inertia="heavy"),
     "carrier", "inertia", "expected a inertia"),
    (lambda d: d["elements"]["centre_diff"].update(efficiency=1.5),
     "centre_diff", "efficiency", "expected a value in (0, 1]"),
    (lambda d: d["elements"]["centre_diff"].update(type="diferential"),
     "centre_diff", "type", "expected one of"),
    (lambda d: d["shafts"]["carrier"].update(inertia=-0.05), "carrier", "inertia", "(0, inf]"),
    (lambda d: d.update(colour="red"), None, "colour", "unknown top-level key"),
])
def test_malformed_layout_names_file_element_and_field(tmp_path, mutate, element, field, words):
    data = copy.deepcopy(_base())
    mutate(data)
    err = _error(tmp_path, data)
    assert err.element == element
    assert err.field == field
    assert words in str(err)


def test_clutch_field_errors(tmp_path):
    data = yaml.safe_load((LAYOUTS / "lsd_zf_2.yaml").read_text())
    data["elements"]["clutch_front"]["outer_diameter"] = "300 kg"
    err = _error(tmp_path, data)
    assert (err.element, err.field) == ("clutch_front", "outer_diameter")
    assert "not a length" in str(err)
    data = yaml.safe_load((LAYOUTS / "lsd_zf_2.yaml").read_text())
    rear = data["elements"]["clutch_rear"]  # its pressure law is a YAML alias of the front's
    rear["pressure"] = {**rear["pressure"], "element": "nonexistent"}
    err = _error(tmp_path, data)
    assert (err.element, err.field) == ("clutch_rear", "pressure.element")
    data = yaml.safe_load((LAYOUTS / "haldex.yaml").read_text())
    data["elements"]["coupling"]["pressure"]["actuator"] = "haldx"
    err = _error(tmp_path, data)
    assert (err.element, err.field) == ("coupling", "pressure.actuator")
    assert "unknown actuator 'haldx'" in str(err)


def test_not_yaml_names_the_line(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: x\nshafts: {a: {inertia: 1}\n")
    with pytest.raises(LayoutError, match=r"bad.yaml: not valid YAML at line"):
        load_layout(path)


def test_cli_reports_without_traceback(tmp_path):
    data = _base()
    data["shafts"]["carrier"].pop("inertia")
    path = _write(tmp_path, data)
    proc = subprocess.run([sys.executable, "-m", "awd_tools.cli", "rig", str(path)],
                          capture_output=True, text=True, cwd=ROOT, check=False)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert "element 'carrier': field 'inertia': missing" in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "awd_tools.cli", "rig", "no_such_layout"],
                          capture_output=True, text=True, cwd=ROOT, check=False)
    assert proc.returncode == 2
    assert "unknown layout 'no_such_layout'" in proc.stderr and "open_real" in proc.stderr


def test_set_command_checks_range_and_name():
    net = Network(load_layout(LAYOUTS / "haldex.yaml"))
    with pytest.raises(ValueError, match=r"\[0, 3e\+06\] Pa"):
        net.set_command("haldex", 5e6)
    with pytest.raises(ValueError, match=r"finite|expected"):
        net.set_command("haldex", float("nan"))
    with pytest.raises(KeyError, match="unknown actuator"):
        net.set_command("nope", 1.0)


# --- every file kind at the boundary (issue 13): one line naming file, element, field ------

BOMB = "\n".join(["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
                 + [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]"
                    for i in range(1, 12)])  # 9^12 nodes once expanded


def _readers(config: Path) -> dict[str, Callable[[Path], object]]:
    """Every configuration file kind and its reader (surfaces from ``config``'s copy)."""
    from awd_ecu.control.hang_on import RANGES, HangOnCalibration  # noqa: PLC0415
    from awd_plant.physics.tyre import load_surfaces  # noqa: PLC0415
    from awd_plant.runner.config import load_scenario, load_vehicle  # noqa: PLC0415

    return {"layout": load_layout, "vehicle": load_vehicle, "scenario": load_scenario,
            "surfaces": load_surfaces,
            "calibration": lambda p: load_calibration(HangOnCalibration, p, RANGES)}


@pytest.mark.parametrize("kind", ["layout", "vehicle", "scenario", "surfaces", "calibration"])
@pytest.mark.parametrize(("content", "words"), [
    (BOMB.encode(), "alias"), (b"\x89PNG\r\n\x1a\n\x00\xff\xfe", "expected UTF-8 text"),
    (b"name: [unclosed\n", "not valid YAML at line"), (b"- 1\n- 2\n", "mapping"),
])
def test_every_file_kind_refuses_bombs_binary_and_malformed_files_in_one_line(
        tmp_path, kind, content, words):
    path = tmp_path / "broken.yaml"
    path.write_bytes(content)
    start = time.perf_counter()
    with pytest.raises(ValueError) as info:
        _readers(tmp_path)[kind](path)
    assert time.perf_counter() - start < 1.0  # refused, not expanded
    text = str(info.value)
    assert text.startswith(str(path)) and "\n" not in text and words in text, text


def _edited(tmp_path, relative: str, edit: Callable[[dict], None]) -> Path:
    data = yaml.safe_load((ROOT / "config" / relative).read_text())
    edit(data)
    return _write(tmp_path, data, Path(relative).name)


@pytest.mark.parametrize(("kind", "relative", "edit", "where"), [
    ("vehicle", "vehicles/thesis.yaml", lambda d: d.update(torque_converter="no"),
     "field 'torque_converter': expected true or false, got str 'no'"),
    ("vehicle", "vehicles/thesis.yaml", lambda d: d.update(mass=1e308), "field 'mass'"),
    ("vehicle", "vehicles/thesis.yaml", lambda d: d.update(mass=1e-300), "field 'mass'"),
    ("vehicle", "vehicles/thesis.yaml", lambda d: d["tyre"].update(nominal_load=1),
     "element 'tyre': field 'nominal_load'"),
    ("layout", "drivelines/haldex.yaml", lambda d: d["ports"].update(input=["x"]),
     "element 'ports': field 'input': unknown shaft ['x']"),
    ("layout", "drivelines/chain_tc.yaml", lambda d: d.update(default_mode=["a"]),
     "field 'default_mode': expected a text value"),
    ("layout", "drivelines/chain_tc.yaml", lambda d: d["modes"]["AWD"].update(CL="yes"),
     "element 'mode AWD': field 'CL'"),
    ("scenario", "scenarios/mu_transition.yaml", lambda d: d["road"].update(segments=5),
     "element 'road': field 'segments': expected a list"),
    ("scenario", "scenarios/mu_transition.yaml", lambda d: d.update(commands=5),
     "field 'commands': expected a mapping"),
    ("scenario", "scenarios/mu_transition.yaml", lambda d: d.update(commands={"haldex": NAN}),
     "element 'commands': field 'haldex': expected a finite number"),
    ("scenario", "scenarios/mu_transition.yaml", lambda d: d.update(duration=1e308),
     "field 'duration'"),
    ("scenario", "scenarios/mu_transition.yaml", lambda d: d.update(duration=3601),
     "field 'duration': expected a value in [0.01, 3600] s"),
    ("scenario", "scenarios/mu_transition.yaml", lambda d: d["driver"].update(neutral="yes"),
     "element 'driver': field 'neutral': expected true or false"),
    ("surfaces", "surfaces.yaml", lambda d: d["dry"]["longitudinal"].update(B=NAN),
     "element 'dry.longitudinal': field 'B': expected a finite number"),
    ("surfaces", "surfaces.yaml", lambda d: d["ice"]["longitudinal"].update(D=math.inf),
     "element 'ice.longitudinal': field 'D'"),
    ("calibration", "ecu/haldex.yaml", lambda d: d.update(kp=NAN),
     "field 'kp': expected a finite number"),
])
def test_strict_types_finite_physical_numbers_and_known_names(tmp_path, kind, relative, edit,
                                                              where):
    path = _edited(tmp_path, relative, edit)
    if kind == "calibration":  # its clutch pack is named relative to the file
        shutil.copytree(ROOT / "config" / "drivelines", tmp_path.parent / "drivelines",
                        dirs_exist_ok=True)
    with pytest.raises(ValueError) as info:
        _readers(tmp_path)[kind](path)
    text = str(info.value)
    assert text.startswith(f"{path}: ") and where in text and "\n" not in text, text


def test_scenario_commands_are_checked_against_the_layouts_actuators(tmp_path):
    from awd_plant.runner.build import build_vehicle  # noqa: PLC0415
    from awd_plant.runner.config import ConfigError, load_scenario  # noqa: PLC0415

    for commands, words in (({"warp": 1.0}, "field 'warp': unknown actuator: expected one of "
                                            "haldex"),
                            ({"haldex": 5e6}, "field 'haldex': expected a value in [0, 3e+06] "
                                              "Pa, got 5000000.0 (layout haldex)")):
        path = _edited(tmp_path, "scenarios/mu_transition.yaml",
                       lambda d, c=commands: d.update(commands=c))
        with pytest.raises(ConfigError) as info:
            build_vehicle(load_scenario(path), "haldex")
        assert str(info.value).startswith(f"{path}: element 'commands': ")
        assert words in str(info.value)


def test_a_mode_value_of_1_is_one_unit_not_on(tmp_path):
    """``1 == True`` in Python: a mode's ``CL: 1`` was read as "on" (the maximum)."""
    path = _edited(tmp_path, "drivelines/chain_tc.yaml",
                   lambda d: d["modes"]["AWD"].update(CL=1))
    assert load_layout(path).modes["AWD"]["CL"] == 1.0


@pytest.mark.parametrize("reader", ["plant", "ecu"])
def test_an_endless_file_and_a_repeated_key_are_refused_in_one_line(tmp_path, reader):
    """/dev/zero has no size to check first: the readers read at most their limit + 1 byte
    (before: all 24 GB of memory); a key given twice is refused (PyYAML keeps the last one
    silently: a second `dry:` in surfaces.yaml ran "dry" on the wet coefficients)."""
    from awd_ecu.control.clutch_pack import ClutchPackError  # noqa: PLC0415
    from awd_ecu.control.clutch_pack import read_yaml as ecu_read_yaml  # noqa: PLC0415
    from awd_plant.physics.yaml_io import ConfigError, read_yaml  # noqa: PLC0415

    read, error = (read_yaml, ConfigError) if reader == "plant" else (ecu_read_yaml,
                                                                      ClutchPackError)
    with pytest.raises(error, match="expected a YAML file of at most 1000000 bytes"):
        read(Path("/dev/zero"))
    twice = tmp_path / "twice.yaml"
    twice.write_text("dry: {mu: 1.0}\nwet: {mu: 0.7, nested: {a: 1, a: 2}}\n")
    with pytest.raises(error, match=r"line 2, column \d+: the key 'a' is repeated"):
        read(twice)
    twice.write_text("dry: 1\ndry: 2\n")
    with pytest.raises(error, match="the key 'dry' is repeated") as info:
        read(twice)
    assert len(str(info.value).splitlines()) == 1
    merged = tmp_path / "merge.yaml"  # merge keys are not repeats
    merged.write_text("a: &x {p: 1}\nb: {<<: *x, q: 2}\n")
    assert read(merged) == {"a": {"p": 1}, "b": {"p": 1, "q": 2}}


def test_the_plant_reader_parses_a_content_once_and_never_hands_out_a_stale_or_shared_copy(
        tmp_path):
    """read_yaml keeps each content's parse (a run reads its files several times): an edited
    file, even of the same size at once, is read anew, and what a caller changes in its
    copy is not what the next caller gets."""
    from awd_plant.physics import yaml_io  # noqa: PLC0415
    from awd_plant.physics.yaml_io import read_yaml  # noqa: PLC0415

    path = tmp_path / "car.yaml"
    path.write_text("mass: 1500\ntyre: {radius: 0.31}\n")
    parses = yaml_io._parsed.cache_info().misses
    first = read_yaml(path)
    read_yaml(path)
    assert yaml_io._parsed.cache_info().misses == parses + 1  # the second read parsed nothing
    first["tyre"]["radius"] = 9.0
    assert read_yaml(path) == {"mass": 1500, "tyre": {"radius": 0.31}}
    path.write_text("mass: 1600\ntyre: {radius: 0.31}\n")  # same size, same instant
    assert read_yaml(path)["mass"] == 1600
    shared = tmp_path / "shared.yaml"  # an alias stays one object in each copy
    shared.write_text("a: &x {p: 1}\nb: *x\n")
    doc = read_yaml(shared)
    assert doc["a"] is doc["b"] and read_yaml(shared)["a"] is not doc["a"]
