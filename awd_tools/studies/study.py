"""Study files (``config/studies/*.yaml``): what to run and what to vary, expanded into runs.

A study names the run's settings (``scenario``, ``layout``, ``vehicle``, ``ecu``,
``calibration``, ``sensors``, ``duration``), fixed overrides for every run (``set``: dotted
paths, overrides.py), and what varies:

* ``grid``: ``{path or setting: [values]}``, every combination;
* ``sample``: ``{method: lhs | random, runs: n, seed: s, ranges: {path: [low, high] |
  {values: [...]}}}``: n points, uniform over each ``[low, high)`` (a list of ``values``: one
  of them, equally likely); ``lhs`` is a Latin hypercube: each of the n equal strata of every
  dimension holds exactly one point (McKay et al. 1979), so few runs cover every range;
* ``seeds``: ``[s, ...]`` or ``{count: n, start: s}``: the sensor-noise seed
  (``vehicle.sensors.seed``, sensors.py) of each run.

The runs are the product grid × sample × seeds, in that order, at most ``max_runs``. Every run
is checked before any runs — each override by the reader of its file, as the file's own field —
and a refusal is one line naming the study file, its field, the run and the file's field.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path
from typing import Any

import numpy as np

from awd_plant.physics.driveline import units as u
from awd_plant.physics.driveline.layout import Fields
from awd_plant.physics.sensors import MODES as SENSOR_MODES
from awd_plant.physics.yaml_io import ConfigError, read_yaml
from awd_plant.runner.build import default_calibration
from awd_plant.runner.config import MAX_DURATION, MIN_DURATION

from . import overrides
from .run import RUN_HASH, files_hashes

SETTINGS = ("scenario", "layout", "vehicle", "ecu", "calibration", "sensors", "duration")
SEED_PATH = "vehicle.sensors.seed"
MAX_RUNS = 10_000  # a study's limit unless it states its own (max_runs)


class StudyError(ConfigError):
    """A study file that cannot be run: one line naming the file, its section and field."""


@dataclass(frozen=True)
class Study:
    name: str
    file: str
    runs: tuple[dict[str, Any], ...]  # the run specifications (run.py), in order
    varied: tuple[str, ...]  # the varied paths and settings: the table's leading columns
    record: bool = False
    retries: int = 2
    description: str = ""
    digest: str = field(default="")  # the hash of the runs: which study a folder holds


def _values(f: Fields, key: str) -> list[Any]:
    value = f.raw(key)
    if not isinstance(value, list):
        raise f.error(key, f"expected a list of values, got {u.short(value)}")
    if not value:
        raise f.error(key, "empty: expected at least one value")
    return value


def check_path(f: Fields, key: str) -> None:
    if key in SETTINGS:
        return
    try:
        overrides.tokens(key)
    except overrides.OverrideError as exc:
        raise f.error(key, str(exc)) from None


def lhs(n: int, dims: int, rng: np.random.Generator) -> np.ndarray:
    """n points in [0, 1)^dims, a Latin hypercube: in each dimension, point i lies in its own
    stratum [k/n, (k+1)/n) (k a random permutation of 0..n-1), uniform within it."""
    strata = np.stack([rng.permutation(n) for _ in range(dims)], axis=1)
    return (strata + rng.random((n, dims))) / n


def _ranges(s: Fields) -> dict[str, tuple[float, float] | list[Any]]:
    r = s.section("ranges", "the sampled ranges")
    if not r.data:
        raise s.error("ranges", "empty: expected {path: [low, high] | {values: [...]}}")
    out: dict[str, tuple[float, float] | list[Any]] = {}
    for key in r.data:
        check_path(r, key)
        spec = r.raw(key)
        if isinstance(spec, dict):
            out[key] = _values(Fields(spec, r.source, f"{r.element}.{key}", "a choice"),
                               "values")
            continue
        ok = (isinstance(spec, list) and len(spec) == 2
              and all(isinstance(x, int | float) and not isinstance(x, bool)
                      and math.isfinite(x) for x in spec))
        if not ok:
            raise r.error(key, f"expected [low, high] (finite numbers) or {{values: [...]}}, "
                               f"got {u.short(spec)}")
        if not spec[0] < spec[1]:
            raise r.error(key, f"empty range: expected [low, high] with low < high, got "
                               f"{u.short(spec)}")
        out[key] = (float(spec[0]), float(spec[1]))
    return out


def _sample(s: Fields) -> tuple[list[dict[str, Any]], int]:
    """The sample's points ({path: value}) and how many."""
    method = s.text("method", "lhs", ("lhs", "random"))
    n = s.integer("runs", lo=1)
    seed = s.integer("seed", 0, lo=0)
    ranges = _ranges(s)
    s.finish()
    rng = np.random.default_rng(seed)
    unit = lhs(n, len(ranges), rng) if method == "lhs" else rng.random((n, len(ranges)))
    points = []
    for row in unit:
        point = {}
        for x, (key, spec) in zip(row, ranges.items(), strict=True):
            if isinstance(spec, list):
                point[key] = spec[min(int(x * len(spec)), len(spec) - 1)]
            else:
                point[key] = float(spec[0] + x * (spec[1] - spec[0]))
        points.append(point)
    return points, n


def _seeds(f: Fields) -> list[int]:
    raw = f.raw("seeds", None)
    if raw is None:
        return []
    if isinstance(raw, dict):
        c = Fields(raw, f.source, "seeds", "the seeds")
        count, start = c.integer("count", lo=1), c.integer("start", 1, lo=0)
        c.finish()
        return list(range(start, start + count))
    seeds = _values(f, "seeds")
    for s in seeds:
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            raise f.error("seeds", f"expected integers ≥ 0, got {u.short(s)}")
    return seeds


def _resolve_file(value: str, study_dir: Path) -> str:
    """A file setting as a worker is given it: a path (relative to the study file, else to
    the working folder) made absolute; a name left a name (each worker finds it in its own
    config folder)."""
    if value.endswith((".yaml", ".yml")):
        for candidate in (study_dir / value, Path(value)):
            if candidate.is_file():
                return str(candidate.resolve())
    return value


def run_spec(settings: dict[str, Any], fixed: dict[str, Any], varied: dict[str, Any],
          study_dir: Path) -> dict[str, Any]:
    values = {**settings, **{k: v for k, v in varied.items() if k in SETTINGS}}
    for key in ("scenario", "calibration", "ecu", "layout", "vehicle", "sensors"):
        if values.get(key) is not None and not isinstance(values[key], str):
            raise ValueError(f"{key}: expected a name or a file, got {u.short(values[key])}")
    if values.get("calibration") is None and default_calibration(values["ecu"]):
        values["calibration"] = values["ecu"]  # config/ecu/<strategy>.yaml, found by name
    for key in ("scenario", "calibration"):
        if values.get(key) is not None:
            values[key] = _resolve_file(values[key], study_dir)
    by_root: dict[str, dict[str, Any]] = {}
    for key, value in {**fixed, **varied}.items():
        if key not in SETTINGS:
            root, inner = overrides.split_root(key)
            by_root.setdefault(root, {})[inner] = value
    return {**values, "overrides": by_root, "varied": dict(varied)}


def run_id(spec: dict[str, Any]) -> str:
    """A run's identity: the hash of its resolved configuration (settings, overrides and the
    config hash of its files' contents), whatever its place in the study. RUN_HASH adds
    nothing to it (the same files and overrides) and is left out: run ids stay those of the
    studies made before it existed."""
    return hashlib.sha256(json.dumps(
        {k: v for k, v in spec.items() if k not in ("varied", "index", "run_id", RUN_HASH)},
        sort_keys=True, default=str).encode()).hexdigest()[:16]


def _blame(exc: Exception, varied: dict[str, Any], origin: dict[str, str]) -> str | None:
    """The varied path the file's error is about (its field), if one is."""
    element, name = getattr(exc, "element", None), getattr(exc, "field", None)
    if isinstance(exc, overrides.OverrideError):
        element, name = None, exc.path
    if name is None:
        return None
    inside = f"{element}.{name}" if element else str(name)
    for key in varied:
        if key in origin and overrides.split_root(key)[1] in (inside, name):
            return key
    return None


def read_settings(f: Fields, scenario: bool = True) -> dict[str, Any]:
    """The run settings at the top of a study file (``scenario`` required unless not
    ``scenario``; ``ecu`` default passive)."""
    settings: dict[str, Any] = {"ecu": f.text("ecu", "passive")}
    if scenario or f.has("scenario"):
        settings["scenario"] = f.text("scenario")
    for key in ("layout", "vehicle", "calibration"):
        if f.has(key):
            settings[key] = f.text(key)
    if f.has("sensors"):
        settings["sensors"] = f.text("sensors", choices=SENSOR_MODES)
    if f.has("duration"):
        settings["duration"] = f.number("duration", u.TIME, lo=MIN_DURATION, hi=MAX_DURATION)
    return settings


def load_study(path: str | Path) -> Study:
    """The study in ``path``, expanded and every run checked (StudyError otherwise)."""
    path = Path(path)
    source = str(path)
    f = Fields(read_yaml(path), source, None, "a study")
    name = f.text("name", path.stem)
    description = f.text("description", "")
    settings = read_settings(f)
    record = f.flag("record", False)
    retries = f.integer("retries", 2, lo=0)
    limit = f.integer("max_runs", MAX_RUNS, lo=1)
    origin: dict[str, str] = {}  # varied key → the study section that varies it
    s = f.section("set", "the overrides of every run")
    fixed = dict(s.data)
    for key in fixed:
        if key in SETTINGS:
            raise s.error(key, "a setting: give it at the top of the study, not in 'set'")
        check_path(s, key)
    g = f.section("grid", "the grid")
    grid = {}
    for key in g.data:
        check_path(g, key)
        grid[key] = _values(g, key)
        origin[key] = f"grid.{key}"
    count = math.prod(len(v) for v in grid.values())
    points: list[dict[str, Any]] = [{}]
    if f.has("sample"):
        s_fields = f.section("sample", "the sample")
        points, n = _sample(s_fields)
        for key in points[0]:
            if key in origin:
                raise s_fields.error("ranges", f"{key} is varied by the grid too")
            origin[key] = f"sample.ranges.{key}"
        count *= n
    seeds = _seeds(f)
    if seeds:
        if SEED_PATH in origin:
            raise f.error("seeds", f"{SEED_PATH} is varied by {origin[SEED_PATH]} too")
        origin[SEED_PATH] = "seeds"
        count *= len(seeds)
    f.finish()
    for key in fixed:
        if key in origin:
            raise ConfigError(source, f"{key} is varied by {origin[key]} too", "set", key)
    if count > limit:  # before expanding: a grid of 10^9 runs is refused, not built
        field_name = "max_runs" if f.has("max_runs") else None
        raise StudyError(source, f"the study expands to {count} runs, more than "
                         f"{'its max_runs' if field_name else 'the default limit'} {limit}",
                         None, field_name or "grid")
    study_dir = path.resolve().parent
    runs = []
    seen: dict[str, int] = {}
    for index, (cell, point, seed) in enumerate(
            product(product(*grid.values()), points, seeds or [None])):
        varied = {**dict(zip(grid, cell, strict=True)), **point,
                  **({SEED_PATH: seed} if seed is not None else {})}
        try:
            spec = run_spec(settings, fixed, varied, study_dir)
            spec["config_hash"], spec[RUN_HASH] = files_hashes(spec)
            spec["run_id"] = run_id(spec)
        except (ValueError, KeyError, TypeError) as exc:
            shown = ", ".join(f"{k} = {u.short(v)}" for k, v in varied.items()) or "no values"
            key = _blame(exc, varied, origin)
            section, where = (origin[key].split(".", 1) if key else (None, None))
            raise StudyError(source, f"run {index} ({shown}): {exc}", section, where
                             ) from None
        if spec["run_id"] in seen:
            raise StudyError(source, f"runs {seen[spec['run_id']]} and {index} are the same "
                             f"run: expected distinct values", None, "grid")
        seen[spec["run_id"]] = index
        spec["index"] = index
        runs.append(spec)
    digest = hashlib.sha256(json.dumps([r["run_id"] for r in runs]).encode()).hexdigest()[:16]
    return Study(name, source, tuple(runs), tuple(origin), record, retries, description, digest)
