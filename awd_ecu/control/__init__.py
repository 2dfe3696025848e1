"""The ECU's control laws, pure Python without ROS: frame (what the ECU sees), strategy and
registry (the interface, the baselines, building a strategy by name), hang_on and
torque_vectoring (the AWD strategies), estimation, thermal, plausibility, safety, calibration,
and core (conditioning → safety → strategy for one frame, for every transport).
"""
