"""Torque vectoring: yaw-rate control through one actuator torque (pure).

    r_ref = v·δ/(L + K_ref·v²),  |r_ref| ≤ (μ̂ + Δμ)·g/max(v, 1)   reference yaw rate (rad/s):
            μ̂ is the friction the car uses now (estimation.py, a lower bound of what the road
            gives), Δμ the headroom the reference may ask beyond it (capped at μ̂ alone, an
            understeering car could never be asked to turn more than it does)
    e     = r_ref − r
    M_z   = I_ff·dr_ref/dt + k_p·e + k_i·∫e dt                  yaw moment demand (N·m): the
            feedforward asks for the yaw acceleration the reference changes by (I_ff ≈ the
            yaw inertia); the integral is frozen while the actuator saturates (anti-windup)
    β̂     = the estimated side slip (estimation.py: the ECU has no true v_y); beyond β_max the
            demand fades to 0 over β_band (side-slip guard)
    u     = M_z / m_u                                          actuator torque (N·m): m_u is
            the yaw moment one N·m of actuator torque makes — on a rear left/right axle
            (track B, wheel radius r, gain k) m_u = k·B/r; on a front/rear biasing transfer
            case (tv_tc, eq. 2-21/2-22) it is the small, speed-dependent effect of moving drive
            torque between the axles, calibrated as a constant
v is the estimated speed v̂ and r the gyro's yaw rate. Below 2 m/s nothing is commanded. A
frame with a non-finite input gives u = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

from .calibration import load_calibration
from .estimation import Estimator, G, VehicleModel
from .frame import SensorFrame
from .plausibility import Faults, guard_faults
from .strategy import ActuatorRange, require_calibration, single_actuator


@dataclass(frozen=True)
class TorqueVectoringCalibration:
    feedforward_inertia: float  # I_ff, kg·m²
    kp: float  # N·m of yaw moment per rad/s
    ki: float  # N·m per rad
    reference_understeer: float  # K_ref, s²/m (rad·s²/m)
    yaw_per_actuator: float  # m_u, N·m of yaw moment per N·m of actuator torque
    max_moment: float  # N·m
    beta_max: float  # rad
    beta_band: float  # rad
    friction_headroom: float  # Δμ


RANGES = {
    "feedforward_inertia": (0.0, 1e5),
    "kp": (0.0, 1e6),
    "ki": (0.0, 1e7),
    "reference_understeer": (-0.01, 0.05),
    "yaw_per_actuator": (1e-3, 1e3),
    "max_moment": (0.0, 1e5),
    "beta_max": (0.0, 0.5),
    "beta_band": (1e-3, 0.5),
    "friction_headroom": (0.0, 1.0),
}


@dataclass
class TorqueVectoringStrategy:
    actuators: dict[str, ActuatorRange]
    calibration: TorqueVectoringCalibration
    car: VehicleModel = field(default_factory=VehicleModel)
    period: float = 0.01
    name: str = "torque_vectoring"
    ranges: ClassVar = RANGES

    def __post_init__(self) -> None:
        self.actuator = single_actuator(self.actuators, "torque", self.name)
        self.estimator = Estimator(self.car, self.period)
        self.reset()

    @classmethod
    def from_file(cls, actuators: dict[str, ActuatorRange], path: str | Path
                  ) -> TorqueVectoringStrategy:
        return cls(actuators, load_calibration(TorqueVectoringCalibration, path, RANGES))

    @classmethod
    def create(cls, name: str, actuators: dict[str, ActuatorRange],
               commands: dict[str, float], calibration: str | None
               ) -> TorqueVectoringStrategy:
        return cls.from_file(actuators, require_calibration(name, calibration))

    def reset(self) -> None:
        self.estimator.reset()
        self.integral = 0.0
        self.reference = 0.0

    @property
    def status(self) -> dict[str, float]:
        return {"yaw_rate_reference": self.reference}

    @property
    def faults(self) -> Faults:
        """What the estimator's guard found in the last step."""
        return guard_faults(self.estimator)

    def step(self, frame: SensorFrame) -> dict[str, float]:
        c = self.calibration
        values = (frame.yaw_rate, frame.steering, frame.ax, frame.ay, *frame.wheel_speed)
        if not all(math.isfinite(v) for v in values):
            self.reset()
            self.estimator.refuse("non-finite input")
            return {self.actuator.name: self.actuator.clamp(0.0)}
        est = self.estimator.update(frame)
        v = est.speed
        if v < 2.0:
            self.integral = 0.0
            return {self.actuator.name: self.actuator.clamp(0.0)}
        wheelbase = self.car.wheelbase
        reference = v * frame.steering / (wheelbase + c.reference_understeer * v * v)
        cap = max(est.mu + c.friction_headroom, 0.3) * G / max(v, 1.0)
        previous, self.reference = self.reference, max(-cap, min(cap, reference))
        error = self.reference - frame.yaw_rate
        rate = (self.reference - previous) / self.period
        moment = c.feedforward_inertia * rate + c.kp * error + c.ki * self.integral
        beta = est.side_slip
        if abs(beta) > c.beta_max:
            moment *= max(0.0, 1.0 - (abs(beta) - c.beta_max) / c.beta_band)
        moment = max(-c.max_moment, min(c.max_moment, moment))
        command = moment / c.yaw_per_actuator
        clamped = self.actuator.clamp(command)
        if clamped == command and abs(moment) < c.max_moment:  # anti-windup
            self.integral += error * self.period
        return {self.actuator.name: clamped}
