"""Reading a bag, the one way every bag tool does it (info, analyze, compare, regress, replay).

A bag is a rosbag2 directory (``metadata.yaml`` and its ``.mcap`` files) or an ``.mcap`` file.
The MCAP records are read in file order with the ``mcap`` library; each chunk is decompressed
and its CRC checked (``awd run`` writes chunk CRCs: awd_plant.ros.recorder; a CRC of 0, as other
writers may leave it, means "not computed" and only the chunk's structure is checked). Reading
stops at the first chunk or record that fails — CRC mismatch, undecodable compression, a
malformed record, the file cut short — and everything before it is used: :func:`survey` says
where the readable part ends in :attr:`Survey.warning`, one line the tools print as is, e.g.
``damaged after t = 4.250 s (chunk 3 of 6, CRC mismatch): readable up to t = 4.250 s of
12.000 s``. A file with no readable message at all is a :class:`BagError`.

The run's metadata (``awd.*`` custom data) is read from ``metadata.yaml`` (safe YAML, no
aliases, bounded size), or, when that is missing or broken, from the ``rosbag2`` metadata
record rosbags writes into the MCAP at close (a recording killed mid-run has neither).
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

NS = 1e-9
METADATA_LIMIT = 1 << 20  # bytes: a rosbag2 metadata.yaml is a few kB
_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


class BagError(ValueError):
    """A path that is not a readable bag; the message names the path and the problem."""


def one_line(text: object) -> str:
    """``text`` fit for one line: line breaks and tabs as single spaces, other control
    characters escaped (``\\x1b``)."""
    flat = re.sub(r"[\t\n\r\v\f]+\s*", " ", str(text)).strip()
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", flat)


def malformed(bag: object, topic: str, log_time: int, why: object) -> BagError:
    """The error for a malformed message (a JointState without a joint the tool reads ...):
    one line naming the bag, the topic, the message's log time (s) and what is wrong."""
    return BagError(f"{one_line(bag)}: {one_line(topic)}: the message at t = "
                    f"{log_time * NS:.3f} s: {one_line(why)}")


@dataclass
class Survey:
    """What a pass over the bag found (times in ns of log time)."""

    path: Path
    files: list[Path]
    channels: dict[int, Any] = field(default_factory=dict)  # mcap Channel by id
    schemas: dict[int, Any] = field(default_factory=dict)  # mcap Schema by id
    counts: dict[int, int] = field(default_factory=dict)  # messages by channel id
    start: int | None = None
    end: int | None = None
    chunks: int = 0  # readable chunks
    loose: int = 0  # readable messages outside chunks (an unchunked MCAP)
    metadata: dict[str, str] = field(default_factory=dict)  # custom data, all keys
    metadata_yaml: bool = False  # the metadata is metadata.yaml's (else the MCAP's record)
    mcap_metadata: dict[str, str] | None = None  # the MCAP's copy (rosbags writes it at close)
    warning: str | None = None

    @property
    def messages(self) -> int:
        return sum(self.counts.values())


def bag_files(path: Path) -> list[Path]:
    """The MCAP files of a bag: ``path`` itself, or those in a rosbag2 directory."""
    if not path.exists():
        raise BagError(f"{one_line(path)}: no such bag")
    if not path.is_dir():
        return [path]
    files = sorted(p for p in path.glob("*.mcap") if p.is_file())
    if not files:
        raise BagError(f"{one_line(path)}: not a bag (no .mcap file)")
    return files


def survey(path: str | Path) -> Survey:
    """Read the whole bag once, checking every chunk; raise :class:`BagError` if nothing of it
    is readable."""
    path = Path(path)
    found = Survey(path, bag_files(path))
    expected = _Expected()
    metadata_problem = None
    if path.is_dir():
        try:
            found.metadata, expected = _metadata_yaml(path / "metadata.yaml")
            found.metadata_yaml = True
        except FileNotFoundError:
            metadata_problem = "no metadata.yaml: the recording did not finish"
        except (OSError, ValueError, yaml.YAMLError) as exc:
            metadata_problem = f"metadata.yaml is unreadable ({one_line(exc)[:100]})"
    damage = None
    for file in found.files:
        if file.stat().st_size == 0:  # (a device or a FIFO too: never opened)
            empty = f"{one_line(file.name)} is empty"
            damage = _where(found, empty) if found.messages else empty
            break
        summary = _summary(file)
        if summary is not None:
            expected.add_summary(summary)
        damage = _scan(file, found)
        if damage is not None:
            break
    if not found.messages:
        reason = damage or "no messages"
        raise BagError(f"{one_line(path)}: not a readable bag ({reason})")
    if found.mcap_metadata is not None:
        if not found.metadata_yaml:
            found.metadata = found.mcap_metadata
        elif found.mcap_metadata != found.metadata:  # one of them changed since the recording
            metadata_problem = ("metadata.yaml's custom data differs from the MCAP's copy "
                                "(using metadata.yaml's)")
    found.warning = _warning(found, damage, expected, metadata_problem)
    return found


def messages(found: Survey, topics: set[str] | None = None) -> Iterator[tuple[Any, Any, Any]]:
    """(schema, channel, message) of the readable part of the bag, the topics in ``topics``
    (default all), each chunk's messages in log-time order (chunks in file order)."""
    from mcap.records import Chunk, Message  # noqa: PLC0415

    left = {"chunks": found.chunks, "loose": found.loose}  # what the survey found readable
    for file in found.files:
        for record in _records(file):
            if isinstance(record, Chunk):
                left["chunks"] -= 1
                inner = [r for r in _unpack(record) if isinstance(r, Message)]
            elif isinstance(record, Message):
                left["loose"] -= 1
                inner = [record]
            else:
                continue
            inner.sort(key=lambda m: m.log_time)
            for message in inner:
                channel = found.channels[message.channel_id]
                if topics is None or channel.topic in topics:
                    yield found.schemas.get(channel.schema_id), channel, message
            if not any(left.values()):  # the damage, if any, comes next: never read it
                return


# --- the pass over the records ---------------------------------------------------------------


def _records(file: Path, stream: Any = None) -> Iterator[Any]:
    """The top-level records of an MCAP file, chunks not unpacked (no record may claim more
    bytes than the file has)."""
    from mcap.stream_reader import StreamReader  # noqa: PLC0415

    limit = max(file.stat().st_size, 1)
    if stream is not None:
        yield from StreamReader(stream, emit_chunks=True, record_size_limit=limit).records
        return
    with file.open("rb") as own:
        yield from StreamReader(own, emit_chunks=True, record_size_limit=limit).records


def _unpack(chunk: Any) -> list[Any]:
    """The records of a chunk, its CRC checked."""
    from mcap.stream_reader import breakup_chunk  # noqa: PLC0415

    return breakup_chunk(chunk, validate_crc=True)


def _scan(file: Path, found: Survey) -> str | None:
    """Add the file's readable records to ``found``; return what stopped the reading (None:
    the whole data section read), as ``chunk <k>, <reason>``: the chunk that is damaged, or
    that a damaged record before it kept from being read."""
    from mcap.records import Channel, Chunk, DataEnd, Message, Metadata, Schema  # noqa: PLC0415

    size = file.stat().st_size
    with file.open("rb") as stream:
        records = _records(file, stream)
        data_end = False
        while True:
            try:
                record = next(records)
            except StopIteration:
                return None
            except Exception as exc:  # a damaged file fails in many ways
                if data_end:  # the data is whole; only the summary after it is damaged
                    return None
                cut = stream.tell() >= size
                return _where(found, "cut short" if cut else _reason(exc))
            if isinstance(record, Chunk):
                try:
                    inner = _unpack(record)
                    _take(found, inner, Channel, Schema, Message)
                except Exception as exc:  # a damaged chunk fails in many ways
                    return _where(found, _reason(exc))
                found.chunks += 1
            elif isinstance(record, Schema | Channel | Message):
                try:
                    _take(found, [record], Channel, Schema, Message)
                except ValueError as exc:
                    return _where(found, str(exc))
                found.loose += isinstance(record, Message)
            elif isinstance(record, Metadata) and record.name == "rosbag2":
                with contextlib.suppress(ValueError, yaml.YAMLError):  # else none, as if killed
                    found.mcap_metadata = _custom_data(
                        record.metadata.get("serialized_metadata", ""), inner=True)[0]
            elif isinstance(record, DataEnd):
                data_end = True


def _take(found: Survey, records: list[Any], channel_type: type, schema_type: type,
          message_type: type) -> None:
    """Count the records (all or none: a message on an unknown channel is damage)."""
    schemas = {r.id: r for r in records if isinstance(r, schema_type)}
    channels = {r.id: r for r in records if isinstance(r, channel_type)}
    known = found.channels.keys() | channels.keys()
    msgs = [r for r in records if isinstance(r, message_type)]
    for m in msgs:
        if m.channel_id not in known:
            raise ValueError(f"a message on an unknown channel {m.channel_id}")
    found.schemas.update(schemas)
    found.channels.update(channels)
    for m in msgs:
        found.counts[m.channel_id] = found.counts.get(m.channel_id, 0) + 1
        found.start = m.log_time if found.start is None else min(found.start, m.log_time)
        found.end = m.log_time if found.end is None else max(found.end, m.log_time)
    for cid in channels:
        found.counts.setdefault(cid, 0)


def _reason(exc: Exception) -> str:
    """Why a record could not be read, in a few words."""
    from mcap.exceptions import EndOfFile, InvalidMagic, RecordLengthLimitExceeded  # noqa: PLC0415
    from mcap.stream_reader import CRCValidationError  # noqa: PLC0415

    if isinstance(exc, CRCValidationError):
        return "CRC mismatch"
    if isinstance(exc, EndOfFile):
        return "cut short"
    if isinstance(exc, InvalidMagic):
        return "not an MCAP file"
    if isinstance(exc, RecordLengthLimitExceeded):
        return "a record longer than the file"
    if "zstd" in type(exc).__name__.lower() or "lz4" in type(exc).__module__.lower():
        return "corrupt compressed data"
    return one_line(f"malformed record: {str(exc) or type(exc).__name__}")[:120]


def _where(found: Survey, reason: str) -> str:
    """The damage: the chunk it is in (the first one not read)."""
    if reason == "not an MCAP file":
        return reason
    return f"chunk {found.chunks + 1}, {reason}"


# --- what the bag should hold --------------------------------------------------------------


@dataclass
class _Expected:
    """The whole recording's extent as its summary or metadata.yaml states it."""

    chunks: int | None = None
    messages: int | None = None
    end: int | None = None  # ns

    def add_summary(self, summary: Any) -> None:
        stats = summary.statistics
        if stats is None:
            return
        self.chunks = (self.chunks or 0) + stats.chunk_count
        if self.messages is None or self.end is None:  # metadata.yaml has it for all files
            self.messages = (self.messages or 0) + stats.message_count
            self.end = max(self.end or 0, stats.message_end_time)


def _summary(file: Path) -> Any:
    """The file's summary section (None when it has none or it is damaged)."""
    from mcap.reader import SeekingReader  # noqa: PLC0415

    try:
        with file.open("rb") as stream:
            return SeekingReader(stream).get_summary()
    except Exception:  # a damaged summary is no summary
        return None


class _NoAliases(yaml.SafeLoader):
    """Safe YAML without aliases (rosbag2 writes none; an alias bomb gets no expansion)."""

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            raise yaml.YAMLError("YAML aliases are not allowed here")
        return super().compose_node(parent, index)


def _custom_data(text: str, inner: bool = False) -> tuple[dict[str, str], _Expected]:
    """rosbag2's ``custom_data`` (bag format version ≥ 6) and the recording's extent from the
    text of a metadata.yaml (its ``rosbag2_bagfile_information`` mapping; ``inner``: that
    mapping itself, as the MCAP's metadata record holds it)."""
    data = yaml.load(text, Loader=_NoAliases)  # a safe loader
    if not isinstance(data, dict):
        raise ValueError("expected a mapping")
    info = data.get("rosbag2_bagfile_information", data if inner else None)
    if not isinstance(info, dict):
        raise ValueError("rosbag2_bagfile_information: expected a mapping")
    custom = info.get("custom_data") or {}
    if not isinstance(custom, dict):
        raise ValueError("custom_data: expected a mapping")
    expected = _Expected()
    try:
        start = int(info["starting_time"]["nanoseconds_since_epoch"])
        expected.end = start + int(info["duration"]["nanoseconds"])
        expected.messages = int(info["message_count"])
    except (KeyError, TypeError, ValueError):
        expected = _Expected()
    return {str(k): str(v) for k, v in custom.items()}, expected


def _metadata_yaml(path: Path) -> tuple[dict[str, str], _Expected]:
    with path.open("rb") as f:
        raw = f.read(METADATA_LIMIT + 1)
    if len(raw) > METADATA_LIMIT:
        raise ValueError(f"larger than {METADATA_LIMIT} bytes")
    return _custom_data(raw.decode("utf-8"))


def _warning(found: Survey, damage: str | None, expected: _Expected,
             metadata_problem: str | None) -> str | None:
    """The one line saying what of the bag is missing (None: all of it was read)."""
    parts = [metadata_problem] if metadata_problem else []
    end = f"{found.end * NS:.3f} s"
    total = f" of {expected.end * NS:.3f} s" if expected.end else ""
    if damage is not None:
        if expected.chunks and damage.startswith("chunk "):
            number, _, reason = damage.partition(",")
            damage = f"{number} of {expected.chunks},{reason}"
        parts.append(f"damaged after t = {end} ({damage}): readable up to t = {end}{total}")
    elif expected.messages is not None and found.messages < expected.messages:
        parts.append(f"damaged: {found.messages} of {expected.messages} messages readable, "
                     f"up to t = {end}{total}")
    elif metadata_problem:
        parts.append(f"readable up to t = {end}")
    return "; ".join(parts) or None
