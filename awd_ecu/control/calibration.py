"""Reading ECU calibration files (``config/ecu/<strategy>.yaml``): every field is known,
numeric, finite and in its range, or the error names the file, the field and what is allowed."""

from __future__ import annotations

import math
from dataclasses import fields
from pathlib import Path
from typing import Any, TypeVar

import yaml

T = TypeVar("T")


class CalibrationError(ValueError):
    def __init__(self, source: str, field: str, message: str) -> None:
        self.source, self.field = source, field
        super().__init__(f"{source}: field '{field}': {message}")


def load_calibration(cls: type[T], path: str | Path,
                     ranges: dict[str, tuple[float, float]]) -> T:
    """An instance of the dataclass ``cls`` from a YAML mapping of its fields; every field is
    required; ``ranges`` gives [min, max] per field."""
    path = Path(path)
    try:
        data: Any = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise CalibrationError(str(path), "-", f"cannot read: {exc.strerror}") from None
    except yaml.YAMLError:
        raise CalibrationError(str(path), "-", "not valid YAML") from None
    if not isinstance(data, dict):
        raise CalibrationError(str(path), "-", "expected a mapping of calibration fields")
    names = [f.name for f in fields(cls)]  # type: ignore[arg-type]
    for key in data:
        if key not in names:
            raise CalibrationError(str(path), str(key),
                                   f"unknown key: expected one of {', '.join(names)}")
    values = {}
    for name in names:
        if name not in data:
            raise CalibrationError(str(path), name, "missing")
        value = data[name]
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(
                value):
            raise CalibrationError(str(path), name, f"expected a finite number, got {value!r}")
        lo, hi = ranges[name]
        if not lo <= value <= hi:
            raise CalibrationError(str(path), name,
                                   f"expected a value in [{lo:g}, {hi:g}], got {value!r}")
        values[name] = float(value)
    return cls(**values)
