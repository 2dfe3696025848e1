# LSD3: ZF torque-sensing clutch limited-slip centre differential (thesis §2.1.1, §3.2.2, §3.3).
name: lsd_zf_3
description: "ZF clutch LSD centre differential, preload 500 Pa + 60 Pa per N*m of input torque (LSD3)"
source: "thesis §3.2.2 (Figs. 3-7...3-11) and §3.3 rig, pressure per unit torque 60 Pa/Nm"
shafts:
  input: {inertia: 0.01}     # chosen
  carrier: {inertia: 0.05}   # chosen
  front: {inertia: 0.01}     # chosen
  rear: {inertia: 0.02}      # chosen
elements:
  # Input pinion/crown: teeth ratio 1.33 at 85 % (Fig. 3-9).
  centre_pinion: {type: gear, mesh: bevel, a: input, b: carrier, ratio: 1.33, efficiency: 0.85}
  # Sun-planet bevel ordinary efficiency 0.92 (Fig. 3-11), applied once on the sun-sun path:
  # that is what the thesis's measured splits imply (README, "LSD splits").
  centre_diff: {type: differential, carrier: carrier, a: front, b: rear, efficiency: 0.92}
  clutch_front: &pack
    type: clutch
    a: front
    b: carrier
    outer_diameter: 300 mm
    inner_diameter: 100 mm
    surfaces: 6
    piston_area: 0.04
    mu_kinetic: 0.2
    mu_static: 0.25
    threshold_pressure: 100
    viscous_drag: 0.0032       # N*m/(rad/s), Fig. 3-10
    pressure:
      law: torque_sensing      # P = preload + gain * |input torque| (Fig. 3-8)
      preload: 500
      gain: 60
      element: centre_pinion
      shaft: input
      lag: 0.005               # chosen: the Lag block's time constant is not given
  clutch_rear:
    <<: *pack
    a: rear
axles:
  front: {input: front, ratio: 1.33}
  rear: {input: rear, ratio: 1.33}
ports: {input: input, front: front, rear: rear}
actuators: {}   # passive: nothing for an ECU to command
modes: {}
