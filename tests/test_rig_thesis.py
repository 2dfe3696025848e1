"""Acceptance: the differential rig reproduces the thesis's measured splits (seed 001 §3.3,
Table 4.1.1) at T_in = 200 N·m and Δω = ω_F − ω_R = 20 rad/s."""

from __future__ import annotations

import itertools

import pytest

from conftest import rig


def test_open_ideal_is_fifty_fifty():
    r = rig("open_ideal")
    assert r.split_front_pct == pytest.approx(50.0, abs=1e-9)
    assert r.b == pytest.approx(0.0, abs=1e-9)
    assert r.tbr == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize(("name", "front_pct"), [("open_real", 45.0), ("open_real2", 42.0)])
def test_open_real_splits(name, front_pct):
    assert rig(name).split_front_pct == pytest.approx(front_pct, abs=1.0)


@pytest.mark.parametrize(("name", "front_pct"),
                         [("torsen_1", 33.4), ("torsen_2", 28.7), ("torsen_3", 23.1)])
def test_torsen_splits(name, front_pct):
    assert rig(name).split_front_pct == pytest.approx(front_pct, abs=1.5)


def test_table_4_1_1_tbr_and_b():
    opdr, tcd2 = rig("open_real"), rig("torsen_2")
    assert opdr.tbr == pytest.approx(1.2, abs=0.05)
    assert opdr.b == pytest.approx(0.09, abs=0.05)
    assert tcd2.tbr == pytest.approx(2.5, abs=0.05)
    assert tcd2.b == pytest.approx(0.43, abs=0.05)


def test_vehicle_torsen_is_the_product_of_its_worm_efficiencies():
    # direct 0.84 × inverse 0.5 = 0.42 on the sun-to-sun path: TBR = 1/0.42, b = 0.58/1.42.
    r = rig("torsen")
    assert r.tbr == pytest.approx(1.0 / 0.42, rel=1e-6)
    assert r.b == pytest.approx(0.58 / 1.42, rel=1e-6)


def test_open_real_delta_torque_matches_figure_3_23():
    # Fig. 3-23: ΔT = T_F − T_R = −23 N·m for Δω > 0 and +23 N·m for Δω < 0.
    ahead, behind = rig("open_real", dw=20.0), rig("open_real", dw=-20.0)
    assert ahead.torque_front - ahead.torque_rear == pytest.approx(-23.0, abs=1.0)
    assert behind.torque_front - behind.torque_rear == pytest.approx(23.0, abs=1.0)


def test_lsd_split_moves_rearward_from_1_to_3():
    splits = [rig(f"lsd_zf_{k}").split_front_pct for k in (1, 2, 3)]
    assert splits[0] > splits[1] > splits[2]
    # Beside the thesis's 38.5, 28 and 19 (README explains the residual difference).
    for ours, thesis in zip(splits, (38.5, 28.0, 19.0), strict=True):
        assert ours == pytest.approx(thesis, abs=1.5)


@pytest.mark.parametrize("name", ["lsd_zf_1", "lsd_zf_2", "lsd_zf_3"])
def test_lsd_b_falls_with_input_torque_towards_a_plateau(name):
    torques = [25.0, 50.0, 100.0, 200.0, 400.0, 800.0]
    b = [rig(name, torque=t).b for t in torques]
    assert all(x > y for x, y in itertools.pairwise(b)), b
    steps = [x - y for x, y in itertools.pairwise(b)]
    assert steps[-1] < 0.2 * steps[0], steps  # it flattens out
    # The plateau is the gear-loss part plus the torque-proportional clutch part:
    # b∞ = (1 − η)/(1 + η) + 2·μ_k·N·r_eff·A·k / (i·η_in) with the layout's parameters.
    k = {"lsd_zf_1": 20.0, "lsd_zf_2": 40.0, "lsd_zf_3": 60.0}[name]
    r_eff = 2 / 3 * (0.15**3 - 0.05**3) / (0.15**2 - 0.05**2)
    plateau = 0.08 / 1.92 + 2 * 0.2 * 6 * r_eff * 0.04 * k / (1.33 * 0.85)
    assert b[-1] == pytest.approx(plateau + 2 * 0.2 * 6 * r_eff * 0.04 * 500 / (800 * 1.33 * 0.85),
                                  rel=0.02)


def test_energy_balance_closes_on_every_rig():
    for name in ("open_real", "torsen_2", "lsd_zf_2", "viscous", "haldex"):
        assert rig(name).energy_residual < 1e-9
