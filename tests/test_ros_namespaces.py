"""Namespaces: every node creates its topics relative, so a namespace moves a whole car (its
/clock and /diagnostics too); the shipped params files work in any namespace; two cars share
one domain without cross-talk; the ``plant`` executable runs the real-time transport."""

from __future__ import annotations

import contextlib
import json
import os
import re
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import rclpy
import yaml
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.validate_namespace import validate_namespace
from test_ros_isolation import _messages
from test_ros_processes import plant_and_ecu

from awd_ecu.ros.node import EcuNode
from awd_plant.ros.domain import reserved_domain, ros_namespace
from awd_plant.ros.lockstep import run_lockstep
from awd_plant.ros.node import PlantNode
from awd_tools.bags.info import read_info
from awd_tools.cli import main
from conftest import ROOT

BIN = Path(sys.executable).parent
# every params file shipped (config/ and, through the symlink, the ament package's share/)
PARAMS_FILES = sorted(p for p in (ROOT / "config").glob("*.yaml")
                      if "ros__parameters" in p.read_text(encoding="utf-8"))
NODES = {"plant": PlantNode, "ecu": EcuNode}


@pytest.mark.parametrize("text", ["car1", "/car1", "/fleet/car_1", "_x", "/", "1car", "car-1",
                                  "/car1/", "//car1", "car 1", "", "/fleet//car1", "c" * 201,
                                  "/fleet/2car"])
def test_a_namespace_is_accepted_exactly_when_ros_accepts_it(text):
    """ros_namespace (used by ``awd run --namespace``) against rclpy's own validator, on the
    absolute form; ours also caps the length at 200 characters (the lock file's name)."""
    absolute = text if text.startswith("/") else f"/{text}"
    try:
        validate_namespace(absolute)
        ros_ok = bool(text) and len(text) <= 200
    except Exception:  # rclpy's InvalidNamespaceException
        ros_ok = False
    if ros_ok:
        assert ros_namespace(text) == absolute
    else:
        with pytest.raises(ValueError, match=f"^expected a ROS namespace .*, got "
                                             f"{re.escape(repr(text))}$"):
            ros_namespace(text)


def test_awd_run_namespace_errors_name_the_option(capsys):
    assert main(["run", "coast_down", "--namespace", "car-1", "--no-bag"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) <= 2 and "argument --namespace: expected a ROS namespace" in err[-1]
    assert "got 'car-1'" in err[-1]
    assert main(["run", "coast_down", "--transport", "direct", "--namespace", "car1",
                 "--duration", "0.1", "--no-bag"]) == 2
    assert ("--namespace needs a ROS transport (lockstep or realtime), got --transport direct"
            in capsys.readouterr().err)


def _file_params(path: Path) -> dict[str, dict[str, object]]:
    """{node name: its parameters} of a params file keyed ``/**/<node>``."""
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    return {key.rpartition("/")[2]: value["ros__parameters"] for key, value in data.items()}


def _as_rcl(value: object) -> object:
    """A params file's value as rcl reads it: ``3.0e6`` is a string to PyYAML (YAML 1.1
    wants the exponent's sign), a double to rcl's parser."""
    if isinstance(value, list):
        return [_as_rcl(v) for v in value]
    if isinstance(value, str) and re.fullmatch(r"[-+]?\d+(\.\d*)?[eE][-+]?\d+", value):
        return float(value)
    return value


@pytest.mark.parametrize("namespace", ["", "/car1", "/fleet/car1"])
@pytest.mark.parametrize("path", PARAMS_FILES, ids=lambda p: p.name)
def test_every_params_file_reaches_its_node_at_the_root_and_in_a_namespace(path, namespace):
    """A node in any namespace takes every value of its shipped params file (a plain
    ``plant:`` key matched /plant only), and its topics resolve in the namespace."""
    assert set(_file_params(path)) <= set(NODES)
    ctx = Context()
    rclpy.init(context=ctx, args=["--ros-args", "--params-file", str(path)])
    try:
        for name, params in _file_params(path).items():
            node = NODES[name](context=ctx, namespace=namespace)
            try:
                assert node.get_fully_qualified_name() == f"{namespace}/{name}"
                for key, value in params.items():
                    got = node.get_parameter(key).value
                    assert (list(got) if isinstance(value, list) else got) == _as_rcl(value), key
                if name == "plant":
                    assert (node.pub["wheel_states"].topic_name
                            == f"{namespace}/vehicle/wheel_states")
                    assert node.pub["clock"].topic_name == f"{namespace}/clock"
                    assert node.ack_subscription.topic_name == f"{namespace}/ecu/ack"
                else:
                    assert node.ack.topic_name == f"{namespace}/ecu/ack"
                    assert node.diag.topic_name == f"{namespace}/diagnostics"
            finally:
                node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)


def test_the_plants_transport_parameter_is_checked_and_read_only():
    ctx = Context()
    rclpy.init(context=ctx, args=[])
    try:
        with pytest.raises(ValueError, match=r"parameter 'transport': expected one of "
                                             r"lockstep, realtime .*, got 'direct'"):
            PlantNode(context=ctx, parameter_overrides=[Parameter("transport", value="direct")])
        node = PlantNode(context=ctx, parameter_overrides=[
            Parameter("transport", value="realtime")])
        try:
            assert node.realtime and node.transport == "realtime"
            result = node.set_parameters([Parameter("transport", value="lockstep")])[0]
            assert not result.successful and node.realtime
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)


def test_a_named_domain_is_reserved_per_namespace(tmp_path, monkeypatch):
    """Two namespaces share a named domain, the same namespace twice is refused, and a
    domain with a namespaced run on it is never picked as a free one (nor the reverse)."""
    monkeypatch.setenv("AWD_DOMAIN_LOCK_DIR", str(tmp_path))  # this test's locks only
    monkeypatch.setenv("ROS_DOMAIN_ID", "0")
    with reserved_domain(101, "car1") as car1, reserved_domain(101, "/car2") as car2:
        assert car1 == car2 == 101
        with pytest.raises(ValueError, match="domain 101: another awd run holds it now in the "
                                             "namespace /car1"), reserved_domain(101, "/car1"):
            pass
        with reserved_domain() as free:
            assert free == 100  # 101 is taken by the two cars
            with pytest.raises(ValueError, match="domain 100: another awd run holds it now"), \
                    reserved_domain(100, "/car3"):
                pass
    with reserved_domain(101, "/car1"):  # released: free again
        pass


def _car_topics(car: str) -> set[str]:
    """Names the car's plant, ECU and recorder create, in its namespace."""
    return {f"/{car}/{topic}" for topic in ("vehicle/wheel_states", "clock", "diagnostics",
                                           "ecu/ack", "ecu/haldex/pressure", "ecu/estimate")}


def _wait_for_topics(observer: Node, topics: set[str],
                     procs: list[subprocess.Popen]) -> set[str]:
    """The graph's topic names once all ``topics`` are among them (while ``procs`` run)."""
    while all(p.poll() is None for p in procs):
        names = {name for name, _ in observer.get_topic_names_and_types()}
        if topics <= names:
            return names
        time.sleep(0.02)
    pytest.fail(f"{topics} never appeared: {[p.communicate()[1] for p in procs]}")


def _run(tmp_path: Path, name: str, domain: int, args: list[str]) -> subprocess.Popen:
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    return subprocess.Popen([str(BIN / "awd"), "run", *args, "--domain", str(domain),
                             "--namespace", name, "--out", str(tmp_path / name), "--json"],
                            env=env, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


# --processes: each car's ECU is a process of its own; the bags are the in-process run's.
# 60 s of sim time each (several wall seconds in lockstep; 20 s could be over before the
# observer had found both cars once lockstep got faster), started together: the runs
# overlap, and the test sees that they do (both cars' topics in the graph at once). (Holding
# the ECU processes with SIGSTOP until then once left a car's ECU deaf to its plant.)
DURATION = 60.0
CARS = {"car1": ["mu_transition", "--layout", "haldex", "--ecu", "haldex", "--duration",
                 str(DURATION), "--processes", "--timeout", "120"],
        "car2": ["launch", "--layout", "haldex", "--ecu", "fixed", "--command",
                 "haldex=1000000", "--duration", str(DURATION), "--processes", "--timeout",
                 "120"]}


def test_two_cars_in_one_domain_give_their_solo_bags_exactly(tmp_path, monkeypatch):
    """car1 (haldex on mu_transition) and car2 (fixed on launch) run side by side in ONE
    domain under /car1 and /car2 (``awd run --domain N --namespace carN --processes``, both
    started together): the graph holds both cars' topics at once (/clock and /diagnostics
    each car's own), no plant sees a foreign command, and each bag (names relative to its
    namespace) equals its solo run's at the root, message for message (but the diagnostics'
    texts)."""
    solo = {"car1": tmp_path / "solo1", "car2": tmp_path / "solo2"}
    run_lockstep("mu_transition", layout="haldex", ecu="haldex", duration=DURATION,
                 out=solo["car1"])
    run_lockstep("launch", layout="haldex", ecu="fixed", commands={"haldex": 1e6},
                 duration=DURATION, out=solo["car2"])
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # to see the cars
    with _shared_domain() as domain:
        _two_cars(tmp_path, domain, solo)


@contextlib.contextmanager
def _shared_domain() -> Iterator[int]:
    """A free domain, named by the test's observer (namespace /observer) the moment it is
    released, so no run picking a free domain takes it before the two cars name it."""
    for _ in range(10):
        with reserved_domain() as domain:
            pass
        with contextlib.ExitStack() as held:
            try:
                held.enter_context(reserved_domain(domain, "/observer"))
            except ValueError:  # taken in between by a concurrent run: another one
                continue
            yield domain
            return
    pytest.fail("no domain stayed free")


def _two_cars(tmp_path: Path, domain: int, solo: dict[str, Path]) -> None:
    ctx = Context()
    rclpy.init(context=ctx, args=[], domain_id=domain)
    observer = Node("observer", context=ctx)
    procs = {name: _run(tmp_path, name, domain, args) for name, args in CARS.items()}
    try:
        # both cars' plants, ECUs and recorders in the graph at once: the runs overlap
        names = _wait_for_topics(observer, _car_topics("car1") | _car_topics("car2"),
                                 list(procs.values()))
        outputs = {name: p.communicate(timeout=240) for name, p in procs.items()}
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
        observer.destroy_node()
        rclpy.shutdown(context=ctx)
    for name, p in procs.items():
        assert p.returncode == 0, (name, outputs[name][1])
    assert "/vehicle/wheel_states" not in names and "/clock" not in names  # nothing at the root
    for name in CARS:
        kpis = json.loads(outputs[name][0])
        assert kpis["domain"] == domain and kpis["namespace"] == f"/{name}"
        assert kpis["foreign_messages"] == 0
        reference = _messages(solo[name])
        assert len(reference["/vehicle/wheel_states"]) == round(DURATION * 100)
        assert _messages(tmp_path / name) == reference, name
        assert read_info(tmp_path / name).metadata["namespace"] == f"/{name}"
    assert "namespace" not in read_info(solo["car1"]).metadata  # a root bag's stays as it was


@pytest.fixture
def env():
    """Processes on a domain reserved for the test, with a session key (commands tagged)."""
    with reserved_domain() as domain:
        yield {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
               "ROS_DOMAIN_ID": str(domain), "AWD_SESSION_KEY": "0123456789abcdef"}


def _plant_and_ecu(env: dict[str, str], plant_args: list[str], ecu_args: list[str],
                   kill_ecu: bool = False) -> tuple[int, str]:
    """The plant's exit code and stderr, with an ECU process beside it (``kill_ecu``: killed
    as soon as the plant has found it and starts its run)."""
    with plant_and_ecu(env, plant_args, tuple(ecu_args)) as (plant, ecu):
        first = plant.stderr.readline()
        if kill_ecu:
            ecu.kill()
        _, rest = plant.communicate(timeout=120)
        ecu.terminate()  # its own clean exit, checked below
        _, ecu_err = ecu.communicate(timeout=30)
    if not kill_ecu:
        assert ecu.returncode == 0 and "Traceback" not in ecu_err, ecu_err
    return plant.returncode, first + rest


def test_plant_and_ecu_processes_in_a_namespace_close_the_loop_in_lockstep(env):
    """``-r __ns:=/car1`` on both: the params files reach them, and every command is taken
    (its tag covers the namespaced topic name on both sides)."""
    code, err = _plant_and_ecu(env, ["-p", "duration:=0.5", "-r", "__ns:=/car1"],
                                  ["-r", "__ns:=/car1"])
    assert code == 0, err
    # ecu.yaml: the fixed strategy commands the haldex coupling, once per frame
    assert "plant: 50 frames, 0.50 s of sim time, 50 commands received, 0 refused " \
           "(lockstep)" in err


def test_the_plant_executable_runs_the_realtime_transport_in_a_namespace(env):
    """``-p transport:=realtime``: the plant ticks on the wall clock, the ECU (``-p
    period:=0.01``) answers on its timer; its commands arrive and are all taken."""
    code, err = _plant_and_ecu(
        env, ["-p", "duration:=1.0", "-p", "transport:=realtime", "-r", "__ns:=/car2"],
        ["-p", "period:=0.01", "-r", "__ns:=/car2"])
    assert code == 0, err
    found = re.search(r"plant: 100 frames, 1\.00 s of sim time, (\d+) commands received, "
                      r"0 refused \(realtime\)", err)
    assert found, err
    assert int(found.group(1)) > 0


def test_the_realtime_plant_ticks_on_without_its_ecu(env):
    """Real time does not wait for answers: with its ECU killed at the start the plant runs
    to the end (in lockstep it stops after ``lockstep_timeout`` with exit 1)."""
    code, err = _plant_and_ecu(env, ["-p", "duration:=1.0", "-p", "transport:=realtime",
                                     "-p", "lockstep_timeout:=0.1"], ["-p", "period:=0.01"],
                               kill_ecu=True)
    assert code == 0, err
    assert "plant: 100 frames, 1.00 s of sim time" in err and "(realtime)" in err


def test_a_bad_transport_parameter_stops_the_plant_with_one_line(env):
    plant = subprocess.run([str(BIN / "plant"), "--ros-args", "-p", "transport:=direct"],
                           env=env, capture_output=True, text=True, timeout=60, check=False)
    assert plant.returncode == 2
    ours = [line for line in plant.stderr.splitlines() if line.startswith("plant:")]
    assert len(ours) == 1 and ours[0].startswith(
        "plant: parameter 'transport': expected one of lockstep, realtime"), plant.stderr
