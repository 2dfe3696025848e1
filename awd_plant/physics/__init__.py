"""The physics of the plant: the driveline engine (``driveline``: layouts as data, one
Lagrange-multiplier solver) and the vehicle around it (``vehicle``, ``vehicle_kernel``: engine
and converter, actuators, tyres, steering, road, body). Pure numpy/numba: no ROS, no bag format,
no plotting, nothing of the layers above (the layer contract in pyproject.toml enforces it).
"""
