"""Recording runs as rosbag2 directories with one zstd-chunked MCAP file (DESIGN.md §5).

rosbags ``Writer(version=9, storage_plugin=MCAP)`` with ``CompressionMode.STORAGE`` and the
Jazzy typestore gives a bag that ``ros2 bag``, Foxglove, PlotJuggler, rosbags and the mcap
readers open. Every message is stamped with the sim time of the tick it describes, and the
log time is that stamp. The run's scenario, layout, ECU and config hash go in the bag's
custom metadata. Every chunk carries the CRC-32 of its uncompressed records (rosbags alone
writes 0, "not computed"), so a reader can tell a damaged chunk (awd_tools.bags.reading).
An existing output directory is never overwritten: the directory is claimed by its creation,
so of two runs into one ``--out`` the second is refused (:class:`BagExistsError`);
:func:`claim_bag` picks the first free name ``NAME``, ``NAME-2``, ``NAME-3`` ... the same way.
``close()`` (also on an exception or Ctrl-C, through the context manager) finishes the bag with
its metadata.yaml.

:class:`BagRecorder` records the direct transport (awd_plant.runner.direct.FrameRecorder);
the lockstep transport's recorder node (lockstep.py) opens its bag with :func:`open_bag` too.
No rclpy here.
"""

from __future__ import annotations

import math
import zlib
from pathlib import Path
from typing import Any, ClassVar

from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer, WriterError
from rosbags.rosbag2.storage_mcap import McapWriter
from rosbags.typesys import Stores, get_typestore

from awd_plant.runner.frame import Frame

from . import cdr
from .contract import load_contract, topic


class BagExistsError(FileExistsError):
    """The bag's directory exists (or another run created it first): nothing is overwritten."""

    def __init__(self, path: Path) -> None:
        super().__init__(f"{path} exists: refusing to overwrite a recording (choose another "
                         "--out)")


_CRC_OFFSET = 1 + 8 + 8 + 8 + 8  # a chunk record: opcode, length, start, end, size, then CRC


class _CrcMcapWriter(McapWriter):
    """rosbags' MCAP storage, with each chunk's CRC-32 written into its header."""

    def close_chunk(self) -> None:
        crc = zlib.crc32(self.chunk.bio.getvalue())
        start = self.bio.tell()
        super().close_chunk()
        end = self.bio.tell()
        self.bio.seek(start + _CRC_OFFSET)
        self.bio.write(crc.to_bytes(4, "little"))
        self.bio.seek(end)


class _CrcWriter(Writer):
    STORAGE_PLUGINS: ClassVar = {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: _CrcMcapWriter}


class _ClaimedWriter(_CrcWriter):
    """A writer into a directory :func:`claim_bag` created (empty: rosbags would refuse it)."""

    def __init__(self, path: Path) -> None:
        super().__init__(path / "_", version=9, storage_plugin=StoragePlugin.MCAP)
        self.path, self.metapath = path, path / "metadata.yaml"

    def open(self) -> None:
        self.storage = self.STORAGE_PLUGINS[self.storage_plugin](self.path, self.compression_mode)


CLAIM = ".awd-claim"  # in a directory claimed for a bag, until its writer takes it


def claim_bag(base: Path, unique: bool = False, limit: int = 1000) -> Path:
    """Create the bag directory ``base`` now (parents as needed), empty but for a claim mark,
    so that of two runs asking for one name only one gets it (mkdir is atomic). ``unique``:
    take the first free name of ``base``, ``base-2``, ``base-3`` ...; else
    :class:`BagExistsError` if ``base`` exists. OSError (permission, a file in the way)
    propagates: the caller says so before the run."""
    base.parent.mkdir(parents=True, exist_ok=True)
    for k in range(1, (limit if unique else 1) + 1):
        path = base if k == 1 else base.with_name(f"{base.name}-{k}")
        try:
            path.mkdir()
        except FileExistsError:
            continue
        (path / CLAIM).touch(exist_ok=False)
        return path
    raise BagExistsError(base)


def release_claim(path: Path) -> None:
    """Remove a claimed bag directory nothing was written into (a run that failed first)."""
    try:
        (path / CLAIM).unlink()
        path.rmdir()
    except OSError:
        pass


def _take_claim(path: Path) -> bool:
    """True if ``path`` is a claimed directory and this process took it (unlinking the mark
    is atomic: one taker only)."""
    try:
        (path / CLAIM).unlink()
    except (FileNotFoundError, NotADirectoryError):
        return False
    return True


def open_bag(path: Path, metadata: dict[str, str]) -> Writer:
    """A new rosbag2 MCAP directory at ``path`` — created now, or claimed before by
    :func:`claim_bag` — with the run's metadata as ``awd.*`` custom data;
    :class:`BagExistsError` if it exists otherwise, even if another process created it a moment
    before this one."""
    path = Path(path)
    try:
        if _take_claim(path):
            writer: Writer = _ClaimedWriter(path)
        else:
            writer = _CrcWriter(path, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        writer.open()  # mkdir (unclaimed): atomic
    except WriterError:
        raise BagExistsError(path) from None
    for key, value in metadata.items():
        writer.set_custom_data(f"awd.{key}", str(value))
    return writer


class BagRecorder:
    """Writes frames and commands to ``path`` (a new rosbag2 directory, or one claimed by
    :func:`claim_bag`; refused at once if it exists otherwise; created by :meth:`open`, or at
    construction when the metadata is given)."""

    def __init__(self, path: str | Path, metadata: dict[str, str] | None = None,
                 actuators: dict[str, str] | None = None) -> None:
        self.path = Path(path)
        if self.path.exists() and not (self.path / CLAIM).exists():
            raise BagExistsError(self.path)
        self.contract = load_contract()
        self.ts = get_typestore(Stores.ROS2_JAZZY)
        self.counts: dict[str, int] = {}
        self._last_diag = -math.inf
        self._closed = False
        self.writer: Writer | None = None
        if metadata is not None:
            self.open(metadata, actuators or {})

    def open(self, metadata: dict[str, str], actuators: dict[str, str]) -> None:
        """Create the bag with the run's metadata and one command topic per actuator
        ({name: "pressure" | "torque"})."""
        self.writer = open_bag(self.path, metadata)
        self.conn = {}
        for key, spec in self.contract["topics"].items():
            self.conn[key] = self.writer.add_connection(spec["name"], spec["type"],
                                                        typestore=self.ts)
        self.actuators = actuators
        for act, kind in actuators.items():
            spec = self.contract["commands"][kind]
            self.conn[f"cmd:{act}"] = self.writer.add_connection(
                spec["name"].format(actuator=act), spec["type"], typestore=self.ts)

    # --- messages -----------------------------------------------------------------------

    def _t(self, name: str) -> Any:
        return self.ts.types[name]

    def _stamp(self, t: float) -> Any:
        sec, nanosec = divmod(round(t * 1e9), 10**9)
        return self._t("builtin_interfaces/msg/Time")(sec=sec, nanosec=nanosec)

    def _header(self, t: float, frame: str = "") -> Any:
        return self._t("std_msgs/msg/Header")(stamp=self._stamp(t), frame_id=frame)

    def _write(self, key: str, msg: Any, msgtype: str, t: float) -> None:
        self._write_raw(key, self.ts.serialize_cdr(msg, msgtype), t)

    def _write_raw(self, key: str, data: bytes, t: float) -> None:
        if key not in self.conn:  # a per-clutch topic, on the first frame
            name, msgtype = topic(self.contract, key)
            self.conn[key] = self.writer.add_connection(name, msgtype, typestore=self.ts)
        self.writer.write(self.conn[key], round(t * 1e9), data)
        self.counts[key] = self.counts.get(key, 0) + 1

    def write_frame(self, f: Frame) -> None:
        """The frame's sensor messages, encoded as the plant node publishes them (cdr.py)."""
        t = f.stamp
        for key, data in cdr.frame_messages(f, self.contract).items():
            self._write_raw(key, data, t)
        if t - self._last_diag >= 1.0 - 1e-9:
            self._last_diag = t
            self.write_diagnostics(t, "awd_plant", 0, "running")

    def write_commands(self, t: float, commands: dict[str, float]) -> None:
        """The ECU commands in effect for the frame stamped t."""
        for act, value in commands.items():
            kind = self.actuators.get(act)
            if kind is None:
                continue
            data = (cdr.wrench_torque_z(t, value) if kind == "torque"
                    else cdr.fluid_pressure(t, value))
            self._write_raw(f"cmd:{act}", data, t)

    def write_estimate(self, t: float, values: dict[str, float]) -> None:
        """The ECU's state estimate for the frame stamped t (/ecu/estimate: one joint per
        signal, the value in position)."""
        names = list(values)
        self._write_raw("estimate", cdr.joint_state(t, names, [values[n] for n in names],
                                                    [0.0] * len(names), [0.0] * len(names)), t)

    def write_diagnostics(self, t: float, name: str, level: int, message: str,
                          values: dict[str, str] | None = None) -> None:
        """One /diagnostics status (the plant's own, or the ECU's on the direct transport)."""
        kv = self._t("diagnostic_msgs/msg/KeyValue")
        status = self._t("diagnostic_msgs/msg/DiagnosticStatus")(
            level=level, name=name, message=message, hardware_id=name,
            values=[kv(key=k, value=v) for k, v in (values or {}).items()])
        msg = self._t("diagnostic_msgs/msg/DiagnosticArray")(header=self._header(t),
                                                             status=[status])
        self._write("diagnostics", msg, "diagnostic_msgs/msg/DiagnosticArray", t)

    def close(self) -> None:
        if not self._closed and self.writer is not None:
            self._closed = True
            self.writer.close()

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
