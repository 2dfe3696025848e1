"""Acceptance: a friction clutch between two inertias sticks, slips and re-locks correctly."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from conftest import network

DT = 1e-3
PACK = {"outer_radius": 0.1, "inner_radius": 0.05, "surfaces": 2, "piston_area": 0.01,
        "mu_kinetic": 0.1, "mu_static": 0.15, "threshold_pressure": 1000.0}


def _pair(pressure: float = 1e5, **pack):
    net = network(
        {"a": 0.2, "b": 0.3},
        {"pack": {"type": "clutch", "a": "a", "b": "b", **{**PACK, **pack},
                  "pressure": {"law": "actuator", "actuator": "p"}},
         "drive": {"type": "torque_source", "shaft": "a"},
         "load": {"type": "torque_source", "shaft": "b"}},
        actuators={"p": {"kind": "pressure", "max": 1e6}})
    net.set_command("p", pressure)
    return net


def _capacities(pressure):
    r_eff = 2 / 3 * (0.1**3 - 0.05**3) / (0.1**2 - 0.05**2)
    k = 2 * r_eff * 0.01 * pressure
    return 0.1 * k, 0.15 * k


def test_capacity_follows_equations_3_6_and_3_7():
    net = _pair(2e5)
    net.step(DT)
    status = net.clutch("pack")
    kin, sta = _capacities(2e5)
    assert status.capacity_kinetic == pytest.approx(kin, rel=1e-12)
    assert status.capacity_static == pytest.approx(sta, rel=1e-12)
    below = _pair(999.0)  # under the engagement threshold: no friction at all
    below.step(DT)
    assert below.clutch("pack").capacity_static == 0.0


def test_stays_locked_below_static_capacity():
    net = _pair()
    _kin, sta = _capacities(1e5)
    net.set_speeds({"a": 10.0, "b": 10.0})
    # the torque the pack must carry: T·J_b/(J_a+J_b) for a drive T on a alone
    drive = 0.95 * sta * 0.5 / 0.3
    net.set_input("drive", drive)
    for _ in range(1000):
        net.step(DT)
        status = net.clutch("pack")
        assert status.state == "stuck"
        assert abs(status.slip) <= 1e-12
        assert abs(status.torque) <= sta
    assert net.clutch("pack").torque == pytest.approx(drive * 0.3 / 0.5, rel=1e-9)


def test_slips_with_kinetic_torque_above_static_capacity():
    net = _pair()
    kin, sta = _capacities(1e5)
    net.set_speeds({"a": 10.0, "b": 10.0})
    net.set_input("drive", 1.05 * sta * 0.5 / 0.3)
    states = []
    for _ in range(200):
        net.step(DT)
        states.append(net.clutch("pack").state)
    assert states[-1] == "slipping"
    status = net.clutch("pack")
    assert status.slip > 0.0
    assert status.torque == pytest.approx(kin, rel=1e-12)  # no drag configured
    assert states.count("stuck") == 0 or states.index("slipping") < 2


def test_relocks_when_slip_crosses_zero_and_does_not_chatter():
    """Start slipping at 20 rad/s with only friction acting: the slip decays at the rate the
    kinetic torque sets, the pack locks when Δω crosses zero, and stays locked."""
    net = _pair()
    kin, _ = _capacities(1e5)
    net.set_speeds({"a": 30.0, "b": 10.0})
    slips, states = [], []
    for _ in range(1500):
        net.step(DT)
        slips.append(net.clutch("pack").slip)
        states.append(net.clutch("pack").state)
    decel = kin * (1 / 0.2 + 1 / 0.3)  # d(Δω)/dt while slipping
    lock_at = next(i for i, s in enumerate(states) if s == "stuck")
    assert lock_at == pytest.approx(20.0 / decel / DT, abs=1.5)
    assert slips[lock_at - 10] == pytest.approx(20.0 - decel * (lock_at - 9) * DT, abs=1e-9)
    assert all(s == "stuck" for s in states[lock_at:])
    assert all(abs(s) <= 1e-12 for s in slips[lock_at:])
    # momentum is conserved through the lock: common speed = (J_a ω_a + J_b ω_b)/(J_a + J_b)
    assert net.speed("a") == pytest.approx((0.2 * 30 + 0.3 * 10) / 0.5, rel=1e-12)


def test_at_most_two_state_changes_per_crossing_under_oscillating_torque():
    """An oscillating drive makes the slip cross zero repeatedly: each crossing costs at most
    two changes (slip → stick, stick → slip)."""
    net = _pair()
    _, sta = _capacities(1e5)
    net.set_speeds({"a": 0.0, "b": 0.0})
    states, slips = [], []
    for k in range(4000):
        net.set_input("drive", 3.0 * sta * np.sin(2 * np.pi * 2.0 * k * DT))
        net.step(DT)
        states.append(net.clutch("pack").state)
        slips.append(net.clutch("pack").slip)
    changes = sum(1 for x, y in itertools.pairwise(states) if x != y)
    crossings = sum(1 for x, y in itertools.pairwise(slips)
                    if (x > 0 >= y) or (x < 0 <= y) or (x == 0) != (y == 0))
    assert {"stuck", "slipping"} <= set(states)
    assert changes <= 2 * max(crossings, 1)
    # and no flicker: a lock may hold for a single step when the slip reaches zero exactly
    # at a step boundary with more torque than the static capacity (a real stick-slip
    # event), but two single-step spells never follow each other
    spells = np.diff([i for i in range(1, len(states)) if states[i] != states[i - 1]])
    assert spells.size
    assert not any(x == 1 and y == 1 for x, y in itertools.pairwise(spells))


def test_brake_holds_a_shaft_against_the_housing():
    net = network(
        {"a": 0.2},
        {"hold": {"type": "brake", "shaft": "a", **PACK,
                  "pressure": {"law": "constant", "value": 2e5}},
         "drive": {"type": "torque_source", "shaft": "a"}})
    _, sta = _capacities(2e5)
    net.set_input("drive", 0.9 * sta)
    for _ in range(100):
        net.step(DT)
    assert net.speed("a") == 0.0 or abs(net.speed("a")) < 1e-12
    net.set_input("drive", 1.1 * sta)
    for _ in range(100):
        net.step(DT)
    assert net.speed("a") > 0.0


def test_force_commanded_brake_uses_the_normal_force():
    """A brake commanded by normal force N: capacity μ·D·n·r_eff·N (pressure N/A)."""
    net = network(
        {"a": 0.2},
        {"hold": {"type": "brake", "shaft": "a", **PACK,
                  "pressure": {"law": "actuator", "actuator": "clamp"}},
         "drive": {"type": "torque_source", "shaft": "a"}},
        actuators={"clamp": {"kind": "force", "max": "20 kN"}})
    net.set_command("clamp", 2000.0)
    net.step(DT)
    kin, sta = _capacities(2000.0 / 0.01)
    status = net.clutch("hold")
    assert status.pressure == pytest.approx(2000.0 / 0.01)
    assert status.capacity_kinetic == pytest.approx(kin, rel=1e-12)
    assert status.capacity_static == pytest.approx(sta, rel=1e-12)
