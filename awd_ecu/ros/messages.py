"""The ECU's command messages: FluidPressure (Pa) and WrenchStamped (N·m about the shaft
axis, z) stamped with the frame they answer. Only the message classes, no rclpy; the sensor
side (messages to a frame) is the pure :func:`awd_ecu.control.frame.frame_from_messages`.
"""

from __future__ import annotations

from typing import Any

from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Header


def command_message(kind: str, stamp: Time, value: float) -> Any:
    """A pressure command (Pa) or an actuator torque (N·m about the shaft axis, z)."""
    if kind == "torque":
        msg = WrenchStamped(header=Header(stamp=stamp))
        msg.wrench.torque.z = float(value)
        return msg
    return FluidPressure(header=Header(stamp=stamp), fluid_pressure=float(value),
                         variance=0.0)
