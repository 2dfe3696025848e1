"""ament_python package awd_tools: the ``awd`` command and the bag tools; the code is the
repository's awd_tools/ (a symlink here), the entry points pyproject.toml's (../awd_setup.py)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from awd_setup import ament_package

ament_package("awd_tools", "The awd command: scenario runs, the differential rig, bag tools")
