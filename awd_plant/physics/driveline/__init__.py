"""The driveline engine: layouts as data, one Lagrange-multiplier solver (no ROS).

Typical use::

    from awd_plant.physics.driveline import Network, load_layout
    net = Network(load_layout("config/drivelines/haldex.yaml"))
    net.set_command("haldex", 5e5)
    net.step(1e-3)
"""

from .elements import Layout
from .layout import LayoutError, layout_from_dict, load_layout
from .network import ClutchStatus, EnergyLedger, Network
from .rig import RigResult, RigSettings, run_rig

__all__ = [
    "ClutchStatus",
    "EnergyLedger",
    "Layout",
    "LayoutError",
    "Network",
    "RigResult",
    "RigSettings",
    "layout_from_dict",
    "load_layout",
    "run_rig",
]
