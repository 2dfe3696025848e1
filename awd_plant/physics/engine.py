"""Engine and torque converter (thesis §3.1, Figs. 3-2, 3-3 and 4-5).

Generic engine (Simscape "normalised 3rd-order polynomial matched to peak power"):
    g(Ω) = P_max·(p1·w + p2·w² − p3·w³),  w = Ω/Ω_P  (spark ignition: p1 = p2 = p3 = 1),
    P(Ω, θ) = θ·g(Ω) for throttle θ ∈ [0, 1];  τ = P/Ω;  no torque below the stall speed or
    above the maximum speed (W, rad/s, N·m).
At low speed τ = θ·P_max·(p1 + p2·w − p3·w²)/Ω_P stays finite, so launches are well posed.
Redline control (Simscape's optional redline controller): the throttle is faded linearly to 0
over the last Δ_r below the maximum speed, θ_eff = θ·min(1, (Ω_max − Ω)/Δ_r), so an unloaded
engine settles just below the redline instead of its torque switching on and off each step.

Torque converter (capacity factor K and torque ratio TR as functions of the speed ratio
SR = Ω_turbine/Ω_pump, tabulated, linear interpolation):
    τ_pump = sign(Ω_p)·(Ω_p/K(SR))²·c(SR),  τ_turbine = TR(SR)·τ_pump   (SR ≤ 1, pump drives)
    τ_turbine = τ_pump = −(Ω_t/K(1/SR))²·c(1/SR)                        (SR > 1, overrun)
K in rad/s/√(N·m). TR·SR ≤ 1 in the tables, so the converter only ever dissipates. At the
coupling point SR = 1 a converter transmits nothing (K → ∞); the tables end below it (SR_n =
0.99), so c(s) = 1 up to SR_n and falls linearly to 0 at s = 1: the torque passes through 0
continuously between drive and overrun instead of jumping from +τ to −τ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def engine_torque(speed: float, throttle: float, max_power: float, speed_at_max_power: float,
                  max_speed: float, stall_speed: float, p1: float, p2: float, p3: float,
                  redline_band: float) -> float:
    """τ(Ω, θ) in N·m (module docstring); θ is clipped to [0, 1]."""
    if speed < stall_speed or speed > max_speed or speed < 0.0:
        return 0.0
    th = min(max(throttle, 0.0), 1.0)
    if redline_band > 0.0:
        th *= min(1.0, (max_speed - speed) / redline_band)
    w = speed / speed_at_max_power
    return th * max_power * (p1 + p2 * w - p3 * w * w) / speed_at_max_power


@njit(cache=True, inline="always")
def interp(xs: np.ndarray, ys: np.ndarray, x: float) -> float:
    """Linear interpolation in an ascending table, held constant beyond its ends."""
    if x <= xs[0]:
        return ys[0]
    if x >= xs[-1]:
        return ys[-1]
    k = np.searchsorted(xs, x, side="right") - 1
    t = (x - xs[k]) / (xs[k + 1] - xs[k])
    return ys[k] + t * (ys[k + 1] - ys[k])


@njit(cache=True, inline="always")
def converter_torques(pump: float, turbine: float, tables: np.ndarray) -> tuple[float, float]:
    """(τ_pump absorbed, τ_turbine delivered) in N·m (module docstring); ``tables`` rows:
    speed ratio, capacity factor K, torque ratio TR."""
    if pump <= 0.0 and turbine <= 0.0:
        return 0.0, 0.0
    if turbine <= pump:
        sr = max(turbine, 0.0) / pump
        k = interp(tables[0], tables[1], sr)
        t_pump = (pump / k) ** 2 * _coupling_fade(sr, tables[0, -1])
        return t_pump, interp(tables[0], tables[2], sr) * t_pump
    sr_inv = max(pump, 0.0) / turbine
    k = interp(tables[0], tables[1], sr_inv)
    t = -((turbine / k) ** 2) * _coupling_fade(sr_inv, tables[0, -1])
    return t, t


@njit(cache=True, inline="always")
def _coupling_fade(sr: float, last: float) -> float:
    """c(SR) of the module docstring: 1 up to the table's last speed ratio, 0 at SR = 1."""
    if sr <= last or last >= 1.0:
        return 1.0
    return max(0.0, (1.0 - sr) / (1.0 - last))


@dataclass(frozen=True)
class GenericEngine:
    max_power: float = 150e3  # W
    speed_at_max_power: float = 4500.0 * math.pi / 30.0  # rad/s
    max_speed: float = 6500.0 * math.pi / 30.0  # rad/s
    stall_speed: float = 0.0  # rad/s
    inertia: float = 0.2  # kg·m²
    p1: float = 1.0
    p2: float = 1.0
    p3: float = 1.0
    redline_band: float = 100.0 * math.pi / 30.0  # rad/s, Δ_r (0: a hard cut at Ω_max)

    def power_demand(self, speed: float) -> float:
        """g(Ω) in W: the maximum power at speed Ω."""
        w = speed / self.speed_at_max_power
        return self.max_power * (self.p1 * w + self.p2 * w * w - self.p3 * w**3)

    @cached_property  # frozen: built once (torque() reads it every control tick)
    def curve(self) -> tuple[float, ...]:
        """The torque curve's parameters, in :func:`engine_torque`'s order after (Ω, θ)."""
        return (self.max_power, self.speed_at_max_power, self.max_speed, self.stall_speed,
                self.p1, self.p2, self.p3, self.redline_band)

    def torque(self, speed: float, throttle: float) -> float:
        """τ(Ω, θ) in N·m; θ is clipped to [0, 1]."""
        return engine_torque(speed, throttle, *self.curve)


@dataclass(frozen=True)
class TorqueConverter:
    """Tables of K(SR) (rad/s/√(N·m)) and TR(SR), SR ascending in [0, 1)."""

    speed_ratio: tuple[float, ...] = (0.0, 0.5, 0.7, 0.8, 0.87, 0.92, 0.96, 0.99)
    capacity_factor: tuple[float, ...] = (13.0, 13.5, 14.5, 15.5, 17.0, 20.0, 28.0, 60.0)
    torque_ratio: tuple[float, ...] = (2.2, 1.6, 1.3, 1.15, 1.0, 1.0, 1.0, 1.0)

    @cached_property
    def tables(self) -> np.ndarray:
        """3 × n: speed ratio, K, TR (what :func:`converter_torques` reads)."""
        return np.array([self.speed_ratio, self.capacity_factor, self.torque_ratio], dtype=float)

    def torques(self, pump: float, turbine: float) -> tuple[float, float]:
        """(τ_pump absorbed, τ_turbine delivered) in N·m for pump and turbine speeds (rad/s)."""
        return converter_torques(pump, turbine, self.tables)
