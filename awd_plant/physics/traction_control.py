"""Engine traction control (the engine management's, not the AWD ECU's): an optional part of
the plant, switched on per scenario, as a test driver switches a production car's TCS.

It cuts the engine torque request when a wheel spins, so that a launch is limited by the
tyres' adhesion rather than by wheels spinning up to the engine's speed limit — the condition
under which a torque-distribution strategy can show what it moves (seed 000 §3.1: an open
axle transmits 2·T_min, whatever the centre does, once a wheel spins).

Per physics step of dt (s), with the wheels' surface speeds ω_w·r and the body's v_x (m/s):

    e = max_w(ω_w·r) − v_x − Δv*,   Δv* = max(κ*·v_x, Δv_min)            (m/s)
    I ← clamp(I + k_i·e·dt, 0, 1),  reduction = clamp(k_p·e + I, 0, 1)
    throttle seen by the engine = pedal · (1 − reduction)

κ* is the target slip ratio, Δv_min the slip speed allowed at standstill (so a launch from
rest is not cut before it starts), k_p in 1/(m/s), k_i in 1/m. The integral is clamped to
[0, 1] (anti-windup); with no wheel above the target it winds back to 0 at the rate k_i·e.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class TractionControlParams:
    target_slip: float = 0.1  # κ*
    min_slip_speed: float = 0.5  # Δv_min, m/s
    kp: float = 2.0  # 1/(m/s)
    ki: float = 1.0  # 1/m


@dataclass
class TractionControl:
    params: TractionControlParams
    integral: float = 0.0
    reduction: float = 0.0

    def step(self, max_wheel_speed: float, vx: float, dt: float) -> float:
        """The factor (0…1) on the driver's throttle for this step; ``max_wheel_speed`` is
        the largest wheel surface speed ω·r (m/s)."""
        p = self.params
        allowed = max(p.target_slip * vx, p.min_slip_speed)
        error = max_wheel_speed - vx - allowed
        self.integral = min(max(self.integral + p.ki * error * dt, 0.0), 1.0)
        self.reduction = min(max(p.kp * error + self.integral, 0.0), 1.0)
        return 1.0 - self.reduction
