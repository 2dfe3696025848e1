# Chain-drive transfer case, thesis §2.6 Table 2-1 (FWD / AWD modes), our reading of the table:
# the input is splined to the front output (ω_IN = ω_F); the multi-plate clutch CL drives the
# ring of a planetary whose sun is the input, and the carrier drives the rear output through
# the chain. CL open: T_R = 0, ω_R free. CL slipping: T_c = (1 + σ)/σ · T_CL reaches the rear
# (T_R = T_CL/σ + T_CL), T_F = T_IN − T_R; CL locked: the planetary turns as a block, ω_R = ω_F.
name: chain_tc
description: "Front-primary chain-drive transfer case: clutch-on-ring planetary to the rear (σ = 2)"
source: "thesis §2.6 Fig. 2-10/2-11, Table 2-1, eq. 2-23/2-24; σ and clutch geometry chosen"
shafts:
  input: {inertia: 0.01}     # chosen
  front: {inertia: 0.01}     # chosen
  ring: {inertia: 0.01}      # chosen
  carrier: {inertia: 0.02}   # chosen
  rear: {inertia: 0.02}      # chosen
elements:
  input_spline: {type: joint, a: input, b: front}
  planetary: {type: planetary, sun: input, ring: ring, carrier: carrier, teeth: [30, 60],
              efficiency: 0.98}                       # σ = 2, chosen
  chain: {type: chain, a: carrier, b: rear, teeth: [38, 38], efficiency: 0.98}  # chosen 1:1
  CL:
    type: clutch
    a: input
    b: ring
    outer_radius: 80 mm      # chosen
    inner_radius: 60 mm
    surfaces: 10
    piston_area: 50 cm^2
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
  FWD: {CL: off}
  AWD: {CL: on}
default_mode: FWD
ports: {input: input, front: front, rear: rear}
