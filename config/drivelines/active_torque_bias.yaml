# Transfer case for an active torque bias system (thesis §2.7, Figs. 2-12…2-14, eq. 2-25):
# input shaft 32 splined to the primary (rear) output 34; clutch 50 drives the sun 78; the end
# plate 86 drives the ring 84; the carrier 90 is the secondary (front) output 36.
# u = z_ring / z_sun = 4  ⇒  T_m = 4·T_CL, T_F = T_CL + T_m = 5·T_CL; T_R = T_IN − T_F.
# Clutch slip ω_IN − ω_sun = 5·(ω_R − ω_F): torque flows to the front when the rear runs faster.
name: active_torque_bias
description: "Rear-primary active torque bias: clutch + planetary (u = 4), T_F = 5·T_CL"
source: "thesis §2.7, eq. 2-25 to 2-27 and its mode table; clutch geometry chosen"
shafts:
  input: {inertia: 0.01}     # chosen
  rear: {inertia: 0.02}      # chosen
  sun: {inertia: 0.005}      # chosen
  front: {inertia: 0.01}     # chosen
elements:
  splines: {type: joint, a: input, b: rear}
  planetary: {type: planetary, sun: sun, ring: input, carrier: front, teeth: [20, 80]}
  CL:
    type: clutch
    a: input
    b: sun
    outer_radius: 70 mm      # chosen
    inner_radius: 50 mm
    surfaces: 8
    piston_area: 30 cm^2
    mu_kinetic: 0.12
    mu_static: 0.14
    threshold_pressure: 0.5 bar
    viscous_drag: 0.005
    pressure: {law: actuator, actuator: CL}
axles:
  front: {input: front, ratio: 1.33}
  rear: {input: rear, ratio: 1.33}
actuators:
  CL: {kind: pressure, min: 0, max: 20 bar}
modes:
  RWD: {CL: off}
  AWD: {CL: on}
default_mode: RWD
ports: {input: input, front: front, rear: rear}
