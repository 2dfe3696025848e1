"""Clutch pack temperature, as plant state, and the friction coefficient's dependence on it.

Each clutch of the layout is one lumped thermal mass (plates, oil film, drum):

    C·dT/dt = P_f − G·(T − T_amb)

with P_f the pack's friction power (W: the kinetic friction work and the viscous drag loss
the driveline ledger books for it, network_kernel.py), C the heat capacity (J/K), G the
conductance to the housing and oil (W/K), T in °C. It is integrated implicitly over each
update interval h (10 ms, vehicle.py) with the heat Q (J) of that interval:

    T⁺ = (C·T + Q + G·h·T_amb) / (C + G·h),   cooling = G·h·(T⁺ − T_amb)

so that C·ΔT + Σ cooling = Σ Q holds exactly (the energy balance the tests check). The
friction coefficients μ_k and μ_s of the pack follow the linear law

    μ(T) = μ_layout · clip(1 + c_μ·(T − T_ref), f_min, f_max)

with μ_layout the layout file's values, taken at T_ref. Defaults (chosen): C = 4000 J/K and
G = 20 W/K (a time constant of 200 s; the haldex calibration's ECU model uses the same
figures), T_amb = T_ref = 40 °C (so a cold start has the layout's μ), c_μ = −0.0015 /K (wet
paper-based friction material loses roughly 10–20 % of its friction coefficient between
about 50 and 150 °C), f ∈ [0.6, 1.1].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ClutchThermalParams:
    heat_capacity: float = 4000.0  # J/K
    conductance: float = 20.0  # W/K to the housing and oil
    ambient: float = 40.0  # °C
    reference: float = 40.0  # °C: the temperature of the layout's friction coefficients
    mu_coefficient: float = -0.0015  # 1/K
    factor_min: float = 0.6
    factor_max: float = 1.1

    def friction_factor(self, temperature: np.ndarray | float) -> np.ndarray:
        """μ(T)/μ_layout."""
        f = 1.0 + self.mu_coefficient * (np.asarray(temperature, dtype=float) - self.reference)
        return np.clip(f, self.factor_min, self.factor_max)


class PackTemperatures:
    """The temperatures of ``n`` clutch packs, with the energy they took in and gave off."""

    def __init__(self, params: ClutchThermalParams, n: int) -> None:
        self.params = params
        self.temperature = np.full(n, params.ambient)  # °C
        self.heat_in = np.zeros(n)  # J, Σ Q
        self.cooled = np.zeros(n)  # J, Σ G·h·(T⁺ − T_amb)

    def update(self, heat: np.ndarray, h: float) -> np.ndarray:
        """Take in the friction heat ``heat`` (J per pack) of an interval of ``h`` s; returns
        the new friction factors."""
        p = self.params
        gh = p.conductance * h
        new = (p.heat_capacity * self.temperature + heat + gh * p.ambient) / (
            p.heat_capacity + gh)
        self.heat_in += heat
        self.cooled += gh * (new - p.ambient)
        self.temperature = new
        return p.friction_factor(new)

    @property
    def stored(self) -> np.ndarray:
        """C·(T − T_amb) per pack, J: the heat still in the packs."""
        return self.params.heat_capacity * (self.temperature - self.params.ambient)
