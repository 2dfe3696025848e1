# Road surfaces: Magic Formula coefficients μ(κ) = D·sin(C·arctan(Bκ − E·(Bκ − arctan Bκ)))
# (thesis §4.1.2, Table "B C D E"; DESIGN.md §4: the thesis's eq. 4-1 drops the C, and its table's
# column labels are shifted: the four numbers per surface are B, C, D, E). The same law in the
# slip angle α (rad) gives the lateral force.
dry:
  description: "Dry asphalt, the thesis's set: μ peaks at 0.97 only at full slip"
  longitudinal: {B: 10, C: 1.3, D: 1.0, E: 0.97}
dry_common:
  description: "Dry asphalt, the common preset: μ ≈ 1.0 near 18 % slip"
  longitudinal: {B: 10, C: 1.9, D: 1.0, E: 0.97}
wet:
  description: "Wet asphalt (thesis)"
  longitudinal: {B: 12, C: 2.3, D: 0.82, E: 1.0}
snow:
  description: "Snow (thesis)"
  longitudinal: {B: 5, C: 2.0, D: 0.3, E: 1.0}
ice:
  description: "Ice (thesis)"
  longitudinal: {B: 4, C: 2.0, D: 0.1, E: 1.0}
