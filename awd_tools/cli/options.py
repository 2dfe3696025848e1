"""The ``awd`` command line's shared option types (each a one-line ``ArgumentTypeError`` on a
bad value) and its usage error."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Mapping, Sequence

from awd_plant.physics.driveline.elements import Actuator
from awd_plant.ros.domain import ros_namespace
from awd_plant.runner.build import command_problem


class UsageError(Exception):
    """A command-line value that cannot be used; printed without a traceback, exit 2."""

def number_type(lo: float, hi: float, unit: str, *, lo_open: bool = False
            ) -> Callable[[str], float]:
    """An option's type: a finite number in [lo, hi] (``(lo, hi]`` with ``lo_open``)."""
    bracket = "(" if lo_open else "["

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            x = math.nan
        if not (math.isfinite(x) and (x > lo if lo_open else x >= lo) and x <= hi):
            raise argparse.ArgumentTypeError(f"expected a finite number in {bracket}{lo:g}, "
                                             f"{hi:g}] {unit}, got {text[:40]!r}")
        return x

    return parse

def assignment_type(text: str) -> tuple[str, float]:
    """``NAME=VALUE``: the value a number (finite and in the actuator's range is checked
    against the layout before the run)."""
    name, sep, value = text.partition("=")
    try:
        if not sep or not name.strip():
            raise ValueError
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text[:40]!r}") from None

def namespace_type(text: str) -> str:
    try:
        return ros_namespace(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def domain_type(text: str) -> int:
    if not text.isdigit() or not 0 <= int(text) <= 232:
        raise argparse.ArgumentTypeError(f"expected a ROS domain id, an integer in [0, 232], "
                                         f"got {text!r}")
    return int(text)


def check_commands(commands: Sequence[tuple[str, float]], actuators: Mapping[str, Actuator],
                    where: str = "") -> None:
    """Every ``--command NAME=VALUE`` names an actuator of the run and is in its range (on
    every transport, before anything runs)."""
    for name, value in commands:
        problem = command_problem(name, value, actuators)
        if problem:
            raise UsageError(f"--command {name}={value:g}: actuator {name!r}{where}: {problem}")
