# The thesis's measured rig figures (seed 001 §3.3 and Table 4.1.1) at T_in = 200 N·m,
# Δω = ω_F − ω_R = 20 rad/s, printed beside ours by `awd rig --thesis` (and `make run`).
# split: T_F share in percent; b: locking coefficient; tbr: torque bias ratio.
open_ideal: {split: 50.0, b: 0.0, tbr: 1.0}
open_real: {split: 45.0, b: 0.09, tbr: 1.2}
open_real2: {split: 42.0}
lsd_zf_1: {split: 38.5}
lsd_zf_2: {split: 28.0}
lsd_zf_3: {split: 19.0}      # the thesis prints 19:80
torsen_1: {split: 33.4}
torsen_2: {split: 28.7, b: 0.43, tbr: 2.5}
torsen_3: {split: 23.1}
torsen: {b: 0.43, tbr: 2.5}  # Table 4.1.1's TCD column
