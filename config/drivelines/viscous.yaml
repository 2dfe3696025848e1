# Viscous coupling between the front and rear propeller shafts (thesis §1.3, §2.4, §3.4).
name: viscous
description: "Front-driven, rear axle through a viscous coupling (permanent, speed-sensing)"
source: "thesis §2.4 (eq. 2-20), §3.4 (eq. 3-19, Fig. 3-27), Table 4.1.1 Viscous column"
shafts:
  input: {inertia: 0.01}   # chosen
  front: {inertia: 0.01}   # chosen
  rear: {inertia: 0.02}    # chosen
elements:
  input_spline: {type: joint, a: input, b: front}
  # T = b1·Δω + sign(Δω)·b2·Δω²  (eq. 3-19), Δω = ω_front − ω_rear.
  # Chosen: 6 N·m/(rad/s) and 0.1 N·m/(rad/s)² give 160 N·m at 20 rad/s, the order of a
  # production passenger-car coupling; the thesis does not list its coefficients.
  coupling: {type: viscous_coupling, a: front, b: rear, coefficients: [6.0, 0.1]}
axles:
  front: {input: front, ratio: 1.33}
  rear: {input: rear, ratio: 1.33}
ports: {input: input, front: front, rear: rear}
actuators: {}   # passive: nothing for an ECU to command
modes: {}
