"""The speed paths give the same results as the reference paths they replace, run side by side
here (issue 15: bit-identical, no stored values)."""

from __future__ import annotations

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
