"""The ECU's side of the topic contract: sensor messages to a :class:`SensorFrame`, and
commands to FluidPressure / WrenchStamped messages stamped with the frame they answer.
No rclpy here: only the message classes.
"""

from __future__ import annotations

import math
from typing import Any

from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Header

from awd_ecu.control.frame import SensorFrame

REQUIRED = ("wheel_states", "wheel_slip", "odometry", "imu", "driver")


def seconds(time: Time) -> float:
    return time.sec + time.nanosec * 1e-9


def _four(values: Any) -> tuple[float, float, float, float]:
    v = [float(x) for x in values]
    return (v + [0.0] * 4)[:4]  # type: ignore[return-value]


def sensor_frame(msgs: dict[str, Any]) -> SensorFrame:
    """The frame from one message per topic key (all with the same stamp)."""
    ws, slip = msgs["wheel_states"], msgs["wheel_slip"]
    odom, imu, drv = msgs["odometry"], msgs["imu"], msgs["driver"]
    inputs = dict(zip(drv.name, drv.position, strict=False))
    dl = msgs.get("driveline")
    driveline = ({n: (float(s), float(t)) for n, s, t in zip(dl.name, dl.velocity, dl.effort,
                                                              strict=False)}
                 if dl is not None else {})
    return SensorFrame(
        stamp=seconds(ws.header.stamp),
        wheel_speed=_four(ws.velocity), hub_torque=_four(ws.effort),
        slip_ratio=_four(slip.position), slip_angle=_four(slip.velocity),
        vx=float(odom.twist.twist.linear.x), vy=float(odom.twist.twist.linear.y),
        yaw_rate=float(imu.angular_velocity.z),
        ax=float(imu.linear_acceleration.x), ay=float(imu.linear_acceleration.y),
        throttle=float(inputs.get("throttle", 0.0)), brake=float(inputs.get("brake", 0.0)),
        steering=float(inputs.get("steering", 0.0)), driveline=driveline)


def command_message(kind: str, stamp: Time, value: float) -> Any:
    """A pressure command (Pa) or an actuator torque (N·m about the shaft axis, z)."""
    if kind == "torque":
        msg = WrenchStamped(header=Header(stamp=stamp))
        msg.wrench.torque.z = float(value)
        return msg
    return FluidPressure(header=Header(stamp=stamp), fluid_pressure=float(value),
                         variance=0.0)


def finite(value: float) -> bool:
    return math.isfinite(value)
