"""Finding ECU strategies without importing the ECU package (DESIGN.md §2: the plant and the
ECU never import each other). Strategies register under the entry-point group
``awd.strategies``; a strategy class is built as ``cls(actuators)`` or, for ``fixed``,
``cls(actuators, commands)``, and offers ``reset()`` and ``step(frame) -> {actuator: value}``.
"""

from __future__ import annotations

from functools import cache
from importlib.metadata import entry_points
from typing import Any

GROUP = "awd.strategies"
ECU_GROUP = "awd.ecu"


def strategy_names() -> list[str]:
    return sorted(ep.name for ep in entry_points(group=GROUP))


@cache
def load_strategy_class(name: str) -> Any:
    for ep in entry_points(group=GROUP):
        if ep.name == name:
            return ep.load()
    raise ValueError(f"unknown ECU strategy {name!r}: expected one of "
                     f"{', '.join(strategy_names()) or '(none installed)'}")


@cache  # scanning the installed distributions takes tens of milliseconds
def _load(group: str, name: str) -> Any:
    for ep in entry_points(group=group):
        if ep.name == name:
            return ep.load()
    raise ValueError(f"no ECU installed under {group}:{name}")


def load_ecu_class(name: str = "default") -> Any:
    """The ECU core class (``awd.ecu`` group): ``cls(strategy, actuators, commands)`` with
    ``answer(messages) -> {actuator: command message}`` and ``answer_direct(frame)``."""
    return _load(ECU_GROUP, name)


def load_ecu_node_class(name: str = "default") -> Any:
    """The ECU's ROS 2 node class (``awd.ecu_node`` group), built as ``cls(context=...,
    parameter_overrides=[...])``."""
    return _load("awd.ecu_node", name)
