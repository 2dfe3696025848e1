"""Driveline compliance (elements.TorsionalSpring, compliance.py): the spring element against
the two-inertia analytic solution and its energy, the reference car's driveline shuffle mode
in a tip-in at √(k_eq/J_eq), and which shafts of every vehicle layout are compliant."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from awd_plant.physics.compliance import compliant_layout
from awd_plant.physics.driveline.elements import Layout, Shaft, SpeedSource, TorsionalSpring
from awd_plant.physics.driveline.network import Network
from awd_plant.physics.vehicle import vehicle_layout
from awd_plant.runner.config import load_vehicle
from awd_plant.runner.paths import find_layout, layout_names

DT = 1e-3
THESIS = load_vehicle("thesis").params


def _crossings(x: np.ndarray) -> float:
    """Mean period (s) between upward zero crossings of x − mean(x), sampled at DT."""
    x = x - x.mean()
    up = np.flatnonzero((x[:-1] < 0.0) & (x[1:] >= 0.0))
    return float(np.diff(up).mean() * DT)


def _swing(j1: float, j2: float, k: float, c: float, steps: int) -> tuple[Network, np.ndarray]:
    """Two inertias on a spring, a starting at 10 rad/s and b at rest: the twist per step."""
    net = Network(Layout("spring", "", "", "<test>", (Shaft("a", j1), Shaft("b", j2)),
                         (TorsionalSpring("k", "a", "b", k, c),)))
    net.set_speeds({"a": 10.0, "b": 0.0})
    net.reset_ledger()
    twist = []
    for _ in range(steps):
        net.step(DT)
        twist.append(net.twist[0])
    return net, np.array(twist)


def test_two_inertias_on_a_spring_swing_at_the_analytic_frequency_without_losing_energy():
    j1, j2, k = 0.2, 0.3, 5000.0
    net, twist = _swing(j1, j2, k, 0.0, 3000)
    analytic = 2.0 * math.pi / math.sqrt(k * (1.0 / j1 + 1.0 / j2))
    assert _crossings(twist) == pytest.approx(analytic, rel=0.01)
    # the implicit midpoint rule stores ½kθ² exactly: no numerical damping, and the ledger
    # (kinetic + spring energy) closes to rounding
    ledger = net.ledger
    assert ledger.kinetic == pytest.approx(ledger.kinetic_initial, rel=1e-9)
    assert ledger.relative_residual < 1e-12 and ledger.loss == 0.0
    assert max(np.abs(twist)) == pytest.approx(10.0 / math.sqrt(k * (1 / j1 + 1 / j2)),
                                               rel=1e-3)


def test_a_damped_spring_decays_at_its_damping_ratio_and_books_the_loss():
    j1, j2, k, c = 0.2, 0.3, 5000.0, 2.0
    j_eq = j1 * j2 / (j1 + j2)
    zeta = c / (2.0 * math.sqrt(k * j_eq))
    net, x = _swing(j1, j2, k, c, 2000)
    peaks = [x[i] for i in range(1, x.size - 1) if x[i - 1] < x[i] >= x[i + 1]]
    decrement = math.log(peaks[0] / peaks[5]) / 5.0
    assert decrement == pytest.approx(2.0 * math.pi * zeta / math.sqrt(1 - zeta**2), rel=0.02)
    ledger = net.ledger
    assert ledger.loss > 0.5 * ledger.kinetic_initial
    assert ledger.relative_residual < 1e-12


def test_the_shuffle_mode_of_a_tip_in_is_the_engine_side_swinging_on_the_shafts():
    """The reference car's own driveline (fwd, one fixed 2.66 ratio, no converter, so the
    engine is on the gearbox), its front hubs turning steadily at 20 rad/s: a 60 N·m
    tip-in. The compliant shafts are the front propeller shaft (k_p, into the final drive of
    ratio i = 1.33) in series with the two half shafts in parallel (2·k_h); the inertias they
    separate are the engine side, J_eq = (J_engine·2.66² + J_input + J_front)·i² at the
    carrier, and the hubs (held). f = √(k_eq/J_eq)/2π, k_eq = 1/(1/(k_p·i²) + 1/(2·k_h));
    the pinion, carrier and side gears between the springs make it a 2-DOF chain whose first
    eigenfrequency is within 2 % of that."""
    p = replace(THESIS, gearbox=None, torque_converter=None, overall_ratio=2.66)
    lay = vehicle_layout(find_layout("fwd"), p)
    holds = tuple(SpeedSource(f"hold_{w}", f"hub_{w}", f"hold_{w}") for w in ("fl", "fr"))
    net = Network(replace(lay, elements=(*lay.elements, *holds)))
    for w in ("fl", "fr"):
        net.set_input(f"hold_{w}", 20.0)
    net.set_speeds({"hub_fl": 20.0, "hub_fr": 20.0})
    net.reset_ledger()
    engine = []
    for k in range(2000):
        net.set_input("engine_torque", 0.0 if k < 100 else 60.0)
        net.step(DT)
        engine.append(net.speed("engine"))
    measured = 1.0 / _crossings(np.array(engine[150:]))
    c, i = p.compliance, 1.33
    inertia = {s.name: s.inertia for s in lay.shafts}
    j_eq = (p.engine.inertia * 2.66**2 + inertia["input"] + inertia["front"]) * i**2
    k_prop, k_half = c.prop_shaft_stiffness * i**2, 2.0 * c.half_shaft_stiffness
    k_eq = 1.0 / (1.0 / k_prop + 1.0 / k_half)
    simple = math.sqrt(k_eq / j_eq) / (2.0 * math.pi)
    j_mid = inertia["front_pinion"] * i**2 + inertia["front_axle"] + 2 * c.half_shaft_inertia
    stiffness = np.array([[k_prop, -k_prop], [-k_prop, k_prop + k_half]])
    modes = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(np.diag([j_eq, j_mid]),
                                                              stiffness)).real))
    print(f"shuffle {measured:.2f} Hz; √(k_eq/J_eq) {simple:.2f} Hz; 2-DOF "
          f"{modes[0] / (2 * math.pi):.2f} Hz")
    assert measured == pytest.approx(simple, rel=0.05)
    assert measured == pytest.approx(modes[0] / (2.0 * math.pi), rel=0.02)
    assert net.ledger.relative_residual < 1e-9  # springs, meshes and sources close


@pytest.mark.parametrize("name", layout_names())
def test_every_driven_axle_has_compliant_propeller_and_half_shafts(name):
    layout = find_layout(name)
    compliant = compliant_layout(layout, THESIS.compliance)
    springs = {e.name for e in compliant.elements if isinstance(e, TorsionalSpring)}
    driven = [a for a in ("front", "rear")
              if any(e.name == f"{a}_final_drive" for e in layout.elements)]
    expected = set()
    for axle in driven:
        wheels = ("fl", "fr") if axle == "front" else ("rl", "rr")
        expected |= {f"{axle}_prop_shaft", *(f"half_shaft_{w}" for w in wheels)}
        assert all(compliant.ports[f"wheel_{w}"] == f"hub_{w}" for w in wheels)
    assert springs == expected
    off = compliant_layout(layout, replace(THESIS.compliance, enabled=False))
    assert off is layout


def _tight_turn_coupling(vehicle: str) -> np.ndarray:
    """The haldex coupling's torque at every 1 ms step of 0.5–5 s of tight_turn (haldex ECU)."""
    from awd_plant.runner.build import build_vehicle, coupling_names, default_calibration  # noqa: PLC0415
    from awd_plant.runner.config import load_scenario  # noqa: PLC0415
    from awd_plant.runner.direct import apply_commands  # noqa: PLC0415
    from awd_plant.runner.driver import Driver  # noqa: PLC0415
    from awd_plant.runner.frame import sensor_frame  # noqa: PLC0415
    from awd_plant.runner.plugins import load_ecu_class  # noqa: PLC0415

    scenario = load_scenario("tight_turn")
    car = build_vehicle(scenario, "haldex", vehicle)
    acts = car.layout.actuators
    core = load_ecu_class()("haldex", {a.name: (a.kind, a.minimum, a.maximum)
                                       for a in acts.values()}, None,
                            default_calibration("haldex"))
    driver, names, torque = Driver(scenario, car.params.wheelbase), coupling_names(car), []
    while car.time < 5.0:
        inputs = driver(car.time, car.body, 0.01)
        apply_commands(car, core.answer_direct(
            sensor_frame(car, names, (inputs.throttle, inputs.brake, inputs.steer))))
        for _ in range(10):
            car.step(DT, inputs)
            torque.append(car.net.clutch("coupling").torque)
    return np.array(torque[500:])


def test_the_tight_turn_coupling_torque_does_not_chatter():
    """Haldex with its ECU at full lock, 2 m/s. The rigid one-gear driveline's coupling
    torque chattered: it reversed from one 1 ms step to the next by up to 209 N·m. On the
    reference car it does not: fewer than 1 % of the steps reverse the step before (both
    above 5 N·m), and the largest single step is the pack opening at its kiss point, where the
    clutch law's capacity falls from μ_s·n·r_eff·A·p_kiss to 0 — a step of the model's own
    physics, not of the integration."""
    x = _tight_turn_coupling("thesis")
    d = np.diff(x)
    reversals = np.count_nonzero((d[:-1] * d[1:] < 0.0) & (np.abs(d[:-1]) > 5.0)
                                 & (np.abs(d[1:]) > 5.0))
    lay = find_layout("haldex")
    pack = next(e for e in lay.elements if e.name == "coupling").friction
    kiss = pack.capacity_per_pascal()[1] * pack.threshold_pressure
    power = np.abs(np.fft.rfft(x - x.mean())) ** 2
    high = power[np.fft.rfftfreq(x.size, DT) > 50.0].sum() / power.sum()
    print(f"{reversals} step reversals in {d.size} steps; largest step "
          f"{np.abs(d).max():.1f} N·m (kiss-point capacity {kiss:.1f} N·m); "
          f"{100 * high:.2f} % of the energy above 50 Hz")
    assert reversals < 0.01 * d.size
    assert np.abs(d).max() <= kiss


def test_the_hub_torques_are_the_half_shafts_spring_torques_unrounded():
    """With compliant half shafts the hub drive torque is the spring's k·θ + c·Δω: the
    published values equal the springs' own (a regression: they were truncated to whole N·m
    when no constraint row fed the hubs)."""
    from awd_plant.physics.vehicle import DriverInput  # noqa: PLC0415
    from awd_plant.runner.build import build_vehicle  # noqa: PLC0415
    from awd_plant.runner.config import load_scenario  # noqa: PLC0415

    car = build_vehicle(load_scenario("circle_40m"), "haldex")
    for _ in range(100):
        car.advance(1e-3, DriverInput(throttle=0.1), 10)
    hubs = car.hub_torques()
    springs = car.net.spring_torques()  # front prop shaft, fl, fr, rear prop shaft, rl, rr
    assert any(t != round(t) for t in hubs)
    assert hubs == pytest.approx([springs[1], springs[2], springs[4], springs[5]], rel=1e-12)
