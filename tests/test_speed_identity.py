"""The speed paths give the same results as the reference paths they replace, run side by side
here (issue 15: bit-identical, no stored values)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from awd_plant.ros import recorder
from awd_plant.ros.recorder import BagRecorder
from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import run_direct


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    out = tmp_path_factory.mktemp("speed") / "bag"
    run_direct(load_scenario("mu_transition"), layout="haldex", ecu="haldex", duration=0.2,
               recorder=BagRecorder(out))
    return out


@pytest.mark.skipif(not hasattr(yaml, "CSafeDumper"), reason="PyYAML without libyaml")
@pytest.mark.parametrize("inner", [False, True])
def test_metadata_text_is_the_pure_python_yamls(bag, inner):
    """libyaml's loader and dumper write the bag's metadata as PyYAML's own do, to the byte,
    for both forms (metadata.yaml and the MCAP's metadata record)."""
    text = (bag / "metadata.yaml").read_text("utf-8")
    info = yaml.safe_load(text)["rosbag2_bagfile_information"]
    # the recorder's own pass kept the types: numbers are numbers, not strings
    assert isinstance(info["message_count"], int) and info["message_count"] > 0
    assert isinstance(info["duration"]["nanoseconds"], int)
    if inner:
        text = yaml.safe_dump(yaml.safe_load(text)["rosbag2_bagfile_information"],
                              sort_keys=False)
    fast = recorder._with_distro(text, inner, yaml.CSafeLoader, yaml.CSafeDumper)
    slow = recorder._with_distro(text, inner, yaml.SafeLoader, yaml.SafeDumper)
    assert fast == slow
    assert recorder._with_distro(text, inner) == slow  # the recorder's own choice
    assert "topics_with_message_count" in fast and recorder.ROS_DISTRO in fast


def _bits(values: list[float]) -> list[str]:
    """The floats' bit patterns (−0.0 and 0.0 differ, NaN equals NaN)."""
    return [float(v).hex() for v in values]


@pytest.mark.parametrize("layout", ["haldex", "lsd_zf_1", "torsen_2", "viscous"])
def test_the_clutch_figures_are_the_clutch_matrix_products(layout):
    """Network.clutch_slips_torques, read clutch by clutch off the shafts' speeds, gives the
    clutch matrix's products to the bit (slipping, stuck and open packs, the brakes at rest
    and braking, before any step and with a non-finite speed)."""
    from awd_plant.runner.build import build_vehicle, coupling_names  # noqa: PLC0415
    from awd_plant.runner.driver import Driver  # noqa: PLC0415

    scenario = load_scenario("brake_in_turn")
    car = build_vehicle(scenario, layout, None)
    net = car.net
    names = [*coupling_names(car), "brake_fl", "brake_fr", "brake_rl", "brake_rr"]
    driver = Driver(scenario, car.params.wheelbase)
    checked = set()
    for _ in range(250):
        fast, slow = net.clutch_slips_torques(names), net._clutch_products(names)
        assert [_bits(v) for v in fast] == [_bits(v) for v in slow]
        checked.update(net._last.config.lock_pos if net._last.config is not None else ())
        car.advance(1e-3, driver(car.time, car.body, 0.01), 10)
    assert checked  # some pack or brake was stuck on the way
    net.omega[0] = math.inf
    with np.errstate(invalid="ignore"):  # 0·∞ in the products
        fast, slow = net.clutch_slips_torques(names), net._clutch_products(names)
    assert [_bits(v) for v in fast] == [_bits(v) for v in slow]
