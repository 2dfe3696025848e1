# Rear-axle left/right torque vectoring: a rear-driven car whose rear differential has a
# superposition actuator that moves drive torque between the rear wheels (added, issue 5).
name: tv_rear
description: "Rear-wheel drive with a left/right torque-vectoring rear differential (±800 N·m)"
source: "chosen: the active-yaw-control rear axle of DESIGN.md §1 (issue 5)"
shafts:
  input: {inertia: 0.01}   # chosen
  rear: {inertia: 0.02}    # chosen
elements:
  input_spline: {type: joint, a: input, b: rear}
  # +u on the right rear wheel, −u on the left: positive u yaws the car to the left (REP-103)
  yaw_actuator: {type: torque_actuator, a: wheel_rr, b: wheel_rl, gain: 1.0, actuator: tv}
axles:
  front: {driven: false}   # free-rolling wheels
  rear: {input: rear, ratio: 1.33}
actuators:
  tv: {kind: torque, min: -800, max: 800, time_constant: 0.03}   # N·m (chosen)
modes: {}   # commanded continuously by the torque-vectoring strategy
ports: {input: input, rear: rear}
