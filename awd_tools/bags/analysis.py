"""Bag analysis: a recorded run back to its time series and KPIs.

The bag is read by :mod:`.reading` (every chunk checked; a damaged or unfinished bag up to its
last good chunk, with the warning saying where it ends), its messages decoded with
``mcap-ros2-support`` from the schemas the file carries (so any rosbag2/MCAP with our topics
will do), the sensor topics aligned on the stamps of ``/vehicle/wheel_states``, and the KPIs
computed by the same numpy code as a live run (:func:`awd_plant.runner.series.kpi_summary`),
so a bag gives the KPIs its run printed, from any transport. A message that is not what its
topic should carry (a foreign bag) is a :class:`BagError`, never a traceback. The JointState
topics are read by joint name with the ECU's reader (awd_ecu.control.joints, ``JOINTS`` below):
their joints may come in any order; a message with a joint missing, unknown or repeated, or an
array of the wrong length, is a :class:`BagError` naming the bag, the topic, the message's time
and the joint.

CSV columns (SI units, REP-103; one row per frame): ``t`` s; ``vx``, ``vy`` m/s (body);
``x``, ``y`` m; ``roll``, ``pitch``, ``yaw`` rad (roll > 0 right side down, pitch > 0 nose
down); ``ax``, ``ay`` m/s²; ``yaw_rate`` rad/s; ``steering`` rad; ``throttle``, ``brake``
[0, 1]; ``omega_<wheel>`` rad/s; ``torque_<wheel>`` N·m (hub); ``slip_<wheel>`` (slip ratio);
``engine_speed`` rad/s, ``engine_torque`` N·m (brake torque); ``coupling_torque`` N·m (the
largest |T| of the clutches and brakes); per clutch, ``clutch_<name>_slip`` rad/s
(Δω = ω_a − ω_b) and ``clutch_<name>_torque`` N·m (transmitted a → b); one column per command
topic, ``cmd_<actuator>`` Pa or N·m (empty before the first command).

The run KPIs ``clutch_slip_energy_kJ`` and ``peak_pack_temperature_C`` come from the clutch and
pack columns through the same code as a live run's (series.py). Bag KPIs beyond the run's:
per-wheel slip peak and RMS, the front share of the hub drive torque, the ECU's peak clutch
temperature estimate (``clutch_temperature_C`` on /diagnostics, reported once a second and at
each change of faults) and its error against the plant's pack temperature
(``clutch_temperature_error_rms_C`` / ``_max_C``), the ECU's state estimate (/ecu/estimate,
columns ``est_<signal>``) against the plant's truth (``estimation_<signal>_rms`` / ``_max``:
speed and lateral speed m/s, side slip rad, slips), the fault codes and their count, and the
WARN/ERROR status counts.
"""

from __future__ import annotations

import contextlib
import csv
import io
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np

from awd_ecu.control.joints import JointSpec, JointStateError
from awd_plant.runner.frame import ENGINE
from awd_plant.runner.series import RunSeries, kpi_summary, slip_energy
from awd_tools.outputs import create_new

from .info import info_of
from .reading import BagError, malformed, messages, one_line, survey

WHEELS = ("fl", "fr", "rl", "rr")
TEMPERATURE_KEY = "clutch_temperature_C"  # the ECU's /diagnostics key (awd_ecu strategies)
# the plant's /vehicle/clutch/<name>/temperature topics (config/contract.yaml per_clutch)
PACK_PREFIX, PACK_SUFFIX = "/vehicle/clutch/", "/temperature"
FAULT_CODE = re.compile(r"\bE\d{3}\b")
ESTIMATE = "/ecu/estimate"  # the ECU's state estimate (config/contract.yaml ecu_outputs)
# the estimated signals against the plant's truth: estimate joint → the truth's column
TRUTH = {"speed": "vx", "lateral_speed": "vy", "side_slip": "side_slip", "mu": "road_mu",
         **{f"slip_{w}": f"slip_{w}" for w in WHEELS}}
WHEEL_JOINTS = tuple(f"wheel_{w}" for w in WHEELS)
# what the analysis reads of each JointState topic, by joint name (the contract's names;
# the driveline's, the brakes' and the estimate's joints are the run's: any name)
JOINTS = {"/vehicle/wheel_states": JointSpec(WHEEL_JOINTS, need=("velocity", "effort")),
          "/vehicle/wheel_slip": JointSpec(WHEEL_JOINTS),
          "/driver/inputs": JointSpec(("throttle", "brake", "steering")),
          "/vehicle/driveline": JointSpec((), allowed=None, need=("velocity", "effort")),
          "/vehicle/brakes": JointSpec((), allowed=None),
          ESTIMATE: JointSpec((), allowed=None)}
SENSORS = {"/vehicle/wheel_states": "wheels", "/vehicle/wheel_slip": "slip",
           "/vehicle/odometry": "odom", "/vehicle/imu": "imu", "/driver/inputs": "driver",
           "/vehicle/driveline": "driveline", "/vehicle/brakes": "brakes"}


@dataclass
class Analysis:
    series: RunSeries
    columns: dict[str, np.ndarray]
    kpis: dict[str, object]
    metadata: dict[str, str] = field(default_factory=dict)
    warning: str | None = None


def analyze(bag: str | Path) -> Analysis:
    """The time series and KPIs of the run recorded in ``bag``."""
    from mcap_ros2.decoder import DecoderFactory  # noqa: PLC0415

    bag = Path(bag)
    found = survey(bag)  # clear errors for what is not a bag
    info = info_of(found)
    rows: dict[str, dict[int, object]] = {key: {} for key in SENSORS.values()}
    commands: dict[str, dict[int, float]] = {}
    levels = [0, 0, 0, 0]  # /diagnostics statuses per level: OK, WARN, ERROR, STALE
    temperatures: list[tuple[int, float]] = []  # the ECU's pack temperature estimates: ns, °C
    packs: dict[str, dict[int, float]] = {}  # the plant's pack temperatures, °C, by clutch
    codes: set[str] = set()  # the fault codes the ECU reported
    estimates: dict[int, dict[str, float]] = {}  # the ECU's /ecu/estimate, by stamp
    decoders: dict[int, Callable[[bytes], Any]] = {}
    factory = DecoderFactory()
    for schema, channel, message in messages(found):
        topic = channel.topic
        if not _wanted(topic):
            continue
        try:
            decoder = decoders.get(channel.id)
            if decoder is None:
                decoder = factory.decoder_for(channel.message_encoding, schema)
                if decoder is None:
                    raise ValueError(f"no decoder for {channel.message_encoding!r}")
                decoders[channel.id] = decoder
            msg = decoder(message.data)
            joints = JOINTS[topic].read(msg) if topic in JOINTS else None
            if topic in SENSORS:
                rows[SENSORS[topic]][_stamp(msg)] = msg if joints is None else joints
            elif topic == "/diagnostics":
                for status in msg.status:
                    level = (int.from_bytes(status.level, "little")
                             if isinstance(status.level, bytes) else int(status.level))
                    levels[min(max(level, 0), 3)] += 1
                    _read_status(status, level, _stamp(msg), temperatures, codes)
            elif topic.startswith(PACK_PREFIX):
                name = topic[len(PACK_PREFIX):-len(PACK_SUFFIX)]
                packs.setdefault(name, {})[_stamp(msg)] = float(msg.temperature)
            elif topic == ESTIMATE:
                estimates[_stamp(msg)] = joints.position
            else:
                value = (msg.wrench.torque.z if hasattr(msg, "wrench")
                         else msg.fluid_pressure)
                commands.setdefault(topic.split("/")[2], {})[_stamp(msg)] = float(value)
        except JointStateError as exc:
            raise malformed(bag, topic, message.log_time, exc) from None
        except Exception as exc:  # a foreign message fails in many ways
            schema_name = schema.name if schema is not None else "no schema"
            raise BagError(f"{one_line(bag)}: {one_line(topic)}: not the message this topic "
                           f"carries ({one_line(schema_name)}: "
                           f"{one_line(exc)[:80] or type(exc).__name__})") from None
    stamps = sorted(s for s in rows["wheels"] if all(s in rows[k] for k in
                                                     ("slip", "odom", "imu", "driver")))
    if not stamps:
        raise BagError(f"{bag}: no complete frame of the sensor topics "
                       f"({', '.join(SENSORS)})")
    columns = _columns(rows, commands, stamps, info.metadata)
    columns.update(_estimate_columns(estimates, stamps))
    for name, values in sorted(packs.items()):
        columns[f"clutch_{name}_temperature"] = np.array([values.get(s, math.nan)
                                                          for s in stamps])
    series = _series(columns, info.metadata)
    kpis = kpi_summary(series)
    kpis.update({k: info.metadata[k] for k in ("scenario", "layout", "ecu", "transport")
                 if k in info.metadata})
    kpis.update(_bag_kpis(columns))
    kpis["warn_statuses"], kpis["error_statuses"] = levels[1], levels[2]
    kpis["peak_clutch_temperature_C"] = (round(max(t for _, t in temperatures), 2)
                                         if temperatures else None)
    kpis.update(temperature_error(temperatures, packs))
    kpis.update(estimation_errors(columns))
    kpis["fault_codes"] = sorted(codes)
    kpis["fault_count"] = len(codes)
    kpis["frames"] = len(stamps)
    return Analysis(series, columns, kpis, info.metadata, info.warning)


def _wanted(topic: str) -> bool:
    """A topic the analysis reads."""
    return (topic in SENSORS or topic in ("/diagnostics", ESTIMATE)
            or (topic.startswith(PACK_PREFIX) and topic.endswith(PACK_SUFFIX))
            or (topic.startswith("/ecu/") and topic != "/ecu/ack" and topic.count("/") == 3))


def _stamp(msg: Any) -> int:
    """A message's header stamp, ns."""
    return int(msg.header.stamp.sec) * 10**9 + int(msg.header.stamp.nanosec)


def _estimate_columns(estimates: dict[int, dict[str, float]], stamps: list[int]
                      ) -> dict[str, np.ndarray]:
    """``est_<signal>`` columns from /ecu/estimate (NaN in a frame without one)."""
    names = sorted({n for e in estimates.values() for n in e})
    return {f"est_{n}": np.array([estimates.get(s, {}).get(n, math.nan) for s in stamps])
            for n in names}


def estimation_errors(columns: dict[str, np.ndarray]) -> dict[str, float | None]:
    """The ECU's estimates against the plant's truth (``TRUTH``): RMS and largest |error|
    per signal over the frames with an estimate, ``estimation_<signal>_rms`` / ``_max`` (m/s,
    rad or -); None without /ecu/estimate. The truth's side slip is atan(v_y/max(v_x, 1)),
    as the ECU defines it; its slips are the plant's tyre slip states; its μ is the mean of the
    surfaces' peak μ under the four wheels (the ECU's μ̂, the friction in use, is a lower
    bound: its error is large while the car uses little of the road)."""
    truth = {**columns, "side_slip": np.arctan2(columns["vy"], np.maximum(columns["vx"], 1.0)),
             "road_mu": np.mean([columns[f"mu_{w}"] for w in WHEELS], axis=0)}
    out: dict[str, float | None] = {}
    for signal, key in TRUTH.items():
        est = columns.get(f"est_{signal}")
        ok = np.isfinite(est) if est is not None else None
        if ok is None or not ok.any():
            out[f"estimation_{signal}_rms"] = out[f"estimation_{signal}_max"] = None
            continue
        e = est[ok] - truth[key][ok]
        out[f"estimation_{signal}_rms"] = round(float(np.sqrt(np.mean(e * e))), 4)
        out[f"estimation_{signal}_max"] = round(float(np.max(np.abs(e))), 4)
    return out


def temperature_error(estimates: list[tuple[int, float]],
                      packs: dict[str, dict[int, float]]) -> dict[str, float | None]:
    """The ECU's pack temperature estimate against the plant's pack temperature (°C): RMS and
    largest |error| over the estimates, each against the plant's latest sample at or before
    it (10 Hz). Only for a layout with one pack, the one the ECU models; else None."""
    none = {"clutch_temperature_error_rms_C": None, "clutch_temperature_error_max_C": None}
    if len(packs) != 1 or not estimates:
        return none
    (plant,) = packs.values()
    times = np.array(sorted(plant))
    values = np.array([plant[t] for t in times])
    errors = []
    for stamp, estimate in estimates:
        k = int(np.searchsorted(times, stamp, side="right")) - 1
        if k >= 0:
            errors.append(estimate - values[k])
    if not errors:
        return none
    e = np.array(errors)
    return {"clutch_temperature_error_rms_C": round(float(np.sqrt(np.mean(e * e))), 3),
            "clutch_temperature_error_max_C": round(float(np.max(np.abs(e))), 3)}


def _read_status(status: Any, level: int, stamp: int, temperatures: list[tuple[int, float]],
                 codes: set[str]) -> None:
    """What an ECU status carries: its clutch temperature estimate and its fault codes."""
    for kv in status.values:
        if kv.key == TEMPERATURE_KEY:
            with contextlib.suppress(ValueError):  # a foreign ECU's text: no temperature
                temperatures.append((stamp, float(kv.value)))
    if level:
        codes.update(FAULT_CODE.findall(status.message))


def _driveline(rows: dict[str, dict[int, object]], stamps: list[int],
               metadata: dict[str, str]) -> dict[str, np.ndarray]:
    """The engine's and each clutch's columns from /vehicle/driveline, by joint name (NaN
    where a frame lacks the topic or the entry). The clutches are the recorded run's (metadata
    ``clutches``); for a foreign bag, every entry but the engine that ever carries torque."""
    frames = rows["driveline"]
    names: list[str] = []
    for s in stamps:
        if s in frames:
            names = list(frames[s].velocity)
            break
    speed = np.full((len(stamps), len(names)), math.nan)
    torque = np.full((len(stamps), len(names)), math.nan)
    for k, s in enumerate(stamps):
        joints = frames.get(s)
        if joints is not None:
            speed[k] = [joints.velocity.get(n, math.nan) for n in names]
            torque[k] = [joints.effort.get(n, math.nan) for n in names]
    index = {n: i for i, n in enumerate(names)}
    if "clutches" in metadata:
        clutches = [n for n in metadata["clutches"].split(",") if n in index]
    else:
        clutches = [n for n in names if n != ENGINE and np.any(np.nan_to_num(torque[:, index[n]]))]
    cols: dict[str, np.ndarray] = {}
    if ENGINE in index:
        cols["engine_speed"] = speed[:, index[ENGINE]]
        cols["engine_torque"] = torque[:, index[ENGINE]]
    others = [i for n, i in index.items() if n != ENGINE]
    cols["coupling_torque"] = (np.max(np.abs(np.nan_to_num(torque[:, others])), axis=1)
                               if others else np.zeros(len(stamps)))
    for n in clutches:
        cols[f"clutch_{n}_slip"] = speed[:, index[n]]
        cols[f"clutch_{n}_torque"] = torque[:, index[n]]
    return cols


def _brakes(frames: dict[int, Any], stamps: list[int]) -> dict[str, np.ndarray]:
    """/vehicle/brakes by joint name: ``brake_<w>_pressure`` Pa, ``brake_<w>_torque`` N·m,
    ``abs_<w>`` and ``edl_<w>`` (1 while acting); none for a bag without the topic."""
    if not frames:
        return {}
    cols: dict[str, np.ndarray] = {}
    for k, s in enumerate(stamps):
        joints = frames.get(s)
        if joints is None:
            continue
        for name, position in joints.position.items():
            keys = ((f"{name}_pressure", position),
                    (f"{name}_torque", joints.effort.get(name, math.nan))) if \
                name.startswith("brake_") else ((name, position),)
            for key, value in keys:
                cols.setdefault(key, np.full(len(stamps), math.nan))[k] = value
    return cols


def clutch_names(columns: dict[str, np.ndarray]) -> list[str]:
    """The clutches with columns (``clutch_<name>_torque`` and ``_slip``), in column order."""
    return [k[len("clutch_"):-len("_torque")] for k in columns
            if k.startswith("clutch_") and k.endswith("_torque")]


def clutch_slip_energy(columns: dict[str, np.ndarray]) -> float:
    """Friction energy (J) dissipated in the clutches: series.slip_energy of the columns."""
    names = clutch_names(columns)
    shape = (columns["t"].size, len(names))
    torque = np.array([columns[f"clutch_{n}_torque"] for n in names]).T.reshape(shape)
    slip = np.array([columns[f"clutch_{n}_slip"] for n in names]).T.reshape(shape)
    return slip_energy(columns["t"], torque, slip)


def attitude(q: Any) -> tuple[float, float, float]:
    """(roll, pitch, yaw) in rad of a quaternion (fields x, y, z, w): the inverse of the
    plant's yaw-pitch-roll orientation (awd_plant.ros.cdr.quaternion)."""
    x, y, z, w = q.x, q.y, q.z, q.w
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def _columns(rows: dict[str, dict[int, object]], commands: dict[str, dict[int, float]],
             stamps: list[int], metadata: dict[str, str]) -> dict[str, np.ndarray]:
    def arr(key: str, get: Callable[[Any], Any]) -> np.ndarray:
        return np.array([get(rows[key][s]) for s in stamps], dtype=float)

    # by joint name (JOINTS): the message's order is no wheel's
    wheels = arr("wheels", lambda j: [j.velocity[n] for n in WHEEL_JOINTS])
    hub = arr("wheels", lambda j: [j.effort[n] for n in WHEEL_JOINTS])
    slip = arr("slip", lambda j: [j.position[n] for n in WHEEL_JOINTS])
    road_mu = arr("slip", lambda j: [j.effort.get(n, math.nan) for n in WHEEL_JOINTS])
    driver = [rows["driver"][s].position for s in stamps]
    cols = {
        "t": np.array(stamps, dtype=float) * 1e-9,
        "vx": arr("odom", lambda m: m.twist.twist.linear.x),
        "vy": arr("odom", lambda m: m.twist.twist.linear.y),
        "x": arr("odom", lambda m: m.pose.pose.position.x),
        "y": arr("odom", lambda m: m.pose.pose.position.y),
        **dict(zip(("roll", "pitch", "yaw"),
                   arr("odom", lambda m: attitude(m.pose.pose.orientation)).T, strict=True)),
        "ax": arr("imu", lambda m: m.linear_acceleration.x),
        "ay": arr("imu", lambda m: m.linear_acceleration.y),
        "yaw_rate": arr("imu", lambda m: m.angular_velocity.z),
        "steering": np.array([d["steering"] for d in driver]),
        "throttle": np.array([d["throttle"] for d in driver]),
        "brake": np.array([d["brake"] for d in driver]),
        **{f"omega_{w}": wheels[:, i] for i, w in enumerate(WHEELS)},
        **{f"torque_{w}": hub[:, i] for i, w in enumerate(WHEELS)},
        **{f"slip_{w}": slip[:, i] for i, w in enumerate(WHEELS)},
        **{f"mu_{w}": road_mu[:, i] for i, w in enumerate(WHEELS)},
        **_driveline(rows, stamps, metadata),
        **_brakes(rows["brakes"], stamps),
    }
    for name, values in sorted(commands.items()):
        cols[f"cmd_{name}"] = np.array([values.get(s, math.nan) for s in stamps])
    return cols


def _bag_kpis(c: dict[str, np.ndarray]) -> dict[str, object]:
    """What a bag adds to the run KPIs: per-wheel slip peak and RMS, the front share of the
    hub drive torque (mean over the frames with drive torque, and its range)."""
    out: dict[str, object] = {}
    for w in WHEELS:
        slip = c[f"slip_{w}"]
        out[f"peak_slip_{w}"] = round(float(np.max(np.abs(slip))), 4)
        out[f"rms_slip_{w}"] = round(float(np.sqrt(np.mean(slip * slip))), 4)
    front = c["torque_fl"] + c["torque_fr"]
    total = front + c["torque_rl"] + c["torque_rr"]
    driving = total > 1.0  # N·m: the share of nothing is undefined
    share = front[driving] / total[driving] if np.any(driving) else np.array([math.nan])
    out["front_torque_share_mean"] = round(float(np.mean(share)), 4)
    out["front_torque_share_min"] = round(float(np.min(share)), 4)
    out["front_torque_share_max"] = round(float(np.max(share)), 4)
    # the brake system: how long ABS and EDL acted on any wheel, s (frames × their period)
    period = float(np.median(np.diff(c["t"]))) if c["t"].size > 1 else 0.0
    for kind in ("abs", "edl"):
        flags = [c[f"{kind}_{w}"] for w in WHEELS if f"{kind}_{w}" in c]
        out[f"{kind}_active_s"] = (round(float(np.sum(np.nanmax(flags, axis=0) > 0.5))
                                         * period, 3) if flags else None)
    return out


def _series(c: dict[str, np.ndarray], metadata: dict[str, str]) -> RunSeries:
    wheels = np.stack([c[f"omega_{w}"] for w in WHEELS], axis=1)
    slip = np.stack([c[f"slip_{w}"] for w in WHEELS], axis=1)
    s = RunSeries(t=c["t"].tolist(), v=np.hypot(c["vx"], c["vy"]).tolist(), ax=c["ax"].tolist(),
                  x=c["x"].tolist(), yaw_rate=c["yaw_rate"].tolist(), slip=slip.tolist(),
                  coupling_torque=c["coupling_torque"].tolist(), steer=c["steering"].tolist(),
                  vy=c["vy"].tolist(), vx=c["vx"].tolist(), y=c["y"].tolist(),
                  yaw=np.unwrap(c["yaw"]).tolist(), ay=c["ay"].tolist(),
                  roll=c["roll"].tolist(), pitch=c["pitch"].tolist())
    s.finite = bool(np.all(np.isfinite(c["vx"] + c["vy"] + c["yaw_rate"] + wheels.sum(axis=1)
                                       + slip.sum(axis=1))))
    s.max_wheel_speed = float(np.max(np.abs(wheels)))
    # the clutch and pack columns, for the run KPIs' slip energy and peak pack temperature
    s.couplings = clutch_names(c)
    s.clutch_torque = np.array([c[f"clutch_{n}_torque"] for n in s.couplings]).T.tolist()
    s.clutch_slip = np.array([c[f"clutch_{n}_slip"] for n in s.couplings]).T.tolist()
    packs = [v for k, v in c.items() if k.startswith("clutch_") and k.endswith("_temperature")]
    s.pack_temperature = (np.fmax.reduce(packs).tolist() if packs
                          else [math.nan] * len(s.t))
    if "wheelbase" in metadata:
        s.wheelbase = float(metadata["wheelbase"])
    if "understeer" in metadata:
        s.understeer = float(metadata["understeer"])
    return s


def write_csv(analysis: Analysis, directory: str | Path, option: str = "--csv") -> Path:
    """``<directory>/series.csv``, a new file (OutputError if it exists or cannot be
    written)."""
    names = list(analysis.columns)
    data = np.column_stack([analysis.columns[n] for n in names])

    def write(raw: IO[bytes]) -> None:
        f = io.TextIOWrapper(raw, newline="", encoding="utf-8")
        out = csv.writer(f)
        out.writerow(names)
        for row in data:
            out.writerow(["" if math.isnan(v) else repr(float(v)) for v in row])
        f.flush()
        f.detach()  # the caller closes the file

    return create_new(csv_path(directory), write, option)


def csv_path(directory: str | Path) -> Path:
    return Path(directory) / "series.csv"
