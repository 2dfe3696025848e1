"""Acceptance: kinematics and torque relations of the centre couplings (seed 001 §2)."""

from __future__ import annotations

import numpy as np
import pytest

from awd_plant.physics.driveline import Network
from conftest import WHEEL_LOADS, held, layout, network, rig, with_sources


@pytest.mark.parametrize("ratio", [0.37, 1.0, 1.33, 2.0, 4.1])
@pytest.mark.parametrize("efficiency", [1.0, 0.8])
def test_open_differential_carrier_turns_at_mean_output_speed(ratio, efficiency):
    """Thesis eq. 2-10/2-11: ω_c = (ω_a + ω_b)/2 at every step, whatever the gear in front."""
    net = network(
        {"input": 0.02, "carrier": 0.05, "left": 0.3, "right": 0.7},
        {"pinion": {"type": "gear", "mesh": "bevel", "a": "input", "b": "carrier",
                    "ratio": ratio, "efficiency": efficiency},
         "diff": {"type": "differential", "carrier": "carrier", "a": "left", "b": "right",
                  "efficiency": efficiency},
         "engine": {"type": "torque_source", "shaft": "input"},
         "load_left": {"type": "torque_source", "shaft": "left"},
         "load_right": {"type": "torque_source", "shaft": "right"}})
    rng = np.random.default_rng(1)
    for _ in range(500):
        net.set_input("engine", rng.uniform(-50, 150))
        net.set_input("load_left", rng.uniform(-80, 20))
        net.set_input("load_right", rng.uniform(-120, 20))
        net.step(1e-3)
        w = net.speeds
        assert w["carrier"] == pytest.approx(0.5 * (w["left"] + w["right"]), abs=1e-11)
        assert w["input"] == pytest.approx(ratio * w["carrier"], abs=1e-10)


@pytest.mark.parametrize("dw", [20.0, -20.0, 5.0])
@pytest.mark.parametrize("pressure", [2e5, 6e5])
def test_active_torque_bias_front_torque_is_five_times_clutch_torque(dw, pressure):
    """Eq. 2-25: T_F = T_CL + T_m = (1 + u)·T_CL with u = 4, while the clutch slips."""
    net = held("active_torque_bias", dw, 300.0, commands={"CL": pressure})
    status = net.clutch("CL")
    assert status.state == "slipping"
    assert status.slip == pytest.approx(5.0 * (-dw), rel=1e-9)  # 5·(ω_R − ω_F)
    t_cl = net.element_torque("CL", "sun")  # clutch torque delivered into the sun
    assert net.multiplier("rig_front") == pytest.approx(5.0 * t_cl, rel=1e-9)
    assert net.multiplier("rig_front") + net.multiplier("rig_rear") == pytest.approx(300.0,
                                                                                      rel=1e-9)


def _steady(name, mode, dw, torque=200.0, commands=None):
    return rig(name, torque=torque, dw=dw, mode=mode, commands=commands or {})


def test_chain_tc_table_2_1_fwd_mode():
    for dw in (-15.0, 0.0, 15.0):
        r = _steady("chain_tc", "FWD", dw)
        # The open pack's viscous drag (slip = 1.5·Δω with σ = 2) reaches the rear as
        # (1 + σ)/σ times itself; apart from that T_F = T_IN and T_R = 0, ∀ω_R.
        drag = 1.5 * 0.005 * abs(1.5 * dw) / 0.98**2  # through planetary and chain losses
        assert r.torque_front == pytest.approx(200.0, abs=drag + 1e-9)
        assert abs(r.torque_rear) <= drag + 1e-9


def test_chain_tc_table_2_1_awd_mode():
    sigma = 2.0
    net = held("chain_tc", 20.0, 200.0, commands={"CL": 3e5})
    t_cl = net.element_torque("CL", "ring")
    t_r = net.multiplier("rig_rear")
    # T_c = (1 + σ)/σ · T_CL through planetary (98 %) and chain (98 %), to the rear output
    assert net.clutch("CL").slip == pytest.approx((1 + sigma) / sigma * 20.0, rel=1e-9)
    assert t_r == pytest.approx((1 + sigma) / sigma * t_cl, rel=0.05)
    assert net.multiplier("rig_front") + t_r == pytest.approx(200.0, rel=0.02)  # T_F = T_IN − T_R


def test_onroad_tc_table_2_2_every_mode():
    sigma = 1.5
    rwd = _steady("onroad_tc", "RWD", 20.0)
    assert rwd.torque_rear == pytest.approx(200.0, rel=0.01)
    assert abs(rwd.torque_front) < 0.2  # only the open CL1 pack's drag
    awd = _steady("onroad_tc", "AWD", 20.0)
    assert awd.torque_front / (awd.torque_front + awd.torque_rear) == pytest.approx(
        1 / (1 + sigma), abs=0.015)  # 98 % planetary efficiency moves it slightly
    # LOCKED, both packs at full pressure, rig forcing Δω = 5 rad/s: CL1 holds (stuck), CL2
    # slips and carries τ from the sun to the carrier. Sun and carrier balances give
    #   T_F = T_IN/(1 + σ) − σ/(1 + σ)·τ,  T_R = σ/(1 + σ)·(T_IN + τ)
    # (Table 2-2's "T_F = T_IN/σ + T_CL": the lock adds a torque to one output and takes it
    # from the other; its σ factors are garbled in the text, README "onroad_tc").
    net = held("onroad_tc", 5.0, 200.0, mode="LOCKED")
    assert net.clutch("CL1").state == "stuck"
    assert net.clutch("CL2").state == "slipping"
    tau = net.clutch("CL2").torque
    t_f, t_r = net.multiplier("rig_front"), net.multiplier("rig_rear")
    assert t_f == pytest.approx(200.0 / (1 + sigma) - sigma / (1 + sigma) * tau, rel=0.03)
    assert t_r == pytest.approx(sigma / (1 + sigma) * (200.0 + tau), rel=0.03)


@pytest.mark.parametrize(("name", "mode"), [
    ("haldex", "AWD"), ("active_torque_bias", "AWD"), ("chain_tc", "AWD"), ("onroad_tc", "LOCKED"),
])
def test_locked_coupling_gives_equal_front_and_rear_speeds(name, mode):
    """Full pressure, an engine torque and unequal axle loads (front on ice, rear on dry):
    once the pack has locked, ω_F = ω_R at every step and the lock carries the difference."""
    net = Network(with_sources(layout(name), {"engine": "input", **WHEEL_LOADS}))
    net.set_mode(mode)
    net.set_speeds({"front": 20.0, "rear": 20.0})
    rng = np.random.default_rng(7)
    for k in range(600):
        net.set_input("engine", 150.0 + 50.0 * rng.standard_normal())
        for wheel, load in zip(WHEEL_LOADS, (-20.0, -20.0, -120.0, -120.0), strict=True):
            net.set_input(wheel, load + 5.0 * rng.standard_normal())
        net.step(1e-3)
        if k >= 10:
            assert net.speed("front") == pytest.approx(net.speed("rear"), abs=1e-9)
    clutches = [c.name for c in net.layout.elements if hasattr(c, "friction")]
    assert any(net.clutch(c).state == "stuck" and abs(net.clutch(c).torque) > 1.0
               for c in clutches)


def test_tv_tc_follows_equations_2_21_and_2_22():
    r_cd, k = 1.5 / 2.5, 3.0
    for t_act in (-100.0, 0.0, 50.0):
        r = rig("tv_tc", torque=200.0, dw=5.0, commands={"tv": t_act})
        assert r.torque_front == pytest.approx(200.0 * (1 - r_cd) - k * t_act, abs=1e-6)
        assert r.torque_rear == pytest.approx(200.0 * r_cd + k * t_act, abs=1e-6)
