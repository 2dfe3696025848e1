"""A hang-on calibration made for one driveline layout is refused on another (awd run, awd
sweep, awd calibrate, the ECU node), naming the file, the field, its value and what the layout
has; a matching one, or one that differs only where the ECU's models do not look, still runs.

The layouts' own gearing is checked against hand computation: haldex 1 and 1.33 (the coupling
in the rear prop shaft, axle ratio 1.33), active_torque_bias 5 and 5 × 1.33 (thesis eq. 2-25),
chain_tc (1 + σ)/σ = 1.5 and 1.5 × 1.33 with σ = 2 (Table 2-1)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from awd_ecu.control.calibration import CalibrationError
from awd_plant.runner.build import run_actuators
from awd_plant.runner.config import load_scenario
from awd_plant.runner.paths import find_layout
from awd_tools.calibration_layout import (
    LayoutShapeError,
    check_run,
    coupling_facts,
)
from awd_tools.cli import main
from awd_tools.studies.calibration_file import CalibrationError as StudyCalibrationError
from awd_tools.studies.calibration_file import load_calibration_study
from awd_tools.studies.study import StudyError, load_study
from conftest import ROOT

CONFIG = ROOT / "config"
ATB = CONFIG / "ecu" / "active_torque_bias.yaml"
HALDEX = CONFIG / "ecu" / "haldex.yaml"


def calibration(tmp_path: Path, source: Path, **changes: object) -> Path:
    """``source`` with ``changes``, its pack's layout made absolute, written to tmp_path."""
    data = yaml.safe_load(source.read_text())
    data["pack"]["layout"] = str((source.parent / data["pack"]["layout"]).resolve())
    data.update(changes)
    path = tmp_path / f"{source.stem}_edited.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def layout_copy(tmp_path: Path, source: str, edit) -> Path:
    data = yaml.safe_load((CONFIG / "drivelines" / f"{source}.yaml").read_text())
    edit(data)
    path = tmp_path / f"{source}_copy.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def check(ecu: str, cal: Path | str, layout: str) -> None:
    scenario = load_scenario("launch")
    check_run(ecu, str(cal), find_layout(layout), run_actuators(scenario, layout))


def refused_run(capsys, *args: str) -> str:
    code = main(["run", "launch", "--transport", "direct", "--no-bag", "--duration", "0.2",
                 *args])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err, err
    return err


@pytest.mark.parametrize(("layout", "actuator", "front", "torque", "slip"), [
    ("haldex", "haldex", True, 1.0, 1.33),
    ("active_torque_bias", "CL", False, 5.0, 6.65),
    ("chain_tc", "CL", True, 1.5, 1.995),
])
def test_the_layouts_coupling_gearing_against_hand_computation(layout, actuator, front, torque,
                                                               slip):
    facts = coupling_facts(find_layout(layout), actuator)
    assert facts.primary_front is front
    assert facts.torque_ratio == pytest.approx(torque, rel=1e-12)
    assert facts.slip_ratio == pytest.approx(slip, rel=1e-12)


def test_a_layout_that_is_no_hang_on_driveline_is_refused(tmp_path):
    with pytest.raises(LayoutShapeError, match="neither axle"):
        coupling_facts(find_layout("onroad_tc"), "CL1")
    with pytest.raises(LayoutShapeError, match="no clutch is commanded by actuator 'tv'"):
        coupling_facts(find_layout("tv_tc"), "tv")
    # through the check: the calibration file, 'pack', and the layout's reason
    both = layout_copy(tmp_path, "haldex", lambda d: d["elements"].update(
        ptu={"type": "gear", "mesh": "bevel", "a": "front", "b": "rear", "ratio": 1.0},
        coupling={**d["elements"]["coupling"], "a": "prop", "b": "front"}))
    with pytest.raises(CalibrationError) as exc:
        check("haldex", HALDEX, str(both))
    assert str(exc.value).startswith(f"{HALDEX}: field 'pack': ")
    assert "it drives both axles from its input shaft 'input'" in str(exc.value)


def test_a_pack_another_actuator_commands_is_refused_by_awd_run(capsys):
    err = refused_run(capsys, "--layout", "chain_tc", "--ecu", "haldex")
    assert f"{HALDEX}: field 'pack': " in err
    assert "haldex.yaml#coupling is commanded by actuator 'haldex' in its layout, but this " \
           "ECU commands 'CL'" in err


def test_another_pack_is_refused_by_awd_run_with_both_packs(capsys):
    err = refused_run(capsys, "--layout", "chain_tc", "--ecu", "active_torque_bias")
    assert err.startswith(f"error: {ATB}: field 'pack': ")
    assert "active_torque_bias.yaml#CL: μ_k·N·r_eff·A = 0.0001744 N·m/Pa" in err
    assert "8 surfaces, r_eff 60.56 mm, A 30 cm²), kiss point 50 kPa" in err
    assert "the layout 'chain_tc'" in err and "runs clutch 'CL' (actuator 'CL'): " \
           "μ_k·N·r_eff·A = 0.0004229 N·m/Pa (μ_k·D 0.12, 10 surfaces, r_eff 70.48 mm, " \
           "A 50 cm²)" in err


def test_another_kiss_point_is_refused(tmp_path):
    kiss = layout_copy(tmp_path, "haldex", lambda d: d["elements"]["coupling"].update(
        threshold_pressure="2 bar"))
    with pytest.raises(CalibrationError, match=r"field 'pack': .*kiss point 100 kPa; .*kiss "
                                               r"point 200 kPa"):
        check("haldex", HALDEX, str(kiss))


def test_the_wrong_primary_axle_is_refused(tmp_path, capsys):
    cal = calibration(tmp_path, ATB, primary_front=1)
    err = refused_run(capsys, "--layout", "active_torque_bias", "--ecu", "active_torque_bias",
                      "--calibration", str(cal))
    assert err == (f"error: {cal}: field 'primary_front': 1 (front-driven, the coupling feeds "
                   f"the rear); the layout 'active_torque_bias' "
                   f"({CONFIG / 'drivelines' / 'active_torque_bias.yaml'}) drives the rear axle "
                   f"from its input, clutch 'CL' feeds the front: expected 0 (rear-driven, the "
                   f"coupling feeds the front)")


def test_the_wrong_torque_ratio_is_refused(tmp_path, capsys):
    cal = calibration(tmp_path, ATB, torque_ratio=1.0, slip_ratio=1.33)
    err = refused_run(capsys, "--layout", "active_torque_bias", "--ecu", "active_torque_bias",
                      "--calibration", str(cal))
    assert err.startswith(f"error: {cal}: field 'torque_ratio': 1 N·m at the secondary final "
                          f"drive's input per N·m of clutch torque: the coupling would "
                          f"transmit 5 × the torque the ECU commands; the layout "
                          f"'active_torque_bias'")
    assert err.endswith("gives 5 through clutch 'CL' (expected within 0.5%)")


def test_the_wrong_slip_ratio_is_refused(tmp_path, capsys):
    cal = calibration(tmp_path, ATB, slip_ratio=1.33)
    err = refused_run(capsys, "--layout", "active_torque_bias", "--ecu", "active_torque_bias",
                      "--calibration", str(cal))
    assert err.startswith(f"error: {cal}: field 'slip_ratio': 1.33 rad/s of clutch slip per "
                          f"rad/s of axle speed difference: the thermal model would see 0.2 × "
                          f"the pack's slip power; the layout 'active_torque_bias'")
    assert err.endswith("gives 6.65 through clutch 'CL' (expected within 0.5%)")


def test_awd_regress_refuses_a_calibration_for_another_layout(tmp_path, capsys):
    """Replaying the haldex sample bag into a calibration geared 4 × is a wrong input (exit
    2, the field named), not a regression of every command."""
    cal = calibration(tmp_path, HALDEX, torque_ratio=4.0)
    sample = ROOT / "bags" / "sample_mu_transition_haldex_3s"
    assert main(["regress", str(sample), "--calibration", str(cal)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {cal}: field 'torque_ratio': ") and "\n" not in err, err


def test_the_baseline_calibration_is_checked_too(capsys):
    err = refused_run(capsys, "--layout", "haldex", "--ecu", "haldex", "--baseline",
                      "chain_tc:active_torque_bias")
    assert err.startswith(f"error: --baseline: {ATB}: field 'pack': ")


def test_a_difference_the_ecu_does_not_model_passes(tmp_path):
    """Another file, name, element name, inertias, μ_s, drag and actuator dynamics: the pack
    the ECU models (μ_k·N·r_eff·A, kiss point) and the gearing are the same."""
    def edit(d):
        d["name"] = "haldex_copy"
        d["shafts"]["prop"]["inertia"] = 0.05
        pack = d["elements"].pop("coupling")
        d["elements"]["hang_on"] = {**pack, "mu_static": 0.2, "viscous_drag": 0.0,
                                    # the same r_eff, N·A: 8 surfaces of twice the area
                                    "surfaces": 8, "piston_area": "70 cm^2"}
        d["actuators"]["haldex"]["time_constant"] = 0.1
    copy = layout_copy(tmp_path, "haldex", edit)
    check("haldex", HALDEX, str(copy))  # the shipped calibration on the copy
    cal = calibration(tmp_path, HALDEX, pack={"layout": str(copy), "element": "hang_on"})
    check("haldex", cal, "haldex")  # a calibration of the copy on the shipped layout


def test_a_matching_calibration_still_runs(capsys):
    assert main(["run", "launch", "--layout", "haldex", "--ecu", "haldex", "--transport",
                 "direct", "--no-bag", "--duration", "0.2", "--json",
                 "--baseline", "active_torque_bias:active_torque_bias"]) == 0
    assert '"finite": true' in capsys.readouterr().out


def test_awd_sweep_refuses_the_run_and_names_the_varied_field(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(yaml.safe_dump({
        "name": "s", "scenario": "launch", "layout": "haldex", "ecu": "haldex",
        "duration": 0.2, "grid": {"calibration.slip_ratio": [1.33, 2.0]}}))
    with pytest.raises(StudyError) as exc:
        load_study(study)
    assert str(exc.value) == (
        f"{study}: element 'grid': field 'calibration.slip_ratio': run 1 "
        f"(calibration.slip_ratio = 2.0): {HALDEX} (overridden): field 'slip_ratio': 2 rad/s "
        f"of clutch slip per rad/s of axle speed difference: the thermal model would see 1.5 × "
        f"the pack's slip power; the layout 'haldex' ({CONFIG / 'drivelines' / 'haldex.yaml'}) "
        f"gives 1.33 through clutch 'coupling' (expected within 0.5%)")
    study.write_text(yaml.safe_dump({
        "name": "s", "scenario": "launch", "layout": "chain_tc", "ecu": "active_torque_bias",
        "duration": 0.2}))
    with pytest.raises(StudyError, match=rf"run 0 \(no values\): {ATB}: field 'pack': "):
        load_study(study)


def test_awd_calibrate_refuses_a_study_on_another_layout(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(yaml.safe_dump({
        "name": "c", "layout": "chain_tc", "ecu": "active_torque_bias", "duration": 0.2,
        "trials": 2, "parameters": {"calibration.kp": [10, 100]},
        "scenarios": [{"scenario": "launch"}],
        "held_out": [{"scenario": "launch", "set": {"road.default": "wet"}, "name": "wet"}],
        "objective": {"time_0_50_kmh_s": {"weight": 1.0, "missing": 10.0}}}))
    with pytest.raises(StudyCalibrationError, match=rf"{ATB}: field 'pack': .*the layout "
                                                    r"'chain_tc'"):
        load_calibration_study(study)
    # the gearing is the hardware's: not a calibrated parameter
    study.write_text(yaml.safe_dump({
        "name": "c", "layout": "haldex", "ecu": "haldex", "duration": 0.2, "trials": 2,
        "parameters": {"calibration.slip_ratio": [1.0, 2.0]},
        "scenarios": [{"scenario": "launch"}],
        "held_out": [{"scenario": "launch", "set": {"road.default": "wet"}, "name": "wet"}],
        "objective": {"time_0_50_kmh_s": {"weight": 1.0, "missing": 10.0}}}))
    with pytest.raises(StudyCalibrationError, match=r"calibration\.slip_ratio.*hardware"):
        load_calibration_study(study)


def test_the_ecu_node_refuses_at_start_up_naming_the_parameter():
    """The node knows the actuators it is given, not the layout: a pack that its reference
    layout commands by another actuator is refused naming 'calibration'."""
    import rclpy  # noqa: PLC0415 - ROS only for this test
    from rclpy.context import Context  # noqa: PLC0415
    from rclpy.parameter import Parameter  # noqa: PLC0415

    from awd_ecu.ros.node import EcuNode, EcuParameterError  # noqa: PLC0415
    from awd_plant.ros.domain import reserved_domain  # noqa: PLC0415

    def params(actuator: str) -> list[Parameter]:
        return [Parameter("strategy", value="haldex"),
                Parameter("calibration", value=str(HALDEX)),
                Parameter("actuator_names", value=[actuator]),
                Parameter("actuator_kinds", value=["pressure"]),
                Parameter("actuator_min", value=[0.0]),
                Parameter("actuator_max", value=[2.0e6])]

    with reserved_domain() as domain:
        context = Context()
        rclpy.init(context=context, args=[], domain_id=domain)
        try:
            with pytest.raises(EcuParameterError) as exc:
                EcuNode(context=context, parameter_overrides=params("CL"))
            assert str(exc.value).startswith(f"parameter 'calibration': {HALDEX}: field "
                                             f"'pack': ")
            assert "is commanded by actuator 'haldex' in its layout, but this ECU commands " \
                   "'CL'" in str(exc.value)
            EcuNode(context=context, parameter_overrides=params("haldex")).destroy_node()
        finally:
            rclpy.shutdown(context=context)
