"""The plant's topics as rclpy sees them: the QoS profile of every endpoint, the rclpy message
class of each type name in the topic contract (contract.py), and the name a node gives rclpy
for a contract name (:func:`relative`)."""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, JointState, Temperature

# Reliable and deep: in lockstep nothing may be dropped, and a recorder subscribing with the
# same profile is compatible with every publisher here.
QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                 history=HistoryPolicy.KEEP_LAST)
# the rclpy message class of each contract type name
MESSAGE_TYPES = {"rosgraph_msgs/msg/Clock": Clock, "sensor_msgs/msg/JointState": JointState,
                 "nav_msgs/msg/Odometry": Odometry, "sensor_msgs/msg/Imu": Imu,
                 "diagnostic_msgs/msg/DiagnosticArray": DiagnosticArray,
                 "sensor_msgs/msg/FluidPressure": FluidPressure,
                 "sensor_msgs/msg/Temperature": Temperature,
                 "geometry_msgs/msg/WrenchStamped": WrenchStamped}


def relative(name: str) -> str:
    """The contract's name as a node creates it: relative (``/vehicle/imu`` → ``vehicle/imu``,
    ``/clock`` → ``clock``), so that ROS resolves it in the node's namespace: the root's
    ``/vehicle/imu`` as before, ``/car1/vehicle/imu`` under ``/car1`` (DESIGN.md §5: a
    namespace moves a whole car, its clock and diagnostics included, so two cars share a
    domain without one's ``/clock`` or ``/diagnostics`` reaching the other)."""
    return name.lstrip("/")
