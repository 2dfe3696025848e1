# Torsen type-1 centre differential: two sun-planet worm gears whose worms mesh through spur
# element gears (thesis §1.1.2, §3.2.3, Fig. 3-14).
name: torsen
description: "Torsen centre differential of the vehicle run: worm 3.46, direct 0.84, inverse 0.5 (TCD)"
source: "thesis Table 4.1.1 TCD column: pinion/crown 1.33 at 100 %, worm 3.46, η_WG 0.84, η_GW 0.5"
shafts:
  input: {inertia: 0.01}        # chosen
  carrier: {inertia: 0.05}      # chosen
  front: {inertia: 0.01}        # chosen
  rear: {inertia: 0.02}         # chosen
  worm_front: {inertia: 0.0005} # chosen: one worm planet (equivalent of the set)
  worm_rear: {inertia: 0.0005}  # chosen
elements:
  input_gear: {type: gear, mesh: bevel, a: input, b: carrier, ratio: 1.33, efficiency: 1.0}
  # ω_worm = 3.46 (ω_sun − ω_carrier) (eq. 3-9); direct = worm drives the sun gear.
  worm_mesh_front: {type: worm_gear, worm: worm_front, gear: front, carrier: carrier,
                    ratio: 3.46, efficiency_direct: 0.84, efficiency_inverse: 0.5}
  worm_mesh_rear: {type: worm_gear, worm: worm_rear, gear: rear, carrier: carrier,
                   ratio: 3.46, efficiency_direct: 0.84, efficiency_inverse: 0.5}
  # The element gears couple the worms with ratio −1 (η_front = η_rear = 100 % in the rig).
  element_gears: {type: gear, mesh: external, a: worm_front, b: worm_rear, ratio: 1.0}
axles:
  front: {input: front, ratio: 1.33}
  rear: {input: rear, ratio: 1.33}
ports: {input: input, front: front, rear: rear}
actuators: {}   # passive: nothing for an ECU to command
modes: {}
