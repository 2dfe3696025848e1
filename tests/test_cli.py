"""The `awd` command line: layouts listing, rig JSON, sweeps and plots."""

from __future__ import annotations

import json

import pytest

from awd_tools.cli import main
from conftest import LAYOUTS, ROOT

REQUIRED = {"layout", "input_torque", "dw", "torque_front", "torque_rear", "split_front_pct",
            "b", "tbr"}
NAMES = ["fwd", "rwd", "open_ideal", "open_real", "open_real2", "lsd_zf_1", "lsd_zf_2",
         "lsd_zf_3", "torsen_1", "torsen_2", "torsen_3", "torsen", "viscous", "haldex",
         "chain_tc", "active_torque_bias", "onroad_tc", "tv_tc"]


def test_layouts_lists_every_required_layout_one_line_each(capsys):
    assert main(["layouts"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    listed = [line.split()[0] for line in lines]
    assert sorted(listed) == sorted(p.stem for p in LAYOUTS.glob("*.yaml"))
    assert set(NAMES) <= set(listed)
    assert len(lines) == len(listed)


def test_rig_json_single_object(capsys):
    assert main(["rig", "open_real", "--input-torque", "200", "--dw", "20", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert isinstance(out, dict)
    assert set(out) >= REQUIRED
    assert out["layout"] == "open_real"
    assert out["split_front_pct"] == pytest.approx(45.0, abs=1.0)


def test_rig_sweeps_give_lists(capsys):
    assert main(["rig", "torsen_1", "--sweep-torque", "50:250:3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [r["input_torque"] for r in out] == [50.0, 150.0, 250.0]
    assert main(["rig", "open_real", "--sweep-dw", "-20:20:5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [r["dw"] for r in out] == [-20.0, -10.0, 0.0, 10.0, 20.0]
    delta = [r["torque_front"] - r["torque_rear"] for r in out]
    assert delta[0] > 0 and delta[2] == pytest.approx(0.0, abs=1e-6) and delta[-1] < 0


def test_rig_fwd_has_no_tbr(capsys):
    assert main(["rig", "fwd", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tbr"] is None and out["split_front_pct"] == pytest.approx(100.0)


@pytest.mark.parametrize("args", [["--sweep-torque", "20:200:4"], ["--sweep-dw", "-30:30:5"],
                                  []])
def test_rig_plots(tmp_path, args):
    path = tmp_path / "rig.png"
    assert main(["rig", "lsd_zf_1", "lsd_zf_2", *args, "--plot", str(path)]) == 0
    assert path.stat().st_size > 10_000
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_rig_modes_and_commands(capsys):
    assert main(["rig", "haldex", "--command", "haldex=300000", "--json"]) == 0
    engaged = json.loads(capsys.readouterr().out)
    assert engaged["torque_rear"] > 50.0
    assert main(["rig", "chain_tc", "--mode", "FWD", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["split_front_pct"] > 99.0
    assert main(["rig", "chain_tc", "--mode", "XWD"]) == 2
    assert "no mode 'XWD'" in capsys.readouterr().err
    assert main(["rig", "haldex", "--command", "haldex=1e9"]) == 2
    assert "[0, 3e+06] Pa" in capsys.readouterr().err


def test_thesis_table(capsys):
    assert main(["rig", "--thesis"]) == 0
    out = capsys.readouterr().out
    assert "thesis F:R" in out
    for name in ("open_real", "lsd_zf_2", "torsen_2", "torsen"):
        assert name in out


def test_run_with_a_baseline_prints_both_and_the_change(capsys):
    assert main(["run", "mu_transition", "--layout", "haldex", "--ecu", "haldex",
                 "--transport", "direct", "--duration", "3", "--no-bag",
                 "--baseline", "fwd"]) == 0
    lines = {line.split()[0]: line.split()[1:] for line in capsys.readouterr().out.splitlines()
             if line.strip() and not line.startswith(" ")}
    run, base, change, unit = lines["mean_accel_mps2"]
    assert unit == "%" and float(change) == pytest.approx(
        100 * (float(run) - float(base)) / float(base), abs=0.06)
    assert lines["layout"] == ["haldex", "fwd"] and lines["ecu"] == ["haldex", "passive"]


def test_run_baseline_errors_name_the_option(capsys):
    assert main(["run", "coast_down", "--transport", "direct", "--duration", "0.1", "--no-bag",
                 "--baseline", "nosuch"]) == 2
    assert "--baseline" in capsys.readouterr().err


def test_run_says_when_it_compiles_the_kernels(capsys, monkeypatch):
    """A fresh checkout's first run compiles the physics kernels: the pause is announced."""
    import awd_plant.physics.vehicle_kernel as kernel  # noqa: PLC0415

    args = ["run", "coast_down", "--transport", "direct", "--duration", "0.1", "--no-bag",
            "--json"]
    monkeypatch.setattr(kernel, "kernels_cached", lambda: False)
    assert main(args) == 0
    assert "compiling the physics kernels" in capsys.readouterr().err
    monkeypatch.setattr(kernel, "kernels_cached", lambda: True)
    assert main(args) == 0
    assert "compiling" not in capsys.readouterr().err


def test_the_run_table_prints_the_energy_books_one_per_line(capsys):
    from awd_tools.cli import main  # noqa: PLC0415

    assert main(["run", "tip_in", "--layout", "haldex", "--transport", "direct", "--no-bag",
                 "--duration", "0.5"]) == 0
    out = capsys.readouterr().out
    lines = [line for line in out.splitlines() if line.startswith("energy.")]
    assert any(line.split()[0] == "energy.engine_work_kJ" for line in lines)
    assert all(len(line) < 80 for line in lines) and "{" not in out
    assert "None" not in out


def test_a_custom_vehicle_file_and_its_base_are_in_the_run_hash(tmp_path):
    from awd_plant.runner.build import build_vehicle, run_metadata  # noqa: PLC0415
    from awd_plant.runner.config import load_scenario  # noqa: PLC0415

    child = tmp_path / "child.yaml"
    child.write_text("base: thesis\nname: heavier\nmass: 1100\n")
    scenario = load_scenario("launch")
    stock = run_metadata(scenario, build_vehicle(scenario, "haldex"), "passive", "direct", None)
    car = build_vehicle(scenario, "haldex", str(child))
    meta = run_metadata(scenario, car, "passive", "direct", None)
    assert meta["vehicle"] == "heavier" and car.params.mass == 1100.0
    assert meta["config_hash"] != stock["config_hash"]
    assert str(child) in car.source_files and any(f.endswith("thesis.yaml")
                                                 for f in car.source_files)


def _refused(capsys, argv: list[str]) -> str:
    """``awd argv`` exits 2 with one line on stderr (argparse's own errors included)."""
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("transport", ["direct", "lockstep", "realtime"])
@pytest.mark.parametrize("value", ["0", "0.005", "inf", "nan", "1e308", "-1", "3601", "soon"])
def test_duration_means_the_same_on_every_transport(capsys, transport, value):
    err = _refused(capsys, ["run", "launch", "--transport", transport, "--no-bag",
                            "--duration", value])
    assert "--duration: expected a finite number in [0.01, 3600] s" in err


@pytest.mark.parametrize("transport", ["direct", "lockstep", "realtime"])
@pytest.mark.parametrize(("command", "words"), [
    ("warp=1", "--command warp=1: actuator 'warp': unknown actuator: expected one of haldex"),
    ("haldex=nan", "--command haldex=nan: actuator 'haldex': expected a value in [0, 3e+06] Pa, "
                   "got nan"),
    ("haldex=4e6", "expected a value in [0, 3e+06] Pa"),
    ("brake_fl=-1", "actuator 'brake_fl': expected a value in [0, "),
])
def test_commands_are_checked_before_the_run_on_every_transport(capsys, transport, command,
                                                                words):
    err = _refused(capsys, ["run", "mu_transition", "--layout", "haldex", "--ecu", "fixed",
                            "--transport", transport, "--no-bag", "--duration", "0.05",
                            "--command", command])
    assert words in err


@pytest.mark.parametrize(("argv", "words"), [
    (["rig", "open_real", "--input-torque", "inf"], "--input-torque: expected a finite number"),
    (["rig", "open_real", "--dw", "nan"], "--dw: expected a finite number"),
    (["rig", "open_real", "--sweep-dw", "0:1:100000"], "N in 1..1000"),
    (["rig", "open_real", "--sweep-torque", "0:inf:3"], "--sweep-torque: expected a finite"),
    (["rig", "haldex", "--command", "haldex=nan"], "actuator 'haldex' of layout 'haldex': "
                                                   "expected a value in [0, 3e+06] Pa"),
    (["replay", "bag", "--rate", "0"], "--rate: expected a finite number in [0.001, 1000]"),
    (["replay", "bag", "--rate", "1e-300"], "--rate: expected a finite number in [0.001, 1000]"),
    (["regress", "bag", "--tolerance", "nan"], "--tolerance: expected a finite number"),
    (["run", "launch", "--timeout", "-1"], "--timeout: expected a finite number in [0.01, 600]"),
    (["run", "launch", "--timeout", "1000"], "--timeout: expected a finite number in [0.01, 600]"),
    (["run", "launch", "--duration", "1e-9"], "--duration: expected a finite number in [0.01, "),
])
def test_numeric_options_are_finite_and_in_range(capsys, argv, words):
    assert words in _refused(capsys, argv)


@pytest.mark.parametrize(("options", "words"), [
    (["--no-bag", "--out", "x"], "--out and --no-bag contradict each other"),
    (["--out", ""], "--out '': expected a folder name without control characters"),
    (["--out", "bad\nname"], "expected a folder name without control characters"),
    (["--ecu", "passive", "--command", "haldex=1e5"], "--command is what the fixed ECU commands"),
    (["--ecu", "fixed", "--command", "haldex=1e5", "--command", "haldex=2e5"],
     "--command haldex: given more than once"),
])
def test_run_options_that_contradict_each_other_are_refused(capsys, tmp_path, monkeypatch,
                                                            options, words):
    monkeypatch.chdir(tmp_path)
    assert words in _refused(capsys, ["run", "launch", "--layout", "haldex", "--transport",
                                      "direct", "--duration", "0.05", *options])
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_a_reader_that_goes_away_ends_the_listing_quietly():
    """`awd rig ... --json | head -c 1` (80 kB, more than the pipe holds): the broken pipe is
    no error (a BrokenPipeError is an OSError: the machine-error line must not catch it
    first)."""
    import subprocess  # noqa: PLC0415
    import sys  # noqa: PLC0415
    from pathlib import Path  # noqa: PLC0415

    awd = Path(sys.executable).parent / "awd"
    proc = subprocess.run(f"'{awd}' rig open_real --sweep-torque 1:400:200 --json | "
                          "head -c 1 > /dev/null; "
                          "echo ${PIPESTATUS[0]}", shell=True, executable="/bin/bash",
                          capture_output=True, text=True, timeout=60, check=False)
    assert proc.stdout.strip() == "0" and proc.stderr == "", proc.stderr


@pytest.mark.parametrize(("ecu", "calibration", "words"), [
    ("passive", "config/ecu/haldex.yaml", "the passive ECU takes no calibration"),
    ("fixed", "config/ecu/haldex.yaml", "the fixed ECU takes no calibration"),
    ("haldex", "no/such/calibration.yaml", "no such file"),
])
def test_run_refuses_a_calibration_it_would_not_use(capsys, ecu, calibration, words):
    """A calibration given to an ECU without one is refused, not silently ignored (a run of
    the passive car would otherwise pass for the calibrated one)."""
    assert main(["run", "coast_down", "--transport", "direct", "--duration", "0.1", "--no-bag",
                 "--ecu", ecu, "--calibration", str(ROOT / calibration)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"--calibration {ROOT / calibration}: {words}" in err
