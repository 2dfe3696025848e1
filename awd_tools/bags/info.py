"""What a recorded run holds: topics, types, counts, time span and the run's metadata.

A rosbag2 directory (``metadata.yaml`` + MCAP, as ``awd run`` and ``ros2 bag record`` write
them) or an ``.mcap`` file, read by :mod:`.reading` like every bag tool reads it: every chunk
checked, a damaged or unfinished bag read up to where it stops being readable, with the one
warning line saying where. Our metadata (scenario, layout, ECU, calibration, vehicle,
transport, version, config hash) is the bag's rosbag2 ``custom_data`` under ``awd.*`` keys.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .reading import NS, BagError, Survey, survey

__all__ = ["BagError", "BagInfo", "TopicSummary", "format_info", "info_of", "read_info"]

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
    return info_of(survey(path))


def info_of(found: Survey) -> BagInfo:
    """The summary of a surveyed bag: one entry per topic (a topic on several channels is
    summed), the awd metadata, the warning."""
    counts: dict[str, int] = {}
    types: dict[str, str] = {}
    for cid, channel in found.channels.items():
        counts[channel.topic] = counts.get(channel.topic, 0) + found.counts.get(cid, 0)
        schema = found.schemas.get(channel.schema_id)
        types[channel.topic] = schema.name if schema is not None else "?"
    topics = [TopicSummary(name, types[name], counts[name]) for name in sorted(counts)]
    metadata = {k.removeprefix("awd."): v for k, v in found.metadata.items()
                if k.startswith("awd.")}
    return BagInfo(found.path, topics, found.start * NS, found.end * NS, metadata,
                   found.warning)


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
