"""awd_plant: the virtual vehicle, in three layers that import downwards only.

- ``physics``: the driveline engine (``physics/driveline``) and every physical element (engine,
  tyres, steering, road, actuators, the vehicle body): pure numpy/numba, no ROS.
- ``runner``: scenarios and vehicles from config/, the driver, the sensor frame, the time series
  and KPIs, and the direct transport (plant + ECU in-process).
- ``ros``: the ROS 2 adapters: the plant node, the lockstep transport, the bag recorders, the CDR
  encoding of the sensor frames and the topic contract.

The ECU is found through entry points (``awd.ecu``, ``awd.ecu_node``), never imported.
"""
