"""Finding the ECU without importing its package (DESIGN.md §2: the plant and the ECU never
import each other): the names of the installed strategies (``awd.strategies``, to check a
run's ``ecu`` early), the ECU core class (``awd.ecu``) and its ROS 2 node class
(``awd.ecu_node``), all registered by pyproject.toml's entry points.
"""

from __future__ import annotations

from functools import cache
from importlib.metadata import entry_points
from typing import Any

STRATEGY_GROUP = "awd.strategies"


def strategy_names() -> list[str]:
    """The installed strategies, sorted (as this process found them first, as :func:`_load`
    loads the ECU: each run's plant checks its ``ecu`` against them)."""
    return list(_strategy_names())


@cache  # scanning the installed distributions takes tens of milliseconds
def _strategy_names() -> tuple[str, ...]:
    return tuple(sorted({ep.name for ep in entry_points(group=STRATEGY_GROUP)}))


@cache  # scanning the installed distributions takes tens of milliseconds
def _load(group: str, name: str) -> Any:
    for ep in entry_points(group=group):
        if ep.name == name:
            return ep.load()
    raise ValueError(f"no ECU installed under {group}:{name}")


def load_ecu_class(name: str = "default") -> Any:
    """The ECU core class (``awd.ecu`` group): ``cls(strategy, actuators, commands,
    calibration)`` with ``answer_values(messages, stamp) -> {actuator: value}`` and
    ``answer_direct(frame) -> {actuator: value}``."""
    return _load("awd.ecu", name)


def load_ecu_node_class(name: str = "default") -> Any:
    """The ECU's ROS 2 node class (``awd.ecu_node`` group), built as ``cls(context=...,
    parameter_overrides=[...])``."""
    return _load("awd.ecu_node", name)
