"""ament_python package awd_ecu: the code is the repository's awd_ecu/ (a symlink here), the
entry points are pyproject.toml's (../awd_setup.py)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from awd_setup import ament_package

ament_package("awd_ecu", "Virtual AWD torque-distribution ECU")
