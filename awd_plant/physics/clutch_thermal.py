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


@dataclass(frozen=True)
class ClutchThermalParams:
    heat_capacity: float = 4000.0  # J/K
    conductance: float = 20.0  # W/K to the housing and oil
    ambient: float = 40.0  # °C
    reference: float = 40.0  # °C: the temperature of the layout's friction coefficients
    mu_coefficient: float = -0.0015  # 1/K
    factor_min: float = 0.6
    factor_max: float = 1.1

    def friction_factor(self, temperature: float) -> float:
        """μ(T)/μ_layout."""
        f = 1.0 + self.mu_coefficient * (temperature - self.reference)
        # min(max(f, f_min), f_max) as tests (the same value, NaN included; CPython 3.11's
        # min/max calls cost more than the arithmetic, 11 packs every 10 ms)
        lo, hi = self.factor_min, self.factor_max
        return lo if f < lo else hi if f > hi else f


class PackTemperatures:
    """The temperatures of ``n`` clutch packs, with the energy they took in and gave off
    (plain floats: a handful of packs, updated every 10 ms inside the physics loop)."""

    def __init__(self, params: ClutchThermalParams, n: int) -> None:
        self.params = params
        self.temperature = [params.ambient] * n  # °C
        self.heat_in = [0.0] * n  # J, Σ Q
        self.cooled = [0.0] * n  # J, Σ G·h·(T⁺ − T_amb)

    def update(self, heat: list[float], h: float) -> list[float]:
        """Take in the heat ``heat`` (J per pack) of an interval of ``h`` s; returns the new
        friction factors."""
        p = self.params
        capacity, ambient = p.heat_capacity, p.ambient
        gh = p.conductance * h
        gained, denominator = gh * ambient, capacity + gh  # the same terms, taken once
        temperature, heat_in, cooled = self.temperature, self.heat_in, self.cooled
        factors = []
        for i, q in enumerate(heat):
            new = (capacity * temperature[i] + q + gained) / denominator
            heat_in[i] += q
            cooled[i] += gh * (new - ambient)
            temperature[i] = new
            factors.append(p.friction_factor(new))
        return factors

    @property
    def stored(self) -> list[float]:
        """C·(T − T_amb) per pack, J: the heat still in the packs."""
        p = self.params
        return [p.heat_capacity * (T - p.ambient) for T in self.temperature]
