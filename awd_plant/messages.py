"""The plant's side of the topic contract: sensor frames to ROS 2 messages (common_interfaces
only, stamped with sim time) and ECU command messages back to checked commands.

Used by the ROS node and by the direct transport alike, so both put the same numbers on the
wire (DESIGN.md §2). No rclpy here: only the message classes.
"""

from __future__ import annotations

import math
from typing import Any

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Quaternion
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, JointState
from std_msgs.msg import Header

from .recorder import Frame, load_contract


def stamp(t: float) -> Time:
    sec, nanosec = divmod(round(t * 1e9), 10**9)
    return Time(sec=sec, nanosec=nanosec)


def seconds(time: Time) -> float:
    return time.sec + time.nanosec * 1e-9


def _joint_state(t: float, names: list[str], position: list[float], velocity: list[float],
                 effort: list[float]) -> JointState:
    msg = JointState()
    msg.header = Header(stamp=stamp(t))
    msg.name, msg.position, msg.velocity, msg.effort = names, position, velocity, effort
    return msg


def frame_messages(frame: Frame, contract: dict[str, Any] | None = None) -> dict[str, Any]:
    """{contract topic key: message} for one sensor frame (the clock included)."""
    c = contract or load_contract()
    t, wheels = frame.stamp, c["wheels"]
    q = Quaternion(x=0.0, y=0.0, z=math.sin(frame.yaw / 2), w=math.cos(frame.yaw / 2))
    odom = Odometry()
    odom.header = Header(stamp=stamp(t), frame_id=c["frames"]["odom"])
    odom.child_frame_id = c["frames"]["base_link"]
    odom.pose.pose.position.x, odom.pose.pose.position.y = frame.x, frame.y
    odom.pose.pose.orientation = q
    odom.twist.twist.linear.x, odom.twist.twist.linear.y = frame.vx, frame.vy
    odom.twist.twist.angular.z = frame.yaw_rate
    imu = Imu()
    imu.header = Header(stamp=stamp(t), frame_id=c["frames"]["base_link"])
    imu.orientation = q
    imu.angular_velocity.z = frame.yaw_rate
    imu.linear_acceleration.x, imu.linear_acceleration.y = frame.ax, frame.ay
    imu.linear_acceleration.z = 9.81
    n_dl = len(frame.driveline_names)
    return {
        "clock": Clock(clock=stamp(t)),
        "wheel_states": _joint_state(t, list(wheels), frame.wheel_angle, frame.wheel_speed,
                                     frame.hub_torque),
        "wheel_slip": _joint_state(t, list(wheels), frame.slip_ratio, frame.slip_angle,
                                   [0.0] * 4),
        "odometry": odom,
        "imu": imu,
        "driveline": _joint_state(t, list(frame.driveline_names), [0.0] * n_dl,
                                  frame.driveline_speed, frame.driveline_torque),
        "driver": _joint_state(t, list(c["driver_inputs"]),
                               [frame.throttle, frame.brake, frame.steering], [0.0] * 3,
                               [0.0] * 3),
    }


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
