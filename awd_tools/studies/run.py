"""One run of a study, as a worker makes it: a pure top-level function of plain data (a dict
that pickles to any Dask worker) returning a plain dict row — never raising: whatever fails in
one run (a configuration its files refuse, the physics diverging, a bag that cannot be written)
is its row's ``status: failed`` with the error's one line.

A run's specification (``spec``): the scenario, layout, vehicle, ECU strategy, calibration file,
sensors mode and duration, its overrides by file (``{"scenario" | "vehicle" | "calibration":
{path: value}}``, overrides.py), the varied values (the table's columns), its ``run_id`` and two
hashes (build.config_hash: SHA-256, 16 hex digits, over files' contents; :func:`files_hashes`):

- ``config_hash``: the configuration files as the study read them, before its overrides (the
  scenario, layout, vehicle and its bases, the calibration): the checkout's. A worker whose
  files hash otherwise fails the run rather than answer another question. Part of the run id.
- ``run_config_hash`` (RUN_HASH): the files the run is built from, as its bag names them — the
  same, but the calibration the ECU reads: an overridden one (the copy beside a recorded run's
  bag) in place of its original. The row's ``config_hash`` column is this one, so a row's value
  is its bag's metadata ``config_hash`` (build.run_metadata). Overrides of the scenario and the
  vehicle are applied to their files' data, not written as files: the bag says them apart by
  its ``overrides``, the row by its varied values.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import socket
import tempfile
import time
import traceback
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from awd_plant.physics.yaml_io import read_yaml
from awd_plant.runner.build import config_hash, run_actuators, run_layout
from awd_plant.runner.config import Scenario, VehicleConfig, load_scenario, load_vehicle
from awd_plant.runner.config import vehicle_data as read_vehicle
from awd_plant.runner.paths import find_layout, named_file
from awd_tools.outputs import OutputError

from ..calibration_layout import check_run
from . import overrides

# the KPIs that measure the machine, not the run: kept out of the determinism comparison
MACHINE_COLUMNS = ("wall_time_s", "cpu_time_s", "worker", "real_time_factor", "kpi_wall_time")


@dataclass(frozen=True)
class Resolved:
    """A run's configuration, loaded and checked: what run_direct is given."""

    scenario: Scenario
    vehicle: VehicleConfig
    layout: str | None
    calibration: str | None  # the file the ECU reads (a temporary one with overrides)
    files: tuple[str, ...]  # the configuration files as read, before overrides (config_hash)
    built: tuple[str, ...]  # the same with the calibration the ECU reads (RUN_HASH: the bag's)


RUN_HASH = "run_config_hash"  # a spec's key: the hash of the files its run is built from


def write_calibration(original: str, changes: dict[str, Any], path: Path) -> str:
    """``original`` with ``changes`` applied, written to ``path``: the ECU reads a
    calibration by file (through its plugin group), so the overridden document becomes one;
    its clutch-pack references (``{layout, element}``, relative to the calibration) are made
    absolute so that they still name the plant's own layout file. An existing ``path`` is
    kept when it holds the same document (a resumed study) and refused otherwise."""
    data = overrides.apply(read_yaml(original), changes)
    if isinstance(data, dict):
        base = Path(original).resolve().parent
        for value in data.values():
            if isinstance(value, dict) and set(value) == {"layout", "element"} \
                    and isinstance(value["layout"], str):
                value["layout"] = str(base / value["layout"])
    text = yaml.safe_dump(data, sort_keys=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with path.open("x", encoding="utf-8") as f:
            f.write(text)
    except FileExistsError:
        if path.read_text(encoding="utf-8") != text:
            raise OutputError(f"{path}: exists and holds another calibration: refusing to "
                              f"overwrite it") from None
    return str(path)


def kept_calibration(bag: str) -> Path:
    """Where a recorded run keeps its overridden calibration: beside its bag folder
    (``bags/00003-<run id>.calibration.yaml``), the file the bag's metadata names."""
    return Path(f"{bag}.calibration.yaml")


def _check_ecu(ecu: str, scenario: Scenario, layout: str | None, vehicle: VehicleConfig,
               used: str | None, calibration: str | None) -> None:
    """Build the ECU as run_direct does: its calibration checked by its own rules and against
    the run's layout (calibration_layout.py; an error naming the original calibration file,
    not the temporary one with the overrides)."""
    try:
        check_run(ecu, used, run_layout(scenario, layout, vehicle),
                  run_actuators(scenario, layout, vehicle))
    except ValueError as exc:
        if used == calibration:
            raise
        error = ValueError(str(exc).replace(str(used), f"{calibration} (overridden)"))
        error.field = getattr(exc, "field", None)  # type: ignore[attr-defined]
        raise error from None  # the file's field, for the study to name its own


@contextlib.contextmanager
def resolved(spec: dict[str, Any], check_ecu: bool = True) -> Iterator[Resolved]:
    """The run ``spec`` describes, loaded and checked as ``awd run`` would (errors name the
    files and fields; a calibration's the original file); a temporary calibration file lives
    for the ``with`` block. ``check_ecu``: also build the ECU once, for its calibration's
    checks (a worker leaves it to the run, which builds it anyway)."""
    changes = spec.get("overrides", {})
    path = spec["scenario"]
    document = (overrides.apply(read_yaml(named_file(path, "scenario", "scenarios")),
                                changes["scenario"]) if changes.get("scenario") else None)
    scenario = load_scenario(path, document)
    name = spec.get("vehicle") or scenario.vehicle
    if changes.get("vehicle"):
        _, data, _ = read_vehicle(name)
        vehicle = load_vehicle(name, overrides.apply(data, changes["vehicle"]))
    else:
        vehicle = load_vehicle(name)
    layout = spec.get("layout") or scenario.layout
    layout_file = find_layout(layout or vehicle.layout).file
    calibration = (str(named_file(spec["calibration"], "calibration", "ecu"))
                   if spec.get("calibration") else None)
    files = (scenario.file, layout_file, *(vehicle.files or (vehicle.file,)),
             *([calibration] if calibration else []))
    with tempfile.TemporaryDirectory(prefix="awd-sweep-") as folder:
        used = calibration
        if calibration and changes.get("calibration"):
            # a recorded run keeps its calibration, so that what its bag names stays readable
            target = (kept_calibration(spec["bag"]) if spec.get("bag")
                      else Path(folder) / Path(calibration).name)
            used = write_calibration(calibration, changes["calibration"], target)
        if check_ecu:
            _check_ecu(spec.get("ecu", "passive"), scenario, layout, vehicle, used, calibration)
        built = (*files[:-1], used) if calibration else files
        yield Resolved(scenario, vehicle, layout, used, files, built)


def files_hashes(spec: dict[str, Any]) -> tuple[str, str]:
    """The run's two hashes, checking the run on the way: its configuration files as read
    (``config_hash``) and as it is built from them (RUN_HASH, its bag's ``config_hash``)."""
    with resolved(spec) as run:
        return config_hash(*run.files), config_hash(*run.built)


def flatten(kpis: dict[str, Any]) -> dict[str, Any]:
    """The KPI summary as table cells: nested summaries (energy) as ``<name>_<key>``, lists as
    comma-joined text, NaN as missing."""
    out: dict[str, Any] = {}
    for key, value in kpis.items():
        if isinstance(value, dict):
            out.update(flatten({f"{key}_{k}": v for k, v in value.items()}))
        elif isinstance(value, list | tuple):
            out[key] = ",".join(map(str, value))
        elif isinstance(value, float) and not math.isfinite(value):
            out[key] = None
        else:
            out[key] = value
    return out


def failed_row(spec: dict[str, Any], error: str | None) -> dict[str, Any]:
    """The row of a run that has no results (yet): its identity, its values, the error."""
    return {"run_id": spec["run_id"], "index": spec["index"], **spec.get("varied", {}),
            "status": "failed", "error": error, "config_hash": spec.get(RUN_HASH)}


def run_one(spec: dict[str, Any]) -> dict[str, Any]:
    """Make the run ``spec`` describes, headless (direct transport); its row: the run id, its
    index, the varied values, ``status`` (ok | failed), ``error`` (one line, or None), every
    KPI, the config hash (of the files it was built from: its bag's), the wall and CPU times
    (s) and the worker (host:pid)."""
    from awd_plant.runner.direct import run_direct  # noqa: PLC0415 - numba: on workers only

    start, cpu = time.perf_counter(), time.process_time()
    row = failed_row(spec, None)
    try:
        with resolved(spec, check_ecu=False) as run:
            found = config_hash(*run.files)
            if spec.get("config_hash") and found != spec["config_hash"]:
                raise ValueError(f"the worker's configuration files differ from the study's "
                                 f"(config hash {found}, expected {spec['config_hash']}): "
                                 f"install the same checkout on every worker")
            row["config_hash"] = config_hash(*run.built)
            recorder = None
            if spec.get("bag"):
                from awd_plant.ros.recorder import BagRecorder  # noqa: PLC0415 - rosbags

                # the bag says what the study changed (the files it names are unchanged)
                recorder = BagRecorder(spec["bag"], extra={
                    "study_run": spec["run_id"],
                    "overrides": json.dumps(spec.get("overrides", {}), sort_keys=True)})
            kpis = run_direct(run.scenario, layout=run.layout, vehicle=run.vehicle,
                              duration=spec.get("duration"), recorder=recorder,
                              ecu=spec.get("ecu", "passive"), calibration=run.calibration,
                              sensors=spec.get("sensors"))
        kpis["kpi_wall_time"] = kpis.pop("wall_time", None)
        for key in ("scenario", "layout", "ecu"):  # the settings' own columns name these
            row.setdefault(key, kpis.pop(key))
        row.update(flatten(kpis))
        row["status"] = "ok" if kpis.get("finite", True) else "failed"
        if row["status"] == "failed":
            row["error"] = "the simulation diverged (a non-finite state)"
    except Exception as exc:  # one run's failure is its row, never the study's
        last = traceback.extract_tb(exc.__traceback__)[-1:]
        where = f" [{Path(last[0].filename).name}:{last[0].lineno}]" if last else ""
        row["error"] = f"{type(exc).__name__}: {' '.join(str(exc).split())}{where}"
    row["wall_time_s"] = round(time.perf_counter() - start, 4)
    # this process's CPU time: below the wall time when the worker waited for a core
    row["cpu_time_s"] = round(time.process_time() - cpu, 4)
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row
