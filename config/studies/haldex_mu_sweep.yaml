# A calibration study (`awd sweep config/studies/haldex_mu_sweep.yaml`): the haldex coupling's
# speed-difference controller (config/ecu/haldex.yaml: kp, ki) against the surface the car
# pulls away on (mu_transition's ice start, replaced by snow, wet or dry), 3 × 3 × 4 = 36 runs
# of the first 3 s of the full-throttle start.
name: haldex_mu_sweep
description: "haldex kp × ki × the launch surface, 3 s of mu_transition"
scenario: mu_transition
layout: haldex
ecu: haldex               # its calibration: config/ecu/haldex.yaml
duration: 3.0             # s of the scenario's 20
max_runs: 100             # refuse a grid that grows past this
grid:
  calibration.kp: [30, 60, 120]     # N·m per rad/s
  calibration.ki: [100, 300, 900]   # N·m per rad
  road.default: [ice, snow, wet, dry]
