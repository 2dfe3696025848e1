"""Input conditioning and plausibility checks in front of every strategy (pure; SI units).

Each sensor frame passes through :meth:`InputConditioner.condition`, which returns the frame
the strategy may use and the faults found, each ``code → (severity, description)`` with
severity 1 (WARN: degraded, a substitute value is used) or 2 (ERROR: the safety monitor ramps
the commands to the safe state).

Scalar inputs (accelerations, yaw rate, pedals, steering, engine speed and torque): a
non-finite value or one outside its physical range (``SCALAR_RANGES``) is rejected and the last
valid value held — E109, WARN; held longer than ``hold_max`` it is stale — E110, ERROR, as it
is at once when there has been no valid value yet (nothing to hold).

Wheel speeds ω_i (rad/s). Wheel i is implausible when

* ω_i is non-finite or |ω_i| > ``wheel_speed_max``;
* it jumps: |ω_i − ω_i,prev| / h > ``wheel_accel_max``, h the time since the previous frame.
  The bound is the largest angular acceleration the wheel can have, (drive + brake torque) /
  wheel inertia, with margin: the plant's scenarios reach 810 rad/s² (tight turn spin-up), the
  default is 5000 rad/s²;
* it drops out: not braking, v_g > ``dropout_speed`` and ω_i·r < ``dropout_ratio``·v_g, v_g
  the slowest of the other three wheels' ground speeds (the ECU has no true speed). A wheel
  on a driven, unbraked car cannot run much slower than the ground, and the others all run
  at least at it (a spinning wheel runs faster, so a spread check against the fastest wheel
  would flag real wheel spin on an open differential; the plant reaches 112 m/s of spread on
  split-μ launch, and both front wheels spin together on ice).

One implausible wheel is replaced by its axle partner (E107, WARN: degraded); two or more leave
no trustworthy slip signal (E108, ERROR) and each is replaced by its last *plausible* reading
(never by an implausible one, however finite). ω_i,prev is that last plausible reading and h the
time since it, measured between the frames' own stamps (those of the wheel-speed message): a
reading that returns after the topic was stale, or after a spike, is judged against the time it
was away, so an implausible reading never becomes the reference the next one is judged by, and
a real step is accepted once the time since the last plausible reading allows it (flagged, not
latched). Limitation: a sensor that fails to a constant value while braking is flagged at the
jump only (braking disables the drop-out check).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from operator import attrgetter

from .frame import WHEELS, SensorFrame

WARN, ERROR = 1, 2

SCALAR_RANGES: dict[str, tuple[float, float]] = {
    "yaw_rate": (-10.0, 10.0),  # rad/s
    "ax": (-50.0, 50.0),  # m/s²
    "ay": (-50.0, 50.0),
    "throttle": (0.0, 1.0),
    "brake": (0.0, 1.0),
    "steering": (-1.0, 1.0),  # rad
    "engine_speed": (-100.0, 1500.0),  # rad/s
    "engine_torque": (-2e3, 5e3),  # N·m
    "engine_request": (-2e3, 5e3),
}
PARTNER = (1, 0, 3, 2)  # the other wheel on the same axle
# the scalar inputs of a frame in one call, and their ranges in the same order
_SCALARS = attrgetter(*SCALAR_RANGES)
_BOUNDS = tuple(SCALAR_RANGES.values())


def _others(speeds: tuple[float, ...]) -> list[float]:
    """For each wheel, the slowest of the other three wheels' speeds: on an unbraked car no
    wheel runs much slower than the ground, so it bounds the ground speed (spinning wheels
    run faster). One sort per frame: the slowest wheel's is the second slowest."""
    order = sorted(range(len(speeds)), key=speeds.__getitem__)
    slowest = order[0]
    others = [speeds[slowest]] * len(speeds)
    others[slowest] = speeds[order[1]]
    return others


def _in_range(value: float, lo: float, hi: float) -> bool:
    """Finite and within [lo, hi] (NaN and ±inf fail)."""
    return math.isfinite(value) and lo <= value <= hi


def _all_in_range(frame: SensorFrame) -> bool:
    """Every scalar input finite and within its range (plain loops: this runs
    for every frame)."""
    for value, (lo, hi) in zip(_SCALARS(frame), _BOUNDS, strict=True):  # noqa: SIM110
        # _in_range, inline: every bound is finite, so the comparison alone also fails
        # NaN and ±inf (tests/test_ecu_plausibility.py holds the bounds finite)
        if not lo <= value <= hi:
            return False
    return True


@dataclass(frozen=True)
class PlausibilityLimits:
    wheel_radius: float = 0.3  # m
    wheel_speed_max: float = 600.0  # rad/s
    wheel_accel_max: float = 5000.0  # rad/s²
    dropout_speed: float = 5.0  # m/s
    dropout_ratio: float = 0.5  # -
    hold_max: float = 0.05  # s of sim time


Faults = dict[str, tuple[int, str]]


def guard_faults(*guards: object) -> Faults:
    """The WARN faults a strategy's own guards (its estimator, its thermal model: each with a
    ``fault`` of (code, description) or None) found in their last update."""
    found: Faults = {}
    for guard in guards:
        fault: tuple[str, str] | None = getattr(guard, "fault", None)
        if fault is not None:
            found[fault[0]] = (WARN, fault[1])
    return found


@dataclass
class InputConditioner:
    limits: PlausibilityLimits = field(default_factory=PlausibilityLimits)
    _held: dict[str, float] = field(default_factory=dict)  # field → last valid value
    _invalid_since: dict[str, float] = field(default_factory=dict)
    # each wheel's last plausible reading (NaN: none yet) and the stamp it was read at
    _wheels: list[float] = field(default_factory=lambda: [math.nan] * len(WHEELS))
    _wheel_stamps: list[float] = field(default_factory=lambda: [math.nan] * len(WHEELS))
    _held_frame: SensorFrame | None = None  # the last frame with every value valid

    def reset(self) -> None:
        self._held_frame = None
        self._held.clear()
        self._invalid_since.clear()
        self._wheels = [math.nan] * len(WHEELS)
        self._wheel_stamps = [math.nan] * len(WHEELS)

    def condition(self, frame: SensorFrame) -> tuple[SensorFrame, Faults]:
        faults: Faults = {}
        if not self._invalid_since and _all_in_range(frame):
            # the common case: every scalar valid, nothing held; the frame itself is the
            # last valid value of each (read back by _materialise when one goes bad)
            self._held_frame = frame
            clean = frame
        else:
            self._materialise()
            changes: dict[str, object] = {}
            for name, (lo, hi) in SCALAR_RANGES.items():
                changes[name] = self._checked(name, getattr(frame, name), lo, hi, frame.stamp,
                                              faults)
            clean = frame.replace(**changes)
        wheels, bad = self._wheel_speeds(clean)
        if len(bad) == 1:
            (i, why), = bad.items()
            faults["E107"] = (WARN, f"implausible {WHEELS[i]} speed ({why}): "
                                    f"using {WHEELS[PARTNER[i]]}")
        elif bad:
            faults["E108"] = (ERROR, "implausible wheel speeds: " + ", ".join(
                f"{WHEELS[i]} ({why})" for i, why in bad.items()))
        if not bad:
            return clean, faults
        return clean.replace(wheel_speed=wheels), faults

    def _materialise(self) -> None:
        """Copy the last all-valid frame's values into the per-value store."""
        held = self._held_frame
        if held is None:
            return
        for name in SCALAR_RANGES:
            self._held[name] = getattr(held, name)
        self._held_frame = None

    def _checked(self, key: str, value: float, lo: float, hi: float, stamp: float,
                 faults: Faults) -> float:
        if _in_range(value, lo, hi):
            self._held[key] = value
            self._invalid_since.pop(key, None)
            return value
        since = self._invalid_since.setdefault(key, stamp)
        if key not in self._held:  # no valid value yet: nothing to hold, never a made-up one
            faults["E110"] = (ERROR, f"invalid {key} = {value!r} and no valid value yet")
        elif stamp - since > self.limits.hold_max:
            faults["E110"] = (ERROR, f"invalid {key} for {stamp - since:.3f} s")
        else:
            faults.setdefault("E109", (WARN, f"invalid {key} = {value!r}, expected "
                                             f"[{lo:g}, {hi:g}]: holding the last valid value"))
        return self._held.get(key, min(max(0.0, lo), hi))

    def _wheel_speeds(self, f: SensorFrame) -> tuple[tuple[float, ...], dict[int, str]]:
        """The wheel speeds to use and the implausible ones {wheel index: why}; each plausible
        reading becomes its wheel's reference (module docstring)."""
        lim = self.limits
        bad: dict[int, str] = {}
        speeds, stamp = f.wheel_speed, f.stamp
        refs, stamps = self._wheels, self._wheel_stamps
        top, accel, radius = lim.wheel_speed_max, lim.wheel_accel_max, lim.wheel_radius
        dropout_speed, dropout_ratio = lim.dropout_speed, lim.dropout_ratio
        others = _others(speeds) if f.brake < 0.05 else None
        for i, w in enumerate(speeds):
            h = stamp - stamps[i]  # NaN before the first plausible reading
            if not math.isfinite(w) or abs(w) > top:
                bad[i] = f"{w!r} rad/s"
            elif h > 0.0 and abs(w - refs[i]) > accel * h:
                bad[i] = f"jump of {w - refs[i]:+.1f} rad/s in {h * 1e3:.0f} ms"
            elif others is not None and (ground := others[i] * radius
                                         ) > dropout_speed and (
                    w * radius < dropout_ratio * ground):
                bad[i] = f"{w * radius:.1f} m/s with the others at {ground:.1f} m/s"
            else:  # only a plausible reading becomes the reference (wheel i's alone: the
                # checks of the others read their own)
                refs[i], stamps[i] = w, stamp
        if not bad:  # the common case: the readings as they are
            return speeds, bad
        wheels = list(speeds)
        if len(bad) == 1:
            (i, _), = bad.items()
            wheels[i] = f.wheel_speed[PARTNER[i]]
        elif bad:  # no substitute to trust: the safe-state ramp follows (E108)
            for i in bad:  # the last plausible reading, 0 before there is one
                wheels[i] = self._wheels[i] if math.isfinite(self._wheels[i]) else 0.0
        return tuple(wheels), bad
