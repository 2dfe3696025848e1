"""Shared helpers for the tests: layouts by name and small networks built from dicts."""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

import pytest

from awd_plant.physics.driveline import Network, load_layout, run_rig
from awd_plant.physics.driveline.elements import TorqueSource
from awd_plant.physics.driveline.rig import RigResult, prepare_rig

# In-process ROS 2 tests talk to themselves only (multi-process tests set LOCALHOST and a
# unique ROS_DOMAIN_ID for their subprocesses).
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")

ROOT = Path(__file__).resolve().parent.parent
LAYOUTS = ROOT / "config" / "drivelines"


def layout(name: str):
    return load_layout(LAYOUTS / f"{name}.yaml")


def rig(name: str, torque: float = 200.0, dw: float = 20.0, **kwargs) -> RigResult:
    return run_rig(layout(name), torque, dw, **kwargs)


def held(name: str, dw: float, torque: float, *, steps: int = 200, mode: str | None = None,
         commands: dict[str, float] | None = None) -> Network:
    """The rig's network for a layout, outputs held at 50 ± dw/2 rad/s, after ``steps`` steps
    of 1 ms with ``torque`` on the input."""
    net = prepare_rig(layout(name), dw, mode=mode, commands=commands)
    net.set_input("rig_input", torque)
    for _ in range(steps):
        net.step(1e-3)
    return net


def with_sources(lay, sources: dict[str, str]):
    """The layout plus one torque source per {input name: shaft} (engines, wheel loads)."""
    extra = tuple(TorqueSource(name, shaft, name) for name, shaft in sources.items())
    return replace(lay, elements=lay.elements + extra)


WHEEL_LOADS = {"load_fl": "wheel_fl", "load_fr": "wheel_fr", "load_rl": "wheel_rl",
               "load_rr": "wheel_rr"}


def network(shafts: dict[str, float], elements: dict[str, dict], **extra) -> Network:
    """A network from {shaft: inertia} and an element mapping."""
    data = {"name": "test", "shafts": {k: {"inertia": v} for k, v in shafts.items()},
            "elements": elements, **extra}
    return Network.from_dict(data)


@pytest.fixture
def layouts_dir() -> Path:
    return LAYOUTS


def record(out: Path, scenario: str = "mu_transition", layout: str = "haldex",
           ecu: str = "haldex", transport: str = "direct", duration: float = 1.0) -> Path:
    """A bag recorded by ``awd run`` at ``out``."""
    from awd_tools.cli import main  # noqa: PLC0415

    assert main(["run", scenario, "--layout", layout, "--ecu", ecu, "--transport", transport,
                 "--duration", str(duration), "--out", str(out), "--json"]) == 0
    return out


def calibration_data(path: Path) -> dict:
    """An ECU calibration file's fields, its pack's layout path made absolute, ready to be
    changed and written elsewhere."""
    import yaml  # noqa: PLC0415

    data = yaml.safe_load(path.read_text())
    if isinstance(data.get("pack"), dict):
        data["pack"] = {**data["pack"], "layout": str(path.parent / data["pack"]["layout"])}
    return data


@pytest.fixture
def ctx():
    """An rclpy context of its own on a DDS domain reserved for the test (domain.py), shut
    down afterwards."""
    import rclpy  # noqa: PLC0415 - only the ROS tests pay for the import
    from rclpy.context import Context  # noqa: PLC0415

    from awd_plant.ros.domain import reserved_domain  # noqa: PLC0415

    with reserved_domain() as domain:
        context = Context()
        rclpy.init(context=context, args=[], domain_id=domain)
        yield context
        rclpy.shutdown(context=context)
