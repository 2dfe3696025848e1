# FWD: front-wheel drive, no centre coupling (thesis §3.1, Table 4.1.1 FWD column).
name: fwd
description: "Front-wheel drive: the input drives the front axle only"
source: "thesis §3.1 Fig. 3-1, Table 4.1.1 (FWD: gearbox 2.66, front differential 1.33)"
shafts:
  input: {inertia: 0.01}   # chosen
  front: {inertia: 0.01}   # chosen
elements:
  input_spline: {type: joint, a: input, b: front}
axles:
  rear: {driven: false}   # free-rolling wheels
  front: {input: front, ratio: 1.33}
ports: {input: input, front: front}
actuators: {}   # passive: nothing for an ECU to command
modes: {}
