"""The architecture as tests: the layer contract of pyproject.toml ([tool.importlinter], run by
`make test` as `lint-imports`) holds with nothing ignored and fails on each kind of violation;
and what import-linter has no contract for: the pure layers import only an allow-list of
external packages (in the graph and at run time), the top-level ``__init__`` files import
nothing, and no module takes another module's underscore names."""

from __future__ import annotations

import ast
import json
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import grimp
import pytest

from conftest import ROOT

BIN = Path(sys.executable).parent
PACKAGES = ("awd_plant", "awd_ecu", "awd_tools")
# the pure layers and the external packages each may import (besides the standard library)
PURE = {"awd_plant.physics": {"numpy", "numba", "yaml"},
        "awd_plant.runner": {"numpy", "numba", "yaml"},
        "awd_ecu.control": {"numpy", "yaml"}}


def lint_imports(root: Path) -> subprocess.CompletedProcess[str]:
    """`lint-imports` on the packages under ``root`` with its pyproject.toml's contracts."""
    env = {**os.environ, "PYTHONPATH": str(root)}  # ahead of the editable install's finder
    return subprocess.run([str(BIN / "lint-imports"), "--config", str(root / "pyproject.toml"),
                           "--no-cache"], cwd=root, env=env, capture_output=True, text=True,
                          timeout=120, check=False)


def contracts() -> list[dict]:
    with (ROOT / "pyproject.toml").open("rb") as f:
        return tomllib.load(f)["tool"]["importlinter"]["contracts"]


def test_the_layer_contract_holds_with_nothing_ignored():
    run = lint_imports(ROOT)
    assert run.returncode == 0, run.stdout + run.stderr
    assert f"{len(contracts())} kept, 0 broken" in run.stdout
    assert not [c["name"] for c in contracts() if "ignore_imports" in c]


# (file, the line after which the violation goes, the violation, what lint-imports says)
VIOLATIONS = {
    "rclpy in the physics": (
        "awd_plant/physics/tyre.py", "import math\n", "import rclpy\n",
        "awd_plant.physics is not allowed to import rclpy"),
    "rclpy in the runner": (
        "awd_plant/runner/series.py", "import math\n", "import rclpy\n",
        "awd_plant.runner is not allowed to import rclpy"),
    "a message package in the ECU's control laws": (
        "awd_ecu/control/thermal.py", "from __future__ import annotations\n",
        "from sensor_msgs.msg import JointState\n",
        "awd_ecu.control is not allowed to import sensor_msgs"),
    "the physics importing the runner": (
        "awd_plant/physics/road.py", "from __future__ import annotations\n",
        "from awd_plant.runner import paths\n",
        "awd_plant.physics.road -> awd_plant.runner.paths"),
    "the runner importing the ROS adapters": (
        "awd_plant/runner/direct.py", "from __future__ import annotations\n",
        "from awd_plant.ros import recorder\n",
        "awd_plant.runner.direct -> awd_plant.ros.recorder"),
    "the physics importing the tools": (
        "awd_plant/physics/engine.py", "from __future__ import annotations\n",
        "from awd_tools.bags import info\n", "awd_plant.physics.engine -> awd_tools.bags.info"),
    "the ECU's control laws importing its node": (
        "awd_ecu/control/core.py", "from __future__ import annotations\n",
        "from awd_ecu.ros import wire\n", "awd_ecu.control.core -> awd_ecu.ros.wire"),
    "the plant importing the ECU": (
        "awd_plant/runner/direct.py", "from __future__ import annotations\n",
        "import awd_ecu.control.core\n", "awd_plant.runner.direct -> awd_ecu.control.core"),
    "the ECU importing the plant": (
        "awd_ecu/control/estimation.py", "from __future__ import annotations\n",
        "from awd_plant.physics import tyre\n",
        "awd_ecu.control.estimation -> awd_plant.physics.tyre"),
    "the ECU importing the tools": (
        "awd_ecu/control/core.py", "from __future__ import annotations\n",
        "from awd_tools.bags import info\n", "awd_ecu.control.core -> awd_tools.bags.info"),
    "a figure module importing the command": (
        "awd_tools/plots/run.py", "from __future__ import annotations\n",
        "from awd_tools import cli\n", "awd_tools.plots.run -> awd_tools.cli"),
    "a package __init__ pulling in the ROS node": (
        "awd_plant/__init__.py", '"""\n', "from .ros import node\n",
        "awd_plant is not allowed to import rclpy"),
    "an import circle between siblings": (
        "awd_plant/physics/engine.py", "from __future__ import annotations\n",
        "from awd_plant.physics import vehicle\n", "No import circles"),
    "a folder given no layer": (
        "awd_plant/util/__init__.py", None, '"""A new folder."""\n',
        "- awd_plant.util"),
    "an underscore module imported from outside its package": (
        "awd_plant/physics/_secret.py", None, "X = 1\n", "awd_plant.physics._secret"),
}
# the second half of a two-file violation: the importer of the underscore module
IMPORTER = {"an underscore module imported from outside its package": (
    "awd_plant/runner/paths.py", "from __future__ import annotations\n",
    "from awd_plant.physics._secret import X\n")}


def insert(path: Path, anchor: str | None, line: str) -> None:
    if anchor is None:  # a new file
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(line, encoding="utf-8")
        return
    text = path.read_text(encoding="utf-8")
    assert anchor in text, f"{path}: the anchor line moved; update this test"
    path.write_text(text.replace(anchor, anchor + line, 1), encoding="utf-8")


@pytest.mark.parametrize("case", sorted(VIOLATIONS))
def test_the_contract_fails_on_a_violation(case, tmp_path):
    """A copy of the tree with one violation in it: lint-imports exits 1 and names it."""
    path, anchor, line, message = VIOLATIONS[case]
    for pkg in PACKAGES:
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    insert(tmp_path / path, anchor, line)
    if case in IMPORTER:
        importer, anchor2, line2 = IMPORTER[case]
        insert(tmp_path / importer, anchor2, line2)
    run = lint_imports(tmp_path)
    assert run.returncode == 1, run.stdout + run.stderr
    assert "BROKEN" in run.stdout.upper() and message in run.stdout, run.stdout


def external_imports(layer: str) -> set[str]:
    """The external top-level packages the modules of ``layer`` import (any import statement,
    also inside functions), and those of the package ``__init__`` files above it."""
    graph = grimp.build_graph(*PACKAGES, include_external_packages=True)
    parents = {".".join(layer.split(".")[:i]) for i in range(1, layer.count(".") + 1)}
    found = set()
    for module in graph.find_descendants(layer) | {layer} | parents:
        for imported in graph.find_modules_directly_imported_by(module):
            top = imported.split(".")[0]
            if top not in PACKAGES and top not in sys.stdlib_module_names:
                found.add(top)
    return found


@pytest.mark.parametrize("layer", sorted(PURE))
def test_the_pure_layers_import_only_their_allow_list(layer):
    assert external_imports(layer) <= PURE[layer]


LOADED = """
import importlib, json, pkgutil, sys
for layer in sys.argv[1:]:
    package = importlib.import_module(layer)
    for info in pkgutil.walk_packages(package.__path__, layer + "."):
        importlib.import_module(info.name)
print(json.dumps(sorted({m.split(".")[0] for m in sys.modules})))
"""


def test_importing_the_pure_layers_loads_no_ros_and_no_plotting():
    """At run time too (a dynamic import or an ``__init__`` would show here): importing every
    module of the physics, the runner and the control laws loads none of the ROS or bag
    packages, nor matplotlib."""
    run = subprocess.run([sys.executable, "-c", LOADED, *PURE], capture_output=True, text=True,
                         timeout=120, check=True, cwd=ROOT)
    loaded = set(json.loads(run.stdout))
    assert "awd_plant" in loaded and "awd_ecu" in loaded
    assert not loaded & {"rclpy", "rosbags", "mcap", "mcap_ros2", "sensor_msgs", "std_msgs",
                         "builtin_interfaces", "rpyutils", "matplotlib"}


def test_the_top_level_packages_import_nothing():
    for pkg in PACKAGES:
        tree = ast.parse((ROOT / pkg / "__init__.py").read_text(encoding="utf-8"))
        assert not [n for n in ast.walk(tree) if isinstance(n, ast.Import | ast.ImportFrom)], pkg


def first_party_module(node: ast.ImportFrom, module: str, is_package: bool) -> str | None:
    """The absolute name of the module ``node`` imports from, when it is one of ours."""
    if node.level:
        base = module.split(".")
        base = base[: len(base) - node.level + (1 if is_package else 0)]
        name = ".".join([*base, node.module] if node.module else base)
    else:
        name = node.module or ""
    return name if name.split(".")[0] in PACKAGES else None


def is_module(root: Path, dotted: str) -> bool:
    path = root / Path(*dotted.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def private(name: str) -> bool:
    """An underscore name that is not a dunder (``__x`` is private too: it is mangled)."""
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def defined_names(tree: ast.AST) -> set[str]:
    """Every name a module defines: functions, classes, assignments, attributes set on any
    object, ``__slots__`` entries, parameters."""
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            names.add(node.attr)
        elif isinstance(node, ast.arg):
            names.add(node.arg)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            names.add(node.value)  # __slots__ = ("_car", ...), field names
    return names


def underscore_uses(root: Path = ROOT) -> list[str]:
    """Another module's underscore names used in the packages: ``from ours import _x``,
    ``module._x``, ``getattr(module, "_x")`` on a module of ours, and ``obj._x`` on anything
    but ``self``/``cls`` when ``_x`` is not defined in the module itself."""
    found = []
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*.py")):
            rel = path.relative_to(root)
            module = ".".join(rel.with_suffix("").parts)
            is_package = path.name == "__init__.py"
            tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
            own = defined_names(tree)
            modules: set[str] = set()  # local names bound to a module or package of ours
            for node in ast.walk(tree):
                if isinstance(node, ast.ImportFrom):
                    source = first_party_module(node, module, is_package)
                    if source is None:
                        continue
                    if any(private(part) for part in source.split(".")):
                        found.append(f"{rel}:{node.lineno}: from {source}")
                    for alias in node.names:
                        if private(alias.name):
                            found.append(f"{rel}:{node.lineno}: {source}.{alias.name}")
                        if is_module(root, f"{source}.{alias.name}"):
                            modules.add(alias.asname or alias.name)
                elif isinstance(node, ast.Import):
                    for alias in node.names:
                        if alias.name.split(".")[0] in PACKAGES:
                            if any(private(part) for part in alias.name.split(".")):
                                found.append(f"{rel}:{node.lineno}: import {alias.name}")
                            modules.add(alias.asname or alias.name.split(".")[0])
            for node in ast.walk(tree):
                if isinstance(node, ast.Attribute) and private(node.attr):
                    base = node.value
                    while isinstance(base, ast.Attribute):
                        base = base.value
                    on_module = isinstance(base, ast.Name) and base.id in modules
                    on_self = isinstance(node.value, ast.Name) and node.value.id in ("self",
                                                                                      "cls")
                    if on_module or (not on_self and node.attr not in own):
                        found.append(f"{rel}:{node.lineno}: {ast.unparse(node)}")
                elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                      and node.func.id in ("getattr", "setattr", "hasattr", "delattr")
                      and len(node.args) >= 2 and isinstance(node.args[1], ast.Constant)
                      and isinstance(node.args[1].value, str) and private(node.args[1].value)
                      and not (isinstance(node.args[0], ast.Name)
                               and node.args[0].id in ("self", "cls"))):
                    found.append(f"{rel}:{node.lineno}: {ast.unparse(node)}")
    return found


def test_no_module_uses_another_modules_underscore_names():
    assert underscore_uses() == []


def test_the_underscore_check_finds_every_form(tmp_path):
    for pkg in PACKAGES:
        (tmp_path / pkg).mkdir()
        (tmp_path / pkg / "__init__.py").write_text("")
    (tmp_path / "awd_plant" / "sub").mkdir()
    (tmp_path / "awd_plant" / "sub" / "__init__.py").write_text("_flag = 1\n")
    (tmp_path / "awd_plant" / "a.py").write_text(
        "def _hidden(): ...\nclass K:\n    def __init__(self):\n        self._state = 0\n")
    (tmp_path / "awd_plant" / "_priv.py").write_text("X = 1\n")
    files = {
        "b.py": "from .a import _hidden\n",
        "c.py": "from awd_plant import a\na._hidden()\n",
        "d.py": "from .a import __doc__\nfrom . import a\nprint(a.__name__)\n",  # dunders
        "e.py": "from awd_plant import sub\nprint(sub._flag)\n",  # a subpackage
        "f.py": "from awd_plant import a\nprint(getattr(a, '_hidden'))\n",
        "g.py": "from .a import __mangled\n",
        "h.py": "def f(obj):\n    return obj.inner._state\n",  # another module's attribute
        "i.py": "class M:\n    def __init__(self):\n        self._x = 1\n"
                "    def f(self, other):\n        return other._x\n",  # its own: fine
        "j.py": "from awd_plant._priv import X\n",
    }
    for name, text in files.items():
        (tmp_path / "awd_plant" / name).write_text(text)
    assert underscore_uses(tmp_path) == [
        "awd_plant/b.py:1: awd_plant.a._hidden",
        "awd_plant/c.py:2: a._hidden",
        "awd_plant/e.py:2: sub._flag",
        "awd_plant/f.py:2: getattr(a, '_hidden')",
        "awd_plant/g.py:1: awd_plant.a.__mangled",
        "awd_plant/h.py:2: obj.inner._state",
        "awd_plant/j.py:1: from awd_plant._priv",
    ]
