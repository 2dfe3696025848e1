"""Quantities in layout files: a bare number in SI units, or a string "value unit".

Every numeric field of a layout has a physical dimension. A bare number is taken in the SI unit
of that dimension; a string such as ``"300 mm"`` or ``"4500 rpm"`` is converted to SI. A unit of
the wrong dimension (``"300 Pa"`` for a diameter) is an error that names the expected units.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm


@dataclass(frozen=True)
class Dimension:
    """A physical dimension: its SI unit name and the accepted unit spellings → SI factor."""

    name: str
    si: str
    units: dict[str, float]
    limit: float = 1e9  # the largest magnitude in SI that is physical for any field of it

    @property
    def unit(self) -> str:
        """The SI unit as it follows a number in a message: " m", or "" for a pure number."""
        return "" if self.si == "-" else f" {self.si}"

    def describe(self) -> str:
        if self.si == "-":  # a pure number: its spellings would read "(, -, %)"
            return "number (or a percentage, e.g. '80 %')"
        return f"{self.name} ({', '.join(self.units)})"


DIMENSIONLESS = Dimension("number", "-", {"": 1.0, "-": 1.0, "%": 0.01}, 1e10)
LENGTH = Dimension("length", "m", {"m": 1.0, "cm": 0.01, "mm": 1e-3}, 1e6)
AREA = Dimension("area", "m^2", {"m^2": 1.0, "m2": 1.0, "cm^2": 1e-4, "mm^2": 1e-6}, 1e3)
INERTIA = Dimension("inertia", "kg*m^2", {"kg*m^2": 1.0, "kg m^2": 1.0, "kgm2": 1.0}, 1e7)
FORCE = Dimension("force", "N", {"N": 1.0, "kN": 1e3}, 1e7)
TORQUE = Dimension("torque", "N*m", {"N*m": 1.0, "Nm": 1.0, "N m": 1.0}, 1e6)
SPEED = Dimension("angular speed", "rad/s", {"rad/s": 1.0, "rpm": RPM}, 1e5)
PRESSURE = Dimension("pressure", "Pa", {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "bar": 1e5}, 1e9)
PRESSURE_PER_TORQUE = Dimension(
    "pressure per torque", "Pa/(N*m)", {"Pa/(N*m)": 1.0, "Pa/Nm": 1.0, "Pa/N*m": 1.0}, 1e9)
DAMPING = Dimension(
    "rotational damping", "N*m*s/rad",
    {"N*m*s/rad": 1.0, "N*m/(rad/s)": 1.0, "Nm/(rad/s)": 1.0, "Nms/rad": 1.0}, 1e7)
TIME = Dimension("time", "s", {"s": 1.0, "ms": 1e-3}, 1e5)
POWER = Dimension("power", "W", {"W": 1.0, "kW": 1e3}, 1e8)
MASS = Dimension("mass", "kg", {"kg": 1.0, "t": 1e3}, 1e6)
VELOCITY = Dimension("speed", "m/s", {"m/s": 1.0, "km/h": 1.0 / 3.6}, 1e3)
ANGLE = Dimension("angle", "rad", {"rad": 1.0, "deg": 3.141592653589793 / 180.0}, 1e3)
DENSITY = Dimension("density", "kg/m^3", {"kg/m^3": 1.0}, 1e5)
PRESSURE_PER_SPEED = Dimension("pressure per speed", "Pa/(m/s)", {"Pa/(m/s)": 1.0,
                                                                   "MPa/(m/s)": 1e6}, 1e12)
PRESSURE_PER_LENGTH = Dimension("pressure per length", "Pa/m", {"Pa/m": 1.0, "MPa/m": 1e6}, 1e12)
HEAT_CAPACITY = Dimension("heat capacity", "J/K", {"J/K": 1.0, "kJ/K": 1e3}, 1e9)
CONDUCTANCE = Dimension("thermal conductance", "W/K", {"W/K": 1.0}, 1e7)
CELSIUS = Dimension("temperature", "degC", {"degC": 1.0, "°C": 1.0}, 1e4)
PER_KELVIN = Dimension("temperature coefficient", "1/K", {"1/K": 1.0}, 1.0)
ACCELERATION = Dimension("acceleration", "m/s^2", {"m/s^2": 1.0, "m/s2": 1.0}, 1e4)
ANGULAR_STIFFNESS = Dimension("angular stiffness", "N*m/rad",
                              {"N*m/rad": 1.0, "Nm/rad": 1.0, "N*m/deg": 180.0 / math.pi}, 1e9)


TINY = 1e-12  # in SI: a non-zero magnitude below this is garbage, not a quantity


class UnitError(ValueError):
    """A quantity could not be read: the message says what was expected."""


def to_si(value: object, dim: Dimension) -> float:
    """Convert a layout value to SI. Raises UnitError with the expected dimension."""
    if isinstance(value, bool):
        raise UnitError(f"expected a {dim.describe()}, got a boolean {value!r}")
    try:
        if isinstance(value, int | float):
            result = float(value)
        elif isinstance(value, str):
            result = _parse(value, dim)
        else:
            raise UnitError(f"expected a {dim.describe()}, got {type(value).__name__} "
                            f"{short(value)}")
    except OverflowError:  # an integer beyond any float
        result = math.inf
    if not math.isfinite(result) or abs(result) > dim.limit:
        raise UnitError(f"expected a finite {dim.name} of magnitude at most "
                        f"{dim.limit:g}{dim.unit}, got {short(value)}")
    if 0.0 < abs(result) < TINY:
        raise UnitError(f"expected a {dim.name} of 0 or of magnitude at least "
                        f"{TINY:g}{dim.unit}, got {short(value)}")
    return result


def short(value: object, width: int = 60) -> str:
    """``repr(value)``, cut to ``width`` characters (an error message stays one short
    line)."""
    text = repr(value)
    return text if len(text) <= width else text[:width - 3] + "..."


_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def _parse(text: str, dim: Dimension) -> float:
    match = _QUANTITY.match(text)
    if match is None:
        raise UnitError(f"expected a {dim.describe()}, got {text!r}")
    number = float(match.group(1))
    unit = match.group(2).replace(" ", "")
    units = {"": 1.0, **{k.replace(" ", ""): v for k, v in dim.units.items()}}  # bare: SI
    if unit not in units:
        raise UnitError(
            f"unit {unit!r} is not a {dim.name}: expected one of {', '.join(dim.units)}"
        )
    return number * units[unit]
