"""ECU regression replay: a recorded run's sensor frames, in order, fed open loop to an ECU,
its commands compared with the recorded ones.

The ECU is the installed ``awd.ecu`` core (found by entry point, as the plant finds it) and it
answers each frame through the same message path as the ECU node (``answer_values``), so the
unchanged strategy and calibration reproduce a recording from any transport exactly: the
recorded commands are stamped with the frame they answer. For each actuator the result is the
largest and the RMS difference over the frames with a recorded command (actuator units: Pa or
N·m) and the number of frames compared. A damaged or unfinished bag is compared up to its last
good chunk (awd_tools.bags.reading), with its warning in :attr:`Regression.warning`. The
ECU's JointState inputs are read by joint name (awd_ecu.control.frame.JOINTS, the ECU's own
reader): a message with a joint missing, unknown or repeated, or an array of the wrong length,
is a :class:`BagError` naming the bag, the topic, the message's time and the joint.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from awd_ecu.control.frame import JOINTS
from awd_ecu.control.joints import JointStateError
from awd_plant.ros.contract import load_contract
from awd_plant.runner.build import (
    actuator_ranges,
    build_vehicle,
    default_calibration,
    ecu_actuators,
)
from awd_plant.runner.config import load_scenario
from awd_plant.runner.paths import config_dir, find_layout
from awd_plant.runner.plugins import load_ecu_class

from ..calibration_layout import check_calibration
from .info import info_of
from .reading import BagError, malformed, messages, one_line, survey


@dataclass(frozen=True)
class ActuatorDifference:
    actuator: str
    frames: int  # frames with a recorded command
    max_abs: float
    rms: float

    def as_dict(self) -> dict[str, object]:
        return {"actuator": self.actuator, "frames": self.frames, "max_abs": self.max_abs,
                "rms": self.rms}


@dataclass(frozen=True)
class Regression:
    bag: Path
    ecu: str
    calibration: str | None
    differences: list[ActuatorDifference]
    warning: str | None = None  # the bag's (reading.survey), when damaged or unfinished

    def within(self, tolerance: float) -> bool:
        return all(d.max_abs <= tolerance for d in self.differences)


def _actuators(meta: dict[str, str], layout: str) -> dict[str, tuple[str, float, float]]:
    """What the recorded ECU could command: the run's car rebuilt from the bag's scenario and
    vehicle (layout actuators and wheel brakes), or the layout's actuators alone when the
    scenario is not known here (a foreign bag)."""
    try:
        scenario = load_scenario(meta["scenario"])
    except (KeyError, ValueError, OSError):
        return actuator_ranges(find_layout(layout).actuators.values())
    return ecu_actuators(build_vehicle(scenario, layout, meta.get("vehicle") or None))


def regress(bag: str | Path, *, ecu: str | None = None, calibration: str | None = None,
            layout: str | None = None,
            progress: Callable[[int, int], None] | None = None) -> Regression:
    """Replay ``bag``'s sensor frames into ``ecu`` (default: the bag's own ECU, calibration
    and layout from its metadata) and compare the commands with the recorded ones."""
    from rosbags.typesys import Stores, get_typestore  # noqa: PLC0415

    found = survey(bag)
    info = info_of(found)
    meta = info.metadata
    ecu = ecu or meta.get("ecu")
    layout_name = layout or meta.get("layout")
    if not ecu or not layout_name:
        why = f" ({info.warning})" if info.warning else ""
        raise BagError(f"{one_line(bag)}: the bag does not say which ECU and layout recorded "
                       f"it{why}: give --ecu and --layout")
    moved = None
    if calibration is None and ecu == meta.get("ecu") and meta.get("calibration"):
        calibration, moved = recorded_calibration(found.path, meta["calibration"])
    if calibration is None:
        calibration = default_calibration(ecu)
    acts = _actuators(meta, layout_name)
    commands = None
    if ecu == "fixed" and meta.get("scenario"):
        commands = {k: v for k, v in load_scenario(meta["scenario"]).commands.items()
                    if k in acts}
    core = load_ecu_class()(ecu, acts, commands, calibration)
    # a calibration made for another driveline is a wrong input, not a regression
    check_calibration(core, calibration, find_layout(layout_name))
    contract = load_contract()
    sensors = {spec["name"]: key for key, spec in contract["topics"].items()
               if key not in ("clock", "diagnostics")}
    command_topics = {contract["commands"][kind]["name"].format(actuator=name): name
                      for name, (kind, _, _) in acts.items()}
    frames: dict[int, dict[str, Any]] = {}
    recorded: dict[str, dict[int, float]] = {name: {} for name in acts}
    typestore = get_typestore(Stores.ROS2_JAZZY)
    for schema, channel, message in messages(found, set(sensors) | set(command_topics)):
        try:
            msg = typestore.deserialize_cdr(message.data, schema.name)
            stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
            if channel.topic in sensors:
                key = sensors[channel.topic]
                if key in JOINTS:
                    JOINTS[key].read(msg)
                frames.setdefault(stamp, {})[key] = msg
            else:
                name = command_topics[channel.topic]
                recorded[name][stamp] = (msg.wrench.torque.z if hasattr(msg, "wrench")
                                         else msg.fluid_pressure)
        except JointStateError as exc:
            raise malformed(bag, channel.topic, message.log_time, exc) from None
        except Exception as exc:  # a foreign message fails in many ways
            raise BagError(f"{one_line(bag)}: {one_line(channel.topic)}: not the message this "
                           f"topic carries ({one_line(exc)[:80] or type(exc).__name__})"
                           ) from None
    sums = {name: [0, 0.0, 0.0] for name in acts}  # frames, max |Δ|, Σ Δ²
    stamps = sorted(frames)
    if not stamps:
        raise BagError(f"{one_line(bag)}: no sensor frames (expected the topics "
                       f"{', '.join(sorted(sensors))})")
    whole = max(len(f) for f in frames.values())
    while info.warning and len(frames[stamps[-1]]) < whole:  # a damaged bag's last frame
        stamps.pop()
    for k, stamp in enumerate(stamps):
        answer = core.answer_values(frames[stamp], stamp * 1e-9)
        for name, value in answer.items():
            if stamp in recorded[name]:
                diff = abs(value - recorded[name][stamp])
                s = sums[name]
                s[0] += 1
                s[1] = max(s[1], diff)
                s[2] += diff * diff
        if progress is not None and (k % 500 == 0 or k == len(stamps) - 1):
            progress(k + 1, len(stamps))
    # the actuators the recording commands (the wheel brakes only when the ECU braked)
    differences = [ActuatorDifference(name, int(n), mx, math.sqrt(sq / n) if n else 0.0)
                   for name, (n, mx, sq) in sums.items()
                   if recorded[name] or not name.startswith("brake_")]
    warning = "; ".join(w for w in (info.warning, moved) if w) or None
    return Regression(Path(bag), ecu, calibration, differences, warning)


def recorded_calibration(bag: Path, recorded: str) -> tuple[str, str | None]:
    """The calibration file a bag names, and a warning when it is not where it was recorded
    (a study folder copied elsewhere, a bag from another checkout): then the file of that name
    beside the bag's folder (a sweep keeps ``bags/<run>.calibration.yaml`` there), else the
    configuration's own ``ecu/<name>``; else the recorded path, for the ECU to refuse."""
    path = Path(recorded)
    if path.is_file():
        return recorded, None
    folder = bag if bag.is_dir() else bag.parent
    for candidate in (folder.parent / path.name, config_dir() / "ecu" / path.name):
        if candidate.is_file():
            return str(candidate), (f"the calibration it names, {recorded}, is not there: "
                                    f"using {candidate}")
    return recorded, None
