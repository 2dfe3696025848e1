# Torque-vectoring transfer case (thesis §2.5, Figs. 2-8/2-9, eq. 2-21/2-22):
#   T_F = T_IN·(1 − R_CD) − k·T_act,   T_R = T_IN·R_CD + k·T_act
# a planetary centre differential (carrier = input, sun → front, ring → rear, σ = 1.5, so
# R_CD = σ/(1 + σ) = 0.6) and an actuator whose torque, amplified by the superposition gear
# k ("TBR" in the equations), moves torque from the front to the rear output when positive.
name: tv_tc
description: "Torque-vectoring transfer case: 40:60 planetary + actuator torque (gain 3)"
source: "thesis §2.5, eq. 2-21/2-22; σ, gain and actuator limits chosen"
shafts:
  input: {inertia: 0.02}     # chosen
  front: {inertia: 0.01}     # chosen (sun)
  rear: {inertia: 0.02}      # chosen (ring)
elements:
  centre_planetary: {type: planetary, sun: front, ring: rear, carrier: input, teeth: [36, 54]}
  tv_actuator: {type: torque_actuator, a: rear, b: front, gain: 3.0, actuator: tv}
axles:
  front: {input: front, ratio: 1.33}
  rear: {input: rear, ratio: 1.33}
actuators:
  tv: {kind: torque, min: -150, max: 150}   # N·m at the actuator (chosen)
ports: {input: input, front: front, rear: rear}
modes: {}   # commanded continuously by the torque-vectoring strategy
