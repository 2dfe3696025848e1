"""What the ECU sees of the vehicle: one sensor frame, in SI units (REP-103).

Built by the ECU node from the topics of the contract (``config/contract.yaml``) that carry the
same stamp; the strategies are pure functions of these frames.
"""

from __future__ import annotations

from dataclasses import dataclass, field

WHEELS = ("wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr")


@dataclass(frozen=True)
class SensorFrame:
    stamp: float  # sim time of the tick, s
    wheel_speed: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # rad/s
    hub_torque: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # N·m
    slip_ratio: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # -
    slip_angle: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # rad
    vx: float = 0.0  # m/s, body frame
    vy: float = 0.0
    yaw_rate: float = 0.0  # rad/s
    ax: float = 0.0  # m/s²
    ay: float = 0.0
    throttle: float = 0.0  # [0, 1]
    brake: float = 0.0  # [0, 1]
    steering: float = 0.0  # mean road-wheel angle, rad
    driveline: dict[str, tuple[float, float]] = field(default_factory=dict)  # speed, torque
