"""Hang-on coupling strategies: one axle is driven, a clutch sends torque to the other.

* ``haldex``: front-driven, the clutch drives the rear axle (secondary torque = clutch torque);
* ``active_torque_bias``: rear-driven, the clutch + planetary (u = 4) drives the front axle with
  T_F = 5·T_CL (thesis eq. 2-25), so the clutch is asked for T_secondary/5.

Per control period h, from the estimate (estimation.py), with s = +1 when the front axle is
the primary one and −1 when it is the rear:

    T_ff  = f_ff(v̂, |a_y|) · max(T_e, 0) · |i(g)| · F_z,secondary/(F_z,f + F_z,r)
            secondary-axle feedforward (N·m): the engine torque the driver requests T_e
            (before any traction-control cut: the coupling is pre-loaded for the demand, not
            for what the slipping wheels leave) and the gear g from the bus, i(g) the
            engine-to-propeller-shaft ratio of that gear (a map), shared as the dynamic axle
            loads and shaped by a map on the speed and lateral acceleration
    e     = max(s·Δω_c − d, 0)                                   primary-axle slip beyond d
    T_fb  = k_p·e + k_i·I,  I = max(∫(s·Δω_c − d) dt, 0)         PI: the integral winds back on
            the signed error once the slip is gone, held at the top (anti-windup)
    T     = T_ff + T_fb, then: launch pre-engagement (v̂ < v_launch and θ > 0.2 ⇒ T ≥ T_launch),
            × f_turn(|δ|, v̂) (a map on steering angle and speed: the coupling opens in tight
            turns and parking), × f_speed(v̂) (a map: less coupling at high speed), braking
            attenuation (brake > 0.05 ⇒ T × (1 − a_b)), T ∈ [0, T_max], |ΔT| ≤ ρ·h; with the
            brake system's ABS acting (its bus flag) T = 0 at once, so the wheels the ABS
            controls are not coupled to each other
    T_CL  = T / i_CL · f_θ                                        i_CL = 1 (Haldex), 5 (ATB);
            f_θ the thermal derating (thermal.py): the pack's slip speed is estimated as
            i_slip × the axle speed difference, its friction power heats the lumped pack
    p     = max(T_CL/(μ_k·N·r_eff·A), p_kiss) + ΔP  for T_CL > 0, else 0   inverse clutch model
            of the pack the layout file defines (clutch_pack.py: the plant's own kiss point)

The fields that describe the driveline, not the tuning — the pack (and the actuator that
commands it in its reference layout), ``primary_front``, ``torque_ratio`` and ``slip_ratio`` —
are fixed while the ECU runs. A calibration whose pack is commanded, in its reference layout, by
another actuator than the one this ECU is given is refused (the file, ``pack``, both names):
the ECU cannot see the layout it runs on, only its actuators. What it assumes of that layout is
:meth:`HangOnStrategy.driveline`, for a tool that reads the layout to compare
(awd_tools/calibration_layout.py).

Δω_c is the front-over-rear speed difference compensated for cornering, so a turning car does
not engage the coupling for its geometry alone. A frame with a non-finite input gives the safe
state (pressure 0) and restarts the estimates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from operator import attrgetter
from pathlib import Path
from typing import ClassVar

from .calibration import CalibrationError, Map1D, Map2D, load_calibration
from .clutch_pack import ClutchPack
from .estimation import Estimator, VehicleModel
from .frame import SensorFrame
from .plausibility import Faults, guard_faults
from .strategy import ActuatorRange, require_calibration, single_actuator
from .thermal import ClutchThermal, ThermalParams


@dataclass(frozen=True)
class HangOnCalibration:
    primary_front: float  # 1: front-driven (the clutch feeds the rear), 0: rear-driven
    torque_ratio: float  # secondary-axle torque per unit of clutch torque (1 Haldex, 5 ATB)
    feedforward: Map2D  # f_ff(v̂ m/s, |a_y| m/s²), -
    gear_ratio: Map1D  # i(gear): engine speed per propeller-shaft speed, by gear number
    kp: float  # N·m per rad/s of compensated front-over-rear speed difference
    ki: float  # N·m per rad
    deadband: float  # rad/s
    max_torque: float  # N·m
    launch_speed: float  # m/s
    launch_torque: float  # N·m
    turn_factor: Map2D  # f_turn(|δ| rad, v̂ m/s), 0…1
    speed_factor: Map1D  # f_speed(v̂ m/s), 0…1
    brake_attenuation: float  # -
    rate_limit: float  # N·m/s
    pack: ClutchPack  # the coupling's pack, for the inverse clutch model
    slip_ratio: float  # clutch slip speed per rad/s of axle speed difference (-)
    thermal_capacity: float  # J/K
    thermal_resistance: float  # K/W
    ambient_temperature: float  # °C
    derate_temperature: float  # °C
    cutoff_temperature: float  # °C
    recover_temperature: float  # °C


RANGES = {
    "primary_front": (0.0, 1.0), "torque_ratio": (0.1, 20.0),
    "feedforward": (0.0, 2.0), "gear_ratio": (-50.0, 50.0), "kp": (0.0, 1e4),
    "ki": (0.0, 1e5), "deadband": (0.0, 50.0), "max_torque": (0.0, 1e4),
    "launch_speed": (0.0, 30.0), "launch_torque": (0.0, 1e4), "turn_factor": (0.0, 1.0),
    "speed_factor": (0.0, 1.0), "brake_attenuation": (0.0, 1.0), "rate_limit": (1.0, 1e6),
    "pack": (0.0, 0.0), "slip_ratio": (0.0, 100.0),
    "thermal_capacity": (1.0, 1e7), "thermal_resistance": (1e-4, 10.0),
    "ambient_temperature": (-40.0, 80.0), "derate_temperature": (0.0, 500.0),
    "cutoff_temperature": (0.0, 600.0), "recover_temperature": (-40.0, 500.0),
}


def _thermal_params(c: HangOnCalibration) -> ThermalParams:
    """The pack's thermal model of calibration ``c`` (its three temperatures in order), once
    ``c`` is checked: its primary axle is one of the two (a 0.5 would silently pick one)."""
    if c.primary_front not in (0.0, 1.0):
        raise ValueError(f"calibration: primary_front: expected 1 (front-driven, the coupling "
                         f"feeds the rear) or 0 (rear-driven), got {c.primary_front:g}")
    if not c.recover_temperature < c.derate_temperature < c.cutoff_temperature:
        raise ValueError("calibration: expected recover_temperature < derate_temperature < "
                         f"cutoff_temperature, got {c.recover_temperature:g}, "
                         f"{c.derate_temperature:g}, {c.cutoff_temperature:g}")
    return ThermalParams(c.thermal_capacity, c.thermal_resistance, c.ambient_temperature,
                         c.derate_temperature, c.cutoff_temperature, c.recover_temperature)


@dataclass(frozen=True)
class CouplingAssumptions:
    """What a hang-on calibration assumes of the driveline it runs on (plain data)."""

    actuator: str  # the actuator the ECU commands (the run's)
    pack: ClutchPack  # the pack's model, from its reference layout
    primary_front: bool  # the front axle is driven, the coupling feeds the rear
    torque_ratio: float  # secondary propeller-shaft torque per N·m of clutch torque
    slip_ratio: float  # clutch slip per rad/s of front-over-rear axle speed difference


def _all_finite(values: tuple[float, ...]) -> bool:
    """Every value finite (a plain loop: this runs for every frame)."""
    for v in values:  # noqa: SIM110 - a loop: no generator per frame
        if not math.isfinite(v):
            return False
    return True


def _check_pack_actuator(pack: ClutchPack, actuator: str, source: str) -> None:
    """Refuse a pack that its reference layout commands by another actuator than the ECU's:
    the calibration was made for another driveline (its inverse clutch model, its kiss point
    and its thermal model are another pack's)."""
    if pack.actuator == actuator:
        return
    has = (f"is commanded by actuator '{pack.actuator}'" if pack.actuator is not None else
           "is commanded by no actuator (its pressure law is not 'actuator')")
    raise CalibrationError(source, "pack", f"{pack.source} {has} in its layout, but this ECU "
                           f"commands '{actuator}': the calibration was made for another "
                           f"layout (give the calibration of the layout that is run, whose "
                           f"pack is the clutch '{actuator}' commands there)")


# the frame's scalar inputs the step reads, in one call (besides the wheel speeds)
_INPUTS = attrgetter("throttle", "brake", "steering", "ax", "ay", "yaw_rate", "engine_request")


@dataclass
class HangOnStrategy:
    actuators: dict[str, ActuatorRange]
    calibration: HangOnCalibration
    car: VehicleModel = field(default_factory=VehicleModel)
    period: float = 0.01
    name: str = "haldex"
    ranges: ClassVar = RANGES
    # what the hardware is, not a tuning: which axle is driven and the coupling's gearing
    fixed_fields: ClassVar = ("primary_front", "torque_ratio", "slip_ratio")

    def __post_init__(self) -> None:
        self.actuator = single_actuator(self.actuators, "pressure", self.name)
        self.estimator = Estimator(self.car, self.period)
        self.thermal = ClutchThermal(_thermal_params(self.calibration))
        self.reset()

    def recalibrate(self, calibration: HangOnCalibration) -> None:
        """Use ``calibration`` from the next step on (checked first); the estimates, the
        controller's state and the pack's temperature are kept."""
        self.thermal.params = _thermal_params(calibration)
        self.calibration = calibration

    def check(self, calibration: HangOnCalibration) -> None:
        """Raise ValueError unless ``calibration``'s fields agree with each other."""
        _thermal_params(calibration)

    def driveline(self) -> CouplingAssumptions:
        """What the calibration assumes of the layout (module docstring)."""
        c = self.calibration
        return CouplingAssumptions(self.actuator.name, c.pack, c.primary_front >= 0.5,
                                   c.torque_ratio, c.slip_ratio)

    @classmethod
    def from_file(cls, actuators: dict[str, ActuatorRange], path: str | Path,
                  name: str = "haldex") -> HangOnStrategy:
        try:
            strategy = cls(actuators, load_calibration(HangOnCalibration, path, RANGES),
                           name=name)
        except ValueError as exc:  # the fields' agreement (_thermal_params): name the file
            if not str(exc).startswith("calibration:"):
                raise
            raise ValueError(str(exc).replace("calibration:", f"{path}:", 1)) from None
        _check_pack_actuator(strategy.calibration.pack, strategy.actuator.name, str(path))
        return strategy

    @classmethod
    def create(cls, name: str, actuators: dict[str, ActuatorRange],
               commands: dict[str, float], calibration: str | None) -> HangOnStrategy:
        return cls.from_file(actuators, require_calibration(name, calibration), name)

    def reset(self) -> None:
        """Back to the initial state; the pack's temperature is physics and is kept."""
        self.estimator.reset()
        self.integral = 0.0
        self.torque = 0.0
        self.derating = 1.0

    @property
    def status(self) -> dict[str, float]:
        """Key estimates for /diagnostics."""
        return {"clutch_temperature_C": self.thermal.temperature,
                "derating": self.thermal.factor(),
                "coupling_torque_Nm": self.torque * self.derating}

    @property
    def faults(self) -> Faults:
        """What the estimator's and the thermal model's guards found in the last step."""
        return guard_faults(self.estimator, self.thermal)

    def step(self, frame: SensorFrame) -> dict[str, float]:
        # every max(x, lo) below is written `lo if x < lo else x` and every min(x, hi)
        # `hi if x > hi else x`: the same value for every input (NaN and signed zeros
        # included, as the builtins compare), at a tenth of the cost of CPython 3.11's
        # builtin call — this runs for every frame
        c, h = self.calibration, self.period
        if not (_all_finite(frame.wheel_speed) and _all_finite(_INPUTS(frame))):
            # implausible input: the safe state (coupling open), estimates restarted
            self.reset()
            self.estimator.refuse("non-finite input")
            self.thermal.fault = None
            return {self.actuator.name: self.actuator.clamp(0.0)}
        est = self.estimator.update(frame)
        speed = est.speed
        front_primary = c.primary_front >= 0.5
        total = est.load_front + est.load_rear
        secondary = est.load_rear if front_primary else est.load_front
        share = secondary / total if total > 0.0 else 0.0
        throttle = frame.throttle
        throttle = 0.0 if throttle < 0.0 else throttle
        throttle = 1.0 if throttle > 1.0 else throttle  # θ within [0, 1]
        request = frame.engine_request
        drive = (0.0 if request < 0.0 else request) * abs(c.gear_ratio.at(frame.gear))
        torque = c.feedforward.at(speed, abs(est.ay)) * drive * share
        sign = 1.0 if front_primary else -1.0
        signed = sign * est.axle_difference - c.deadband
        error = 0.0 if signed < 0.0 else signed
        feedback = c.kp * error + c.ki * self.integral
        if torque + feedback < c.max_torque or signed < 0.0:  # anti-windup at the top
            # the signed error: the integral winds back once the slip is gone
            integral = self.integral + signed * h
            self.integral = 0.0 if integral < 0.0 else integral
        torque += feedback
        if speed < c.launch_speed and throttle > 0.2:
            launch = c.launch_torque
            torque = launch if launch > torque else torque
        torque *= c.turn_factor.at(abs(frame.steering), speed) * c.speed_factor.at(speed)
        if frame.brake > 0.05:
            torque *= 1.0 - c.brake_attenuation
        torque = 0.0 if torque < 0.0 else torque
        top = c.max_torque
        torque = top if top < torque else torque  # T within [0, T_max]
        step = c.rate_limit * h
        low, high = self.torque - step, self.torque + step
        torque = low if low > torque else torque
        self.torque = high if high < torque else torque  # |ΔT| ≤ ρ·h
        if frame.abs_active:  # the ABS controls a wheel: the coupling opens at once
            self.torque, self.integral = 0.0, 0.0
        slip = c.slip_ratio * abs(est.axle_difference)
        # the derating scales the command only: applied to the rate limiter's state it would
        # compound from tick to tick
        self.derating = self.thermal.update(self.torque * self.derating / c.torque_ratio
                                            * slip, h)
        pressure = c.pack.pressure(self.torque * self.derating / c.torque_ratio)
        return {self.actuator.name: self.actuator.clamp(pressure)}
