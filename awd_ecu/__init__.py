"""awd_ecu: the virtual AWD torque-distribution ECU, in two layers.

- ``control``: the control laws and everything around them, pure Python without ROS: the sensor
  frame, the strategies (baselines, hang-on couplings, torque vectoring) and their registry,
  estimation, clutch thermal model, plausibility checks, safety monitor, calibration files,
  and ``core.EcuCore`` tying them together.
- ``ros``: the thin ROS 2 node and its command messages.

The plant never imports this package: it finds the ECU through the entry points that
pyproject.toml registers (``awd.strategies``, ``awd.ecu``, ``awd.ecu_node``).
"""
