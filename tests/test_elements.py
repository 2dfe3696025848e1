"""Element laws against their analytic forms (thesis eq. 2-1…3-19, seed 000 eq. 3)."""

from __future__ import annotations

import numpy as np
import pytest

from awd_plant.physics.driveline import units as u
from awd_plant.physics.driveline.elements import ClutchFriction, ViscousCoupling
from conftest import held, network, rig

DT = 1e-3


def test_effective_radius_and_capacity():
    f = ClutchFriction(outer_radius=0.15, inner_radius=0.05, surfaces=6, piston_area=0.04,
                       mu_kinetic=0.2, mu_static=0.25, threshold_pressure=100.0)
    assert f.effective_radius == pytest.approx(2 / 3 * 0.00325 / 0.02, rel=1e-12)
    kin, sta = f.capacity(4500.0)
    assert kin == pytest.approx(0.2 * 6 * 0.108333333 * 0.04 * 4500.0, rel=1e-6)
    assert sta / kin == pytest.approx(0.25 / 0.2)
    assert f.capacity(99.0) == (0.0, 0.0)


def test_viscous_polynomial_is_odd_and_matches_equation_3_19():
    vc = ViscousCoupling("vc", "a", "b", (1.0, 0.5, 0.1, 0.01, 0.001))
    for dw in (0.3, 2.0, 7.5):
        expected = 0.5 * dw**2 + 0.1 * dw**3 + 0.01 * dw**4 + 0.001 * dw**5
        assert vc.nonlinear_torque(dw) == pytest.approx(expected)
        assert vc.nonlinear_torque(-dw) == pytest.approx(-expected)


def test_viscous_coupling_on_the_rig_follows_its_polynomial():
    for dw in (-30.0, -10.0, 10.0, 30.0):
        r = rig("viscous", torque=200.0, dw=dw)
        tau = 6.0 * dw + np.sign(dw) * 0.1 * dw * dw  # transmitted front → rear
        assert r.torque_rear == pytest.approx(tau, rel=1e-6)
        assert r.torque_front == pytest.approx(200.0 - tau, rel=1e-6)


def test_zf_pressure_law_preload_plus_gain_times_input_torque():
    r = rig("lsd_zf_2", torque=150.0, dw=20.0)
    net = held("lsd_zf_2", 20.0, 150.0, steps=300)
    status = net.clutch("clutch_front")
    assert status.pressure == pytest.approx(500.0 + 40.0 * 150.0, rel=1e-6)
    assert status.state == "slipping"
    assert r.torque_front < r.torque_rear


def test_planetary_willis_relation():
    net = network(
        {"sun": 0.01, "ring": 0.05, "carrier": 0.08},
        {"p": {"type": "planetary", "sun": "sun", "ring": "ring", "carrier": "carrier",
               "teeth": [30, 75]},
         "ts": {"type": "torque_source", "shaft": "sun"},
         "tr": {"type": "torque_source", "shaft": "ring"}})
    rng = np.random.default_rng(5)
    for _ in range(300):
        net.set_input("ts", rng.uniform(-10, 10))
        net.set_input("tr", rng.uniform(-10, 10))
        net.step(DT)
        w = net.speeds
        assert w["sun"] + 2.5 * w["ring"] == pytest.approx(3.5 * w["carrier"], abs=1e-10)
    # loss-free torque ratios 1 : σ : −(1 + σ)
    t_s = net.element_torque("p", "sun")
    assert net.element_torque("p", "ring") == pytest.approx(2.5 * t_s)
    assert net.element_torque("p", "carrier") == pytest.approx(-3.5 * t_s)


def test_worm_gear_kinematics_and_self_locking():
    def worm(inverse):
        return network(
            {"worm": 0.001, "gear": 0.5},
            {"w": {"type": "worm_gear", "worm": "worm", "gear": "gear", "ratio": 20.0,
                   "efficiency_direct": 0.6, "efficiency_inverse": inverse},
             "motor": {"type": "torque_source", "shaft": "worm"},
             "load": {"type": "torque_source", "shaft": "gear"}})

    net = worm(0.3)
    net.set_input("motor", 1.0)
    for _ in range(200):
        net.step(DT)
    assert net.speed("worm") == pytest.approx(20.0 * net.speed("gear"), rel=1e-12)
    assert net.mesh_mode("w") == "a"  # the worm drives
    # driven from the gear side with a positive inverse efficiency it back-drives
    back = worm(0.3)
    back.set_input("load", 50.0)
    for _ in range(200):
        back.step(DT)
    assert back.speed("gear") > 0.0
    assert back.mesh_mode("w") == "b"
    # with inverse efficiency ≤ 0 the gear cannot drive the worm: it stays put
    for inverse in (0.0, -0.2):
        locked = worm(inverse)
        locked.set_input("load", 50.0)
        for _ in range(200):
            locked.step(DT)
            assert abs(locked.speed("gear")) < 1e-12
        # ... while the worm still drives the gear
        locked.set_input("motor", 5.0)
        for _ in range(200):
            locked.step(DT)
        assert locked.speed("gear") != 0.0


def test_units_in_layout_values():
    assert u.to_si("300 mm", u.LENGTH) == pytest.approx(0.3)
    assert u.to_si("30 bar", u.PRESSURE) == pytest.approx(3e6)
    assert u.to_si("4500 rpm", u.SPEED) == pytest.approx(4500 * 2 * np.pi / 60)
    assert u.to_si("83 %", u.DIMENSIONLESS) == pytest.approx(0.83)
    with pytest.raises(u.UnitError, match="not a length"):
        u.to_si("3 Pa", u.LENGTH)
