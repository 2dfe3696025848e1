# OPDR: real open centre differential (thesis §3.2.1 "Real 1": sun-sun 83 %, carrier-driveshaft 92 %).
name: open_real
description: "Real open bevel centre differential, sun-sun 83 %, carrier-driveshaft 92 % (OPDR)"
source: 'thesis §3.2.1 "Real open center differential", §3.3 rig "Real 1", Table 4.1.1'
shafts:
  input: {inertia: 0.01}     # chosen
  carrier: {inertia: 0.05}   # chosen
  front: {inertia: 0.01}     # chosen
  rear: {inertia: 0.02}      # chosen
elements:
  centre_pinion: {type: gear, mesh: bevel, a: input, b: carrier, ratio: 1.33, efficiency: 0.92}
  centre_diff: {type: differential, carrier: carrier, a: front, b: rear, efficiency: 0.83}
axles:
  front: {input: front, ratio: 1.33}
  rear: {input: rear, ratio: 1.33}
ports: {input: input, front: front, rear: rear}
actuators: {}   # passive: nothing for an ECU to command
modes: {}
