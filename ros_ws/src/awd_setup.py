"""The setup of the ament_python packages in this workspace, from the repository's
``pyproject.toml``: the one list of console scripts and ``awd.*`` entry points, so that
``colcon build`` here installs exactly what ``pip install`` of the repository does.

Each package takes the entries whose target lies in it (``awd = "awd_tools.cli:main"`` goes to
``awd_tools``, ``haldex = "awd_ecu.control.hang_on:HangOnStrategy"`` to ``awd_ecu``), its
Python package and subpackages (the symlink beside its setup.py), its ament index marker and
package.xml. Console scripts go to ``lib/<package>/`` (setup.cfg), where ``ros2 run`` looks.

The packages' code and data are relative symlinks into the repository (``awd_plant ->
../../../awd_plant``), so ``ros_ws/`` builds only inside a checkout: from another workspace,
clone the whole repository into its ``src/`` (colcon finds these three packages under it). A
copy of ``ros_ws/`` alone stops here with one line saying what to do (ahead of colcon's own
traceback).
"""

from __future__ import annotations

import os
import sys
import tomllib
from pathlib import Path
from typing import NoReturn

from setuptools import find_packages, setup

PYPROJECT = Path(__file__).resolve().parents[2] / "pyproject.toml"


def check_checkout(here: Path) -> None:
    """Exit with one line if ``here`` (a package directory of ros_ws/src) is not inside a
    checkout of the repository: a symlink beside its setup.py that points nowhere (ros_ws/
    copied alone) or no pyproject.toml two levels up (a copy that followed the symlinks)."""
    advice = ("ros_ws/ builds only inside a checkout of the awd-ecu repository (its sources are "
              "symlinks into it): clone the whole repository into your workspace's src/")
    for link in sorted(here.iterdir()):
        if link.is_symlink() and not link.exists():
            fail(f"error: {link}: expected the repository's {link.name}/ at "
                 f"{os.path.normpath(here / link.readlink())}, got a dangling symlink; {advice}")
    if not PYPROJECT.is_file():
        fail(f"error: {here / 'setup.py'}: expected the repository's pyproject.toml at "
             f"{PYPROJECT}, got no such file; {advice}")


def fail(message: str) -> NoReturn:
    # printed, not the SystemExit's text: colcon reads setup.py through distutils' run_setup,
    # which swallows SystemExit (and its message) and raises a RuntimeError of its own
    print(message, file=sys.stderr)
    raise SystemExit(1)


def project() -> dict:
    with PYPROJECT.open("rb") as f:
        return tomllib.load(f)["project"]


def entry_points(package: str) -> dict[str, list[str]]:
    """{group: ["name = module:attr", ...]} of pyproject.toml whose module is in ``package``;
    ``[project.scripts]`` is the ``console_scripts`` group."""
    meta = project()
    groups = {"console_scripts": meta.get("scripts", {}), **meta.get("entry-points", {})}
    out: dict[str, list[str]] = {}
    for group, entries in groups.items():
        mine = [f"{name} = {target}" for name, target in sorted(entries.items())
                if target.split(":")[0].split(".")[0] == package]
        if mine:
            out[group] = mine
    return out


def ament_package(package: str, description: str,
                  data_files: list[tuple[str, list[str]]] | None = None) -> None:
    """``setup()`` of the ament_python package ``package``, run from its directory (as colcon
    and setuptools run a setup.py: the data files are relative to it)."""
    here = Path.cwd()
    check_checkout(here)
    setup(
        name=package,
        version=project()["version"],
        packages=find_packages(where=str(here), include=[package, f"{package}.*"]),
        data_files=[
            ("share/ament_index/resource_index/packages", [f"resource/{package}"]),
            (f"share/{package}", ["package.xml"]),
            *(data_files or []),
        ],
        install_requires=["setuptools"],
        zip_safe=False,
        description=description,
        license=project()["license"],
        entry_points=entry_points(package),
    )
