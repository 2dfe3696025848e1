"""Clutch thermal model and derating (pure).

One lumped mass: C·dθ/dt = P_slip − (θ − θ_amb)/R, with P_slip = |T_CL·Δω_CL| the friction
power in the pack (W), C in J/K, R in K/W, θ in °C. The capacity the strategy may ask for is
derated linearly from 1 at θ_derate to 0 at θ_cutoff; past θ_cutoff the pack is cut off (0)
until it has cooled below θ_recover (hysteresis, θ_recover < θ_derate).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ThermalParams:
    capacity: float = 4000.0  # J/K
    resistance: float = 0.05  # K/W
    ambient: float = 40.0  # °C
    derate: float = 150.0  # °C
    cutoff: float = 200.0  # °C
    recover: float = 120.0  # °C


@dataclass
class ClutchThermal:
    params: ThermalParams
    temperature: float = 0.0
    cut_off: bool = False

    def __post_init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.temperature = self.params.ambient
        self.cut_off = False

    def update(self, power: float, dt: float) -> float:
        """Advance by dt with slip power ``power`` (W); return the capacity factor [0, 1]."""
        p = self.params
        self.temperature += dt * (abs(power) - (self.temperature - p.ambient) / p.resistance
                                  ) / p.capacity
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
        return max(0.0, (p.cutoff - self.temperature) / (p.cutoff - p.derate))
