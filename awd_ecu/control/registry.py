"""Which strategies the ECU offers, and building one by name.

The strategies are plugins registered under the entry-point group ``awd.strategies`` (in
``pyproject.toml``, the one list that the pip install and the colcon build of ``ros_ws`` both
install), so the ECU node, the plant's parameter check and the tools all see the same set, and
a strategy of another distribution is found the same way. A strategy class offers
``create(name, actuators, commands, calibration) -> Strategy`` (strategy.py).
"""

from __future__ import annotations

from functools import cache
from importlib.metadata import entry_points
from typing import Any

from .strategy import ActuatorRange, Strategy

GROUP = "awd.strategies"


def strategy_names() -> list[str]:
    """The installed strategies, sorted (as this process found them first, as
    :func:`strategy_class` loads them: a run's nodes check their names each)."""
    return list(_names())


@cache  # scanning the installed distributions takes tens of milliseconds
def _names() -> tuple[str, ...]:
    return tuple(sorted({ep.name for ep in entry_points(group=GROUP)}))


@cache  # scanning the installed distributions takes tens of milliseconds
def strategy_class(name: str) -> Any:
    for ep in entry_points(group=GROUP):
        if ep.name == name:
            return ep.load()
    raise ValueError(f"unknown ECU strategy {name!r}: expected one of "
                     f"{', '.join(strategy_names()) or '(none installed)'}")


def make_strategy(name: str, actuators: dict[str, ActuatorRange],
                  commands: dict[str, float] | None = None,
                  calibration: str | None = None) -> Strategy:
    """The strategy called ``name`` for these actuators (``calibration``: its YAML file;
    ``commands``: the fixed strategy's values)."""
    return strategy_class(name).create(name, actuators, commands or {}, calibration)
