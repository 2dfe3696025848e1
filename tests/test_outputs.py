"""Where `awd` writes: the run's summary plot inside its bag, nothing overwritten, generated
bag names safe and unique, and every output that cannot be written refused in one line before
the work (exit 2)."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from awd_plant.ros.recorder import BagExistsError, claim_bag, open_bag
from awd_tools.cli import main
from awd_tools.cli.run import bag_folder
from awd_tools.outputs import safe_name
from conftest import ROOT, record

BIN = Path(sys.executable).parent


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    return record(tmp_path_factory.mktemp("outputs") / "bag", duration=0.5)


def _one_error(capsys, *prefixes: str) -> str:
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    assert all(p in err for p in prefixes), err
    return err


def test_the_summary_plot_is_inside_the_bag_and_the_readers_accept_it(tmp_path, capsys):
    """`--out victim` leaves victim.png alone; `--out pic.png` is a bag directory like any
    other; rosbags, the mcap reader and `awd info` read a bag with its summary.png."""
    from mcap.reader import make_reader  # noqa: PLC0415
    from rosbags.highlevel import AnyReader  # noqa: PLC0415

    victim = tmp_path / "victim.png"
    victim.write_bytes(b"precious")
    bag = record(tmp_path / "victim", duration=0.3)
    assert victim.read_bytes() == b"precious"
    assert (bag / "summary.png").stat().st_size > 10_000
    assert sorted(p.name for p in bag.iterdir()) == ["metadata.yaml", "summary.png",
                                                     "victim.mcap"]
    pic = record(tmp_path / "pic.png", duration=0.3)
    assert pic.is_dir() and (pic / "summary.png").is_file()
    with AnyReader([bag]) as reader:
        assert sum(1 for _ in reader.messages()) == reader.message_count > 0
    with (bag / "victim.mcap").open("rb") as f:
        assert sum(1 for _ in make_reader(f, validate_crcs=True).iter_messages()) > 0
    capsys.readouterr()
    assert main(["info", str(bag)]) == 0 and not capsys.readouterr().err


def test_every_chunk_carries_its_crc(bag):
    from mcap.records import Chunk  # noqa: PLC0415
    from mcap.stream_reader import StreamReader  # noqa: PLC0415

    (mcap,) = bag.glob("*.mcap")
    with mcap.open("rb") as f:
        chunks = [r for r in StreamReader(f, emit_chunks=True).records if isinstance(r, Chunk)]
    assert chunks and all(c.uncompressed_crc != 0 for c in chunks)


@settings(max_examples=200, deadline=None, database=None)
@given(st.text(max_size=80))
def test_generated_names_are_one_safe_component(text):
    name = safe_name(text)
    assert name and "/" not in name and "\\" not in name and ".." not in name
    assert not name.startswith((".", "-")) and name.isprintable() and len(name) <= 64


@pytest.mark.parametrize("scenario", ["../x", "/etc/x", "a/../../b", "x\n\x1b[2Jy", "..", ""])
def test_a_hostile_scenario_name_keeps_the_default_bag_in_bags(tmp_path, monkeypatch, scenario):
    """The default bag is bags/<name>, whatever the scenario calls itself, and two runs in
    the same second get two bags (-2)."""
    monkeypatch.setenv("AWD_CONFIG_DIR", str(tmp_path / "config"))
    args = argparse.Namespace(out=None, ecu="haldex")
    first = bag_folder(args, scenario, "haldex")
    second = bag_folder(args, scenario, "haldex")
    bags = tmp_path / "bags"
    assert first.parent == bags and second.parent == bags and first != second
    assert second.name.startswith(first.name) and second.name.endswith("-2")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bags"]


def test_concurrent_claims_of_one_name_get_distinct_bags(tmp_path):
    """Eight runs of one scenario in one second (threads racing on one name): eight bags."""
    from concurrent.futures import ThreadPoolExecutor  # noqa: PLC0415

    base = tmp_path / "bags" / "mu_transition-haldex-haldex-20260101-000000"
    with ThreadPoolExecutor(8) as pool:
        paths = list(pool.map(lambda _: claim_bag(base, unique=True), range(8)))
    assert len(set(paths)) == 8
    assert sorted(p.name for p in paths) == sorted(
        [base.name, *(f"{base.name}-{k}" for k in range(2, 9))])


def test_an_existing_or_concurrently_created_bag_is_never_written_into(tmp_path):
    """The directory is the claim: of two writers of one path, the second is refused."""
    path = tmp_path / "bag"
    claimed = claim_bag(path)
    with pytest.raises(BagExistsError):
        claim_bag(path)
    writer = open_bag(claimed, {"x": "1"})
    with pytest.raises(BagExistsError):
        open_bag(claimed, {"x": "2"})  # the claim was taken: as if another run made it
    writer.close()
    assert (path / "metadata.yaml").is_file()


def test_two_runs_into_one_out_at_once(tmp_path):
    """Started together: one records (exit 0, a complete bag), the other exits 2 with one
    line, before recording anything."""
    out = tmp_path / "same"
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}
    cmd = [str(BIN / "awd"), "run", "mu_transition", "--transport", "direct", "--duration",
           "0.5", "--out", str(out), "--json"]
    procs = [subprocess.Popen(cmd, env=env, cwd=ROOT, stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = sorted((p.wait(timeout=120), p.stderr.read()) for p in procs)
    (win, _), (lose, err) = results
    assert (win, lose) == (0, 2)
    assert err.startswith("error: --out") and err.count("\n") == 1, err
    from awd_tools.bags.info import read_info  # noqa: PLC0415

    info = read_info(out)
    assert info.warning is None and info.end == pytest.approx(0.5)


def _blocked(tmp_path: Path) -> Path:
    """A file where a folder is expected."""
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    return blocker


def test_outputs_that_cannot_be_written_are_refused_before_the_work(bag, tmp_path, capsys):
    blocker = _blocked(tmp_path)
    assert main(["run", "mu_transition", "--transport", "direct", "--out",
                 str(blocker / "bag")]) == 2
    _one_error(capsys, "--out", "is not a directory")
    assert main(["analyze", str(bag), "--csv", str(blocker / "dir")]) == 2
    _one_error(capsys, "--csv", "is not a directory")
    assert main(["analyze", str(bag), "--plots", str(blocker)]) == 2
    _one_error(capsys, "--plots", "is not a directory")
    assert main(["compare", str(bag), "--plots", str(blocker / "x")]) == 2
    _one_error(capsys, "--plots", "is not a directory")
    assert main(["rig", "open_ideal", "--plot", str(blocker / "x.png")]) == 2
    _one_error(capsys, "--plot", "is not a directory")
    assert blocker.read_text() == "not a directory"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes anywhere")
def test_a_read_only_folder_is_refused(bag, tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o555)
    assert main(["analyze", str(bag), "--csv", str(locked)]) == 2
    _one_error(capsys, "--csv", "permission denied")
    assert main(["rig", "open_ideal", "--plot", str(locked / "x.png")]) == 2
    _one_error(capsys, "--plot", "permission denied")


def test_existing_artefacts_are_never_overwritten(bag, tmp_path, capsys):
    csv = tmp_path / "series.csv"
    csv.write_text("mine")
    assert main(["analyze", str(bag), "--csv", str(tmp_path)]) == 2
    _one_error(capsys, "--csv", "refusing to overwrite")
    plot = tmp_path / "rig.png"
    plot.write_text("mine")
    assert main(["rig", "open_ideal", "--plot", str(plot)]) == 2
    _one_error(capsys, "--plot", "refusing to overwrite")
    (tmp_path / "compare.png").write_text("mine")
    assert main(["compare", str(bag), "--plots", str(tmp_path)]) == 2
    _one_error(capsys, "--plots", "refusing to overwrite")
    assert {p.read_text() for p in (csv, plot, tmp_path / "compare.png")} == {"mine"}
    # a missing parent is created: the artefact is new
    assert main(["rig", "open_ideal", "--plot", str(tmp_path / "new" / "rig.png")]) == 0
    assert (tmp_path / "new" / "rig.png").stat().st_size > 10_000
