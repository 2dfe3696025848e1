# Torsen type-1 centre differential: two sun-planet worm gears whose worms mesh through spur
# element gears (thesis §1.1.2, §3.2.3, Fig. 3-14).
# The rig's single "worm efficiency" is the efficiency of the whole sun-to-sun worm path; it is
# given here as the inverse (sun drives worm) efficiency with the direct one at 1.0, so the path
# efficiency is inverse × direct = the thesis value (README, "Torsen").
name: torsen_3
description: "Torsen centre differential, worm path efficiency 30 % (TCD3)"
source: "thesis §3.3 rig TCD3: worm 30 %, ratio 3.46, input gear 2 at 95 %"
shafts:
  input: {inertia: 0.01}        # chosen
  carrier: {inertia: 0.05}      # chosen
  front: {inertia: 0.01}        # chosen
  rear: {inertia: 0.02}         # chosen
  worm_front: {inertia: 0.0005} # chosen: one worm planet (equivalent of the set)
  worm_rear: {inertia: 0.0005}  # chosen
elements:
  input_gear: {type: gear, mesh: bevel, a: input, b: carrier, ratio: 2.0, efficiency: 0.95}
  # ω_worm = 3.46 (ω_sun − ω_carrier) (eq. 3-9); direct = worm drives the sun gear.
  worm_mesh_front: {type: worm_gear, worm: worm_front, gear: front, carrier: carrier,
                    ratio: 3.46, efficiency_direct: 1.0, efficiency_inverse: 0.3}
  worm_mesh_rear: {type: worm_gear, worm: worm_rear, gear: rear, carrier: carrier,
                   ratio: 3.46, efficiency_direct: 1.0, efficiency_inverse: 0.3}
  # The element gears couple the worms with ratio −1 (η_front = η_rear = 100 % in the rig).
  element_gears: {type: gear, mesh: external, a: worm_front, b: worm_rear, ratio: 1.0}
axles:
  front: {input: front, ratio: 1.33}
  rear: {input: rear, ratio: 1.33}
ports: {input: input, front: front, rear: rear}
actuators: {}   # passive: nothing for an ECU to command
modes: {}
