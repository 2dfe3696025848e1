"""The topic contract (``config/contract.yaml``): the plant's topic names, message types,
wheel and driver-input joint names, frame ids and the ECU command topics, read by the node,
the recorders and the bag tools from this one file."""

from __future__ import annotations

from typing import Any

from awd_plant.physics.yaml_io import load_yaml
from awd_plant.runner.paths import config_dir


def load_contract() -> dict[str, Any]:
    return load_yaml((config_dir() / "contract.yaml").read_text(encoding="utf-8"))
