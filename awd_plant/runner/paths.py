"""Where the project's data lives, and finding layouts by name."""

from __future__ import annotations

import functools
import os
from pathlib import Path

from awd_plant.physics.driveline.elements import Layout
from awd_plant.physics.driveline.layout import load_layout
from awd_plant.physics.yaml_io import ConfigError


def config_dir() -> Path:
    """``$AWD_CONFIG_DIR`` if set; else the repository's ``config/`` (a source checkout or an
    editable install); else ``<prefix>/share/awd_plant/config`` (a colcon install, where this
    file is ``<prefix>/lib/pythonX.Y/site-packages/awd_plant/runner/paths.py``)."""
    env = os.environ.get("AWD_CONFIG_DIR")
    if env:
        return Path(env)
    return _shipped_config_dir()


@functools.cache
def _shipped_config_dir() -> Path:
    """The checkout's or the install's ``config/``, found once (resolving this file's path
    takes a system call per directory, and a run asks for it many times)."""
    package = Path(__file__).resolve().parents[1]  # awd_plant/
    repo = package.parent / "config"
    if repo.is_dir():
        return repo
    return package.parents[3] / "share" / "awd_plant" / "config"


def layouts_dir() -> Path:
    return config_dir() / "drivelines"


def layout_names() -> list[str]:
    return sorted(p.stem for p in layouts_dir().glob("*.yaml"))


def named_file(name_or_path: str | Path, kind: str, folder: str) -> Path:
    """The file a command names: a path (``.yaml``/``.yml``, or an existing file), else
    ``config/<folder>/<name>.yaml``; an unknown name a ConfigError listing the known ones."""
    if not isinstance(name_or_path, str | Path) or not str(name_or_path).strip():
        raise ConfigError(str(config_dir() / folder), f"expected a {kind} name or a path to a "
                          f".yaml file, got {name_or_path!r}")
    candidate = Path(name_or_path)
    try:
        if candidate.suffix in (".yaml", ".yml") or candidate.is_file():
            return candidate
        found = config_dir() / folder / f"{name_or_path}.yaml"
        if found.is_file():
            return found
    except (OSError, ValueError):  # a name too long, or with a NUL byte, for a path
        pass
    known = ", ".join(sorted(p.stem for p in (config_dir() / folder).glob("*.yaml")))
    raise ConfigError(str(config_dir() / folder), f"unknown {kind} {str(name_or_path)[:80]!r}: "
                      f"expected one of {known} or a path to a .yaml file")


def find_layout(name_or_path: str) -> Layout:
    """Load a layout by name (``config/drivelines/NAME.yaml``) or by file path."""
    return load_layout(named_file(name_or_path, "layout", "drivelines"))
