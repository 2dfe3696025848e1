"""A study's results: a journal of finished runs and the one table made from it.

Each finished run is appended to ``runs.jsonl`` (one JSON line, flushed and synced before the
next is taken), so a study killed at any moment keeps every row it had; a line cut short by the
kill is ignored. ``results.parquet`` is the table of the journal — one row per run, its latest
(a failed run run again on a resume is replaced, never repeated), in the study's order — made
at the end of every invocation (also on Ctrl-C), replacing the previous one made from the same
journal.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from .run import MACHINE_COLUMNS
from .study import SETTINGS

JOURNAL, TABLE = "runs.jsonl", "results.parquet"
# the columns after the varied values and before the KPIs, and those at the end
HEAD = ("run_id", "index")
STATUS = ("status", "error")
TAIL = ("config_hash", "wall_time_s", "cpu_time_s", "worker")
# columns that describe the run, not its outcome (no objective, figure or summary is made of
# them: the machine's times are not the run's)
NOT_KPIS = (*HEAD, *STATUS, *TAIL, *MACHINE_COLUMNS, *SETTINGS, "bag", "sim_time")


class Journal:
    """``<folder>/runs.jsonl``: the rows of the runs finished so far."""

    def __init__(self, folder: str | Path) -> None:
        self.path = Path(folder) / JOURNAL

    def rows(self) -> list[dict[str, Any]]:
        if not self.path.is_file():
            return []
        rows = []
        for line in self.path.read_text(encoding="utf-8").splitlines():
            try:
                row = json.loads(line)
            except json.JSONDecodeError:  # the last line of a study killed while writing it
                continue
            if isinstance(row, dict) and "run_id" in row:
                rows.append(row)
        return rows

    def append(self, row: dict[str, Any]) -> None:
        line = json.dumps(row, default=str) + "\n"
        with self.path.open("a", encoding="utf-8") as f:
            f.write(line)
            f.flush()
            os.fsync(f.fileno())


def latest(rows: Iterable[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """{run_id: its last row}."""
    out: dict[str, dict[str, Any]] = {}
    for row in rows:
        out[row["run_id"]] = row
    return out


def finished(rows: Iterable[dict[str, Any]]) -> set[str]:
    """The run ids with a row of status ok: skipped on a resume."""
    return {run_id for run_id, row in latest(rows).items() if row.get("status") == "ok"}


def _column(values: list[Any]) -> pa.Array:
    """One column, typed by its values: booleans, integers, numbers (integers among floats
    become floats), else text (anything not a string as its JSON)."""
    given = [v for v in values if v is not None]
    if given and all(isinstance(v, bool) for v in given):
        return pa.array(values, pa.bool_())
    if given and all(isinstance(v, int | float) and not isinstance(v, bool) for v in given):
        kind = pa.int64() if all(isinstance(v, int) for v in given) else pa.float64()
        return pa.array(values, kind)
    return pa.array([v if v is None or isinstance(v, str) else json.dumps(v) for v in values],
                    pa.string())


def table(rows: Sequence[dict[str, Any]], varied: Sequence[str]) -> pa.Table:
    """The results table: one row per run id (its latest), in index order; columns: run id,
    index, the varied values, status, error, the KPIs, ``config_hash`` (SHA-256, 16 hex
    digits, of the configuration files the run was built from — scenario, layout, vehicle and
    its bases, the calibration the ECU read, an overridden one the copy beside the bag: the
    bag's metadata ``config_hash``; run.py), wall and CPU time, worker."""
    ordered = sorted(latest(rows).values(), key=lambda r: r.get("index", 0))
    names: dict[str, None] = dict.fromkeys([*HEAD, *varied, *STATUS])
    for row in ordered:
        names.update(dict.fromkeys(k for k in row if k not in TAIL))
    names.update(dict.fromkeys(TAIL))
    return pa.table({name: _column([row.get(name) for row in ordered]) for name in names})


def write_table(folder: str | Path, rows: Sequence[dict[str, Any]], varied: Sequence[str]
                ) -> Path:
    """``<folder>/results.parquet`` from ``rows`` (written aside, then moved into place: a
    reader never sees half a table)."""
    path = Path(folder) / TABLE
    partial = path.with_suffix(".parquet.partial")
    pq.write_table(table(rows, varied), partial)
    partial.replace(path)
    return path
