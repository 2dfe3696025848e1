# OPDI: ideal open centre differential (thesis §3.2.1, Table 4.1.1).
name: open_ideal
description: "Ideal open bevel centre differential, 50:50, no meshing losses (OPDI)"
source: 'thesis §3.2.1 "Ideal open center differential", Table 4.1.1'
shafts:
  input: {inertia: 0.01}     # chosen: gearbox output / driveshaft stub
  carrier: {inertia: 0.05}   # chosen: differential case with crown wheel
  front: {inertia: 0.01}     # chosen: front propeller shaft
  rear: {inertia: 0.02}      # chosen: rear propeller shaft (longer)
elements:
  centre_pinion: {type: gear, mesh: bevel, a: input, b: carrier, ratio: 1.33, efficiency: 1.0}
  centre_diff: {type: differential, carrier: carrier, a: front, b: rear, efficiency: 1.0}
axles:
  front: {input: front, ratio: 1.33}
  rear: {input: rear, ratio: 1.33}
ports: {input: input, front: front, rear: rear}
actuators: {}   # passive: nothing for an ECU to command
modes: {}
