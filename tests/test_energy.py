"""Acceptance: the energy ledger closes (input − output − loss = ΔE_k), every loss is ≥ 0."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from conftest import network

DT = 1e-3
STEPS = 10_000  # 10 s


def _random_drive(net, inputs, rng, scale):
    values = {}
    for k in range(STEPS):
        if k % 10 == 0:  # new random torques every 10 ms
            values = {name: rng.uniform(-scale, scale) for name in inputs}
        for name, v in values.items():
            net.set_input(name, v)
        yield k
        net.step(DT)


def _lossless():
    return network(
        {"engine": 0.2, "gb": 0.05, "carrier": 0.05, "front": 0.3, "rear": 0.4, "ring": 0.02,
         "worm": 0.01, "aux": 0.1, "idler": 0.03},
        {"gearbox": {"type": "gear", "mesh": "bevel", "a": "engine", "b": "gb", "ratio": 2.0},
         "planetary": {"type": "planetary", "sun": "gb", "ring": "ring", "carrier": "carrier",
                       "teeth": [24, 60]},
         "diff": {"type": "differential", "carrier": "carrier", "a": "front", "b": "rear"},
         "worm_drive": {"type": "worm_gear", "worm": "worm", "gear": "aux", "ratio": 12.0},
         "chain": {"type": "chain", "a": "aux", "b": "idler", "teeth": [20, 31]},
         "spur": {"type": "gear", "a": "idler", "b": "ring", "teeth": [17, 40]},
         "engine_torque": {"type": "torque_source", "shaft": "engine"},
         "front_load": {"type": "torque_source", "shaft": "front"},
         "rear_load": {"type": "torque_source", "shaft": "rear"},
         "worm_torque": {"type": "torque_source", "shaft": "worm"}})


def test_loss_free_network_closes_its_energy_balance():
    net = _lossless()
    rng = np.random.default_rng(42)
    for _ in _random_drive(net, net.inputs, rng, 50.0):
        pass
    led = net.ledger
    assert led.loss == 0.0
    assert led.numerical == 0.0  # no damping, no locks: the step adds nothing of its own
    assert led.input > 100.0  # the test did real work
    assert led.relative_residual < 1e-9, led


def test_loss_free_network_with_a_moving_speed_source():
    net = network(
        {"a": 0.1, "b": 0.2, "c": 0.05},
        {"ab": {"type": "gear", "a": "a", "b": "b", "teeth": [20, 50]},
         "bc": {"type": "chain", "a": "b", "b": "c", "ratio": 0.5},
         "hold": {"type": "speed_source", "shaft": "c"},
         "push": {"type": "torque_source", "shaft": "a"}})
    rng = np.random.default_rng(3)
    target = 0.0
    for k in range(STEPS):
        target += rng.normal(0.0, 0.2)
        net.set_input("hold", target)
        if k % 10 == 0:
            net.set_input("push", rng.uniform(-20, 20))
        net.step(DT)
    assert net.ledger.relative_residual < 1e-9, net.ledger


def _lossy():
    pack = {"outer_radius": 0.1, "inner_radius": 0.06, "surfaces": 4, "piston_area": 0.002,
            "mu_kinetic": 0.12, "mu_static": 0.15, "threshold_pressure": 1e4,
            "viscous_drag": 0.01}
    net = network(
        {"engine": 0.2, "gb": 0.05, "carrier": 0.05, "front": 0.3, "rear": 0.4, "ring": 0.02,
         "worm": 0.01, "aux": 0.1},
        {"gearbox": {"type": "gear", "mesh": "bevel", "a": "engine", "b": "gb", "ratio": 2.0,
                     "efficiency": 0.95},
         "planetary": {"type": "planetary", "sun": "gb", "ring": "ring", "carrier": "carrier",
                       "teeth": [24, 60], "efficiency": 0.97},
         "ring_brake": {"type": "brake", "shaft": "ring", **pack,
                        "pressure": {"law": "actuator", "actuator": "brake"}},
         "diff": {"type": "differential", "carrier": "carrier", "a": "front", "b": "rear",
                  "efficiency": 0.85},
         "lsd": {"type": "clutch", "a": "front", "b": "rear", **pack,
                 "pressure": {"law": "actuator", "actuator": "lsd"}},
         "worm_drive": {"type": "worm_gear", "worm": "worm", "gear": "aux", "ratio": 12.0,
                        "efficiency_direct": 0.7, "efficiency_inverse": 0.4},
         "vc": {"type": "viscous_coupling", "a": "rear", "b": "aux",
                "coefficients": [2.0, 0.05, 0.001]},
         "engine_torque": {"type": "torque_source", "shaft": "engine"},
         "front_load": {"type": "torque_source", "shaft": "front"},
         "rear_load": {"type": "torque_source", "shaft": "rear"},
         "worm_torque": {"type": "torque_source", "shaft": "worm"}},
        actuators={"brake": {"kind": "pressure", "max": 5e6},
                   "lsd": {"kind": "pressure", "max": 5e6}})
    net.layout.shafts  # noqa: B018 - the layout is loaded and validated
    return net


def test_lossy_network_every_loss_non_negative_and_balance_closes():
    net = _lossy()
    rng = np.random.default_rng(11)
    worst = 0.0
    states = set()
    modes = set()
    for k in _random_drive(net, net.inputs, rng, 60.0):
        if k % 50 == 0:
            net.set_command("brake", rng.choice([0.0, rng.uniform(0.0, 5e6)]))
            net.set_command("lsd", rng.choice([0.0, rng.uniform(0.0, 2e6)]))
        if k:
            worst = min(worst, *net.losses.values())
            states.add(net.clutch("lsd").state)
            states.add(net.clutch("ring_brake").state)
            modes.update(net.mesh_mode(m) for m in ("gearbox", "diff", "worm_drive"))
    assert worst >= 0.0
    assert {"stuck", "slipping"} <= states  # the random run exercised both clutch states
    assert {"a", "b"} <= modes  # and both power-flow directions
    led = net.ledger
    assert led.loss > 10.0
    assert 0.0 <= led.numerical < 1e-3 * led.loss  # lock-ups and reversals: small
    assert led.relative_residual < 1e-9, led


def test_power_flow_direction_does_not_chatter():
    """Steady driving through a lossy gear: the driving side is decided once, not per step."""
    net = network(
        {"a": 0.1, "b": 0.2},
        {"g": {"type": "gear", "mesh": "bevel", "a": "a", "b": "b", "ratio": 3.0,
               "efficiency": 0.9},
         "drive": {"type": "torque_source", "shaft": "a"},
         "load": {"type": "torque_source", "shaft": "b"}})
    net.set_speeds({"a": 30.0})
    net.set_input("drive", 10.0)
    net.set_input("load", -25.0)
    seen = []
    for _ in range(2000):
        net.step(DT)
        seen.append(net.mesh_mode("g"))
    assert set(seen) == {"a"}
    # overrun: the load now drives the input; one change of direction, then steady
    net.set_input("drive", -5.0)
    net.set_input("load", 5.0)
    for _ in range(500):  # short of the speed reversal, which would be a second, real change
        net.step(DT)
        seen.append(net.mesh_mode("g"))
    changes = sum(1 for x, y in itertools.pairwise(seen) if x != y)
    assert changes == 1
    assert net.losses["g"] > 0.0


@pytest.mark.parametrize("eta", [0.9, 0.6])
def test_gear_efficiency_scales_the_driven_torque(eta):
    """Seed 000 eq. 1–2: with a driving a, T_b = −η·i·T_a (here a bevel of ratio i, same sense)."""
    net = network(
        {"a": 0.1, "b": 0.2},
        {"g": {"type": "gear", "mesh": "bevel", "a": "a", "b": "b", "ratio": 2.0,
               "efficiency": eta},
         "drive": {"type": "torque_source", "shaft": "a"},
         "hold": {"type": "speed_source", "shaft": "b", "value": 10.0}})
    net.set_speeds({"b": 10.0})
    net.set_input("drive", 40.0)
    net.step(DT)
    assert net.multiplier("hold") == pytest.approx(eta * 2.0 * 40.0, rel=1e-9)
    assert net.losses["g"] == pytest.approx((1 - eta) * 40.0 * 20.0, rel=1e-9)


def test_a_configuration_built_on_first_use_steps_as_one_built_before():
    """The compiled step returns MISS, changing nothing, when it needs a configuration not yet
    built; the retry must take exactly the step a network that had it all along takes."""
    def run(prebuilt):
        net = _lossy()
        for key in prebuilt:
            net._config_index(*key)
        rng = np.random.default_rng(5)
        speeds = []
        for k in _random_drive(net, net.inputs, rng, 60.0):
            if k % 50 == 0:
                net.set_command("brake", rng.choice([0.0, rng.uniform(0.0, 5e6)]))
                net.set_command("lsd", rng.choice([0.0, rng.uniform(0.0, 2e6)]))
            speeds.append(net.omega.copy())
        return net, np.array(speeds)

    first, fresh = run([])
    keys = list(first._config_of)
    assert len(keys) > 5  # the random run needed several configurations
    second, warm = run(keys)
    assert np.array_equal(fresh, warm)
    assert first.ledger == second.ledger
