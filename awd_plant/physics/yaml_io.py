"""YAML reading with libyaml's C parser when PyYAML has it (several times faster than the
pure-Python one; the same safe subset)."""

from __future__ import annotations

from typing import Any

import yaml

_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load_yaml(text: str) -> Any:
    return yaml.load(text, Loader=_LOADER)
