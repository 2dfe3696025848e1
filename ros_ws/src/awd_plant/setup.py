"""ament_python package awd_plant: the code is the repository's awd_plant/ (a symlink here),
the data its config/ (installed to share/awd_plant/config), the entry points pyproject.toml's
(../awd_setup.py)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from awd_setup import ament_package

HERE = Path(__file__).resolve().parent


def config_files() -> list[tuple[str, list[str]]]:
    out: dict[str, list[str]] = {}
    # the YAML data and the Foxglove layout (config/foxglove/*.json), as pyproject's data-files
    for path in sorted([*(HERE / "config").rglob("*.yaml"), *(HERE / "config").rglob("*.json")]):
        rel = path.relative_to(HERE)
        out.setdefault(f"share/awd_plant/{rel.parent}", []).append(str(rel))
    return sorted(out.items())


ament_package("awd_plant", "Virtual AWD vehicle and driveline plant", config_files())
