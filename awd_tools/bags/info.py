"""What a recorded run holds: topics, types, counts, time span and the run's metadata.

Reads a rosbag2 directory (``metadata.yaml`` + MCAP, as ``awd run`` and ``ros2 bag record``
write them) through rosbags, and falls back to scanning the MCAP file itself when the
directory has no ``metadata.yaml`` — a recording killed before it could finish — or when an
``.mcap`` file is given directly. A scan stops at the first unreadable record and says where
the bag ends. Our metadata (scenario, layout, ECU, calibration, vehicle, transport, version,
config hash) is the bag's rosbag2 ``custom_data`` under ``awd.*`` keys.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml

NS = 1e-9


class BagError(ValueError):
    """A path that is not a readable bag; the message names the path and the problem."""


@dataclass(frozen=True)
class TopicSummary:
    name: str
    type: str
    count: int


@dataclass
class BagInfo:
    path: Path
    topics: list[TopicSummary]
    start: float  # s, log time of the first message
    end: float  # s, of the last
    metadata: dict[str, str] = field(default_factory=dict)
    warning: str | None = None  # set when the bag is incomplete

    @property
    def messages(self) -> int:
        return sum(t.count for t in self.topics)

    @property
    def duration(self) -> float:
        return max(0.0, self.end - self.start)

    def as_dict(self) -> dict[str, object]:
        return {"path": str(self.path), "duration_s": round(self.duration, 9),
                "start_s": self.start, "end_s": self.end, "messages": self.messages,
                "topics": [{"name": t.name, "type": t.type, "count": t.count}
                           for t in self.topics],
                "metadata": self.metadata, "warning": self.warning}


def read_info(path: str | Path) -> BagInfo:
    """The summary of the bag at ``path`` (a rosbag2 directory or an ``.mcap`` file)."""
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such bag")
    if path.is_dir():
        if (path / "metadata.yaml").is_file():
            return _read_rosbag2(path)
        info = _scan_mcap(mcap_file(path))
        info.path = path
        info.warning = ("no metadata.yaml: the recording did not finish"
                        + (f"; {info.warning}" if info.warning else f"; it ends at "
                           f"{info.end:.3f} s"))
        return info
    return _scan_mcap(path)


def mcap_file(bag: Path) -> Path:
    """The MCAP file of a bag: ``bag`` itself, or the one in a rosbag2 directory."""
    if not bag.is_dir():
        return bag
    files = sorted(bag.glob("*.mcap"))
    if not files:
        raise BagError(f"{bag}: not a bag (no metadata.yaml and no .mcap file)")
    return files[0]


def _read_rosbag2(path: Path) -> BagInfo:
    from rosbags.highlevel import AnyReader, AnyReaderError  # noqa: PLC0415
    from rosbags.rosbag2 import ReaderError  # noqa: PLC0415

    try:
        with AnyReader([path]) as reader:
            counts: dict[str, int] = {}
            types: dict[str, str] = {}
            for conn in reader.connections:
                counts[conn.topic] = counts.get(conn.topic, 0) + conn.msgcount
                types[conn.topic] = conn.msgtype
            start, end = reader.start_time, reader.end_time
        custom = _custom_data(path / "metadata.yaml")
    except (AnyReaderError, ReaderError, OSError, ValueError, KeyError, yaml.YAMLError) as exc:
        raise BagError(f"{path}: not a readable rosbag2 bag ({exc})") from None
    topics = [TopicSummary(name, types[name], counts[name]) for name in sorted(counts)]
    if not sum(counts.values()):
        raise BagError(f"{path}: the bag has no messages")
    # rosbags reports end as one past the last message's log time
    return BagInfo(path, topics, start * NS, (end - 1) * NS, _ours(custom))


def _custom_data(metadata: Path) -> dict[str, str]:
    """rosbag2's ``custom_data`` (bag format version ≥ 6)."""
    info = (yaml.safe_load(metadata.read_text()) or {}).get("rosbag2_bagfile_information", {})
    return {str(k): str(v) for k, v in (info.get("custom_data") or {}).items()}


def _ours(custom: dict[str, str]) -> dict[str, str]:
    return {k.removeprefix("awd."): v for k, v in custom.items() if k.startswith("awd.")}


def _scan_mcap(path: Path) -> BagInfo:
    from mcap.reader import NonSeekingReader  # noqa: PLC0415

    counts: dict[str, int] = {}
    types: dict[str, str] = {}
    start = end = None
    warning = None
    try:
        with path.open("rb") as stream:
            reader = NonSeekingReader(stream)
            try:
                for schema, channel, message in reader.iter_messages(log_time_order=False):
                    counts[channel.topic] = counts.get(channel.topic, 0) + 1
                    types[channel.topic] = schema.name if schema is not None else "?"
                    t = message.log_time
                    start = t if start is None else min(start, t)
                    end = t if end is None else max(end, t)
            # a corrupt or cut file fails in many ways (McapError, struct.error, zstd,
            # EOFError ...): whatever it is, it ends the readable part
            except Exception as exc:
                if start is None:
                    raise BagError(f"{path}: not a readable MCAP file "
                                   f"({str(exc) or type(exc).__name__})") from None
                warning = (f"the file is cut short: readable up to {end * NS:.3f} s "
                           f"({str(exc) or type(exc).__name__})")
    except OSError as exc:
        raise BagError(f"{path}: cannot be read ({exc})") from None
    if start is None or end is None:
        raise BagError(f"{path}: the bag has no messages")
    topics = [TopicSummary(name, types[name], counts[name]) for name in sorted(counts)]
    return BagInfo(path, topics, start * NS, end * NS, {}, warning)


def format_info(info: BagInfo) -> str:
    """The human-readable summary ``awd info`` prints."""
    lines = [f"bag         {info.path}",
             f"duration    {info.duration:.3f} s ({info.start:.3f} … {info.end:.3f} s)",
             f"messages    {info.messages}"]
    for key, value in info.metadata.items():
        lines.append(f"{key:<11} {value}")
    width = max(len(t.name) for t in info.topics)
    type_width = max(len(t.type) for t in info.topics)
    lines.append("topics")
    lines += [f"  {t.name:<{width}}  {t.type:<{type_width}}  {t.count:>7}" for t in info.topics]
    if info.warning:
        lines.append(f"warning     {info.warning}")
    return "\n".join(lines)
