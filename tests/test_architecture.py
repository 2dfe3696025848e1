"""The architecture as tests: the layer contract of pyproject.toml ([tool.importlinter], run by
`make test` as `lint-imports`) holds, it fails on each kind of violation, and no module takes
another module's underscore names (which import-linter has no contract for)."""

from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT

BIN = Path(sys.executable).parent
PACKAGES = ("awd_plant", "awd_ecu", "awd_tools")


def lint_imports(root: Path) -> subprocess.CompletedProcess[str]:
    """`lint-imports` on the packages under ``root`` with its pyproject.toml's contracts."""
    env = {**os.environ, "PYTHONPATH": str(root)}  # ahead of the editable install's finder
    return subprocess.run([str(BIN / "lint-imports"), "--config", str(root / "pyproject.toml"),
                           "--no-cache"], cwd=root, env=env, capture_output=True, text=True,
                          timeout=120, check=False)


def test_the_layer_contract_holds():
    run = lint_imports(ROOT)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "6 kept, 0 broken" in run.stdout


# (file, the line after which the violation goes, the violation, what lint-imports says)
VIOLATIONS = {
    "rclpy in the physics": (
        "awd_plant/physics/tyre.py", "import math\n", "import rclpy\n",
        "awd_plant.physics is not allowed to import rclpy"),
    "a message package in the ECU's control laws": (
        "awd_ecu/control/thermal.py", "from __future__ import annotations\n",
        "from sensor_msgs.msg import JointState\n",
        "awd_ecu.control is not allowed to import sensor_msgs"),
    "the physics importing the runner": (
        "awd_plant/physics/road.py", "from __future__ import annotations\n",
        "from awd_plant.runner import paths\n",
        "awd_plant.physics.road -> awd_plant.runner.paths"),
    "the plant importing the ECU": (
        "awd_plant/runner/direct.py", "from __future__ import annotations\n",
        "import awd_ecu.control.core\n", "awd_plant.runner.direct -> awd_ecu.control.core"),
    "the ECU importing the tools": (
        "awd_ecu/control/core.py", "from __future__ import annotations\n",
        "from awd_tools.bags import info\n", "awd_ecu.control.core -> awd_tools.bags.info"),
    "an import circle between siblings": (
        "awd_plant/physics/engine.py", "from __future__ import annotations\n",
        "from awd_plant.physics import vehicle\n", "No import circles"),
}


@pytest.mark.parametrize("case", sorted(VIOLATIONS))
def test_the_contract_fails_on_a_violation(case, tmp_path):
    """A copy of the tree with one violation in it: lint-imports exits 1 and names it."""
    path, anchor, line, message = VIOLATIONS[case]
    for pkg in PACKAGES:
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    target = tmp_path / path
    text = target.read_text(encoding="utf-8")
    assert anchor in text, f"{path}: the anchor line moved; update this test"
    target.write_text(text.replace(anchor, anchor + line, 1), encoding="utf-8")
    run = lint_imports(tmp_path)
    assert run.returncode == 1, run.stdout + run.stderr
    assert "BROKEN" in run.stdout.upper() and message in run.stdout, run.stdout


def first_party_module(node: ast.ImportFrom, module: str) -> str | None:
    """The absolute name of the module ``node`` imports from, when it is one of ours."""
    if node.level:
        base = module.split(".")[: -node.level]
        name = ".".join([*base, node.module] if node.module else base)
    else:
        name = node.module or ""
    return name if name.split(".")[0] in PACKAGES else None


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts if parts[-1] != "__init__" else [*parts[:-1], "__init__"])


def underscore_imports(root: Path = ROOT) -> list[str]:
    """``from <one of ours> import _name`` and ``<module of ours>._name`` anywhere in the
    packages (dunder names aside)."""
    found = []
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*.py")):
            module = module_name(path, root)
            tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
            modules: set[str] = set()  # local names bound to a module of ours
            for node in ast.walk(tree):
                if isinstance(node, ast.ImportFrom) and first_party_module(node, module):
                    source = first_party_module(node, module)
                    for alias in node.names:
                        if alias.name.startswith("_") and not alias.name.startswith("__"):
                            found.append(f"{path.relative_to(root)}:{node.lineno}: {source}."
                                         f"{alias.name}")
                        if (root / Path(*source.split("."), f"{alias.name}.py")).is_file():
                            modules.add(alias.asname or alias.name)
                elif isinstance(node, ast.Import):
                    for alias in node.names:
                        if alias.name.split(".")[0] in PACKAGES:
                            modules.add(alias.asname or alias.name.split(".")[0])
            for node in ast.walk(tree):
                if (isinstance(node, ast.Attribute) and node.attr.startswith("_")
                        and not node.attr.startswith("__")):
                    base = node.value
                    while isinstance(base, ast.Attribute):
                        base = base.value
                    if isinstance(base, ast.Name) and base.id in modules:
                        found.append(f"{path.relative_to(root)}:{node.lineno}: "
                                     f"{ast.unparse(node)}")
    return found


def test_no_module_imports_another_modules_underscore_names():
    assert underscore_imports() == []


def test_the_underscore_check_finds_both_forms(tmp_path):
    for pkg in PACKAGES:
        (tmp_path / pkg).mkdir()
    (tmp_path / "awd_plant" / "a.py").write_text("def _hidden(): ...\n")
    (tmp_path / "awd_plant" / "b.py").write_text("from .a import _hidden\n")
    (tmp_path / "awd_plant" / "c.py").write_text("from awd_plant import a\na._hidden()\n")
    (tmp_path / "awd_plant" / "d.py").write_text("from .a import __doc__\n")  # a dunder
    assert underscore_imports(tmp_path) == ["awd_plant/b.py:1: awd_plant.a._hidden",
                                            "awd_plant/c.py:2: a._hidden"]
