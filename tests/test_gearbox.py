"""The automatic gearbox (awd_plant/physics/gearbox.py): its kinematics and element torques
against the closed forms and the published ZF 6HP26 ratios, the shifts' phases in the
vehicle, the 0–100 km/h launch, kick-down, reverse, lock-up and the one-gear configuration."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from awd_plant.physics.driveline.elements import Layout, Shaft, SpeedSource, TorqueSource
from awd_plant.physics.driveline.network import Network
from awd_plant.physics.gearbox import (
    APPLY,
    ELEMENTS,
    GearboxParams,
    element_factors,
    gear_ratio,
    gearbox_parts,
)
from awd_plant.physics.road import Road
from awd_plant.physics.tyre import load_surfaces
from awd_plant.physics.vehicle import DriverInput, Vehicle
from awd_plant.ros.recorder import BagRecorder
from awd_plant.runner.config import ConfigError, load_scenario, load_vehicle
from awd_plant.runner.direct import run_direct
from awd_plant.runner.paths import find_layout
from awd_plant.runner.series import RunSeries
from conftest import ROOT

DT = 1e-3
P = GearboxParams()
THESIS = load_vehicle("thesis").params
SURFACES = load_surfaces(ROOT / "config" / "surfaces.yaml")
# ZF 6HP26 as published (rounded to 3 decimals)
PUBLISHED = {1: 4.171, 2: 2.340, 3: 1.521, 4: 1.143, 5: 0.867, 6: 0.691, -1: -3.403}


def test_ratios_are_the_closed_forms_and_the_published_ones():
    s1, s2, s3 = P.sigmas()
    closed = {1: (1 + s1) / s3, 2: (1 + s1) * (s2 + s3) / (s3 * (1 + s2)), 3: 1 + s1,
              4: 1 / (1 - s1 * s3 / (1 + s1)), 5: 1 / (1 + s1 * s2 / (1 + s1)),
              6: 1 / (1 + s2), -1: -(1 + s1) / s2}
    for gear, value in closed.items():
        assert gear_ratio(P, gear) == pytest.approx(value, rel=1e-12)
        assert gear_ratio(P, gear) == pytest.approx(PUBLISHED[gear], abs=6e-4)


def _gearset(gear: int) -> Network:
    """The gearset alone on a rig: an input torque, the output held at a speed, ``gear``'s
    two elements at full pressure."""
    shafts, elements = gearbox_parts(P, "input", "out", 1.0)
    pressures = {e: (1e7 if e in APPLY[gear] else 0.0) for e in ELEMENTS}
    elements = [replace(e, pressure=replace(e.pressure, value=pressures[e.name[-1]]))
                if e.name.startswith("shift_") else e for e in elements]
    layout = Layout("gearset", "", "", "<test>", (Shaft("input", 0.05), *shafts,
                                                  Shaft("out", 0.1)),
                    (*elements, TorqueSource("drive", "input", "drive"),
                     SpeedSource("held", "out", "held")))
    return Network(layout)


@pytest.mark.parametrize("gear", sorted(APPLY))
def test_the_network_carries_the_element_torques_of_the_static_solve(gear):
    """Through the driveline engine: input torque 100 N·m, output turning steadily at
    10 rad/s; the two applied elements carry factor × 100 N·m and the output gets
    η^±1·i × 100 (the output stage carries the gearbox's loss)."""
    net = _gearset(gear)
    ratio = gear_ratio(P, gear)
    net.set_input("held", 10.0)
    net.set_speeds({"out": 10.0, "input": 10.0 * ratio})
    net.set_input("drive", 100.0)
    for _ in range(5):
        net.step(DT)
    factors = element_factors(P, gear)
    for e, k in factors.items():
        status = net.clutch(f"shift_{e}")
        assert status.state == "stuck"
        assert abs(status.torque) == pytest.approx(100.0 * k, rel=1e-6)
    assert net.speed("input") == pytest.approx(10.0 * ratio, rel=1e-9)
    # forward gears: the input drives, the output gets η·i·τ; reverse: the input turns
    # backwards against its torque, so the held output drives the set and gets i·τ/η
    eta = P.efficiency if ratio > 0.0 else 1.0 / P.efficiency
    assert -net.element_torque("held", "out") == pytest.approx(100.0 * ratio * eta, rel=1e-6)


def _car(layout: str = "haldex", road: Road | None = None, **box: float) -> Vehicle:
    params = THESIS if not box else replace(THESIS, gearbox=replace(THESIS.gearbox, **box))
    return Vehicle(params, find_layout(layout), road or Road(), SURFACES)


@pytest.fixture(scope="module")
def launch(tmp_path_factory):
    """The 0–100 km/h launch (scenarios/launch.yaml) on haldex with the haldex ECU,
    recorded."""
    out = tmp_path_factory.mktemp("launch") / "bag"
    series = RunSeries()
    kpis = run_direct(load_scenario("launch"), layout="haldex", ecu="haldex", series=series,
                      recorder=BagRecorder(out))
    return kpis, series, out


def test_the_launch_reaches_100_kmh_in_4_5_to_7_s_with_the_gears_shifting(launch):
    kpis, series, out = launch
    v, t = np.array(series.v), np.array(series.t)
    reached = int(np.argmax(v >= 100.0 / 3.6))
    start = t[np.flatnonzero(v[:reached] < 0.01)[-1]]  # the last frame at rest
    t100 = float(t[reached] - start)
    print(f"0-100 km/h {kpis['time_0_100_kmh_s']} s (series: {t100:.2f} s)")
    assert 4.5 <= kpis["time_0_100_kmh_s"] <= 7.0
    assert kpis["time_0_100_kmh_s"] == pytest.approx(t100, abs=0.011)
    gears = []
    with AnyReader([out], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conns = [c for c in reader.connections if c.topic == "/vehicle/powertrain"]
        for conn, _, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            gears.append(int(msg.position[list(msg.name).index("gear")]))
    changes = [g for k, g in enumerate(gears) if k == 0 or g != gears[k - 1]]
    print("gears in the bag:", changes)
    assert changes[:4] == [1, 2, 3, 4]  # one at a time, up
    # traction control on dry: no wheel above a slip of 0.3 for more than 0.5 s at a stretch
    slip = np.array(series.slip)
    for w in range(4):
        above = np.concatenate([[0], (slip[:, w] > 0.3).astype(int), [0]])
        edges = np.flatnonzero(np.diff(above))
        longest = max((edges[1::2] - edges[::2]) * 0.01, default=0.0)
        assert longest <= 0.5, (w, longest)


def _trace(car: Vehicle, throttle, until: float) -> list[dict[str, float]]:
    rows = []
    out_shaft = car.layout.ports["input"]
    while car.time < until - 1e-9:
        car.step(DT, DriverInput(throttle=throttle(car.time)))
        rows.append({"t": car.time, "gear": car.tcu.gear, "phase": car.tcu.phase,
                     "engine": car.engine_speed, "turbine": car.net.speed("turbine"),
                     "ring": car.net.speed("gearbox_ring"),
                     "out_torque": car.net.element_torque("gearbox_output", out_shaft),
                     "lockup": car.net.clutch("lockup").state})
    return rows


def _shifts(rows: list[dict]) -> list[tuple[int, int]]:
    """(first, last) row index of each shift (phases other than steady)."""
    busy = np.array([r["phase"] != "steady" for r in rows], dtype=int)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], busy, [0]])))
    return list(zip(edges[::2], edges[1::2] - 1, strict=True))


def test_an_upshift_has_a_torque_hole_an_inertia_phase_and_synchronises_the_engine():
    """The 2 → 3 upshift at full throttle, lock-up closed: 0.3–0.5 s from the torque phase's
    start to Y's lock; the output torque falls in the torque phase (to the 3rd gear level,
    i3/i2 = 0.65 of the 2nd gear torque, and below), the engine is pulled down by the shift
    element itself to the 3rd gear's synchronous speed i3·ω_ring."""
    car = _car()
    car.command("haldex", 3e6)
    rows = _trace(car, lambda t: 1.0, 6.0)
    shifts = _shifts(rows)
    start, end = next((a, b) for a, b in shifts if rows[b]["gear"] == 3)
    before, after = rows[start - 1], rows[end + 1]
    duration = rows[end]["t"] - rows[start]["t"] + DT
    phases = [r["phase"] for r in rows[start:end + 1]]
    print(f"2-3 shift {duration:.3f} s: torque {phases.count('torque')} ms, inertia "
          f"{phases.count('inertia')} ms, lock {phases.count('lock')} ms; output torque "
          f"{before['out_torque']:.0f} → min {min(r['out_torque'] for r in rows[start:end]):.0f}")
    assert 0.3 <= duration <= 0.5
    assert phases.count("torque") == round(P.torque_phase / DT)
    assert phases.count("inertia") > 50  # ms: the engine is synchronised by the clutch
    assert before["lockup"] == "stuck" and after["lockup"] == "stuck"
    hole = min(r["out_torque"] for r in rows[start:end])
    assert hole < 0.7 * before["out_torque"]
    ratio3 = gear_ratio(P, 3)
    assert after["engine"] == pytest.approx(ratio3 * after["ring"], rel=1e-6)
    assert before["engine"] == pytest.approx(gear_ratio(P, 2) * before["ring"], rel=1e-6)


def test_kick_down_shifts_down_with_the_engine_speeding_up_first():
    """Cruising at 100 km/h on a quarter throttle, then full throttle: the TCU shifts down
    (power-on: the off-going element slips first and the engine runs up to the lower gear's
    synchronous speed before the on-coming one applies)."""
    car = _car()
    car.set_speed(100.0 / 3.6)
    rows = _trace(car, lambda t: 0.25 if t < 3.0 else 1.0, 3.0)
    cruise = rows[-1]["gear"]
    rows = _trace(car, lambda t: 1.0, 4.5)
    start, end = _shifts(rows)[0]
    phases = [r["phase"] for r in rows[start:end + 1]]
    assert rows[end + 1]["gear"] == cruise - 1
    assert phases[0] == "release" and phases.count("release") > 30
    assert rows[start]["t"] - 3.0 < 0.05  # at the kick-down
    lower = gear_ratio(P, cruise - 1)
    assert rows[end + 1]["engine"] == pytest.approx(lower * rows[end + 1]["ring"], rel=1e-3)
    print(f"kick-down {cruise} → {cruise - 1} in {rows[end]['t'] - rows[start]['t']:.3f} s")


def test_reverse_drives_the_car_backwards():
    car = _car("fwd")
    car.select("R")
    rows = _trace(car, lambda t: 0.3, 3.0)
    assert car.gear == -1 and rows[-1]["gear"] == -1
    assert car.body.vx < -2.0
    assert rows[-1]["ring"] < 0.0 < rows[-1]["turbine"]


def test_the_lock_up_clutch_closes_above_its_speed_in_second_and_up():
    car = _car()
    car.set_speed(60.0 / 3.6)
    rows = _trace(car, lambda t: 0.3, 1.0)
    assert rows[-1]["gear"] >= 2 and rows[-1]["lockup"] == "stuck"
    assert rows[-1]["engine"] == pytest.approx(rows[-1]["turbine"], rel=1e-9)
    slow = _car()
    rows = _trace(slow, lambda t: 0.2, 1.0)  # from rest, in first
    assert all(r["lockup"] != "stuck" for r in rows)


def test_the_one_gear_thesis_car_keeps_the_thesis_ratio():
    params = load_vehicle("thesis_one_gear").params
    car = Vehicle(params, find_layout("haldex"), Road(), SURFACES)
    assert params.gearbox is None and car.tcu is None and car.gear == 1
    car.net.set_speeds({"input": 10.0})
    assert car.net.speed("turbine") / car.net.speed("prop") == pytest.approx(2.66)
    # the thesis's own tyre (no load sensitivity) on a rigid steering, its quasi-static load
    # transfer; the rest is thesis.yaml's
    assert params.tyre.load_sensitivity == 0.0 and params.tyre.stiffness_peak_load == 0.0
    assert params.steering.per_newton == 0.0
    own = ("gearbox", "name", "overall_ratio", "gearbox_efficiency", "tyre", "steering",
           "suspension", "compliance")
    assert {k: v for k, v in vars(params).items() if k not in own} \
        == {k: v for k, v in vars(THESIS).items() if k not in own}


def test_gearbox_section_errors_name_the_field(tmp_path):
    base = (ROOT / "config" / "vehicles" / "thesis.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(base.replace("type: automatic", "type: cvt"))
    with pytest.raises(ConfigError, match=r"gearbox.*type.*expected one of fixed, automatic"):
        load_vehicle(bad)
    bad.write_text(base.replace("full_throttle: 3000 rpm", "full_throttle: 7000 rpm"))
    with pytest.raises(ConfigError, match=r"gearbox.*downshift.*below the upshift"):
        load_vehicle(bad)
    bad.write_text("base: no_such_car\n")
    with pytest.raises(ConfigError, match="unknown vehicle 'no_such_car'"):
        load_vehicle(bad)


def test_shifting_keeps_the_driveline_energy_balance():
    """The network's ledger over a run with four upshifts (clutch slip, lock-up, converter)
    closes to rounding: no shift creates or loses energy unaccounted."""
    car = _car()
    car.command("haldex", 3e6)
    car.net.reset_ledger()
    _trace(car, lambda t: 1.0, 9.0)
    ledger = car.net.ledger
    assert car.tcu.shifts >= 3
    print(ledger)
    assert ledger.relative_residual <= 1e-9
    assert ledger.numerical <= 1e-3 * ledger.input  # the lock-ups' impulses are small


def test_drive_is_held_in_neutral_while_the_car_rolls_backwards():
    """Reverse interlock: D selected at −5 m/s stays in neutral (no forward gear, the front
    wheels not driven against the motion) until the car is below 1 m/s, then engages."""
    car = _car("fwd")
    car.select("R")
    _trace(car, lambda t: 0.3, 2.5)
    assert car.body.vx < -1.0
    car.select("D")
    assert car.gear == 0 and car.tcu.selector == "N"
    while car.body.vx < -1.0:
        car.step(DT, DriverInput(brake=0.3))
        assert car.gear == 0
    for _ in range(50):
        car.step(DT, DriverInput(brake=0.3))
    assert car.tcu.selector == "D" and car.gear == 1


def test_a_garage_shift_mid_shift_clears_the_torque_cut_and_set_speed_starts_clean():
    """Selecting a range (or restarting at a speed) in the middle of an upshift's inertia
    phase leaves no engine torque cut behind; set_speed restarts the springs untwisted and
    the body without roll, pitch or accelerations."""
    car = _car()
    car.command("haldex", 3e6)
    while car.tcu.phase != "inertia":
        car.step(DT, DriverInput(throttle=1.0))
    car.step(DT, DriverInput(throttle=1.0))
    assert car.tcu.torque_factor < 1.0
    car.select("D")
    assert car.tcu.torque_factor == 1.0 and car.tcu.phase == "steady"
    for _ in range(30):  # through the TCU's next updates: no cut comes back
        car.step(DT, DriverInput(throttle=1.0))
        assert car.tcu.torque_factor == 1.0 or car.tcu.phase != "steady"
    car.set_speed(20.0)
    assert not car.net.twist.any() and not car.body.a[6:].any()
    car.step(DT, DriverInput())
    assert max(abs(t) for t in car.hub_torques()) < 50.0  # no wound-up half shafts


def test_the_tcu_alone_runs_an_upshift_through_its_phases_at_the_stated_pressures():
    """The TCU's law (shift_control.py) on its own inputs, 1 → 2 at full throttle: the torque
    phase ramps X (D) down and Y (C) up to p_sync = k_C·(|τ|·(1 − cut) + J·Δω/T_i)/(Pa per
    N·m) over 120 ms, the inertia phase cuts the engine torque by 30 % until the input is
    synchronous, the lock phase ramps C to full over 60 ms; then 2nd, A and C at full."""
    from awd_plant.physics.shift_control import ShiftControl, Wiring  # noqa: PLC0415

    wiring = Wiring(ring=0, input=1, engine=2, packs=(3, 4, 5, 6, 7), lockup_pack=8,
                    engine_inertia=0.2, turbine_inertia=0.05, period=0.01)
    tcu = ShiftControl(P, 600.0, 300.0, wiring)
    out, torque, dt = 6300.0 * np.pi / 30.0 / tcu.ratios[1], 250.0, 1e-3
    per_nm = 1.0 / P.element.capacity_per_pascal()[0]
    slip = (tcu.ratios[1] - tcu.ratios[2]) * out
    sync = tcu.factors[2]["C"] * (torque * (1.0 - P.torque_cut)
                                  + 0.05 * slip / P.inertia_phase) * per_nm
    phases, t = [], 0.0
    speed = tcu.ratios[1] * out  # the input stays in 1st until the inertia phase
    while t < 1.0:
        cmd = tcu.update(dt, 1.0, out, speed, torque, 5.0)
        t += dt
        phases.append(tcu.phase)
        if tcu.phase == "torque" and abs(t - 0.061) < 1e-9:  # half way through the ramp
            assert cmd.pressures["C"] == pytest.approx(0.5 * sync, rel=1e-9)
            assert cmd.pressures["D"] == pytest.approx(0.5 * tcu.full["D"], rel=1e-9)
        if tcu.phase == "inertia" and phases[-2] == "inertia":  # the cut from its 2nd update
            assert cmd.torque_factor == pytest.approx(1.0 - P.torque_cut)
            assert cmd.pressures["C"] == pytest.approx(sync, rel=1e-12)
            if t > 0.3:
                speed = tcu.ratios[2] * out  # synchronous in 2nd
    changes = [p for k, p in enumerate(phases) if k == 0 or p != phases[k - 1]]
    assert changes == ["torque", "inertia", "lock", "steady"]
    assert phases.count("torque") == 120 and phases.count("lock") == 60
    assert tcu.gear == 2 and tcu.shifts == 1 and tcu.torque_factor == 1.0
    assert tcu.pressures == {e: (tcu.full[e] if e in ("A", "C") else 0.0) for e in ELEMENTS}


def test_no_upshift_while_a_driven_wheel_spins():
    """split_mu_spin (traction control off): the ice wheels spin the gearbox input past the
    full-throttle upshift speed in first, and the TCU holds first while the brake system
    reports a driven wheel spinning (its surface speed above 1.2·v_x + 1 m/s)."""
    from awd_plant.runner.build import build_vehicle  # noqa: PLC0415
    from awd_plant.runner.driver import Driver  # noqa: PLC0415

    scenario = load_scenario("split_mu_spin")
    car = build_vehicle(scenario, "open_ideal")
    driver = Driver(scenario, car.params.wheelbase)
    radius, above = car.params.tyre.radius, 0
    while car.time < 4.0:
        inputs = driver(car.time, car.body, 0.01)
        car.advance(DT, inputs, 10)
        fastest = max(float(car.net.omega[i]) for i in car.wheel_index) * radius
        spinning = fastest > 1.2 * abs(car.body.vx) + 1.0
        input_speed = car.tcu.ratios[1] * car.net.speed("gearbox_ring")
        if spinning and input_speed > P.up_speed[1] + 10.0:
            above += 1
            assert car.gear == 1, car.time
    assert inputs.throttle == 1.0 and above >= 50  # 0.5 s past the upshift speed, in first


def test_set_speed_drops_a_range_waiting_for_the_car_to_slow():
    """R selected while rolling forward waits in neutral; restarting the car (set_speed)
    drops it, so the car stays in neutral when it is slow, where the waiting range would
    have engaged."""
    car = _car("fwd")
    car.set_speed(10.0)
    car.select("R")
    assert car.tcu.selector == "N" and car.tcu.pending == "R"
    car.set_speed(0.5)
    assert car.tcu.pending is None
    for _ in range(30):
        car.step(DT, DriverInput(brake=0.3))
    assert car.tcu.selector == "N" and car.gear == 0


def test_the_synchronised_inertia_is_the_turbine_and_the_engine_once_locked_up():
    """J_in of the TCU's sync pressure (shift_control.input_inertia): the turbine with the
    lock-up open, turbine + engine with it full, the engine alone without a converter."""
    from awd_plant.physics.shift_control import (  # noqa: PLC0415
        ST_LOCKUP,
        ShiftControl,
        Wiring,
        input_inertia,
    )

    for pack, expected in ((8, (0.05, 0.25)), (-1, (0.2, 0.2))):
        tcu = ShiftControl(P, 600.0, 300.0, Wiring(0, 1, 2, (3, 4, 5, 6, 7), pack, 0.2, 0.05,
                                                   0.01))
        tcu.state[ST_LOCKUP] = 0.5 * tcu.lockup_full
        assert input_inertia(tcu.par, tcu.state) == expected[0]
        tcu.state[ST_LOCKUP] = tcu.lockup_full
        assert input_inertia(tcu.par, tcu.state) == pytest.approx(expected[1], rel=1e-15)


def test_the_vehicle_steps_nothing_for_no_steps():
    car = _car()
    car.advance(DT, DriverInput(throttle=1.0), 0)
    assert car.time == 0.0 and car.body.vx == 0.0


def test_the_vehicle_refuses_steps_it_cannot_take():
    """A step count that is not whole (2.5 would never be done), a dt that is not > 0, an EDL
    that is not one, a gear that is not one: each refused with what was expected."""
    from awd_plant.physics.brakes import EdlParams  # noqa: PLC0415

    car = _car()
    with pytest.raises(TypeError, match="integer"):
        car.advance(DT, DriverInput(), 2.5)
    for dt in (0.0, -1e-3, float("nan")):
        with pytest.raises(ValueError, match="dt must be > 0 s"):
            car.advance(dt, DriverInput(), 1)
    with pytest.raises(TypeError, match="expected a BrakeTractionControl or None"):
        car.edl = EdlParams()
    assert car.edl is None
    for gear in (True, 7, 0):
        with pytest.raises(ValueError, match="gear: expected 1…6"):
            car.tcu.engage(gear)
    assert car.time == 0.0 and car.gear == 1
