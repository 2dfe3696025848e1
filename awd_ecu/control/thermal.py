"""Clutch thermal model and derating (pure).

One lumped mass: C·dθ/dt = P_slip − (θ − θ_amb)/R, with P_slip = |T_CL·Δω_CL| the friction
power in the pack (W), C in J/K, R in K/W, θ in °C. The capacity the strategy may ask for is
derated linearly from 1 at θ_derate to 0 at θ_cutoff; past θ_cutoff the pack is cut off (0)
until it has cooled below θ_recover (hysteresis, θ_recover < θ_derate).

Guarded (E113, WARN): a non-finite slip power or time step leaves the temperature where it
was; a power beyond ``max_power`` is clamped to it; the temperature is kept within
[θ_amb, ``max_temperature``] (a non-finite one is held). So no input, however absurd, drives
the estimate out of the physical range (and the pack cools back from at most
``max_temperature``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

THERMAL_FAULT = "E113"


@dataclass(frozen=True)
class ThermalParams:
    capacity: float = 4000.0  # J/K
    resistance: float = 0.05  # K/W
    ambient: float = 40.0  # °C
    derate: float = 150.0  # °C
    cutoff: float = 200.0  # °C
    recover: float = 120.0  # °C
    max_power: float = 1e6  # W: far above any pack's slip power
    max_temperature: float = 1000.0  # °C


@dataclass
class ClutchThermal:
    params: ThermalParams
    temperature: float = 0.0
    cut_off: bool = False
    fault: tuple[str, str] | None = None  # (code, description) of the last update's guard

    def __post_init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.temperature = self.params.ambient
        self.cut_off = False
        self.fault = None

    def update(self, power: float, dt: float) -> float:
        """Advance by dt with slip power ``power`` (W); return the capacity factor [0, 1]."""
        p = self.params
        self.fault = None
        if not (math.isfinite(power) and math.isfinite(dt) and dt >= 0.0):
            self.fault = (THERMAL_FAULT, f"clutch thermal model: slip power {power!r} W over "
                                         f"{dt!r} s: temperature held")
            return self.factor()
        if abs(power) > p.max_power:
            self.fault = (THERMAL_FAULT, f"clutch thermal model: slip power {power:.3g} W, "
                                         f"expected at most {p.max_power:g} W: clamped")
            power = p.max_power
        heated = self.temperature + dt * (
            abs(power) - (self.temperature - p.ambient) / p.resistance) / p.capacity
        if not math.isfinite(heated) or heated > p.max_temperature:
            self.fault = (THERMAL_FAULT, f"clutch thermal model: temperature {heated:.3g} °C, "
                                         f"expected at most {p.max_temperature:g} °C: clamped")
            heated = p.max_temperature if heated > p.max_temperature else self.temperature
        ambient = p.ambient
        self.temperature = ambient if ambient > heated else heated  # max(θ, θ_amb), as a test
        if self.temperature >= p.cutoff:
            self.cut_off = True
        elif self.cut_off and self.temperature <= p.recover:
            self.cut_off = False
        return self.factor()

    def factor(self) -> float:
        p = self.params
        if self.cut_off:
            return 0.0
        if self.temperature <= p.derate:
            return 1.0
        factor = (p.cutoff - self.temperature) / (p.cutoff - p.derate)
        return factor if factor > 0.0 else 0.0  # max(0, factor), as a test: every frame
