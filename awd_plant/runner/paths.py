"""Where the project's data lives, and finding layouts by name."""

from __future__ import annotations

import os
from pathlib import Path

from awd_plant.physics.driveline.elements import Layout
from awd_plant.physics.driveline.layout import LayoutError, load_layout


def config_dir() -> Path:
    """``$AWD_CONFIG_DIR`` if set; else the repository's ``config/`` (a source checkout or an
    editable install); else ``<prefix>/share/awd_plant/config`` (a colcon install, where this
    file is ``<prefix>/lib/pythonX.Y/site-packages/awd_plant/runner/paths.py``)."""
    env = os.environ.get("AWD_CONFIG_DIR")
    if env:
        return Path(env)
    package = Path(__file__).resolve().parents[1]  # awd_plant/
    repo = package.parent / "config"
    if repo.is_dir():
        return repo
    return package.parents[3] / "share" / "awd_plant" / "config"


def layouts_dir() -> Path:
    return config_dir() / "drivelines"


def layout_names() -> list[str]:
    return sorted(p.stem for p in layouts_dir().glob("*.yaml"))


def find_layout(name_or_path: str) -> Layout:
    """Load a layout by name (``config/drivelines/NAME.yaml``) or by file path."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.is_file():
        return load_layout(path)
    candidate = layouts_dir() / f"{name_or_path}.yaml"
    if not candidate.is_file():
        raise LayoutError(str(layouts_dir()), f"unknown layout {name_or_path!r}: expected one of "
                          f"{', '.join(layout_names())} or a path to a .yaml file")
    return load_layout(candidate)
