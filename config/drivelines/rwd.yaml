# RWD: rear-wheel drive, no centre coupling.
name: rwd
description: "Rear-wheel drive: the input drives the rear axle only"
source: "chosen counterpart of the thesis's FWD vehicle (rear differential 1.33)"
shafts:
  input: {inertia: 0.01}   # chosen
  rear: {inertia: 0.02}    # chosen
elements:
  input_spline: {type: joint, a: input, b: rear}
axles:
  front: {driven: false}   # free-rolling wheels
  rear: {input: rear, ratio: 1.33}
ports: {input: input, rear: rear}
actuators: {}   # passive: nothing for an ECU to command
modes: {}
