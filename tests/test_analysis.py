"""`awd analyze`: the KPIs of a bag equal those of its live run and agree between the lockstep
and direct transports; CSV and plot; a cut bag is analysed as far as it goes."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from awd_tools.cli import main
from conftest import record

DERIVED = ("finite", "distance_m", "final_speed_mps", "mean_accel_mps2", "peak_accel_mps2",
           "time_0_50_kmh_s", "peak_front_slip", "peak_rear_slip", "peak_slip_difference",
           "peak_yaw_rate_rps", "peak_coupling_torque_Nm", "mean_abs_slip",
           "yaw_rate_rms_error_rps", "peak_sideslip_rad", "max_wheel_speed_rps")


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    root = tmp_path_factory.mktemp("analysis")
    return {t: record(root / t, "step_steer", "tv_rear", "torque_vectoring", transport=t,
                      duration=2.0) for t in ("direct", "lockstep")}


def _analyze(capsys, *args):
    capsys.readouterr()
    assert main(["analyze", *map(str, args), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_the_same_kpis_over_lockstep_and_direct_and_as_the_live_run(bags, capsys):
    direct, lockstep = (_analyze(capsys, bags[t]) for t in ("direct", "lockstep"))
    assert {k: direct[k] for k in DERIVED} == {k: lockstep[k] for k in DERIVED}
    assert direct["frames"] == lockstep["frames"] == 200
    assert direct["transport"] == "direct" and lockstep["transport"] == "lockstep"
    assert main(["run", "step_steer", "--layout", "tv_rear", "--ecu", "torque_vectoring",
                 "--transport", "direct", "--duration", "2", "--no-bag", "--json"]) == 0
    live = json.loads(capsys.readouterr().out)
    assert {k: direct[k] for k in DERIVED} == {k: live[k] for k in DERIVED}
    assert direct["yaw_rate_rms_error_rps"] > 0.0
    # the live lockstep run's KPIs use the car's own understeer yardstick too
    assert main(["run", "step_steer", "--layout", "tv_rear", "--ecu", "torque_vectoring",
                 "--duration", "2", "--no-bag", "--json"]) == 0
    live = json.loads(capsys.readouterr().out)
    for k in ("yaw_rate_rms_error_understeer_rps", "yaw_peak_overshoot_understeer"):
        assert live[k] == direct[k], k
    assert live["yaw_rate_rms_error_understeer_rps"] != live["yaw_rate_rms_error_rps"]
    # tv_rear is rear-driven with free-rolling front wheels: the front share of drive is ~0
    assert abs(direct["front_torque_share_mean"]) < 0.02
    assert direct["peak_slip_rl"] >= direct["rms_slip_rl"] > 0.0


def test_a_live_lockstep_run_has_the_direct_runs_clutch_figures(capsys):
    """`awd run` over lockstep gave clutch_slip_energy_kJ 0.0 (its series had no couplings):
    the clutch figures of the live run are the direct run's, and not zero."""
    runs = {}
    for transport in ("direct", "lockstep"):
        assert main(["run", "mu_transition", "--layout", "haldex", "--ecu", "haldex",
                     "--transport", transport, "--duration", "1", "--no-bag", "--json"]) == 0
        runs[transport] = json.loads(capsys.readouterr().out)
    for k in ("clutch_slip_energy_kJ", "peak_pack_temperature_C", "peak_coupling_torque_Nm"):
        assert runs["lockstep"][k] == runs["direct"][k], k
    assert runs["direct"]["clutch_slip_energy_kJ"] > 0.0


@pytest.fixture(scope="module")
def haldex_bags(tmp_path_factory):
    root = tmp_path_factory.mktemp("haldex")
    return {t: record(root / t, duration=3.0, transport=t) for t in ("direct", "lockstep")}


def test_the_bag_kpis_agree_over_lockstep_and_direct(haldex_bags, capsys):
    """Engine, clutch, temperature and fault figures too: the direct transport records the
    ECU's /diagnostics as its node publishes them."""
    direct, lockstep = (_analyze(capsys, haldex_bags[t]) for t in ("direct", "lockstep"))
    for k in ("transport", "wall_time", "real_time_factor"):
        direct.pop(k, None), lockstep.pop(k, None)
    assert direct == lockstep
    assert direct["clutch_slip_energy_kJ"] > 0.0
    # the ECU's estimate starts at the calibration's ambient and rises while the pack slips
    assert direct["peak_clutch_temperature_C"] > 40.0
    assert direct["fault_count"] == 0 and direct["fault_codes"] == []


def test_slip_energy_matches_the_plants_clutch_loss():
    """∫|T·Δω|dt over the 100 Hz frames against the network's own ledger of the pack's
    friction loss at 1 kHz, on a run where the coupling slips hard (a fixed, low pressure)."""
    from awd_plant.runner.build import build_vehicle, coupling_names  # noqa: PLC0415
    from awd_plant.runner.config import load_scenario  # noqa: PLC0415
    from awd_plant.runner.driver import Driver  # noqa: PLC0415
    from awd_plant.runner.frame import sensor_frame  # noqa: PLC0415
    from awd_tools.bags.analysis import clutch_slip_energy  # noqa: PLC0415

    scenario = load_scenario("mu_transition_spin")
    car = build_vehicle(scenario, "haldex", None)
    car.net.set_command("haldex", 2.0e5)  # Pa: a fraction of the pack's capacity
    driver = Driver(scenario, car.params.wheelbase)
    names = coupling_names(car)
    frames, ledger = [sensor_frame(car, names, (0.0, 0.0, 0.0))], 0.0
    for _ in range(300):
        inputs = driver(car.time, car.body, 0.01)
        for _ in range(10):
            car.step(1e-3, inputs)
            ledger += 1e-3 * car.net.losses["coupling"]
        frames.append(sensor_frame(car, names, (inputs.throttle, inputs.brake, inputs.steer)))
    k = frames[0].driveline_names.index("coupling")
    columns = {"t": np.array([f.stamp for f in frames]),
               "clutch_coupling_slip": np.array([f.driveline_speed[k] for f in frames]),
               "clutch_coupling_torque": np.array([f.driveline_torque[k] for f in frames])}
    sampled = clutch_slip_energy(columns)
    print(f"slip energy: frames {sampled:.1f} J, plant ledger {ledger:.1f} J")
    assert ledger > 1000.0  # J: the pack really slipped
    assert sampled == pytest.approx(ledger, rel=0.03)


def test_csv_and_plot(bags, capsys, tmp_path):
    out = _analyze(capsys, bags["direct"], "--csv", tmp_path, "--plots", tmp_path)
    with open(out["csv"]) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 200
    assert {"t", "vx", "yaw_rate", "omega_rl", "slip_rr", "steering", "cmd_tv"} <= set(rows[0])
    assert float(rows[-1]["t"]) == pytest.approx(2.0)
    assert (tmp_path / "summary.png").stat().st_size > 10_000
    assert main(["analyze", str(bags["direct"]), "--csv", str(tmp_path)]) == 2  # no overwrite


def test_the_thesis_figure_set(haldex_bags, capsys, tmp_path):
    out = _analyze(capsys, haldex_bags["direct"], "--plots", tmp_path)
    names = {"summary.png", "powertrain.png", "axles.png", "slips.png", "vehicle.png",
             "clutches.png"}
    assert {p.rsplit("/", 1)[1] for p in out["plots"]} == names
    for name in names:
        assert (tmp_path / name).stat().st_size > 10_000
    assert main(["analyze", str(haldex_bags["direct"]), "--plots", str(tmp_path)]) == 2
    assert "refusing to overwrite" in capsys.readouterr().err


def test_the_engine_is_on_the_driveline_topic(haldex_bags):
    """Engine speed (rad/s) and brake torque (N·m) are in the bag: full throttle from rest
    raises the speed from idle, with torque up to the engine's peak."""
    from awd_tools.bags.analysis import analyze  # noqa: PLC0415

    c = analyze(haldex_bags["direct"]).columns
    assert c["engine_speed"][-1] > 2.0 * c["engine_speed"][0] > 0.0
    assert 100.0 < np.max(c["engine_torque"]) < 450.0
    # the coupling's torque column excludes the engine's
    assert np.all(c["coupling_torque"] == np.abs(c["clutch_coupling_torque"]))


def test_a_cut_bag_is_analysed_as_far_as_it_goes(capsys, tmp_path):
    cut = record(tmp_path / "cut", duration=20.0)  # several MCAP chunks
    (cut / "metadata.yaml").unlink()
    (mcap,) = cut.glob("*.mcap")
    data = mcap.read_bytes()
    mcap.write_bytes(data[: len(data) // 2])
    capsys.readouterr()
    assert main(["analyze", str(cut), "--json"]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert 100 < out["frames"] < 2000
    assert "did not finish" in captured.err and "readable up to" in captured.err


def test_not_a_bag(tmp_path, capsys):
    (tmp_path / "x.mcap").write_bytes(b"\x89MCAP0\r\n garbage")
    assert main(["analyze", str(tmp_path / "x.mcap")]) == 2
    assert capsys.readouterr().err.startswith("error:")


def test_compare_puts_the_runs_side_by_side(bags, capsys, tmp_path):
    capsys.readouterr()
    assert main(["compare", str(bags["direct"]), str(bags["lockstep"]), "--plots",
                 str(tmp_path)]) == 0
    lines = {line.split()[0]: line for line in capsys.readouterr().out.splitlines()[1:]}
    assert "(+0.0 %)" in lines["yaw_rate_rms_error_rps"]  # the same run over two transports
    assert lines["transport"].split()[1:] == ["direct", "lockstep"]
    assert (tmp_path / "compare.png").stat().st_size > 10_000
    assert (tmp_path / "compare_driveline.png").stat().st_size > 10_000
    assert main(["compare", str(bags["direct"]), str(bags["lockstep"]), "--plots",
                 str(tmp_path)]) == 2  # never overwritten
    assert "refusing to overwrite" in capsys.readouterr().err
    assert main(["compare", str(bags["direct"]), str(bags["direct"]), "--json"]) == 0
    runs = json.loads(capsys.readouterr().out)
    assert len(runs) == 2 and runs[0]["mean_accel_mps2"] == runs[1]["mean_accel_mps2"]
