"""`awd info`: topics, counts, time span and metadata of a bag — complete, killed mid-run
(SIGKILL: no metadata.yaml, a cut MCAP), or not a bag at all."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from awd_tools.bags.info import read_info
from awd_tools.cli import main
from conftest import ROOT, record

BIN = Path(sys.executable).parent


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    return record(tmp_path_factory.mktemp("info") / "bag", duration=0.5)


def test_info_of_a_complete_bag(bag, capsys):
    capsys.readouterr()
    assert main(["info", str(bag), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    counts = {t["name"]: t["count"] for t in info["topics"]}
    assert counts["/vehicle/wheel_states"] == 50 and counts["/ecu/haldex/pressure"] == 50
    assert counts["/clock"] == 50
    assert info["start_s"] == pytest.approx(0.01) and info["end_s"] == pytest.approx(0.5)
    meta = info["metadata"]
    assert meta["scenario"] == "mu_transition" and meta["layout"] == "haldex"
    assert meta["ecu"] == "haldex" and meta["transport"] == "direct"
    assert meta["calibration"].endswith("config/ecu/haldex.yaml")
    assert len(meta["config_hash"]) == 16 and meta["version"]
    assert info["warning"] is None
    assert main(["info", str(bag)]) == 0
    text = capsys.readouterr().out
    assert "/vehicle/wheel_states" in text and "sensor_msgs/msg/JointState" in text


def test_info_of_a_recording_killed_mid_run(tmp_path, capsys):
    out = tmp_path / "killed"
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}
    # 120 s of sim time (> 10 s of wall time): the kill lands mid-run
    proc = subprocess.Popen([str(BIN / "awd"), "run", "mu_transition", "--layout", "haldex",
                             "--ecu", "haldex", "--duration", "120", "--out", str(out)],
                            env=env, cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while sum(p.stat().st_size for p in out.glob("*.mcap")) < 150_000:
        assert proc.poll() is None, "the run ended before it could be killed"
        assert time.monotonic() < deadline, "the run did not record"
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert not (out / "metadata.yaml").exists()
    info = read_info(out)
    assert 0.0 < info.end < 120.0 and info.messages > 100
    assert "did not finish" in info.warning
    assert main(["info", str(out)]) == 0
    assert "warning" in capsys.readouterr().err


@pytest.mark.parametrize("make", ["empty_dir", "garbage", "empty_file", "missing"])
def test_not_a_bag_is_one_clear_line_and_exit_2(tmp_path, capsys, make):
    path = tmp_path / ("x.mcap" if make in ("garbage", "empty_file") else "x")
    if make == "empty_dir":
        path.mkdir()
    elif make == "garbage":
        path.write_bytes(b"this is not an MCAP file at all" * 10)
    elif make == "empty_file":
        path.write_bytes(b"")
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {path}") and err.count("\n") == 1 and "Traceback" not in err


@pytest.fixture(scope="module")
def chunked(tmp_path_factory):
    """A bag of three MCAP chunks (4.5 s, direct)."""
    return record(tmp_path_factory.mktemp("chunked") / "bag", duration=4.5)


def _chunk_spans(bag: Path) -> list[tuple[int, int]]:
    """(start, end) byte offsets of each chunk record's compressed data in the bag's MCAP."""
    from mcap.reader import SeekingReader  # noqa: PLC0415

    (mcap,) = bag.glob("*.mcap")
    with mcap.open("rb") as f:
        summary = SeekingReader(f).get_summary()
    return [(c.chunk_start_offset + 60, c.chunk_start_offset + c.chunk_length)
            for c in summary.chunk_indexes]


def _damaged(chunked: Path, tmp_path: Path, positions: list[int]) -> Path:
    bag = tmp_path / "damaged"
    shutil.copytree(chunked, bag)
    (mcap,) = bag.glob("*.mcap")
    data = bytearray(mcap.read_bytes())
    for p in positions:
        data[p] ^= 0x5A
    mcap.write_bytes(bytes(data))
    return bag


@pytest.mark.parametrize("tool", ["info", "analyze", "compare", "regress"])
def test_flipped_bytes_are_named_alike_by_every_tool(chunked, tmp_path, capsys, tool):
    """20 bytes flipped in the second chunk: each tool reads the first chunk only and says so
    in one line — the chunk, why, and how much of the recording is left."""
    start, _ = _chunk_spans(chunked)[1]
    bag = _damaged(chunked, tmp_path, list(range(start + 100, start + 120)))
    capsys.readouterr()
    argv = {"info": ["info", str(bag), "--json"], "analyze": ["analyze", str(bag), "--json"],
            "compare": ["compare", str(bag), str(chunked), "--json"],
            "regress": ["regress", str(bag), "--json"]}[tool]
    assert main(argv) == 0
    captured = capsys.readouterr()
    (line,) = captured.err.splitlines()
    first = read_info(chunked)
    assert line.startswith(f"warning: {bag}: damaged after t = ")
    assert "(chunk 2 of 3, " in line and f"of {first.end:.3f} s" in line
    out = json.loads(captured.out)
    if tool == "info":
        assert 0.5 < out["end_s"] < 0.8 * first.end
    elif tool == "analyze":
        assert 50 < out["frames"] < 0.8 * 450
    elif tool == "compare":
        assert out[0]["frames"] < out[1]["frames"] == 450
    else:
        assert out["within"] and 50 < out["actuators"][0]["frames"] < 0.8 * 450


def test_a_crc_mismatch_is_named(chunked, tmp_path):
    """A chunk whose records decompress but do not match its CRC (here the stored CRC is
    changed, so the compression cannot tell): the CRC check stops the reading there."""
    from mcap.reader import SeekingReader  # noqa: PLC0415

    (mcap,) = chunked.glob("*.mcap")
    with mcap.open("rb") as f:
        second = SeekingReader(f).get_summary().chunk_indexes[1]
    crc_at = second.chunk_start_offset + 1 + 8 + 8 + 8 + 8  # opcode, length, times, size
    bag = _damaged(chunked, tmp_path, [crc_at])
    info = read_info(bag)
    assert "(chunk 2 of 3, CRC mismatch)" in info.warning
    assert info.end < 0.8 * read_info(chunked).end


def test_a_broken_metadata_yaml_falls_back_to_the_mcap(chunked, tmp_path, capsys):
    """metadata.yaml is not YAML (or an alias bomb): the MCAP's own copy of the metadata is
    used, everything is read, one warning line says so."""
    for text in ("{{{ not yaml", "a: &a [1, 1]\nb: &b [*a, *a]\n"):
        bag = tmp_path / f"meta{len(text)}"
        shutil.copytree(chunked, bag)
        (bag / "metadata.yaml").write_text(text)
        info = read_info(bag)
        assert info.metadata["ecu"] == "haldex" and info.messages == read_info(chunked).messages
        assert info.warning.startswith("metadata.yaml is unreadable")
        capsys.readouterr()
        assert main(["analyze", str(bag), "--json"]) == 0
        assert capsys.readouterr().err.count("\n") == 1
