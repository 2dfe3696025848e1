"""The automatic gearbox: a six-speed Lepelletier gearset with clutch-to-clutch shifts and a
torque-converter lock-up clutch (its shift control, the TCU, is shift_control.py).

Gearset (the ZF 6HP26 arrangement; tooth counts as published for it: front planetary
sun 37 / ring 71, Ravigneaux small sun 31, large sun 38, ring 85). Shafts: input (the
turbine), the front carrier P1, the Ravigneaux small sun S1, large sun S2, carrier C and ring
R (the output). The front planetary's sun is fixed and its ring is the input, so it is a
reduction ω_in = (1 + z_s/z_r)·ω_P1 (elements.GearPair: the sun's reaction goes to the
housing). The Ravigneaux set is elements.Ravigneaux. Five shift elements (friction packs in
the same driveline engine as the rest of the car): clutches A (P1 → S1), B (P1 → S2),
E (input → C) and brakes C (S2) and D (C). Two are applied in each gear:

    gear   1    2    3    4    5    6    R
    apply  A+D  A+C  A+B  A+E  B+E  C+E  B+D

With σ1 = z_s/z_r of P1, σ2 = z_S2/z_R, σ3 = z_S1/z_R the ratios i = ω_in/ω_out are
    i1 = (1+σ1)/σ3,  i2 = (1+σ1)(σ2+σ3)/(σ3(1+σ2)),  i3 = 1+σ1,  i4 = 1/(1 − σ1σ3/(1+σ1)),
    i5 = 1/(1 + σ1σ2/(1+σ1)),  i6 = 1/(1+σ2),  iR = −(1+σ1)/σ2
i.e. 4.171, 2.340, 1.521, 1.143, 0.867, 0.691, −3.403 (:func:`gear_ratio` solves the rows
instead, and tests/test_gearbox.py checks both). Consecutive gears share one element, so every
shift releases one element (X, off-going) and applies one (Y, on-coming). An output stage
(``final_ratio``, efficiency η: the gearset's and the pump's losses) drives the layout's input.

Element torques: :func:`element_factors` gives, per gear, the torque each applied element
carries per N·m of input torque (a static solve of the same rows), which sizes each element's
full pressure p_full = margin·max_gear(k)·τ_in,max / (μ_k·n·r_eff·A) and the shift pressures.

The shift control (the TCU: gear choice and each shift's phases) is shift_control.py.

Units: SI (rad/s, N·m, Pa, s); speeds given in rpm in the vehicle file are converted there.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .driveline.elements import (
    Clutch,
    ClutchFriction,
    ConstantPressure,
    GearPair,
    Ravigneaux,
    Shaft,
)
from .driveline.units import RPM

ELEMENTS = ("A", "B", "C", "D", "E")
APPLY = {1: ("A", "D"), 2: ("A", "C"), 3: ("A", "B"), 4: ("A", "E"), 5: ("B", "E"),
         6: ("C", "E"), -1: ("B", "D")}
FORWARD = (1, 2, 3, 4, 5, 6)
# the gearset's shafts, in the order of the rows below
SHAFTS = ("input", "p1_carrier", "small_sun", "large_sun", "carrier", "ring")
CONNECTS = {"A": ("p1_carrier", "small_sun"), "B": ("p1_carrier", "large_sun"),
            "C": ("large_sun", None), "D": ("carrier", None), "E": ("input", "carrier")}


@dataclass(frozen=True)
class GearboxParams:
    """The automatic gearbox (defaults chosen for the 1000 kg / 150 kW thesis car)."""

    p1_sun: int = 37  # ZF 6HP26 tooth counts
    p1_ring: int = 71
    small_sun: int = 31
    large_sun: int = 38
    ring: int = 85
    # chosen: 6th at 209 km/h (the car's drag-limited top speed) turns the engine at
    # 4900 rpm, just past its power peak (4500 rpm), so 6th is the top-speed gear; 1st then
    # gives 15.7 engine : wheels, twice the dry-road adhesion limit at peak torque, so a launch
    # is traction-limited (TCS) and 1st reaches 47 km/h at 6200 rpm
    final_ratio: float = 2.83
    efficiency: float = 0.97  # chosen: gearset, bearings and pump of a 6-speed AT
    # chosen, of the size of an AT's wet packs; each element's full pressure follows from
    # its largest torque (module docstring)
    element: ClutchFriction = field(default_factory=lambda: ClutchFriction(
        outer_radius=0.09, inner_radius=0.07, surfaces=8, piston_area=0.008,
        mu_kinetic=0.12, mu_static=0.14))
    lockup: ClutchFriction = field(default_factory=lambda: ClutchFriction(
        outer_radius=0.13, inner_radius=0.10, surfaces=2, piston_area=0.02,
        mu_kinetic=0.12, mu_static=0.14))
    margin: float = 1.5  # capacity at full pressure over the largest torque carried
    inertias: tuple[float, ...] = (0.01, 0.008, 0.004, 0.006, 0.02, 0.02)  # kg·m², SHAFTS[1:]…
    up_speed: tuple[float, float] = (1800.0 * RPM, 6200.0 * RPM)  # at θ = 0, 1
    down_speed: tuple[float, float] = (1100.0 * RPM, 3000.0 * RPM)
    kickdown_throttle: float = 0.95
    kickdown_speed: float = 4300.0 * RPM
    torque_phase: float = 0.12  # s
    inertia_phase: float = 0.25  # s, the synchronisation time aimed at
    lock_ramp: float = 0.06  # s
    torque_cut: float = 0.3  # engine torque reduction during an upshift's inertia phase
    dwell: float = 0.4  # s between shifts
    lockup_speed: float = 8.0  # m/s
    lockup_ramp: float = 0.4  # s

    def sigmas(self) -> tuple[float, float, float]:
        """(σ1, σ2, σ3) of the module docstring."""
        return self.p1_sun / self.p1_ring, self.large_sun / self.ring, self.small_sun / self.ring


def _rows(p: GearboxParams, applied: tuple[str, ...]) -> np.ndarray:
    """The gearset's constraint rows (over SHAFTS) with ``applied`` elements locked."""
    index = {s: k for k, s in enumerate(SHAFTS)}

    def row(coefs: dict[str, float]) -> np.ndarray:
        v = np.zeros(len(SHAFTS))
        for s, c in coefs.items():
            v[index[s]] += c
        return v

    zr = p.ring
    rows = [row({"input": 1.0, "p1_carrier": -(1.0 + p.p1_sun / p.p1_ring)}),
            row({"large_sun": p.large_sun, "carrier": -p.large_sun - zr, "ring": zr}),
            row({"small_sun": p.small_sun, "carrier": -p.small_sun + zr, "ring": -zr})]
    for e in applied:
        a, b = CONNECTS[e]
        rows.append(row({a: 1.0} if b is None else {a: 1.0, b: -1.0}))
    return np.array(rows)


def gear_ratio(p: GearboxParams, gear: int) -> float:
    """i = ω_in/ω_out of ``gear`` (1…6, −1 reverse), from the kinematic rows' null space."""
    rows = _rows(p, APPLY[gear])
    speeds = np.linalg.svd(rows)[2][-1]
    return float(speeds[0] / speeds[-1])


def gear_speeds(p: GearboxParams, gear: int, ring_speed: float, source: str
                ) -> dict[str, float]:
    """The gearset's shaft speeds (rad/s) in ``gear`` with its ring (output) at
    ``ring_speed``, named as :func:`gearbox_parts` names them (the input is ``source``)."""
    speeds = np.linalg.svd(_rows(p, APPLY[gear]))[2][-1]
    speeds = speeds * (ring_speed / speeds[-1])
    return {(source if s == "input" else f"gearbox_{s}"): float(v)
            for s, v in zip(SHAFTS, speeds, strict=True)}


def element_factors(p: GearboxParams, gear: int) -> dict[str, float]:
    """|torque| each applied element carries per N·m of input torque in ``gear`` (static
    equilibrium Jᵀλ + τ_out·e_out = −e_in over the gearset's rows)."""
    rows = _rows(p, APPLY[gear])
    a = np.column_stack([rows.T, np.eye(len(SHAFTS))[-1]])
    b = -np.eye(len(SHAFTS))[0]
    x = np.linalg.solve(a, b)
    return {e: abs(float(x[3 + k])) for k, e in enumerate(APPLY[gear])}


def gearbox_parts(p: GearboxParams, source: str, output: str, output_ratio: float
                  ) -> tuple[list[Shaft], list[object]]:
    """The gearset's shafts (after ``source``, the input) and elements: the front reduction,
    the Ravigneaux set, the five shift elements (pressure set by the TCU) and the output stage
    (ring : ``output`` = ``output_ratio``, lossy)."""
    name = {s: (source if s == "input" else f"gearbox_{s}") for s in SHAFTS}
    shafts = [Shaft(name[s], j) for s, j in zip(SHAFTS[1:], p.inertias, strict=False)]
    elements: list[object] = [
        GearPair("gearbox_p1", name["input"], name["p1_carrier"],
                 1.0 + p.p1_sun / p.p1_ring),
        Ravigneaux("gearbox_ravigneaux", name["small_sun"], name["large_sun"], name["ring"],
                   name["carrier"], p.small_sun, p.large_sun, p.ring)]
    for e in ELEMENTS:
        a, b = CONNECTS[e]
        elements.append(Clutch(f"shift_{e}", name[a], None if b is None else name[b],
                               p.element, ConstantPressure(0.0)))
    elements.append(GearPair("gearbox_output", name["ring"], output, output_ratio, False,
                             p.efficiency))
    return shafts, elements
