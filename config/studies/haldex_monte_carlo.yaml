# A Monte Carlo study: the haldex car's launch on a snow → dry track with the mass, the initial
# speed and the coupling's kp drawn as a Latin hypercube (each of the 8 equal strata of every
# range holds one run), each run with 3 sensor-noise seeds: 24 runs.
name: haldex_monte_carlo
description: "LHS over mass, initial speed and kp, 3 sensor-noise seeds, haldex on mu_transition"
scenario: mu_transition
layout: haldex
ecu: haldex
duration: 2.0
set:
  road.default: snow
  road.segments[0].surface: dry     # from 20 m on
sample:
  method: lhs
  runs: 8
  seed: 1
  ranges:
    vehicle.mass: [1500, 2200]      # kg
    initial.speed: [0.0, 5.0]       # m/s
    calibration.kp: [30, 150]       # N·m per rad/s
seeds: {count: 3, start: 1}         # vehicle.sensors.seed
