"""The plant node's ROS 2 messages besides its sensor frames (cdr.py encodes those, for the
node and the direct transport's recorder alike): its /diagnostics status, sim-time stamps, and
the value of an ECU command message. No rclpy here: only the message classes.
"""

from __future__ import annotations

from typing import Any

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Header


def stamp(t: float) -> Time:
    sec, nanosec = divmod(round(t * 1e9), 10**9)
    return Time(sec=sec, nanosec=nanosec)


def seconds(time: Time) -> float:
    return time.sec + time.nanosec * 1e-9


def plant_diagnostics(t: float, level: int, message: str,
                      values: dict[str, str] | None = None) -> DiagnosticArray:
    status = DiagnosticStatus(level=bytes([level]), name="awd_plant", message=message,
                              hardware_id="awd_plant",
                              values=[KeyValue(key=k, value=v) for k, v in (values or {}).items()])
    return DiagnosticArray(header=Header(stamp=stamp(t)), status=[status])


def command_value(msg: Any) -> float:
    """The commanded value of a FluidPressure (Pa) or WrenchStamped (torque about z, N·m)."""
    if isinstance(msg, FluidPressure):
        return float(msg.fluid_pressure)
    return float(msg.wrench.torque.z)
