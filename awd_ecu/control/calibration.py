"""Reading ECU calibration files (``config/ecu/<strategy>.yaml``): every field is known,
numeric, finite and in its range, or the error names the file, the field and what is allowed.

A field may be a lookup table, as production calibrations are:

* :class:`Map1D`, written ``{x: [x_0 … x_n], y: [y_0 … y_n]}``: y(x) piecewise linear through
  the points, held at y_0 below x_0 and at y_n above x_n (clamped, never extrapolated);
* :class:`Map2D`, written ``{x: [...], y: [...], z: [[z_00 … z_0m], …, [z_n0 … z_nm]]}``
  (row i at x_i, column j at y_j): z(x, y) bilinear in the cell, each input clamped to its
  axis first.

Axes have at least two points, strictly increasing and finite; every table value is finite
and within the field's range. A bad table fails naming the file, the table and the part of it
(``x``, ``y``, ``z[i]``) with what was expected.

A field may also be a :class:`~awd_ecu.control.clutch_pack.ClutchPack`, written
``{layout: <driveline file, relative to the calibration>, element: <clutch>}``: the ECU's
model of the pack it commands is read from the plant's own layout file.

The scalar fields of a loaded calibration may be changed at run time (the ECU node's
``calibration.<field>`` parameters): :func:`scalar_fields` lists them with their ranges,
:func:`retuned` gives a new calibration with some of them changed, each checked by the same
rule as the file's fields. Tables and packs are changed by editing the file only.
"""

from __future__ import annotations

import functools
import math
from bisect import bisect_right
from dataclasses import dataclass, field, fields, replace
from itertools import pairwise
from pathlib import Path
from typing import Any, TypeVar, get_type_hints

from .clutch_pack import ClutchPack, ClutchPackError, read_clutch_pack, read_yaml

T = TypeVar("T")


def _spans(axis: tuple[float, ...]) -> tuple[float, ...]:
    """axis[i + 1] − axis[i] for each segment i (once per table: every lookup divides by
    one; the same subtraction as in the lookup, so the same value)."""
    return tuple(b - a for a, b in pairwise(axis))


def _segment(axis: tuple[float, ...], spans: tuple[float, ...], x: float) -> tuple[int, float]:
    """(i, t): x clamped to the axis lies t ∈ [0, 1] of the way from axis[i] to axis[i + 1]
    (``spans``: :func:`_spans` of the axis)."""
    # min(max(x, lo), hi) as two tests (no builtin calls: every map, every frame); NaN and
    # a signed zero pass both as they pass min and max
    if x < axis[0]:  # noqa: PLR1730 - see above
        x = axis[0]
    if x > axis[-1]:  # noqa: PLR1730
        x = axis[-1]
    # the insertion point searched within [1, n − 1] only: i = min(p, n − 1) − 1 ≤ n − 2, the
    # last segment for x at the axis' end (and for NaN, as the full search caps it)
    i = bisect_right(axis, x, 1, len(axis) - 1) - 1
    return i, (x - axis[i]) / spans[i]


# The maps are evaluated several times per frame: each keeps its axes' spans and its
# values' steps, computed once (private fields, not compared or printed), and is called as
# ``m.at(x)`` (a method call; ``m(x)`` is the same function, reached by CPython's slower
# call of an instance).


@dataclass(frozen=True)
class Map1D:
    """y(x), piecewise linear, clamped (module docstring)."""

    x: tuple[float, ...]
    y: tuple[float, ...]
    _dx: tuple[float, ...] = field(init=False, repr=False, compare=False)
    _dy: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_dx", _spans(self.x))  # frozen: set once, here
        object.__setattr__(self, "_dy", _spans(self.y))

    def at(self, x: float) -> float:
        """y(x) = y_i + t·(y_{i+1} − y_i)."""
        i, t = _segment(self.x, self._dx, x)
        return self.y[i] + t * self._dy[i]

    __call__ = at


@dataclass(frozen=True)
class Map2D:
    """z(x, y), bilinear, clamped (module docstring)."""

    x: tuple[float, ...]
    y: tuple[float, ...]
    z: tuple[tuple[float, ...], ...]
    _dx: tuple[float, ...] = field(init=False, repr=False, compare=False)
    _dy: tuple[float, ...] = field(init=False, repr=False, compare=False)
    _dz: tuple[tuple[float, ...], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_dx", _spans(self.x))  # frozen: set once, here
        object.__setattr__(self, "_dy", _spans(self.y))
        object.__setattr__(self, "_dz", tuple(_spans(row) for row in self.z))

    def at(self, x: float, y: float) -> float:
        """z(x, y): linear in y along rows i and i + 1, then linear in x between them."""
        i, u = _segment(self.x, self._dx, x)
        j, v = _segment(self.y, self._dy, y)
        z, dz = self.z, self._dz
        low = z[i][j] + v * dz[i][j]
        high = z[i + 1][j] + v * dz[i + 1][j]
        return low + u * (high - low)

    __call__ = at


class CalibrationError(ValueError):
    """A calibration that cannot be used: one line, ``<file>: field '<field>': <what was
    expected>`` (the file's own problems, unreadable or not YAML, with no field)."""

    def __init__(self, source: str, field: str | None, message: str) -> None:
        self.source, self.field, self.detail = source, field, " ".join(message.split())
        where = f"{source}: field '{field}'" if field is not None else source
        super().__init__(f"{where}: {' '.join(message.split())}")


def load_calibration(cls: type[T], path: str | Path,
                     ranges: dict[str, tuple[float, float]]) -> T:
    """An instance of the dataclass ``cls`` from a YAML mapping of its fields; every field is
    required; ``ranges`` gives [min, max] per field."""
    path = Path(path)
    try:
        data: Any = read_yaml(path)
    except ClutchPackError as exc:  # the file's own problem: its text names the file
        raise CalibrationError(str(path), None, str(exc).removeprefix(f"{path}: ")) from None
    if not isinstance(data, dict):
        raise CalibrationError(str(path), None, "expected a mapping of calibration fields, "
                                                f"got {repr(data)[:40]}")
    names = [f.name for f in fields(cls)]  # type: ignore[arg-type]
    for key in data:
        if key not in names:
            raise CalibrationError(str(path), str(key)[:40],
                                   f"unknown key: expected one of {', '.join(names)}")
    kinds = _kinds(cls)
    values: dict[str, object] = {}
    for name in names:
        if name not in data:
            raise CalibrationError(str(path), name, "missing")
        value, where = data[name], _Where(str(path), name, ranges[name])
        if kinds[name] is Map1D:
            values[name] = _map1d(value, where)
        elif kinds[name] is Map2D:
            values[name] = _map2d(value, where)
        elif kinds[name] is ClutchPack:
            values[name] = _clutch_pack(value, where, path.parent)
        else:
            values[name] = where.number(value, name)
    return cls(**values)


@functools.cache
def _kinds(cls: type) -> dict[str, Any]:
    """The field types of a calibration class, resolved once per class (the annotations are
    strings: resolving them compiles each, at every load of a calibration otherwise)."""
    return get_type_hints(cls)


def scalar_fields(calibration: Any, ranges: dict[str, tuple[float, float]]
                  ) -> dict[str, tuple[float, float, float]]:
    """{field: (value, min, max)} for each number of ``calibration`` (a loaded dataclass),
    in field order; tables and packs are left out."""
    kinds = _kinds(type(calibration))
    return {f.name: (getattr(calibration, f.name), *ranges[f.name])
            for f in fields(calibration) if kinds[f.name] is float}


def retuned(calibration: T, ranges: dict[str, tuple[float, float]], changes: dict[str, object],
            source: str) -> T:
    """``calibration`` with the scalar fields ``changes`` names set, each checked as a field
    of the file is (a CalibrationError names ``source`` and the field)."""
    known = scalar_fields(calibration, ranges)
    values = {}
    for name, value in changes.items():
        if name not in known:
            raise CalibrationError(source, name, f"unknown or not a number: expected one of "
                                                 f"{', '.join(known)}")
        values[name] = _Where(source, name, ranges[name]).number(value, name)
    return replace(calibration, **values)  # type: ignore[type-var]


def _finite(value: object) -> float | None:
    """``value`` as a finite float, or None (not a number, a flag, NaN, ±inf, or an integer
    too large for a float)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    try:
        x = float(value)
    except OverflowError:
        return None
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class _Where:
    """A field being read: its file, its name and the range of its values."""

    source: str
    field: str
    bounds: tuple[float, float]

    def error(self, part: str, message: str) -> CalibrationError:
        return CalibrationError(self.source, part, message)

    def number(self, value: object, part: str, bounded: bool = True) -> float:
        x = _finite(value)
        if x is None:
            raise self.error(part, f"expected a finite number, got {repr(value)[:40]}")
        lo, hi = self.bounds
        if bounded and not lo <= x <= hi:
            raise self.error(part, f"expected a value in [{lo:g}, {hi:g}], got {x!r}")
        return x

    def keys(self, value: object, wanted: tuple[str, ...]) -> dict[str, Any]:
        if not isinstance(value, dict) or set(value) != set(wanted):
            got = sorted(map(str, value)) if isinstance(value, dict) else type(value).__name__
            raise self.error(self.field, f"expected a table with the keys {', '.join(wanted)}, "
                                         f"got {got}")
        return value

    def axis(self, value: object, name: str) -> tuple[float, ...]:
        part = f"{self.field}.{name}"
        if not isinstance(value, list) or len(value) < 2:
            raise self.error(part, f"expected a list of at least 2 numbers, got "
                                   f"{repr(value)[:40]}")
        axis = tuple(self.number(v, part, bounded=False) for v in value)
        if any(b <= a for a, b in pairwise(axis)):
            raise self.error(part, f"expected strictly increasing values, got {list(axis)}")
        return axis

    def row(self, value: object, part: str, length: int) -> tuple[float, ...]:
        if not isinstance(value, list) or len(value) != length:
            raise self.error(part, f"expected a list of {length} numbers (one per axis "
                                   f"point), got {repr(value)[:40]}")
        return tuple(self.number(v, part) for v in value)


def _clutch_pack(value: object, where: _Where, folder: Path) -> ClutchPack:
    spec = where.keys(value, ("layout", "element"))
    try:
        return read_clutch_pack(folder / str(spec["layout"]), str(spec["element"]))
    except ClutchPackError as exc:
        raise where.error(where.field, str(exc)) from None


def _map1d(value: object, where: _Where) -> Map1D:
    table = where.keys(value, ("x", "y"))
    x = where.axis(table["x"], "x")
    return Map1D(x, where.row(table["y"], f"{where.field}.y", len(x)))


def _map2d(value: object, where: _Where) -> Map2D:
    table = where.keys(value, ("x", "y", "z"))
    x, y = where.axis(table["x"], "x"), where.axis(table["y"], "y")
    rows = table["z"]
    if not isinstance(rows, list) or len(rows) != len(x):
        raise where.error(f"{where.field}.z", f"expected {len(x)} rows (one per x point), "
                                              f"got {repr(rows)[:40]}")
    return Map2D(x, y, tuple(where.row(r, f"{where.field}.z[{i}]", len(y))
                             for i, r in enumerate(rows)))
