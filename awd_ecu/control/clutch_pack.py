"""The ECU's model of the clutch pack it commands, read from the driveline layout file the
plant is built from, so ECU and plant share one kiss point and one capacity (pure).

The pack follows the plant's law (thesis eq. 3-6/3-7, awd_plant ClutchFriction):

    r_eff = 2/3·(r_o³ − r_i³)/(r_o² − r_i²),   T_k = D·μ_k·N·r_eff·A·P  for P ≥ P_kiss, else 0

so the inverse the strategies use is P(T) = max(T/(μ_k·N·r_eff·A), P_kiss) + ΔP for T > 0,
else 0 (ΔP = 5 kPa, 2 N·m on the haldex pack, so the lagging actuator crosses the kiss point):
below the kiss point's own torque T_kiss = μ_k·N·r_eff·A·P_kiss the pack gives 0 or T_kiss,
nothing between (D the layout's de-rating, 1 unless it says otherwise; radii or diameters as
the layout gives them). A calibration names it as ``{layout: <file, relative to the calibration>,
element: <the clutch's name>}``; lengths (m, cm, mm), areas (m^2, cm^2, mm^2) and pressures
(Pa, kPa, bar, MPa) are read as the layout writes them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

# Pa above the pressure the law asks for: the actuator's first-order lag only approaches its
# command, so a command at the kiss point itself would leave the pack just short of it
KISS_MARGIN = 5000.0

_UNITS = {"length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
          "area": {"m^2": 1.0, "cm^2": 1e-4, "mm^2": 1e-6},
          "pressure": {"Pa": 1.0, "kPa": 1e3, "bar": 1e5, "MPa": 1e6},
          "number": {"": 1.0}}


@dataclass(frozen=True)
class ClutchPack:
    mu_kinetic: float
    surfaces: float
    effective_radius: float  # m
    piston_area: float  # m²
    kiss_pressure: float  # Pa
    source: str = ""  # the layout file and element it was read from

    @property
    def torque_per_pascal(self) -> float:
        """μ_k·N·r_eff·A, N·m/Pa."""
        return self.mu_kinetic * self.surfaces * self.effective_radius * self.piston_area

    @property
    def kiss_torque(self) -> float:
        """The torque at the kiss point, N·m (the least the engaged pack transmits)."""
        return self.torque_per_pascal * self.kiss_pressure

    def pressure(self, torque: float) -> float:
        """The apply pressure (Pa) for a clutch torque (N·m): module docstring."""
        if torque <= 0.0:
            return 0.0
        return max(torque / self.torque_per_pascal, self.kiss_pressure) + KISS_MARGIN


class ClutchPackError(ValueError):
    pass


def _quantity(value: Any, kind: str, where: str) -> float:
    units = _UNITS[kind]
    if isinstance(value, bool):
        raise ClutchPackError(f"{where}: expected a {kind}, got {value!r}")
    if isinstance(value, int | float):
        return float(value)
    number, _, unit = str(value).strip().partition(" ")
    if unit.strip() not in units:
        raise ClutchPackError(f"{where}: expected a {kind} in {', '.join(u for u in units if u)}"
                              f", got {value!r}")
    try:
        return float(number) * units[unit.strip()]
    except ValueError:
        raise ClutchPackError(f"{where}: expected a {kind}, got {value!r}") from None


def read_clutch_pack(layout: Path, element: str) -> ClutchPack:
    """The pack of clutch ``element`` in the layout file ``layout``."""
    try:
        data = yaml.safe_load(layout.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ClutchPackError(f"{layout}: cannot read: {exc.strerror}") from None
    spec = (data or {}).get("elements", {}).get(element) if isinstance(data, dict) else None
    if not isinstance(spec, dict) or spec.get("type") != "clutch":
        raise ClutchPackError(f"{layout}: no clutch element {element!r}")
    where = f"{layout}: elements.{element}"
    if "outer_diameter" in spec or "inner_diameter" in spec:  # as the layout reader allows
        ro = _quantity(spec.get("outer_diameter"), "length", f"{where}.outer_diameter") / 2.0
        ri = _quantity(spec.get("inner_diameter"), "length", f"{where}.inner_diameter") / 2.0
    else:
        ro = _quantity(spec.get("outer_radius"), "length", f"{where}.outer_radius")
        ri = _quantity(spec.get("inner_radius"), "length", f"{where}.inner_radius")
    if not 0.0 <= ri < ro:
        raise ClutchPackError(f"{where}: expected 0 <= inner_radius < outer_radius")
    derating = _quantity(spec.get("derating", 1.0), "number", f"{where}.derating")
    return ClutchPack(
        # the worn-disc de-rating D scales the capacity as the plant's does
        mu_kinetic=derating * _quantity(spec.get("mu_kinetic"), "number",
                                        f"{where}.mu_kinetic"),
        surfaces=_quantity(spec.get("surfaces"), "number", f"{where}.surfaces"),
        effective_radius=2.0 / 3.0 * (ro**3 - ri**3) / (ro**2 - ri**2),
        piston_area=_quantity(spec.get("piston_area"), "area", f"{where}.piston_area"),
        kiss_pressure=_quantity(spec.get("threshold_pressure", 0.0), "pressure",
                                f"{where}.threshold_pressure"),
        source=f"{layout}#{element}")
