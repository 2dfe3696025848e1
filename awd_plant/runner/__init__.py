"""Running scenarios, without ROS: configuration files (``config``, ``paths``), the driver,
building a run (``build``), the plant's sensor frame (``frame``), the per-tick series and KPIs
(``series``) and the direct transport (``direct``: plant and ECU coupled in-process). Imports
only the physics; records through a recorder handed in (the ROS layer's BagRecorder).
"""
