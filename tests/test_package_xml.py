"""The package.xml files of ros_ws: valid format 3 (catkin_pkg, the parser rosdep and colcon
use), and `rosdep install` brings what each package imports: every ROS package and every
Python library with a rosdep key is an ``exec_depend``; a library without a key that resolves
on Ubuntu 24.04 is named in a comment there (pip installs it from pyproject.toml)."""

from __future__ import annotations

import ast
import re
import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

from conftest import ROOT

PACKAGES = ("awd_plant", "awd_ecu", "awd_tools")
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]

# imported module -> (its distribution in pyproject.toml, its rosdep key in ros/rosdistro
# rosdep/python.yaml, or None where no key resolves on Ubuntu noble: python3-numba has rules
# for bionic and focal only; rosbags, mcap, mcap-ros2-support and foxglove-sdk have no key)
LIBRARIES = {
    "numpy": ("numpy", "python3-numpy"),
    "yaml": ("PyYAML", "python3-yaml"),
    "matplotlib": ("matplotlib", "python3-matplotlib"),
    "numba": ("numba", None),
    "rosbags": ("rosbags", None),
    "mcap": ("mcap", None),
    "mcap_ros2": ("mcap-ros2-support", None),
    "foxglove": ("foxglove-sdk", None),
    "dask": ("dask", None),  # awd sweep's engine (dask.distributed)
    "distributed": ("distributed", None),
    "pyarrow": ("pyarrow", None),  # awd sweep's Parquet table
    "optuna": ("optuna", None),  # awd calibrate's sampler
    # not imported here: rosbags' ruamel.yaml loads its C emitter for every bag's metadata
    "ruamel": ("ruamel.yaml.clib", None),
}
# the ROS 2 Python packages come from the ros-jazzy-* wheels; their rosdep key is their name
ROS = {"rclpy", "builtin_interfaces", "rcl_interfaces"}


def is_ros(module: str) -> bool:
    return module in ROS or module.endswith("_msgs")


def imported(package: str) -> set[str]:
    """The top-level modules that ``package``'s code imports, less the standard library's."""
    found: set[str] = set()
    for path in (ROOT / package).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                found.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module.split(".")[0])
    return found - set(sys.stdlib_module_names) - {package}


def comments(package_xml: Path) -> str:
    root = ET.parse(package_xml, ET.XMLParser(target=ET.TreeBuilder(insert_comments=True)))
    return " ".join(el.text or "" for el in root.iter() if el.tag is ET.Comment)


def named(word: str, text: str) -> bool:
    # "mcap" must not be taken for named inside "mcap-ros2-support"
    return re.search(rf"(?<![\w-]){re.escape(word)}(?![\w-])", text) is not None


def requirement_name(requirement: str) -> str:
    return re.split(r"[<>=!~;\[ ]", requirement, maxsplit=1)[0]


@pytest.mark.parametrize("package", PACKAGES)
def test_package_xml_is_valid_format_3(package):
    warnings: list[str] = []
    pkg = parse_package(ROOT / "ros_ws" / "src" / package, warnings=warnings)  # validates
    assert warnings == []
    assert (pkg.package_format, pkg.name, pkg.version) == (3, package, PYPROJECT["version"])
    assert pkg.get_build_type() == "ament_python"


@pytest.mark.parametrize("package", PACKAGES)
def test_rosdep_brings_what_the_package_imports(package):
    path = ROOT / "ros_ws" / "src" / package / "package.xml"
    declared = {dep.name for dep in parse_package(path.parent).exec_depends}
    modules = imported(package)
    unknown = {m for m in modules if not is_ros(m) and m not in LIBRARIES and m not in PACKAGES}
    assert unknown == set(), f"{package} imports {sorted(unknown)}: add them to LIBRARIES"
    missing = {m for m in modules if (is_ros(m) or m in PACKAGES) and m not in declared}
    keyed = {LIBRARIES[m][1] for m in modules if m in LIBRARIES and LIBRARIES[m][1]}
    missing |= keyed - declared
    assert missing == set(), f"{path}: no exec_depend for {sorted(missing)}"
    # no key left behind by a library the package no longer imports
    assert {d for d in declared if d.startswith("python3-")} == keyed
    unkeyed = [LIBRARIES[m][0] for m in sorted(modules) if m in LIBRARIES and not LIBRARIES[m][1]]
    text = comments(path)
    assert [d for d in unkeyed if not named(d, text)] == [], (
        f"{path}: name the pip-only libraries in a comment")


def test_every_python_dependency_has_its_rosdep_decision():
    """A new dependency in pyproject.toml fails here until LIBRARIES says its rosdep key (or
    that it has none), so the package.xml test above covers it."""
    wheels = {requirement_name(r) for r in PYPROJECT["dependencies"]}
    libraries = {dist for dist, _ in LIBRARIES.values()}
    assert {w for w in wheels if not w.startswith("ros-jazzy-")} == libraries


def test_ros_ws_readme_pip_installs_the_pinned_unkeyed_libraries():
    """ros_ws/README.md's pip line installs exactly the libraries rosdep cannot bring, at the
    versions pyproject.toml pins."""
    lines = [ln for ln in (ROOT / "ros_ws" / "README.md").read_text().splitlines()
             if ln.startswith("pip install ")]
    unkeyed = {dist for dist, key in LIBRARIES.values() if key is None}
    pinned = {r for r in PYPROJECT["dependencies"] if requirement_name(r) in unkeyed}
    assert [set(ln.split()[2:]) for ln in lines] == [pinned]
