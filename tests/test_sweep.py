"""`awd sweep`: study files expanded and checked, runs on a Dask cluster equal to the same runs
made serially, resumable, a failing run a row, a killed worker costing no row, a cluster closed
in order and quietly."""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from awd_plant.physics.yaml_io import ConfigError, read_yaml
from awd_plant.runner.paths import config_dir
from awd_tools.studies.engine import close, local_client, run_study
from awd_tools.studies.results import JOURNAL
from awd_tools.studies.run import MACHINE_COLUMNS, run_one
from awd_tools.studies.study import SEED_PATH, lhs, load_study

BASE = """\
scenario: mu_transition
layout: haldex
ecu: haldex
duration: {duration}
"""


def study_file(tmp_path: Path, body: str, duration: float = 0.5, name: str = "s.yaml") -> Path:
    path = tmp_path / name
    path.write_text(BASE.format(duration=duration) + body, encoding="utf-8")
    return path


def table(out: Path) -> list[dict]:
    return pq.read_table(out / "results.parquet").to_pylist()


def kpis(row: dict) -> dict:
    return {k: v for k, v in row.items() if k not in MACHINE_COLUMNS}


@pytest.fixture(scope="module")
def client():
    c = local_client(2)
    yield c
    close(c)


# --- expansion --------------------------------------------------------------------------------

def test_grid_times_seeds_is_every_combination_once(tmp_path):
    path = study_file(tmp_path, """\
grid:
  calibration.max_torque: [300, 600, 1200]
  road.default: [ice, dry]
seeds: [4, 9]
""")
    study = load_study(path)
    assert len(study.runs) == 12
    assert [r["index"] for r in study.runs] == list(range(12))
    combos = {(r["varied"]["calibration.max_torque"], r["varied"]["road.default"],
               r["varied"][SEED_PATH]) for r in study.runs}
    assert combos == {(t, s, seed) for t in (300, 600, 1200) for s in ("ice", "dry")
                      for seed in (4, 9)}
    assert len({r["run_id"] for r in study.runs}) == 12
    run = study.runs[0]
    assert run["overrides"] == {"calibration": {"max_torque": 300},
                                "scenario": {"road.default": "ice"},
                                "vehicle": {"sensors.seed": 4}}


@pytest.mark.parametrize("n,dims", [(1, 1), (7, 3), (40, 2)])
def test_latin_hypercube_hits_each_stratum_once_per_dimension(n, dims):
    points = lhs(n, dims, np.random.default_rng(3))
    assert points.shape == (n, dims)
    for d in range(dims):
        assert sorted(np.floor(points[:, d] * n).astype(int)) == list(range(n))


def test_sample_is_reproducible_from_its_seed_and_stays_in_its_ranges(tmp_path):
    def sample(seed: int, method: str = "lhs") -> list[tuple]:
        path = study_file(tmp_path, f"""\
sample:
  method: {method}
  runs: 6
  seed: {seed}
  ranges:
    vehicle.mass: [1500, 2100]
    road.default: {{values: [ice, snow, dry]}}
""", name=f"s{seed}{method}.yaml")
        return [(r["varied"]["vehicle.mass"], r["varied"]["road.default"])
                for r in load_study(path).runs]

    first = sample(1)
    assert first == sample(1)
    assert first != sample(2)
    assert all(1500 <= m < 2100 and s in ("ice", "snow", "dry") for m, s in first)
    # the strata of the mass: one run in each sixth of [1500, 2100)
    assert sorted(int((m - 1500) // 100) for m, _ in first) == list(range(6))
    assert sample(1, "random") != first


# --- refusals -------------------------------------------------------------------------------

@pytest.mark.parametrize("body,wanted", [
    ("grid:\n  calibration.kpp: [30]\n", ["grid", "calibration.kpp", "field 'kpp'",
                                          "unknown key"]),
    ("grid:\n  vehicle.masss: [1500]\n", ["grid", "vehicle.masss", "field 'masss'"]),
    ("grid:\n  road.segments[7].surface: [dry]\n", ["grid", "road.segments[7].surface",
                                                    "no [7]"]),
    ("grid:\n  calibration.max_torque: [abc]\n", ["grid", "calibration.max_torque",
                                                  "expected a finite number, got 'abc'"]),
    ("grid:\n  vehicle.mass: [heavy]\n", ["grid", "vehicle.mass", "field 'mass'"]),
    ("grid:\n  road.default: [tarmac]\n", ["grid", "road.default", "unknown surface"]),
    ("grid:\n  calibration.max_torque: []\n", ["grid", "calibration.max_torque", "empty"]),
    ("grid:\n  calibration.max_torque: 300\n", ["grid", "calibration.max_torque",
                                                "expected a list"]),
    ("sample:\n  runs: 4\n  ranges:\n    vehicle.mass: [1500, 1500]\n",
     ["sample.ranges", "vehicle.mass", "empty range"]),
    ("max_runs: 5\ngrid:\n  calibration.max_torque: [300, 600, 1200]\nseeds: [1, 2]\n",
     ["max_runs", "6 runs", "max_runs 5"]),
    ("grid:\n  calibration..kp: [1]\n", ["grid", "calibration..kp", "joined by '.'"]),
    ("set:\n  driver.throttle: 2.0\n", ["driver", "throttle", "expected values in [0, 1]"]),
    ("grids:\n  calibration.kp: [1]\n", ["field 'grids'", "unknown key"]),
])
def test_a_bad_study_is_refused_naming_the_file_and_field(tmp_path, body, wanted):
    path = study_file(tmp_path, body)
    with pytest.raises(ConfigError) as err:  # StudyError is one
        load_study(path)
    text = str(err.value)
    assert "\n" not in text
    assert text.startswith(str(path))
    for part in wanted:
        assert part in text, text


def test_overrides_reach_the_run_and_the_row():
    spec = {"run_id": "r", "index": 0, "scenario": "mu_transition", "layout": "haldex",
            "ecu": "haldex", "calibration": "haldex", "duration": 2.0,
            "overrides": {"scenario": {"road.default": "dry"}}}
    free = run_one(spec)
    capped = run_one({**spec, "overrides": {**spec["overrides"],
                                            "calibration": {"max_torque": 150.0}},
                      "varied": {"calibration.max_torque": 150.0}})
    assert free["status"] == capped["status"] == "ok"
    assert free["peak_coupling_torque_Nm"] > 150.0 * 1.05
    assert capped["peak_coupling_torque_Nm"] <= 150.0 * 1.05
    assert capped["calibration.max_torque"] == 150.0
    heavy = run_one({**spec, "overrides": {**spec["overrides"], "vehicle": {"mass": 3000}}})
    assert heavy["final_speed_mps"] < free["final_speed_mps"]


# --- running ----------------------------------------------------------------------------------

MIXED = """\
grid:
  calibration.max_torque: [300, 1200]
  road.default: [ice, snow, dry]
seeds: [1, 2]
"""


def test_a_cluster_gives_exactly_the_serial_kpis(tmp_path, client):
    study = load_study(study_file(tmp_path, MIXED))
    serial = run_study(study, tmp_path / "serial", serial=True)
    spread = run_study(study, tmp_path / "cluster", client)
    assert serial.ran == spread.ran == len(study.runs) == 12
    a, b = table(tmp_path / "serial"), table(tmp_path / "cluster")
    assert [r["run_id"] for r in a] == [r["run_id"] for r in b]
    assert all(r["status"] == "ok" for r in a + b)
    assert [kpis(r) for r in a] == [kpis(r) for r in b]
    assert len({r["worker"] for r in b}) == 2  # both workers took runs
    # the seeds matter: the same cell with another noise seed is another result
    assert kpis(a[0]) != kpis(a[1])


def test_a_resume_makes_only_the_runs_not_finished(tmp_path):
    study = load_study(study_file(tmp_path, MIXED))
    made = []

    def stop_after_three(row):
        made.append(row["run_id"])
        if len(made) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(study, tmp_path / "out", serial=True, on_row=stop_after_three)
    assert len(table(tmp_path / "out")) == 3  # the table is written on Ctrl-C too
    again = []
    summary = run_study(study, tmp_path / "out", serial=True,
                        on_row=lambda row: again.append(row["run_id"]))
    assert summary.skipped == 3 and summary.ran == len(again) == len(study.runs) - 3
    assert not set(made) & set(again)
    rows = table(tmp_path / "out")
    assert sorted(r["run_id"] for r in rows) == sorted(r["run_id"] for r in study.runs)


def test_another_study_is_refused_in_a_study_folder(tmp_path):
    run_study(load_study(study_file(tmp_path, "grid:\n  road.default: [ice]\n")),
              tmp_path / "out", serial=True)
    other = load_study(study_file(tmp_path, "grid:\n  road.default: [dry]\n", name="o.yaml"))
    with pytest.raises(ValueError, match="holds another study"):
        run_study(other, tmp_path / "out", serial=True)


def test_a_failing_run_is_a_row_with_its_error(tmp_path, client):
    study = load_study(study_file(tmp_path, "grid:\n  road.default: [ice, dry]\n"))
    broken = {**study.runs[1], "run_id": "broken", "index": 2, "scenario": "no_such_scenario"}
    study = replace(study, runs=(*study.runs, broken))
    summary = run_study(study, tmp_path / "out", client)
    rows = table(tmp_path / "out")
    assert summary.failed == 1 and len(rows) == 3
    assert [r["status"] for r in rows] == ["ok", "ok", "failed"]
    assert "no_such_scenario" in rows[2]["error"] and rows[2]["final_speed_mps"] is None
    assert rows[0]["error"] is None


def test_killing_a_worker_mid_study_loses_and_repeats_no_row(tmp_path):
    study = load_study(study_file(tmp_path, MIXED, duration=1.5))
    c = local_client(2)
    try:
        pids = list(c.run(os.getpid).values())
        killed = []

        def kill_one(row):
            # the worker that did not make the first row: it is running a run right now, so
            # the kill lands mid-run and that run must be retried
            if not killed:
                other = next(p for p in pids if str(p) != row["worker"].rpartition(":")[2])
                os.kill(other, signal.SIGKILL)
                killed.append(other)

        summary = run_study(study, tmp_path / "out", c, on_row=kill_one)
    finally:
        close(c)
    assert killed
    rows = table(tmp_path / "out")
    ids = [r["run_id"] for r in rows]
    assert sorted(ids) == sorted(r["run_id"] for r in study.runs)
    journal = (tmp_path / "out" / JOURNAL).read_text().splitlines()
    assert len(journal) == summary.ran == len(study.runs)  # each run journalled once
    assert len({json.loads(line)["run_id"] for line in journal}) == len(study.runs)
    assert all(r["status"] == "ok" for r in rows)


def test_a_recorded_study_writes_one_bag_per_run(tmp_path):
    study = load_study(study_file(tmp_path, "record: true\ngrid:\n  road.default: [ice, dry]\n",
                                  duration=0.3))
    run_study(study, tmp_path / "out", serial=True)
    rows = table(tmp_path / "out")
    bags = sorted((tmp_path / "out" / "bags").iterdir())
    assert [r["bag"] for r in rows] == [str(b) for b in bags] and len(bags) == 2
    assert all((b / "metadata.yaml").is_file() for b in bags)


def test_a_recorded_run_keeps_the_calibration_its_bag_names(tmp_path):
    """An overridden calibration is a file beside the run's bag, the one its metadata names
    (not a temporary file gone after the run), holding the run's values; a resume keeps it."""
    from awd_tools.bags.info import read_info  # noqa: PLC0415

    study = load_study(study_file(tmp_path, "record: true\ngrid:\n  calibration.max_torque: "
                                            "[300, 900]\n", duration=0.3))
    run_study(study, tmp_path / "out", serial=True)
    bags = sorted(p for p in (tmp_path / "out" / "bags").iterdir() if p.is_dir())
    named = [Path(read_info(b).metadata["calibration"]) for b in bags]
    assert named == [b.with_name(b.name + ".calibration.yaml") for b in bags]
    assert [read_yaml(p)["max_torque"] for p in named] == [300, 900]
    # and what the study changed, in its metadata: the overrides by file and the run's id
    infos = [read_info(b).metadata for b in bags]
    assert [json.loads(i["overrides"])["calibration"] for i in infos] == [
        {"max_torque": 300}, {"max_torque": 900}]
    assert [i["study_run"] for i in infos] == [r["run_id"] for r in sorted(
        table(tmp_path / "out"), key=lambda r: r["index"])]
    assert read_yaml(named[0])["kp"] == read_yaml(config_dir() / "ecu" / "haldex.yaml")["kp"]
    assert run_study(study, tmp_path / "out", serial=True).ran == 0
    # the study folder moved elsewhere: regress finds the calibration beside the bag, says so
    from awd_tools.bags.regress import regress  # noqa: PLC0415

    (tmp_path / "out").rename(tmp_path / "moved")
    moved = tmp_path / "moved" / "bags" / bags[1].name
    result = regress(moved)
    assert result.calibration == str(moved.with_name(moved.name + ".calibration.yaml"))
    assert result.within(0.0) and "is not there: using" in result.warning


def test_a_rows_config_hash_is_its_bags(tmp_path):
    """results.parquet's config_hash is the bag's metadata config_hash of the same run: the
    files it was built from, an overridden calibration the copy beside the bag (so two
    torque limits, two hashes); the same run unrecorded has the same value."""
    from awd_tools.bags.info import read_info  # noqa: PLC0415

    body = "grid:\n  calibration.max_torque: [300, 900]\n  road.default: [ice]\n"
    study = load_study(study_file(tmp_path, "record: true\n" + body, duration=0.2))
    run_study(study, tmp_path / "out", serial=True)
    rows = table(tmp_path / "out")
    assert [r["config_hash"] for r in rows] == [
        read_info(r["bag"]).metadata["config_hash"] for r in rows]
    assert len({r["config_hash"] for r in rows}) == 2
    plain = load_study(study_file(tmp_path, body, duration=0.2, name="plain.yaml"))
    run_study(plain, tmp_path / "plain", serial=True)
    assert [r["config_hash"] for r in table(tmp_path / "plain")] == [
        r["config_hash"] for r in rows]
    # a run that fails before it is built has the value all the same (from its spec)
    broken = replace(plain, runs=({**plain.runs[0], "scenario": "no_such_scenario"},))
    run_study(broken, tmp_path / "broken", serial=True)
    assert [r["config_hash"] for r in table(tmp_path / "broken")] == [rows[0]["config_hash"]]


def test_a_malformed_cluster_address_is_one_line(tmp_path, capsys):
    """`--address foo` (no port): refused in one line naming the option and what it expects,
    no traceback (dask's own ValueError)."""
    from awd_tools.cli import main  # noqa: PLC0415

    study = Path(__file__).resolve().parent.parent / "config/studies/haldex_mu_sweep.yaml"
    assert main(["sweep", str(study), "--address", "foo", "--out", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: --address foo: ")
    assert "expected a running Dask scheduler" in err


# --- closing the cluster ----------------------------------------------------------------------

class Records(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.NOTSET)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


def test_close_closes_the_client_then_the_cluster_with_its_loggers_quiet():
    """What distributed, tornado and asyncio log while the cluster closes (CommClosedError
    tracebacks from a comm closed under a heartbeat) is not emitted; the client is closed
    before the cluster, the cluster also when the client's close fails; the loggers' levels
    are restored after."""
    c = local_client(1)
    cluster, order, seen = c.cluster, [], Records()
    loggers = [logging.getLogger(name) for name in ("distributed", "distributed.comm.tcp",
                                                     "tornado", "tornado.application",
                                                     "asyncio")]
    levels = [logger.level for logger in loggers]
    client_close, cluster_close = c.close, cluster.close

    def noisy(name, closing):
        def close_it(*args, **kwargs):
            order.append(name)
            for logger in (logging.getLogger("distributed.comm.tcp"),
                           logging.getLogger("tornado.application"),
                           logging.getLogger("asyncio")):
                logger.error("Traceback (most recent call last): ... CommClosedError")
            closing(*args, **kwargs)
            if name == "client" and order.count(name) == 1:  # not again in Client.__del__
                raise OSError("the client's close failed")
        return close_it

    for logger in loggers:
        logger.addHandler(seen)
    try:
        c.close, cluster.close = noisy("client", client_close), noisy("cluster", cluster_close)
        with pytest.raises(OSError, match="close failed"):
            close(c)
    finally:
        for logger in loggers:
            logger.removeHandler(seen)
    assert order == ["client", "cluster"]
    assert c.status == "closed" and cluster.status.name == "closed"
    assert [r.getMessage() for r in seen.records] == []
    assert [logger.level for logger in loggers] == levels


def test_a_sweep_on_two_workers_prints_no_traceback(tmp_path):
    """The command's stderr, start to exit (the cluster's teardown included): the summary
    line only."""
    study = study_file(tmp_path, "grid:\n  road.default: [ice, snow, wet, dry]\n", duration=0.3)
    done = subprocess.run([sys.executable, "-m", "awd_tools.cli", "sweep", str(study),
                           "--workers", "2", "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr and "CommClosedError" not in done.stderr
    assert done.stderr.splitlines() == [line for line in done.stderr.splitlines()
                                        if line.startswith("s: 4/4 runs")]
