"""Checking an ECU calibration against the driveline layout it is run on (the plant's layout
read here, the ECU's assumptions from its strategy: only the tools see both).

A hang-on calibration (awd_ecu/control/hang_on.py) describes its driveline as well as its
tuning: the pack it commands (``pack``: an element of a reference layout), which axle is driven
(``primary_front``), the coupling's torque gearing (``torque_ratio``) and its slip gearing
(``slip_ratio``). Each is derived here from the layout of the run, with every clutch open:

* the pack: the layout's clutch commanded by the ECU's actuator; the ECU's inverse clutch model
  uses μ_k·D·N·r_eff·A (N·m/Pa) and the kiss point only, so those two must agree (to
  :data:`PACK_TOLERANCE`); the other fields (μ_s, drag, the file and element names) are the
  plant's alone;
* the primary axle: the one whose carrier speed the input shaft fixes,
  e_axle − k·e_input ∈ rowspace(J_C) (J_C the layout's constraint rows);
* the slip and torque gearing: the clutch slip Δω = ω_a − ω_b written as
  Δω = c_p·ω_p + c_s·ω_s + (a combination of rows), with c_p = −c_s (the slip is proportional to
  the speed difference of the two axles). On the axle carriers |c_s| is ``slip_ratio`` (rad/s of
  slip per rad/s of ω̄_front − ω̄_rear, as the ECU estimates it); on the final drives' input
  shafts it is ``torque_ratio``: by virtual work (loss-free), a clutch torque T_CL gives
  T_s = |c_s|·T_CL at the secondary axle's input (haldex: 1; active_torque_bias: 5).

A ratio within :data:`RATIO_TOLERANCE` of the layout's passes; any other difference is a
:class:`~awd_ecu.control.calibration.CalibrationError` naming the calibration file, its field,
the value and what the layout has. A strategy that states no such assumptions (no
``driveline()``) is not checked.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from awd_ecu.control.calibration import CalibrationError
from awd_ecu.control.clutch_pack import ClutchPack
from awd_ecu.control.hang_on import CouplingAssumptions
from awd_plant.physics.driveline.elements import (
    Actuator,
    ActuatorPressure,
    Clutch,
    ClutchFriction,
    Layout,
)
from awd_plant.runner.build import (
    actuator_ranges,
    default_calibration,
    run_actuators,
    run_layout,
)
from awd_plant.runner.config import Scenario, VehicleConfig
from awd_plant.runner.plugins import load_ecu_class

# relative: the ECU and the plant read the same numbers through two unit parsers, which may
# differ in the last bits only
PACK_TOLERANCE = 1e-9
# relative (chosen): the calibrations write their ratios to three significant figures (1.33,
# 6.65), which rounds by at most 0.4 %; a larger difference is another gearing
RATIO_TOLERANCE = 5e-3
AXLES = ("front", "rear")
UNCALIBRATED = ("passive", "fixed")  # the command sources without a calibration file


class LayoutShapeError(ValueError):
    """A layout on which a hang-on coupling's assumptions mean nothing (its text says why)."""


@dataclass(frozen=True)
class CouplingFacts:
    """A hang-on coupling's driveline as the layout defines it (module docstring)."""

    clutch: Clutch
    primary_front: bool
    torque_ratio: float
    slip_ratio: float


class _Kinematics:
    """The layout's permanent constraint rows (clutches open), to test which speeds the others
    fix."""

    def __init__(self, layout: Layout) -> None:
        self.index = {s.name: i for i, s in enumerate(layout.shafts)}
        rows = []
        for element in layout.elements:
            for row in getattr(element, "rows", list)():
                if row.target is not None:  # a speed source: ω = v(t), not a gearing
                    continue
                v = np.zeros(len(self.index))
                for shaft, coef in (*row.port_a.items(), *row.port_b.items()):
                    if shaft in self.index:  # the ground turns at 0: no term
                        v[self.index[shaft]] += coef
                rows.append(v)
        self.rows = np.array(rows).reshape(len(rows), len(self.index))

    def unit(self, shaft: str) -> np.ndarray:
        v = np.zeros(len(self.index))
        v[self.index[shaft]] = 1.0
        return v

    def express(self, target: np.ndarray, basis: list[np.ndarray]) -> np.ndarray | None:
        """x with target = Σ x_i·basis_i + (a combination of rows), unique; None when there
        is none or it is not unique."""
        rows = self.rows.T
        full = np.column_stack([rows, *basis])
        scale = max(1.0, float(np.abs(full).max()))
        rank_rows = np.linalg.matrix_rank(rows, tol=1e-9 * scale) if rows.size else 0
        if np.linalg.matrix_rank(full, tol=1e-9 * scale) < rank_rows + len(basis):
            return None  # the basis speeds are tied to each other: no unique answer
        solution, *_ = np.linalg.lstsq(full, target, rcond=None)
        if np.linalg.norm(full @ solution - target) > 1e-9 * max(1.0, np.linalg.norm(target)):
            return None
        return np.asarray(solution[rows.shape[1]:])


def coupling_facts(layout: Layout, actuator: str) -> CouplingFacts:
    """The clutch ``actuator`` commands in ``layout``, the axle its input drives and the
    clutch's gearing (module docstring); LayoutShapeError when the layout has no such clutch
    or is no hang-on driveline."""
    clutches = [e for e in layout.elements if isinstance(e, Clutch)
                and isinstance(e.pressure, ActuatorPressure) and e.pressure.actuator == actuator]
    if len(clutches) != 1:
        raise LayoutShapeError(f"{'no' if not clutches else 'more than one'} clutch is "
                               f"commanded by actuator '{actuator}'")
    clutch = clutches[0]
    if clutch.b is None:
        raise LayoutShapeError(f"its clutch '{clutch.name}' is a brake, not a coupling")
    k = _Kinematics(layout)
    finals = {e.name.removesuffix("_final_drive"): e.a for e in layout.elements
              if e.name in ("front_final_drive", "rear_final_drive")
              and hasattr(e, "a")}
    source = layout.ports.get("input")
    if source not in k.index or set(finals) != set(AXLES):
        raise LayoutShapeError("it has no input port and two driven axles: a hang-on "
                               "coupling feeds one axle from the other")
    carriers = [k.unit(f"{axle}_axle") for axle in AXLES]
    driven = [k.express(c, [k.unit(source)]) is not None for c in carriers]
    if driven.count(True) != 1:
        raise LayoutShapeError(f"it drives {'both axles' if all(driven) else 'neither axle'} "
                               f"from its input shaft '{source}' with the clutches open: no "
                               f"hang-on coupling")
    primary_front = driven[0]
    slip = k.unit(clutch.a) - k.unit(clutch.b)
    ratios = []
    for basis, where in ((carriers, "the axles"),
                         ([k.unit(finals[axle]) for axle in AXLES], "the final drives")):
        x = k.express(slip, basis)
        if x is None or not math.isclose(x[0], -x[1], rel_tol=1e-9, abs_tol=1e-12):
            raise LayoutShapeError(f"its clutch '{clutch.name}' does not slip in proportion "
                                   f"to the speed difference of {where}")
        ratios.append(abs(float(x[1])))  # |c_s| = |c_p|: either axle's
    return CouplingFacts(clutch, primary_front, torque_ratio=ratios[1], slip_ratio=ratios[0])


def _pack_text(mu: float, surfaces: float, radius: float, area: float, kiss: float) -> str:
    return (f"μ_k·N·r_eff·A = {mu * surfaces * radius * area:.4g} N·m/Pa (μ_k·D {mu:g}, "
            f"{surfaces:g} surfaces, r_eff {radius * 1e3:.4g} mm, A {area * 1e4:.4g} cm²), kiss "
            f"point {kiss / 1e3:g} kPa")


def _model_text(pack: ClutchPack) -> str:
    return _pack_text(pack.mu_kinetic, pack.surfaces, pack.effective_radius, pack.piston_area,
                      pack.kiss_pressure)


def _layout_text(f: ClutchFriction) -> str:
    return _pack_text(f.mu_kinetic * f.derating, f.surfaces, f.effective_radius,
                      f.piston_area, f.threshold_pressure)


def _axle(front: bool) -> str:
    return ("1 (front-driven, the coupling feeds the rear)" if front else
            "0 (rear-driven, the coupling feeds the front)")


def check_coupling(assumed: CouplingAssumptions, calibration: str, layout: Layout) -> None:
    """Refuse ``calibration`` (the file the assumptions were read from) unless what it assumes
    of the driveline is what ``layout`` has (module docstring)."""
    where = f"the layout '{layout.name}' ({layout.file})"
    try:
        facts = coupling_facts(layout, assumed.actuator)
    except LayoutShapeError as exc:
        raise CalibrationError(calibration, "pack", f"{assumed.pack.source} is a hang-on "
                               f"coupling's pack, but on {where}: {exc}") from None
    pack, friction = assumed.pack, facts.clutch.friction
    kinetic, _ = friction.capacity_per_pascal()
    if not (math.isclose(pack.torque_per_pascal, kinetic, rel_tol=PACK_TOLERANCE)
            and math.isclose(pack.kiss_pressure, friction.threshold_pressure,
                             rel_tol=PACK_TOLERANCE, abs_tol=1e-9)):
        raise CalibrationError(calibration, "pack", f"{pack.source}: {_model_text(pack)}; "
                               f"{where} runs clutch '{facts.clutch.name}' (actuator "
                               f"'{assumed.actuator}'): {_layout_text(friction)}: the ECU's "
                               f"inverse clutch model would command another pack's pressures "
                               f"(give a calibration whose pack is {{layout: "
                               f"{layout.file}, element: {facts.clutch.name}}})")
    if assumed.primary_front != facts.primary_front:
        raise CalibrationError(calibration, "primary_front", f"{_axle(assumed.primary_front)}; "
                               f"{where} drives the {AXLES[not facts.primary_front]} axle from "
                               f"its input, clutch '{facts.clutch.name}' feeds the "
                               f"{AXLES[facts.primary_front]}: expected "
                               f"{_axle(facts.primary_front)}")
    for name, value, fact, meaning in (
            ("torque_ratio", assumed.torque_ratio, facts.torque_ratio,
             "N·m at the secondary final drive's input per N·m of clutch torque: the coupling "
             "would transmit {:.3g} × the torque the ECU commands"),
            ("slip_ratio", assumed.slip_ratio, facts.slip_ratio,
             "rad/s of clutch slip per rad/s of axle speed difference: the thermal model would "
             "see {:.3g} × the pack's slip power")):
        if not math.isclose(value, fact, rel_tol=RATIO_TOLERANCE):
            shown = fact / value if name == "torque_ratio" else value / fact
            raise CalibrationError(calibration, name, f"{value:g} {meaning.format(shown)}"
                                   f"; {where} gives {fact:.4g} through clutch "
                                   f"'{facts.clutch.name}' (expected within "
                                   f"{RATIO_TOLERANCE:.1%})")


def check_calibration(core: Any, calibration: str | None, layout: Layout) -> None:
    """Refuse the calibration of the ECU ``core`` (an ``awd.ecu`` core, built for the run's
    actuators from the file ``calibration``) unless it fits ``layout``; a strategy that states
    no driveline assumptions passes."""
    driveline = getattr(getattr(core, "strategy", None), "driveline", None)
    if driveline is not None and calibration:
        check_coupling(driveline(), calibration, layout)


def check_run(ecu: str, calibration: str | None, layout: Layout,
              actuators: Mapping[str, Actuator]) -> None:
    """Build the ECU ``ecu`` as a run on ``layout`` does (for its ``actuators``: the layout's
    and the wheel brakes), so its own refusals come first, then refuse its ``calibration``
    unless it fits ``layout``."""
    core = load_ecu_class()(ecu, actuator_ranges(actuators.values()), {}, calibration)
    check_calibration(core, calibration, layout)


def check_files(ecu: str, scenario: Scenario, layout: str | None = None,
                vehicle: str | VehicleConfig | None = None,
                calibration: str | None = None) -> None:
    """:func:`check_run` for a run of ``scenario`` as the files give it (``layout``, else the
    scenario's, else the vehicle's; ``calibration``, else the strategy's default): what
    ``awd run`` and ``awd check`` refuse before a run. The command sources without a
    calibration (:data:`UNCALIBRATED`) pass."""
    if ecu in UNCALIBRATED:
        return
    check_run(ecu, calibration or default_calibration(ecu), run_layout(scenario, layout, vehicle),
              run_actuators(scenario, layout, vehicle))
