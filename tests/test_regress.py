"""`awd regress`: a recorded run's frames fed open loop to the ECU reproduce its commands
exactly with the same strategy and calibration, over both transports and both command types;
a changed gain shows on the affected actuator and fails."""

from __future__ import annotations

import json
import shutil

import pytest
import yaml

from awd_tools.cli import main
from conftest import ROOT, calibration_data, record


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    root = tmp_path_factory.mktemp("regress")
    return {
        "direct": record(root / "direct"),
        "lockstep": record(root / "lockstep", transport="lockstep"),
        "tv": record(root / "tv", "step_steer", "tv_rear", "torque_vectoring", duration=2.0),
    }


def _regress(capsys, *args):
    capsys.readouterr()
    code = main(["regress", *map(str, args), "--json"])
    return code, json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("which", ["direct", "lockstep", "tv"])
def test_the_unchanged_ecu_reproduces_the_recording_exactly(bags, capsys, which):
    code, out = _regress(capsys, bags[which])
    assert code == 0 and out["within"]
    (act,) = out["actuators"]
    assert act["frames"] == (200 if which == "tv" else 100)
    assert act["max_abs"] == 0.0 and act["rms"] == 0.0


def test_a_changed_gain_shows_on_the_actuator_and_fails(bags, capsys, tmp_path):
    cal = calibration_data(ROOT / "config" / "ecu" / "haldex.yaml")
    cal["max_torque"] = 0.5 * cal["max_torque"]  # the launch on ice holds the maximum
    path = tmp_path / "haldex.yaml"
    path.write_text(yaml.safe_dump(cal))
    code, out = _regress(capsys, bags["lockstep"], "--calibration", path)
    (act,) = out["actuators"]
    assert code == 1 and not out["within"]
    assert act["actuator"] == "haldex" and act["max_abs"] > 1e3 and act["rms"] > 0.0
    # the same difference passes a tolerance above it
    code, _ = _regress(capsys, bags["lockstep"], "--calibration", path, "--tolerance",
                       act["max_abs"] * 1.01)
    assert code == 0


def test_a_foreign_bag_is_a_clear_error(bags, capsys, tmp_path):
    foreign = tmp_path / "foreign"
    shutil.copytree(bags["direct"], foreign)
    meta = yaml.safe_load((foreign / "metadata.yaml").read_text())
    meta["rosbag2_bagfile_information"].pop("custom_data")
    (foreign / "metadata.yaml").write_text(yaml.safe_dump(meta))
    assert main(["regress", str(foreign)]) == 2
    assert "give --ecu and --layout" in capsys.readouterr().err
    code, out = _regress(capsys, foreign, "--ecu", "haldex", "--layout", "haldex")
    assert code == 0 and out["actuators"][0]["max_abs"] == 0.0


def test_a_bag_without_metadata_yaml_uses_the_mcap_record(bags, capsys, tmp_path):
    """metadata.yaml gone: the run's metadata is read from the MCAP's rosbag2 record, the whole
    recording compared, with the warning."""
    bag = tmp_path / "bag"
    shutil.copytree(bags["direct"], bag)
    (bag / "metadata.yaml").unlink()
    code, out = _regress(capsys, bag)
    assert code == 0 and out["actuators"][0]["frames"] == 100
    assert out["actuators"][0]["max_abs"] == 0.0
    assert main(["regress", str(bag)]) == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no metadata.yaml" in err


def test_a_cut_bag_is_compared_up_to_its_last_good_chunk(capsys, tmp_path):
    """A recording killed mid-run (no metadata.yaml, the MCAP cut in its third chunk):
    compared exactly up to the damage, one warning line naming where it ends, exit 0."""
    bag = record(tmp_path / "cut", duration=4.5)  # three chunks
    (bag / "metadata.yaml").unlink()
    (mcap,) = bag.glob("*.mcap")
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * 0.8)])
    assert main(["regress", str(bag)]) == 2  # the metadata went with the file's end
    assert "give --ecu and --layout" in capsys.readouterr().err
    code, out = _regress(capsys, bag, "--ecu", "haldex", "--layout", "haldex")
    (act,) = out["actuators"]
    assert code == 0 and 0 < act["frames"] < 450 and act["max_abs"] == 0.0
    assert main(["regress", str(bag), "--ecu", "haldex", "--layout", "haldex"]) == 0
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith(f"warning: {bag}: no metadata.yaml") and "chunk 3" in line
    assert "readable up to t = " in line


def test_the_shipped_sample_bag_regresses_exactly(capsys):
    """bags/sample_mu_transition_haldex_3s (recorded in lockstep on another checkout): its
    calibration is found in this one's config/ecu, said in a warning when the recorded path
    is not there, and today's haldex ECU answers its 300 frames exactly as recorded."""
    sample = ROOT / "bags" / "sample_mu_transition_haldex_3s"
    assert main(["regress", str(sample), "--tolerance", "0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["within"] and out["calibration"].endswith("config/ecu/haldex.yaml")
    assert [(a["actuator"], a["frames"], a["max_abs"]) for a in out["actuators"]] == [
        ("haldex", 300, 0.0)]
