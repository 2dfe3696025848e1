# A calibration study (`awd sweep config/studies/haldex_mu_sweep.yaml`): the haldex coupling's
# torque limit and rate limit (config/ecu/haldex.yaml: max_torque, rate_limit) against the
# surface the car pulls away on (mu_transition's ice start, replaced by snow, wet or dry):
# 3 × 2 × 4 = 24 runs of the first 3 s of the full-throttle start.
name: haldex_mu_sweep
description: "haldex max_torque × rate_limit × the launch surface, 3 s of mu_transition"
scenario: mu_transition
layout: haldex
ecu: haldex               # its calibration: config/ecu/haldex.yaml
duration: 3.0             # s of the scenario's 20
max_runs: 100             # refuse a grid that grows past this
grid:
  calibration.max_torque: [300, 600, 1200]   # N·m
  calibration.rate_limit: [5000, 20000]       # N·m/s
  road.default: [ice, snow, wet, dry]
