"""Per-run overrides by dotted path: ``calibration.kp``, ``vehicle.mass``,
``road.segments[1].surface`` (a path in the scenario file), ``vehicle.sensors.seed``.

An override sets one value in a configuration file's document as read, before the file's own
reader checks it — so an overridden value is checked exactly as the file's own (its range,
its type, an unknown key), and the error names the file's field. A path may name a key the
file leaves out (the reader's default), but a list index must exist.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Mapping
from typing import Any

# the files a path may change: its first name, or the scenario's when it names none of these
ROOTS = ("scenario", "vehicle", "calibration")
_NAME = r"[A-Za-z_][A-Za-z0-9_]*(?:\[\d+\])*"
_PATH = re.compile(rf"{_NAME}(?:\.{_NAME})*")
_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")


class OverrideError(ValueError):
    """A path that names no place in the document (its text says where it stops)."""

    def __init__(self, message: str, path: str | None = None) -> None:
        super().__init__(message)
        self.path = path  # the path inside its file


def split_root(path: str) -> tuple[str, str]:
    """(root file, path inside it) of a dotted override path."""
    head, _, rest = path.partition(".")
    if head in ROOTS and rest:
        return head, rest
    return "scenario", path


def tokens(path: str) -> list[str | int]:
    """``road.segments[1].surface`` → ["road", "segments", 1, "surface"]; OverrideError for a
    path that is not names joined by dots, each with optional ``[index]``es."""
    if not isinstance(path, str) or not _PATH.fullmatch(path):
        raise OverrideError(f"expected names and [index]es joined by '.', got {path!r}")
    return [name if name else int(index) for name, index in _TOKEN.findall(path)]


def apply(document: Any, changes: Mapping[str, Any]) -> Any:
    """A deep copy of ``document`` with each ``{path: value}`` set (missing mappings on the
    way created: the reader then refuses keys it does not know)."""
    out = copy.deepcopy(document)
    for path, value in changes.items():
        keys = tokens(path)
        node = out
        for i, key in enumerate(keys):
            last = i == len(keys) - 1
            where = _shown(keys[:i]) or "the file"
            if isinstance(key, int):
                if not isinstance(node, list):
                    raise OverrideError(f"{path}: {where} is not a list", path)
                if key >= len(node):
                    raise OverrideError(f"{path}: {where} has {len(node)} item(s), no "
                                        f"[{key}]", path)
            elif not isinstance(node, dict):
                raise OverrideError(f"{path}: {where} is not a mapping", path)
            if last:
                node[key] = copy.deepcopy(value)
            else:
                if isinstance(key, str) and node.get(key) is None:
                    node[key] = [] if isinstance(keys[i + 1], int) else {}
                node = node[key]
    return out


def _shown(keys: list[str | int]) -> str:
    text = ""
    for key in keys:
        text += f"[{key}]" if isinstance(key, int) else (f".{key}" if text else key)
    return text
