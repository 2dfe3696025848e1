# Transfer case of an AWD on-road vehicle (Mercedes), thesis §2.8 Table 2-2, our reading:
# a planetary centre differential, carrier = input, sun → front, ring → rear, σ = z_r/z_s.
# CL1 connects the sun to the front output; CL2 locks the sun to the carrier (locks the set).
#   RWD    (CL1 off, CL2 on):  T_R = T_IN, T_F = 0, ω_IN = ω_R, ω_F free
#   AWD    (CL1 on,  CL2 off): T_F/T_IN = 1/(1 + σ), T_R/T_IN = σ/(1 + σ),
#                              ω_F = (1 + σ)·ω_IN − σ·ω_R (Willis), ω_CL1 = ω_F
#   LOCKED (CL1 on,  CL2 on):  ω_F = ω_R = ω_IN; T_F = T_IN/(1 + σ) + T_CL2, T_R = σ·T_IN/(1 + σ) − T_CL2
name: onroad_tc
description: "Planetary centre differential (40:60) with front disconnect (CL1) and lock (CL2)"
source: "thesis §2.8 Figs. 2-15/2-16, Table 2-2, eq. 2-28/2-29; σ = 1.5 and clutches chosen"
shafts:
  input: {inertia: 0.02}     # chosen: carrier with input shaft
  sun: {inertia: 0.005}      # chosen
  rear: {inertia: 0.02}      # chosen: ring gear with rear output
  front: {inertia: 0.01}     # chosen
elements:
  centre_planetary: {type: planetary, sun: sun, ring: rear, carrier: input, teeth: [36, 54],
                     efficiency: 0.98}
  CL1: &pack
    type: clutch
    a: sun
    b: front
    outer_radius: 80 mm      # chosen
    inner_radius: 60 mm
    surfaces: 10
    piston_area: 50 cm^2
    mu_kinetic: 0.12
    mu_static: 0.14
    threshold_pressure: 0.5 bar
    viscous_drag: 0.005
    pressure: {law: actuator, actuator: CL1}
  CL2:
    <<: *pack
    a: sun
    b: input
    pressure: {law: actuator, actuator: CL2}
axles:
  front: {input: front, ratio: 1.33}
  rear: {input: rear, ratio: 1.33}
actuators:
  CL1: {kind: pressure, min: 0, max: 20 bar}
  CL2: {kind: pressure, min: 0, max: 20 bar}
modes:
  RWD: {CL1: off, CL2: on}
  AWD: {CL1: on, CL2: off}
  LOCKED: {CL1: on, CL2: on}
default_mode: AWD
ports: {input: input, front: front, rear: rear}
