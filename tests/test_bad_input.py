"""Acceptance: bad layouts are refused with the file, element and field named."""

from __future__ import annotations

import copy
import subprocess
import sys

import pytest
import yaml

from awd_plant.physics.driveline import LayoutError, Network, layout_from_dict, load_layout
from conftest import LAYOUTS, ROOT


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
