"""The automatic gearbox's shift control (the transmission control unit, TCU), compiled so the
vehicle's physics step runs it between its own steps (vehicle_kernel.physics_steps): a shift
costs no Python, and a control period is one compiled call whatever the gearbox does.

The TCU updates every physics step during a shift, every ``period`` (10 ms) otherwise. Its
inputs are what a TCU measures: throttle, the output and turbine speeds, the engine's torque
signal (through an open converter: the turbine torque it delivers), the car's speed and the
brake system's wheel-spin flag.

* schedule: with n_g = i_g·ω_out the input speed in gear g, upshift when n_g > n_up(θ) (linear
  in throttle θ between ``up_speed``), downshift when n_g < n_down(θ) and n_{g−1} < 0.95·n_up(θ)
  (hysteresis: no downshift into an upshift); kick-down (θ ≥ ``kickdown_throttle``) raises
  n_down to ``kickdown_speed``; one gear at a time, ``dwell`` between shifts; no upshift
  while the brake system reports a driven wheel spinning (its surface speed above
  1.2·v_x + 1 m/s), as production TCUs inhibit them on the ESC's wheel-slip signal.
* upshift and coasting downshift: torque phase (``torque_phase`` s: X ramps from its holding
  pressure to 0 while Y rises to p_sync; the output torque falls to the new gear's level: the
  shift's torque hole), then inertia phase (Y held at p_sync, slipping, pulls the input to its
  new synchronous speed; engine torque cut by ``torque_cut`` on upshifts; not synchronous
  after T_i, Y's pressure rises on to p_full over another T_i), then Y ramps to p_full
  (``lock_ramp`` s). p_sync gives Y the capacity k_Y·(|τ_in|·(1 − cut) + J_in·Δω/T_i),
  with Δω the synchronous speed change, T_i = ``inertia_phase`` and J_in what Y synchronises:
  the turbine, and the engine once the lock-up holds it (the engine alone without a
  converter).
* power-on downshift: inertia phase first (X lowered to 0.6 of its holding pressure: it slips
  and the engine's torque speeds the input up), then, at synchronous speed, the torque phase
  (Y to p_full, X to 0).
* lock-up: applied (ramp ``lockup_ramp`` s) in gears ≥ 2 above ``lockup_speed`` of the car
  (m/s at the wheels' rolling radius), released below it less 2 m/s; it stays closed through
  shifts, so the shift elements synchronise the engine itself.
* selector: D, R or N engage at once (a garage shift); a drive range selected against the
  car's motion faster than ``SELECT_SPEED`` waits in neutral, and engages at the first update
  the car is that slow (a TCU's reverse interlock).

The TCU's parameters and state are two float arrays (``PAR_*`` and ``ST_*`` positions below)
so the compiled step reads and writes them; :class:`ShiftControl` is their Python face.
Gears are 1…6 and −1 (reverse); the element indices 0…4 are gearbox.ELEMENTS (A…E).
Units: SI (rad/s, N·m, Pa, s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .engine import converter_torques
from .gearbox import APPLY, ELEMENTS, FORWARD, GearboxParams, element_factors, gear_ratio

SELECT_SPEED = 1.0  # m/s: a drive range against the motion engages below it
SELECTORS = ("D", "R", "N")
PHASES = ("steady", "torque", "inertia", "lock", "release")
STEADY, TORQUE, INERTIA, LOCK, RELEASE = range(5)
GEARS = (*FORWARD, -1)  # the gears' slots in the ratio, factor and element tables

# parameters: on (1/0), the schedule, the phases' times, the lock-up, Pa per N·m of an
# element's kinetic capacity, the update period, the inertias, the converter (1/0), the
# network's shafts and packs, then the per-element and per-gear tables at the offsets below
(PAR_ON, PAR_UP0, PAR_UP1, PAR_DOWN0, PAR_DOWN1, PAR_KD_THROTTLE, PAR_KD_SPEED, PAR_DWELL,
 PAR_TORQUE_PHASE, PAR_INERTIA_PHASE, PAR_LOCK_RAMP, PAR_CUT, PAR_LOCKUP_SPEED,
 PAR_LOCKUP_RAMP, PAR_LOCKUP_FULL, PAR_PER_NM, PAR_PERIOD, PAR_J_ENGINE, PAR_J_TURBINE,
 PAR_CONVERTER, PAR_RING, PAR_INPUT, PAR_ENGINE, PAR_LOCKUP_PACK) = range(24)
PAR_PACKS = 24  # the five elements' packs in the network
PAR_FULL = PAR_PACKS + 5  # their full pressures, Pa
PAR_RATIO = PAR_FULL + 5  # i = ω_in/ω_out per gear slot
PAR_FACTORS = PAR_RATIO + 7  # 7 × 5: torque per N·m of input each element carries per gear
PAR_APPLIED = PAR_FACTORS + 35  # 7 × 2: the two elements applied per gear
PAR_SIZE = PAR_APPLIED + 14

# state: selector (index in SELECTORS), gear, target gear, phase (index in PHASES), time in
# the phase, time since the last shift ended, X's pressure at the torque phase's start, Y's
# in the inertia phase, the torque cut, the on-coming and off-going elements, the lock-up's
# pressure and state (1/0), the shifts begun, J_in, the time since the last update, the
# factor on the engine torque commanded, the selector waiting for the car to slow (−1: none),
# then the five elements' pressures
(ST_SELECTOR, ST_GEAR, ST_TARGET, ST_PHASE, ST_T, ST_SINCE, ST_HOLD, ST_SYNC, ST_CUT, ST_ON,
 ST_OFF, ST_LOCKUP, ST_LOCKUP_ON, ST_SHIFTS, ST_INERTIA, ST_ELAPSED, ST_FACTOR,
 ST_PENDING) = range(18)
ST_PRESSURE = 18
ST_SIZE = ST_PRESSURE + 5


@njit(cache=True, inline="always")
def _slot(gear: int) -> int:
    return gear - 1 if gear > 0 else 6


@njit(cache=True, inline="always")
def _ratio(par: np.ndarray, gear: int) -> float:
    return par[PAR_RATIO + _slot(gear)]


@njit(cache=True, inline="always")
def _applied(par: np.ndarray, gear: int, k: int) -> int:
    return int(par[PAR_APPLIED + 2 * _slot(gear) + k])


@njit(cache=True, inline="always")
def engage(par: np.ndarray, st: np.ndarray, gear: int) -> None:
    """Put ``gear`` in at once (0: neutral): its two elements at full pressure."""
    for e in range(5):
        st[ST_PRESSURE + e] = 0.0
    if gear != 0:
        for k in range(2):
            e = _applied(par, gear, k)
            st[ST_PRESSURE + e] = par[PAR_FULL + e]
        st[ST_GEAR] = st[ST_TARGET] = gear
    st[ST_PHASE], st[ST_T], st[ST_CUT], st[ST_SINCE] = STEADY, 0.0, 0.0, math.inf


@njit(cache=True, inline="always")
def initial_gear(par: np.ndarray, output_speed: float) -> int:
    """The gear a car coasting with gearbox output speed ``output_speed`` would be in: the
    highest whose input speed is above 1.3·n_down(0), else 1st."""
    floor = 1.3 * par[PAR_DOWN0]
    best = 1
    for g in range(1, 7):
        if _ratio(par, g) * output_speed >= floor:
            best = g
    return best


@njit(cache=True, inline="always")
def select(par: np.ndarray, st: np.ndarray, selector: int, drive_gear: int) -> None:
    """The selector (index in SELECTORS) at once: D in ``drive_gear``, R or N."""
    st[ST_SELECTOR] = selector
    engage(par, st, drive_gear if selector == 0 else (-1 if selector == 1 else 0))


@njit(cache=True, inline="always")
def _sync_pressure(par: np.ndarray, st: np.ndarray, out: float, torque: float, cut: float
                   ) -> float:
    gear, target, on = int(st[ST_GEAR]), int(st[ST_TARGET]), int(st[ST_ON])
    slip = abs(_ratio(par, gear) - _ratio(par, target)) * abs(out)
    need = par[PAR_FACTORS + 5 * _slot(target) + on] * (
        abs(torque) * (1.0 - cut) + st[ST_INERTIA] * slip / par[PAR_INERTIA_PHASE])
    return min(need * par[PAR_PER_NM], par[PAR_FULL + on])


@njit(cache=True, inline="always")
def _begin(par: np.ndarray, st: np.ndarray, target: int, torque: float, out: float) -> None:
    gear = int(st[ST_GEAR])
    upshift = target > gear
    st[ST_TARGET] = target
    off = on = 0
    for k in range(2):  # X: gear's element target does not apply; Y: the reverse
        x, y = _applied(par, gear, k), _applied(par, target, k)
        if x != _applied(par, target, 0) and x != _applied(par, target, 1):
            off = x
        if y != _applied(par, gear, 0) and y != _applied(par, gear, 1):
            on = y
    st[ST_OFF], st[ST_ON] = off, on
    st[ST_HOLD] = st[ST_PRESSURE + off]
    st[ST_SYNC] = _sync_pressure(par, st, out, torque, par[PAR_CUT] if upshift else 0.0)
    power_on_down = not upshift and torque > 20.0
    st[ST_PHASE], st[ST_T] = (RELEASE if power_on_down else TORQUE), 0.0
    st[ST_SHIFTS] += 1.0


@njit(cache=True, inline="always")
def _schedule(par: np.ndarray, st: np.ndarray, throttle: float, out: float, torque: float,
              spinning: bool) -> None:
    g = int(st[ST_GEAR])
    th = min(max(throttle, 0.0), 1.0)
    up = par[PAR_UP0] + th * (par[PAR_UP1] - par[PAR_UP0])
    down = par[PAR_DOWN0] + th * (par[PAR_DOWN1] - par[PAR_DOWN0])
    if th >= par[PAR_KD_THROTTLE]:
        down = max(down, par[PAR_KD_SPEED])
    speed = _ratio(par, g) * out
    if g < 6 and speed > up and not spinning:
        _begin(par, st, g + 1, torque, out)
    elif g > 1 and speed < down and _ratio(par, g - 1) * out < 0.95 * up:
        _begin(par, st, g - 1, torque, out)


@njit(cache=True, inline="always")
def _lock_phase(st: np.ndarray) -> None:
    st[ST_GEAR] = st[ST_TARGET]
    st[ST_PRESSURE + int(st[ST_OFF])] = 0.0
    st[ST_SYNC] = st[ST_PRESSURE + int(st[ST_ON])]
    st[ST_PHASE], st[ST_T] = LOCK, 0.0


@njit(cache=True, inline="always")
def _shift(par: np.ndarray, st: np.ndarray, out: float, speed: float, torque: float) -> None:
    on, off = int(st[ST_ON]), int(st[ST_OFF])
    gear, target, phase = int(st[ST_GEAR]), int(st[ST_TARGET]), int(st[ST_PHASE])
    synced = abs(speed - _ratio(par, target) * out) < 3.0
    upshift = target > gear
    full_on = par[PAR_FULL + on]
    if phase == TORQUE:
        s = min(st[ST_T] / par[PAR_TORQUE_PHASE], 1.0)
        st[ST_PRESSURE + off] = st[ST_HOLD] * (1.0 - s)
        st[ST_PRESSURE + on] = st[ST_SYNC] * s
        if s >= 1.0:
            if gear == target or synced:
                _lock_phase(st)
            else:
                st[ST_PHASE], st[ST_T] = INERTIA, 0.0
    elif phase == INERTIA:
        st[ST_CUT] = par[PAR_CUT] if upshift else 0.0
        # not synchronous by T_i (an open converter's turbine torque rises as the turbine
        # slows): Y's pressure rises on to p_full over another T_i
        t_i = par[PAR_INERTIA_PHASE]
        late = max(0.0, st[ST_T] - t_i) / t_i
        st[ST_PRESSURE + on] = min(st[ST_SYNC] + late * (full_on - st[ST_SYNC]), full_on)
        if synced or st[ST_T] > 1.5:
            _lock_phase(st)
    elif phase == RELEASE:
        factor = par[PAR_FACTORS + 5 * _slot(gear) + off]
        st[ST_PRESSURE + off] = 0.6 * min(st[ST_HOLD], factor * abs(torque) * par[PAR_PER_NM])
        if speed >= _ratio(par, target) * out - 3.0 or st[ST_T] > 1.5:
            st[ST_GEAR] = target
            st[ST_HOLD], st[ST_SYNC] = st[ST_PRESSURE + off], full_on
            st[ST_PHASE], st[ST_T] = TORQUE, 0.0
    elif phase == LOCK:
        s = min(st[ST_T] / par[PAR_LOCK_RAMP], 1.0)
        st[ST_PRESSURE + on] = st[ST_SYNC] + s * (full_on - st[ST_SYNC])
        st[ST_CUT] = (1.0 - s) * st[ST_CUT]
        if s >= 1.0:
            st[ST_PHASE], st[ST_CUT], st[ST_SINCE] = STEADY, 0.0, 0.0


@njit(cache=True, inline="always")
def _lockup(par: np.ndarray, st: np.ndarray, dt: float, car_speed: float) -> None:
    engaged = st[ST_SELECTOR] == 0 and st[ST_GEAR] >= 2
    if st[ST_LOCKUP_ON] > 0.5:
        on = engaged and car_speed > par[PAR_LOCKUP_SPEED] - 2.0
    else:
        on = engaged and car_speed > par[PAR_LOCKUP_SPEED]
    st[ST_LOCKUP_ON] = 1.0 if on else 0.0
    full = par[PAR_LOCKUP_FULL]
    if on:
        st[ST_LOCKUP] = min(st[ST_LOCKUP] + full * dt / par[PAR_LOCKUP_RAMP], full)
    else:
        st[ST_LOCKUP] = 0.0


@njit(cache=True, inline="always")
def update(par: np.ndarray, st: np.ndarray, dt: float, throttle: float, output_speed: float,
           input_speed: float, input_torque: float, car_speed: float, spinning: bool) -> None:
    """Advance the TCU by ``dt`` (s): the schedule when steady, the shift's phases, the
    lock-up; the commands are the state's pressures, lock-up pressure and torque factor
    (1 − the cut)."""
    st[ST_T] += dt
    if st[ST_PHASE] == STEADY:
        st[ST_SINCE] += dt
        if st[ST_SELECTOR] == 0 and st[ST_SINCE] >= par[PAR_DWELL]:
            _schedule(par, st, throttle, output_speed, input_torque, spinning)
    if st[ST_PHASE] != STEADY:
        _shift(par, st, output_speed, input_speed, input_torque)
    _lockup(par, st, dt, car_speed)
    st[ST_FACTOR] = 1.0 - st[ST_CUT]


@njit(cache=True, inline="always")
def apply(par: np.ndarray, st: np.ndarray, cl_par: np.ndarray, istate: np.ndarray) -> None:
    """The state's pressures onto the shift elements' and the lock-up's packs (``cl_par``
    column 1, the network's apply pressures), flagging a change for the capacities
    (``istate[0]``, as Network.set_pack_pressures does)."""
    for e in range(6):
        k = int(par[PAR_PACKS + e]) if e < 5 else int(par[PAR_LOCKUP_PACK])
        if k < 0:
            continue
        p = st[ST_PRESSURE + e] if e < 5 else st[ST_LOCKUP]
        if cl_par[k, 1] != p:
            cl_par[k, 1] = p
            istate[0] = 1


@njit(cache=True, inline="always")
def input_inertia(par: np.ndarray, st: np.ndarray) -> float:
    """J_in, kg·m²: what the on-coming element synchronises: the turbine, and the engine once
    the lock-up holds it (the engine alone without a converter)."""
    if par[PAR_CONVERTER] > 0.5:
        locked = st[ST_LOCKUP] >= par[PAR_LOCKUP_FULL]
        return par[PAR_J_TURBINE] + (par[PAR_J_ENGINE] if locked else 0.0)
    return par[PAR_J_ENGINE]


@njit(cache=True, inline="always")
def tick(par: np.ndarray, st: np.ndarray, throttle: float, omega: np.ndarray,
         engine_torque: float, tc: np.ndarray, fastest: float, vx: float, cl_par: np.ndarray,
         istate: np.ndarray) -> None:
    """The TCU's update on the vehicle after a physics step (``throttle`` the driver's, ω the
    network's speeds, ``engine_torque`` the engine's last, ``tc`` the converter's tables,
    ``fastest`` the fastest wheel's surface speed ω·r, m/s, NaN if one is NaN: the brake
    system's wheel-spin signal): a waiting selector engages first when the car is slow
    enough; then the update over the time since the last (ST_ELAPSED), its pressures onto the
    packs and its torque factor."""
    pending = int(st[ST_PENDING])
    if pending >= 0 and abs(vx) <= SELECT_SPEED:
        st[ST_PENDING] = -1.0
        select(par, st, pending, initial_gear(par, omega[int(par[PAR_RING])]))
        st[ST_FACTOR] = 1.0  # a garage shift ends any shift's torque intervention
        apply(par, st, cl_par, istate)
    pump, turbine = omega[int(par[PAR_ENGINE])], omega[int(par[PAR_INPUT])]
    torque = engine_torque
    if par[PAR_CONVERTER] > 0.5 and st[ST_LOCKUP] <= 0.0:
        torque = converter_torques(pump, turbine, tc)[1]
    st[ST_INERTIA] = input_inertia(par, st)
    spinning = fastest > 1.2 * abs(vx) + 1.0
    update(par, st, st[ST_ELAPSED], throttle, omega[int(par[PAR_RING])], turbine, torque, vx,
           spinning)
    st[ST_ELAPSED] = 0.0
    apply(par, st, cl_par, istate)


# the Python side's entry points (ShiftControl): compiled calls of the same laws, without
# numba's runtime like physics_steps (they allocate nothing)
@njit(cache=True, _nrt=False)
def _engage(par: np.ndarray, st: np.ndarray, gear: int) -> None:
    engage(par, st, gear)


@njit(cache=True, _nrt=False)
def _select(par: np.ndarray, st: np.ndarray, selector: int, drive_gear: int) -> None:
    select(par, st, selector, drive_gear)


@njit(cache=True, _nrt=False)
def _initial_gear(par: np.ndarray, output_speed: float) -> int:
    return initial_gear(par, output_speed)


@njit(cache=True, _nrt=False)
def _update(par: np.ndarray, st: np.ndarray, dt: float, throttle: float, output_speed: float,
            input_speed: float, input_torque: float, car_speed: float, spinning: bool) -> None:
    update(par, st, dt, throttle, output_speed, input_speed, input_torque, car_speed, spinning)


@dataclass
class ShiftCommand:
    """What the TCU commands after an update: the five elements' and the lock-up clutch's
    pressures (Pa) and the factor on the engine's torque (1 = no intervention)."""

    pressures: dict[str, float]
    lockup: float
    torque_factor: float


@dataclass(frozen=True)
class Wiring:
    """Where the TCU's signals and elements are in the vehicle's network: the gearbox ring
    (output) and input shafts, the engine's shaft, the five elements' packs (gearbox.ELEMENTS
    order) and the lock-up's (−1: no converter), and the inertias it synchronises."""

    ring: int
    input: int
    engine: int
    packs: tuple[int, ...]
    lockup_pack: int
    engine_inertia: float
    turbine_inertia: float
    period: float


class ShiftControl:
    """The TCU (module docstring) over its parameter and state arrays (``par``, ``state``:
    what the compiled step reads and writes)."""

    def __init__(self, p: GearboxParams, input_torque_max: float, engine_torque_max: float,
                 wiring: Wiring) -> None:
        self.p = p
        self.ratios = {g: gear_ratio(p, g) for g in APPLY}
        self.factors = {g: element_factors(p, g) for g in APPLY}
        per_nm = 1.0 / p.element.capacity_per_pascal()[0]  # Pa per N·m of kinetic capacity
        self.full = {e: p.margin * input_torque_max * per_nm
                     * max(f.get(e, 0.0) for f in self.factors.values()) for e in ELEMENTS}
        self.lockup_full = p.margin * engine_torque_max / p.lockup.capacity_per_pascal()[0]
        w = wiring
        par = np.zeros(PAR_SIZE)
        par[:PAR_PACKS] = [
            1.0, *p.up_speed, *p.down_speed, p.kickdown_throttle, p.kickdown_speed, p.dwell,
            p.torque_phase, p.inertia_phase, p.lock_ramp, p.torque_cut, p.lockup_speed,
            p.lockup_ramp, self.lockup_full, per_nm, w.period, w.engine_inertia,
            w.turbine_inertia, 1.0 if w.lockup_pack >= 0 else 0.0, w.ring, w.input, w.engine,
            w.lockup_pack]
        par[PAR_PACKS:PAR_FULL] = w.packs
        par[PAR_FULL:PAR_RATIO] = [self.full[e] for e in ELEMENTS]
        for s, g in enumerate(GEARS):
            par[PAR_RATIO + s] = self.ratios[g]
            par[PAR_FACTORS + 5 * s:PAR_FACTORS + 5 * s + 5] = [
                self.factors[g].get(e, 0.0) for e in ELEMENTS]
            par[PAR_APPLIED + 2 * s:PAR_APPLIED + 2 * s + 2] = [
                ELEMENTS.index(e) for e in APPLY[g]]
        self.par = par
        self.state = np.zeros(ST_SIZE)
        self.state[ST_SINCE], self.state[ST_FACTOR], self.state[ST_PENDING] = math.inf, 1.0, -1.0
        self.state[ST_INERTIA] = w.turbine_inertia if w.lockup_pack >= 0 else w.engine_inertia
        self.engage(1)

    # --- what the vehicle and its users read ----------------------------------------------

    @property
    def busy(self) -> bool:
        """A shift is in progress (the TCU updates every step)."""
        return self.state[ST_PHASE] != STEADY

    @property
    def phase(self) -> str:
        """"steady", "torque", "inertia", "lock" or "release"."""
        return PHASES[int(self.state[ST_PHASE])]

    @property
    def gear(self) -> int:
        """The gear engaged (the old one until a shift's inertia phase ends)."""
        return int(self.state[ST_GEAR])

    @property
    def selector(self) -> str:
        return SELECTORS[int(self.state[ST_SELECTOR])]

    @property
    def shifts(self) -> int:
        """Shifts begun since the start."""
        return int(self.state[ST_SHIFTS])

    @property
    def pressures(self) -> dict[str, float]:
        """The shift elements' commanded pressures, Pa."""
        return dict(zip(ELEMENTS, self.state[ST_PRESSURE:].tolist(), strict=True))

    @property
    def lockup(self) -> float:
        """The lock-up clutch's commanded pressure, Pa."""
        return float(self.state[ST_LOCKUP])

    @property
    def torque_factor(self) -> float:
        """The factor on the engine's torque commanded (1: no shift intervention)."""
        return float(self.state[ST_FACTOR])

    @property
    def pending(self) -> str | None:
        """A drive range selected against the motion, waiting for the car to slow."""
        k = int(self.state[ST_PENDING])
        return None if k < 0 else SELECTORS[k]

    @pending.setter
    def pending(self, selector: str | None) -> None:
        self.state[ST_PENDING] = -1.0 if selector is None else SELECTORS.index(selector)

    # --- what the vehicle does -------------------------------------------------------------

    def engage(self, gear: int | None) -> None:
        """Put ``gear`` in at once (None: neutral), e.g. at the start of a run."""
        if gear is not None and (isinstance(gear, bool) or gear not in APPLY):
            raise ValueError(f"gear: expected 1…6, −1 (reverse) or None, got {gear!r}")
        _engage(self.par, self.state, 0 if gear is None else int(gear))

    def initial_gear(self, output_speed: float) -> int:
        """The gear a car rolling with gearbox output speed ``output_speed`` would be in
        (coasting): the highest whose input speed is above 1.3·n_down(0)."""
        return _initial_gear(self.par, output_speed)

    def start_lockup(self, on: bool) -> None:
        """Set the lock-up clutch's state at once (the start of a run)."""
        self.state[ST_LOCKUP_ON] = 1.0 if on else 0.0
        self.state[ST_LOCKUP] = self.lockup_full if on else 0.0

    def select(self, selector: str, drive_gear: int = 1, pending: str | None = None) -> None:
        """The driver's selector: "D" (in ``drive_gear``), "R" or "N" (a garage shift: at
        once); ``pending``: the range to engage once the car is below SELECT_SPEED. It ends
        any shift's torque intervention."""
        for name in (selector, pending):
            if name is not None and name not in SELECTORS:
                raise ValueError(f"selector: expected D, R or N, got {name!r}")
        if isinstance(drive_gear, bool) or drive_gear not in FORWARD:
            raise ValueError(f"drive gear: expected 1…6, got {drive_gear!r}")
        _select(self.par, self.state, SELECTORS.index(selector), int(drive_gear))
        self.state[ST_PENDING] = -1.0 if pending is None else SELECTORS.index(pending)
        self.state[ST_FACTOR] = 1.0

    def update(self, dt: float, throttle: float, output_speed: float, input_speed: float,
               input_torque: float, car_speed: float, spinning: bool = False) -> ShiftCommand:
        """Advance the TCU by ``dt`` (s) on its measured inputs and return its commands (the
        compiled step calls the same law through :func:`tick`)."""
        _update(self.par, self.state, dt, throttle, output_speed, input_speed, input_torque,
                car_speed, spinning)
        return ShiftCommand(self.pressures, self.lockup, self.torque_factor)


def no_tcu() -> tuple[np.ndarray, np.ndarray]:
    """The (par, state) of a vehicle without the automatic: off, torque factor 1."""
    par, state = np.zeros(PAR_SIZE), np.zeros(ST_SIZE)
    state[ST_FACTOR], state[ST_PENDING] = 1.0, -1.0
    return par, state
