"""``awd layouts`` and ``awd scenarios``: what the configuration holds, one line each."""

from __future__ import annotations

import argparse
from typing import Any

from awd_plant.runner.paths import config_dir, find_layout, layout_names

from .options import UsageError


def register(sub: Any) -> None:
    """Add this module's commands to the ``awd`` subparsers ``sub``."""
    p = sub.add_parser("layouts", help="list the driveline layouts, one line each",
                       description="List config/drivelines/*.yaml: name, actuators, modes, "
                                   "description.")
    p.set_defaults(func=cmd_layouts)
    p = sub.add_parser("scenarios", help="list the scenarios, one line each",
                       description="List config/scenarios/*.yaml: name, duration, description.")
    p.set_defaults(func=cmd_scenarios)


def cmd_layouts(args: argparse.Namespace) -> int:
    if not layout_names():
        raise UsageError(f"no layouts in {config_dir() / 'drivelines'} (set AWD_CONFIG_DIR to "
                         "a config directory with drivelines/*.yaml)")
    rows = []
    for name in layout_names():
        layout = find_layout(name)
        acts = ",".join(layout.actuators) or "-"
        modes = ",".join(layout.modes) or "-"
        rows.append((name, acts, modes, layout.description))
    width = max(len(r[0]) for r in rows)
    for name, acts, modes, desc in rows:
        print(f"{name:<{width}}  actuators={acts:<9} modes={modes:<16} {desc}")
    return 0

def cmd_scenarios(args: argparse.Namespace) -> int:
    from awd_plant.runner.config import load_scenario, scenario_names  # noqa: PLC0415

    for name in scenario_names():
        sc = load_scenario(name)
        print(f"{name:<20} {sc.duration:6.1f} s  {sc.description}")
    return 0
