"""The topic contract (``config/contract.yaml``): the plant's topic names, message types,
wheel and driver-input joint names, frame ids, the per-clutch topics and the ECU command
topics, read by the node, the recorders and the bag tools from this one file."""

from __future__ import annotations

from typing import Any

from awd_plant.physics.yaml_io import load_yaml
from awd_plant.runner.paths import config_dir

CLUTCH_TEMPERATURE = "clutch_temperature:"  # + the clutch's name: a frame message's key


def load_contract() -> dict[str, Any]:
    return load_yaml((config_dir() / "contract.yaml").read_text(encoding="utf-8"))


def topic(contract: dict[str, Any], key: str) -> tuple[str, str]:
    """(topic name, type) of a frame message's key: a ``topics`` entry of the contract, or
    ``clutch_temperature:<clutch>`` for a pack's temperature topic, or an ``ecu_outputs``
    entry."""
    if key.startswith(CLUTCH_TEMPERATURE):
        spec = contract["per_clutch"]["temperature"]
        return spec["name"].format(clutch=key[len(CLUTCH_TEMPERATURE):]), spec["type"]
    spec = contract["topics"].get(key) or contract["ecu_outputs"][key]
    return spec["name"], spec["type"]


def run_topics(contract: dict[str, Any], actuators: dict[str, str],
               clutches: list[str]) -> dict[str, str]:
    """{topic name: type} of everything a run records: the contract's topics, the ECU's
    outputs, one command topic per actuator ({name: "pressure" | "torque"}) and one temperature
    topic per clutch pack — what a viewer may subscribe to before the run has begun."""
    keys = [*contract["topics"], *contract["ecu_outputs"],
            *(f"{CLUTCH_TEMPERATURE}{name}" for name in clutches)]
    out = dict(topic(contract, key) for key in keys)
    for name, kind in actuators.items():
        spec = contract["commands"][kind]
        out[spec["name"].format(actuator=name)] = spec["type"]
    return out
