"""The brake system: hydraulic wheel brakes, ABS, and brake-based traction control of a
spinning wheel on an open axle (the "electronic differential lock", EDL). Both controllers
are the brake system's own, in the plant, beside the engine's traction control, and each is
switched per scenario (``driver.abs``, ``driver.edl``).

Each wheel brake is a friction pack against the housing (driveline/elements.Clutch) whose
apply pressure p (Pa) follows the demand through the hydraulics, a first-order lag:

    p⁺ = p + (p_d − p)·h/(τ + h)        (implicit, per physics step h)
    p_d = min(max(p_pedal, p_ECU, p_EDL), p_ABS)

with p_pedal = pedal·p_max (the driver: p_max gives the wheel its full-pedal torque
T_max = μ_k·n·r_eff·A·p_max, the vehicle file's ``brakes``), p_ECU the ECU's command on
``/ecu/brake_<wheel>/pressure`` (range-checked [0, p_max]) and p_EDL the traction control's.

**ABS** (every physics step, vehicle_kernel.brake_pressures), per wheel, while braking and the
wheel's contact patch moves faster than v_ABS: a pressure ceiling p_ABS that is dumped while
the wheel's longitudinal slip κ is below κ_release and still falling (p_ABS ← min(p_ABS, p) −
r_dump·h), held otherwise, and rebuilt above κ_apply (p_ABS ← p_ABS + r_build·h); outside
braking p_ABS = p_max. The wheel is "under ABS control" while p_ABS < its demand.
κ = (ω·r − v_cx)/v_cx is the wheel's kinematic slip from its speed, as a wheel-speed sensor
gives it (no tyre relaxation lag), and the true ground speed at the wheel (a production ABS
estimates that speed).

**EDL** (every 10 ms), per axle while the driver drives (throttle > 0.05, no pedal) below
v_EDL: with each wheel's slip speed s_i = σ·(ω_i·r − v_cx,i) (m/s, σ the sign of v_x: the
contact-patch speeds take the turn's geometry out, so a cornering car's outer wheel is not
"spinning") and Δv* = max(κ*·|v_x|, Δv_min), the error of the faster-slipping wheel
e = min(s_fast − Δv*, s_fast − s_slow − Δv*) (it must spin, and spin more than the other)
drives a PI I ← clamp(I + k_i·e·h, 0, p_EDL,max), p_EDL = clamp(k_p·e + I, 0, p_EDL,max) on
that wheel, 0 on the other; it winds back when the error is negative. An undriven axle's
wheels do not spin, so it leaves them alone. Braking the spinning wheel gives it a reaction
torque, so an open differential passes more than 2·T_min (seed 000 §3.1).

Defaults (chosen): τ = 20 ms; κ_release −0.15, κ_apply −0.08 (between the slip of the dry,
wet, snow and ice peaks: 0.09…0.39), r_dump 60 MPa/s, r_build 30 MPa/s (tuned on straight
stops from 100 km/h, tests/test_brakes.py), v_ABS 1 m/s (ABS
hands over to the locked wheels at walking pace, as production systems do); EDL κ* 0.1,
Δv_min 0.5 m/s, k_p 2 MPa per m/s, k_i 4 MPa per m, p_EDL,max 3 MPa, v_EDL 15 m/s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class BrakeParams:
    time_constant: float = 0.02  # s, hydraulics
    abs_release_slip: float = -0.15
    abs_apply_slip: float = -0.08
    abs_dump_rate: float = 60e6  # Pa/s
    abs_build_rate: float = 30e6  # Pa/s
    abs_min_speed: float = 1.0  # m/s

    def abs_array(self) -> np.ndarray:
        """The kernel's ``abs_par``: [κ_release, κ_apply, r_dump, r_build, v_ABS]."""
        return np.array([self.abs_release_slip, self.abs_apply_slip, self.abs_dump_rate,
                         self.abs_build_rate, self.abs_min_speed])


@dataclass(frozen=True)
class EdlParams:
    target_slip: float = 0.1  # κ*
    min_slip_speed: float = 0.5  # Δv_min, m/s
    kp: float = 2e6  # Pa per m/s
    ki: float = 4e6  # Pa per m
    max_pressure: float = 3e6  # Pa
    max_speed: float = 15.0  # m/s


# the EDL's parameters (BrakeTractionControl.par) and state: [I front, I rear (Pa), front active,
# rear active (1/0)]
E_KP, E_KI, E_TARGET, E_MIN_SLIP, E_MAX_P, E_MAX_SPEED = range(6)


@njit(cache=True, inline="always")
def edl_step(par: np.ndarray, state: np.ndarray, omega: np.ndarray, patch_speed: np.ndarray,
             radius: float, vx: float, driving: bool, h: float, out: np.ndarray) -> None:
    """The EDL's PIs over an interval ``h`` (module docstring): ``omega`` the four wheel speeds
    (rad/s), ``patch_speed`` each contact patch's speed along its wheel (v_cx, m/s), fl, fr,
    rl, rr; the four EDL pressures (Pa) into ``out``."""
    sense = 1.0 if vx >= 0.0 else -1.0
    # min/max as the comparisons Python's make (min(a, b) is b only if b < a: NaN included),
    # the law the Python class ran before it was compiled
    allowed, least = par[E_TARGET] * abs(vx), par[E_MIN_SLIP]
    allowed = least if least > allowed else allowed
    top, wind_back = par[E_MAX_P], not driving or abs(vx) > par[E_MAX_SPEED]
    for i in range(4):
        out[i] = 0.0
    for axle in range(2):
        i, j = 2 * axle, 2 * axle + 1
        s_i = sense * (omega[i] * radius - patch_speed[i])
        s_j = sense * (omega[j] * radius - patch_speed[j])
        if s_i >= s_j:
            fast, s_fast, s_slow = i, s_i, s_j
        else:
            fast, s_fast, s_slow = j, s_j, s_i
        error, other = s_fast - allowed, s_fast - s_slow - allowed
        error = other if other < error else error
        if wind_back:
            error = 0.0 if error > 0.0 else error  # wind back only
        integral = state[axle] + par[E_KI] * error * h
        integral = 0.0 if integral < 0.0 else integral
        state[axle] = integral = top if top < integral else integral
        pressure = par[E_KP] * error + integral
        pressure = 0.0 if pressure < 0.0 else pressure
        pressure = top if top < pressure else pressure
        state[2 + axle] = 1.0 if pressure > 0.0 else 0.0
        out[fast] = pressure


@njit(cache=True, _nrt=False)
def _edl_step(par: np.ndarray, state: np.ndarray, omega: np.ndarray, patch_speed: np.ndarray,
              radius: float, vx: float, driving: bool, h: float, out: np.ndarray) -> None:
    edl_step(par, state, omega, patch_speed, radius, vx, driving, h, out)


class BrakeTractionControl:
    """EDL: one PI per axle (front: wheels 0, 1; rear: 2, 3), the pressure on the faster
    wheel, over its parameter and state arrays (``par``, ``state``: what the compiled step
    reads and writes, vehicle_kernel.physics_steps, every 10 ms)."""

    def __init__(self, params: EdlParams) -> None:
        self.params = params
        self.par = np.array([params.kp, params.ki, params.target_slip, params.min_slip_speed,
                             params.max_pressure, params.max_speed])
        self.state = np.zeros(4)

    @property
    def integral(self) -> list[float]:
        """The PIs' integrals, Pa (front, rear)."""
        return self.state[:2].tolist()

    @property
    def active(self) -> list[bool]:
        """Each axle's PI brakes a wheel (front, rear)."""
        return [a > 0.5 for a in self.state[2:].tolist()]

    def step(self, omega: list[float], patch_speed: list[float], radius: float, vx: float,
             driving: bool, h: float) -> list[float]:
        """:func:`edl_step`; returns the four EDL pressures (Pa)."""
        if len(omega) != 4 or len(patch_speed) != 4:
            raise ValueError(f"EDL step: expected 4 wheel speeds and 4 patch speeds (fl, fr, "
                             f"rl, rr), got {len(omega)} and {len(patch_speed)}")
        out = np.zeros(4)
        _edl_step(self.par, self.state, np.array(omega, dtype=float),
                  np.array(patch_speed, dtype=float), radius, vx, driving, h, out)
        return out.tolist()
