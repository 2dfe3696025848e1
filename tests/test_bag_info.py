"""`awd info`: topics, counts, time span and metadata of a bag — complete, killed mid-run
(SIGKILL: no metadata.yaml, a cut MCAP), or not a bag at all."""

from __future__ import annotations

import json
import os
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
