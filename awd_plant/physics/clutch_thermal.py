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
from numba import njit

# the parameters' array (ClutchThermalParams.array) and each pack's state row
T_C, T_G, T_AMBIENT, T_REFERENCE, T_MU, T_FMIN, T_FMAX = range(7)
P_TEMPERATURE, P_HEAT_IN, P_COOLED = range(3)  # °C, J Σ Q, J Σ G·h·(T⁺ − T_amb)


@njit(cache=True, inline="always")
def friction_factor(par: np.ndarray, temperature: float) -> float:
    """μ(T)/μ_layout (module docstring)."""
    f = 1.0 + par[T_MU] * (temperature - par[T_REFERENCE])
    # min(max(f, f_min), f_max) as the comparisons (the same value, NaN included)
    lo, hi = par[T_FMIN], par[T_FMAX]
    return lo if f < lo else hi if f > hi else f


@njit(cache=True, inline="always")
def take_heat(par: np.ndarray, packs: np.ndarray, i: int, q: float, h: float) -> float:
    """Pack ``i`` takes in the heat ``q`` (J) of an interval of ``h`` s (module docstring's
    implicit step); returns its new friction factor."""
    gh = par[T_G] * h
    ambient = par[T_AMBIENT]
    new = (par[T_C] * packs[i, P_TEMPERATURE] + q + gh * ambient) / (par[T_C] + gh)
    packs[i, P_HEAT_IN] += q
    packs[i, P_COOLED] += gh * (new - ambient)
    packs[i, P_TEMPERATURE] = new
    return friction_factor(par, new)


@njit(cache=True, _nrt=False)
def _take_heat(par: np.ndarray, packs: np.ndarray, heat: np.ndarray, h: float,
               factors: np.ndarray) -> None:
    for i in range(heat.shape[0]):
        factors[i] = take_heat(par, packs, i, heat[i], h)


@dataclass(frozen=True)
class ClutchThermalParams:
    heat_capacity: float = 4000.0  # J/K
    conductance: float = 20.0  # W/K to the housing and oil
    ambient: float = 40.0  # °C
    reference: float = 40.0  # °C: the temperature of the layout's friction coefficients
    mu_coefficient: float = -0.0015  # 1/K
    factor_min: float = 0.6
    factor_max: float = 1.1

    def array(self) -> np.ndarray:
        """The compiled law's parameters (T_* positions)."""
        return np.array([self.heat_capacity, self.conductance, self.ambient, self.reference,
                         self.mu_coefficient, self.factor_min, self.factor_max])

    def friction_factor(self, temperature: float) -> float:
        """μ(T)/μ_layout."""
        return friction_factor(self.array(), temperature)


class PackTemperatures:
    """The temperatures of ``n`` clutch packs, with the energy they took in and gave off, over
    the compiled law's arrays (``par``, ``state``: n × [T °C, Σ Q J, Σ cooling J]; the
    vehicle's compiled step updates them every 10 ms, vehicle_kernel.physics_steps)."""

    def __init__(self, params: ClutchThermalParams, n: int) -> None:
        self.params = params
        self.par = params.array()
        self.state = np.zeros((n, 3))
        self.state[:, P_TEMPERATURE] = params.ambient

    @property
    def temperature(self) -> list[float]:
        """°C per pack."""
        return self.state[:, P_TEMPERATURE].tolist()

    @property
    def heat_in(self) -> list[float]:
        """J per pack: the heat taken in, Σ Q."""
        return self.state[:, P_HEAT_IN].tolist()

    @property
    def cooled(self) -> list[float]:
        """J per pack: the heat given off, Σ G·h·(T⁺ − T_amb)."""
        return self.state[:, P_COOLED].tolist()

    def update(self, heat: list[float], h: float) -> list[float]:
        """Take in the heat ``heat`` (J per pack) of an interval of ``h`` s; returns the new
        friction factors."""
        if len(heat) != self.state.shape[0]:
            raise ValueError(f"pack temperatures: expected {self.state.shape[0]} heats (one "
                             f"per pack), got {len(heat)}")
        factors = np.zeros(len(heat))
        _take_heat(self.par, self.state, np.array(heat, dtype=float), h, factors)
        return factors.tolist()

    @property
    def stored(self) -> list[float]:
        """C·(T − T_amb) per pack, J: the heat still in the packs."""
        p = self.params
        return [p.heat_capacity * (T - p.ambient) for T in self.temperature]
