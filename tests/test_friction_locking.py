"""Lossy differentials lock like friction (thesis eq. 2-7): while the torque bias is within
the TBR there is no relative motion; beyond it the outputs slip with T_slow/T_fast = TBR."""

from __future__ import annotations

import itertools

import pytest
import yaml

from awd_plant.physics.driveline import Network, layout_from_dict
from conftest import LAYOUTS

DT = 1e-3


def _centre_only(name: str) -> Network:
    """The layout's centre differential alone, with torque sources on input, front, rear."""
    data = yaml.safe_load((LAYOUTS / f"{name}.yaml").read_text())
    data.pop("axles")
    for worm in ("worm_front", "worm_rear"):  # so that the slip's acceleration costs no torque
        if worm in data["shafts"]:
            data["shafts"][worm]["inertia"] = 1e-9
    for port in ("input", "front", "rear"):
        data["elements"][f"t_{port}"] = {"type": "torque_source", "shaft": port}
    return Network(layout_from_dict(data))


def _run(net, t_in, front_share, steps=1000):
    """Carrier torque split front_share : 1 − front_share among the output loads."""
    gain = {"torsen_2": 2.0 * 0.95, "open_real": 1.33 * 0.92}[net.layout.name]
    carrier = t_in * gain
    net.set_input("t_input", t_in)
    net.set_input("t_front", -front_share * carrier)
    net.set_input("t_rear", -(1.0 - front_share) * carrier)
    rel = []
    for _ in range(steps):
        net.step(DT)
        rel.append(net.speed("front") - net.speed("rear"))
    return rel


@pytest.mark.parametrize(("name", "tbr"), [("torsen_2", 2.5), ("open_real", 1.0 / 0.83)])
def test_locked_within_tbr(name, tbr):
    net = _centre_only(name)
    net.set_speeds({"front": 25.0, "rear": 25.0})
    lo = 1.0 / (1.0 + tbr)
    for share in (0.5, lo + 0.02, 1.0 - lo - 0.02):
        rel = _run(net, 200.0, share)
        assert max(abs(r) for r in rel) < 1e-9, (share, max(rel), min(rel))
        assert net.mesh_mode(_bias_element(name)) == "locked"


@pytest.mark.parametrize(("name", "tbr"), [("torsen_2", 2.5), ("open_real", 1.0 / 0.83)])
def test_slips_at_tbr_beyond_it(name, tbr):
    net = _centre_only(name)
    net.set_speeds({"front": 25.0, "rear": 25.0})
    lo = 1.0 / (1.0 + tbr)
    rel = _run(net, 200.0, lo - 0.01)  # front lightly loaded: it runs ahead
    assert rel[-1] > 0.1 and all(b >= a - 1e-12 for a, b in itertools.pairwise(rel))
    t_front = sum(net.element_torque(e, "front") for e in net.elements_on("front"))
    t_rear = sum(net.element_torque(e, "rear") for e in net.elements_on("rear"))
    assert t_rear / t_front == pytest.approx(tbr, rel=1e-4)


def _bias_element(name):
    return {"torsen_2": "worm_mesh_rear", "open_real": "centre_diff"}[name]

