"""``awd report STUDY_DIR``: a finished study's summary table and figures.

Read from the study's folder (``awd sweep --out``): ``results.parquet`` (one row per run) and
``study.json`` (which columns are the varied parameters). The KPIs are the table's other
columns, less the run's settings and the machine's measures; only the numeric ones (integers
and floats) are summarised: per KPI, over the runs of status ok with a finite value, the count,
mean, sample standard deviation (ddof = 1; NaN under two values), min, median and max.

Figures (matplotlib, Agg, loaded only here): each chosen KPI against each varied parameter
(a numeric parameter: points grouped by the other categorical parameters, joined through the
group's mean at each value when the parameter takes few values — a grid axis; a categorical
one: a box per value with its points), a histogram of each chosen KPI (the Monte Carlo
distribution), and with two objectives the Pareto front (:func:`pareto_front`) highlighted.
Everything goes into a new folder (``<study>/report``, else ``report-2``, ``report-3``…; or
``--out``, which must not exist), every file created exclusively (awd_tools.outputs).
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from awd_tools.outputs import OutputError, check_directory, create_new, safe_name

from .engine import CLAIM
from .results import NOT_KPIS, TABLE

SENSES = ("min", "max")
FEW_VALUES = 12  # a numeric parameter with at most this many values is drawn as lines
STATS = ("count", "mean", "std", "min", "median", "max")


class ReportError(ValueError):
    """A study folder or a request that cannot be reported; one line."""


@dataclass(frozen=True)
class Results:
    folder: Path
    columns: dict[str, list[Any]]  # the table, by column
    varied: tuple[str, ...]
    numeric: tuple[str, ...]  # the numeric KPIs, in table order
    numeric_params: tuple[str, ...]  # the varied parameters that are numbers
    kpis: tuple[str, ...]  # every KPI column
    ok: np.ndarray  # bool per run: status ok

    def values(self, name: str) -> np.ndarray:
        """Column ``name`` as floats (None → NaN)."""
        return np.array([np.nan if v is None else float(v) for v in self.columns[name]])


def load(folder: str | Path) -> Results:
    """The study in ``folder``; ReportError naming the missing or empty file."""
    folder = Path(folder)
    path = folder / TABLE
    if not path.is_file():
        raise ReportError(f"{folder}: no {TABLE} (expected the folder of `awd sweep --out`)")
    try:
        varied = tuple(json.loads((folder / CLAIM).read_text(encoding="utf-8"))["varied"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ReportError(f"{folder / CLAIM}: unreadable or without 'varied' ({exc})") from None
    table = pq.read_table(path)
    if table.num_rows == 0:
        raise ReportError(f"{path}: empty study: no runs")
    kpis = tuple(n for n in table.column_names if n not in NOT_KPIS and n not in varied)

    def numbers(name: str) -> bool:
        kind = table.schema.field(name).type
        return pa.types.is_integer(kind) or pa.types.is_floating(kind)

    columns = table.to_pydict()
    ok = np.array([s == "ok" for s in columns["status"]])
    return Results(folder, columns, varied, tuple(filter(numbers, kpis)),
                   tuple(filter(numbers, varied)), kpis, ok)


def objective(text: str) -> tuple[str, str]:
    """``KPI[:min|max]`` → (KPI, sense); min by default."""
    name, _, sense = text.partition(":")
    sense = sense or "min"
    if not name or sense not in SENSES:
        raise ReportError(f"--pareto {text}: expected KPI, KPI:min or KPI:max")
    return name, sense


def pareto_front(points: Sequence[tuple[float, float]], senses: tuple[str, str] = ("min", "min")
                 ) -> list[int]:
    """The indices (ascending) of the non-dominated points. Point p dominates q when p is no
    worse than q in both objectives and strictly better in one (better: smaller for ``min``,
    larger for ``max``); equal points do not dominate each other, so ties on the front are
    all kept. O(n²): a study's runs are few."""
    signs = np.array([1.0 if s == "min" else -1.0 for s in senses])
    p = np.asarray(points, dtype=float).reshape(-1, 2) * signs  # now both minimised
    front = []
    for i, q in enumerate(p):
        dominated = np.any(np.all(p <= q, axis=1) & np.any(p < q, axis=1))
        if not dominated:
            front.append(i)
    return front


def summary(res: Results, kpis: Sequence[str]) -> list[dict[str, Any]]:
    """One row per KPI: its statistics over the ok runs with a finite value."""
    rows = []
    for name in kpis:
        x = res.values(name)[res.ok]
        x = x[np.isfinite(x)]
        n = len(x)
        rows.append({"kpi": name, "count": n,
                     "mean": float(np.mean(x)) if n else math.nan,
                     "std": float(np.std(x, ddof=1)) if n > 1 else math.nan,
                     "min": float(np.min(x)) if n else math.nan,
                     "median": float(np.median(x)) if n else math.nan,
                     "max": float(np.max(x)) if n else math.nan})
    return rows


def format_summary(rows: Sequence[dict[str, Any]]) -> str:
    width = max([len("kpi"), *(len(r["kpi"]) for r in rows)])
    lines = [f"{'kpi':<{width}}  " + "  ".join(f"{s:>11}" for s in STATS)]
    for r in rows:
        cells = [f"{r['count']:>11d}", *(f"{r[s]:>11.5g}" for s in STATS[1:])]
        lines.append(f"{r['kpi']:<{width}}  " + "  ".join(cells))
    return "\n".join(lines)


def _check_kpis(res: Results, kpis: Sequence[str], option: str) -> None:
    for name in kpis:
        if name not in res.kpis:
            raise ReportError(f"{option} {name}: not a KPI of {res.folder / TABLE} "
                              f"(available: {', '.join(res.numeric)})")
        if name not in res.numeric:
            raise ReportError(f"{option} {name}: not numeric (a {type_name(res, name)} "
                              f"column); expected one of: {', '.join(res.numeric)}")


def type_name(res: Results, name: str) -> str:
    given = [v for v in res.columns[name] if v is not None]
    return type(given[0]).__name__ if given else "empty"


def _new_folder(res: Results, out: str | Path | None) -> Path:
    """``out`` (which must not exist), else the first of report, report-2… that does not."""
    if out is not None:
        out = Path(out)
        if out.exists():
            raise OutputError(f"--out {out}: exists: refusing to overwrite a report")
        return check_directory(out, "--out")
    n = 1
    while True:
        folder = res.folder / ("report" if n == 1 else f"report-{n}")
        try:
            check_directory(res.folder, "STUDY_DIR", folder)
            folder.mkdir()  # exclusive: a folder made meanwhile by another report is skipped
            return folder
        except FileExistsError:
            n += 1


def _plots(res: Results, kpis: Sequence[str], folder: Path,
           pareto: tuple[tuple[str, str], tuple[str, str]] | None,
           front: list[int]) -> list[Path]:
    import matplotlib  # noqa: PLC0415 - matplotlib only when reporting

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    paths: list[Path] = []

    def save(fig: Any, name: str) -> None:
        fig.tight_layout()
        try:
            paths.append(create_new(folder / f"{safe_name(name, 120)}.png",
                                    lambda f: fig.savefig(f, format="png", dpi=100)))
        finally:
            plt.close(fig)

    ok = res.ok
    categorical = [p for p in res.varied if p not in res.numeric_params]
    for param in res.varied:
        column = [v for v, good in zip(res.columns[param], ok, strict=True) if good]
        for kpi in kpis:
            y = res.values(kpi)[ok]
            fig, ax = plt.subplots(figsize=(6.4, 4.2))
            if param in res.numeric_params:
                x = np.array(column, dtype=float)
                others = [p for p in categorical if p != param]
                labels = [", ".join(f"{p}={res.columns[p][i]}" for p in others)
                          for i in np.flatnonzero(ok)]
                for label in dict.fromkeys(labels):
                    sel = np.array([lab == label for lab in labels])
                    dots = ax.scatter(x[sel], y[sel], s=18, label=label or None)
                    xs = np.unique(x[sel])
                    if 1 < len(xs) <= FEW_VALUES:
                        ax.plot(xs, [np.nanmean(y[sel][x[sel] == v]) for v in xs],
                                color=dots.get_facecolor()[0])
                if others:
                    ax.legend(fontsize=7)
            else:
                names = list(dict.fromkeys(str(v) for v in column))
                groups = [y[[str(v) == n for v in column]] for n in names]
                ax.boxplot([g[np.isfinite(g)] for g in groups], tick_labels=names)
                for k, g in enumerate(groups, start=1):  # the points, spread to be seen
                    ax.scatter(k + np.linspace(-0.08, 0.08, len(g)), g, s=12, alpha=0.6)
            ax.set(xlabel=param, ylabel=kpi, title=f"{kpi} vs {param}")
            ax.grid(True, alpha=0.3)
            save(fig, f"{kpi}_vs_{param}")
    for kpi in kpis:
        y = res.values(kpi)[ok]
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        ax.hist(y[np.isfinite(y)], bins="auto")
        ax.set(xlabel=kpi, ylabel="runs", title=f"{kpi}: {int(np.isfinite(y).sum())} runs")
        ax.grid(True, alpha=0.3)
        save(fig, f"hist_{kpi}")
    if pareto is not None:
        (a, sa), (b, sb) = pareto
        xa, xb = res.values(a), res.values(b)
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        ax.scatter(xa[ok], xb[ok], s=14, color="0.6", label="runs")
        order = sorted(front, key=lambda i: xa[i])
        ax.plot(xa[order], xb[order], "o-", color="tab:red", label="Pareto front")
        ax.set(xlabel=f"{a} ({sa})", ylabel=f"{b} ({sb})", title=f"Pareto front: {a} vs {b}")
        ax.grid(True, alpha=0.3)
        ax.legend()
        save(fig, f"pareto_{a}_{b}")
    return paths


def report(study_dir: str | Path, out_dir: str | Path | None = None,
           kpis: Sequence[str] | None = None, pareto: tuple[str, str] | None = None,
           ) -> list[Path]:
    """Print the summary table (and the Pareto front of ``pareto``: two ``KPI[:min|max]``),
    write it as ``summary.csv`` with the figures into a new folder; return the files made.
    ``kpis`` default: the numeric KPIs that vary over the ok runs (the table: every numeric
    KPI)."""
    res = load(study_dir)
    objectives = None
    if pareto is not None:
        objectives = (objective(pareto[0]), objective(pareto[1]))
        _check_kpis(res, [name for name, _ in objectives], "--pareto")
    if kpis:
        _check_kpis(res, kpis, "--kpis")
    shown = list(kpis) if kpis else list(res.numeric)
    rows = summary(res, shown)
    if not kpis:
        kpis = [r["kpi"] for r in rows if r["count"] > 1 and r["max"] > r["min"]]
    failed = [i for i, good in enumerate(res.ok) if not good]
    print(f"{res.folder}: {len(res.ok)} runs, {len(res.ok) - len(failed)} ok, {len(failed)} "
          f"failed")
    print(format_summary(rows))
    for i in failed:
        error = str(res.columns["error"][i] or "").strip().splitlines() or ["(no error)"]
        print(f"failed run {res.columns['index'][i]}: {error[0]}")
    front: list[int] = []
    if objectives is not None:
        (a, sa), (b, sb) = objectives
        xa, xb = res.values(a), res.values(b)
        usable = np.flatnonzero(res.ok & np.isfinite(xa) & np.isfinite(xb))
        front = [int(usable[k]) for k in pareto_front(
            list(zip(xa[usable], xb[usable], strict=True)), (sa, sb))]
        print(f"Pareto front of {a} ({sa}) and {b} ({sb}): {len(front)} of {len(usable)} runs")
        for i in sorted(front, key=lambda i: xa[i]):
            values = ", ".join(f"{p}={res.columns[p][i]}" for p in res.varied)
            print(f"  run {res.columns['index'][i]}: {a}={xa[i]:.5g} {b}={xb[i]:.5g}  {values}")
    folder = _new_folder(res, out_dir)
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=["kpi", *STATS], lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    paths = [create_new(folder / "summary.csv", lambda f: f.write(text.getvalue().encode()))]
    if res.ok.any():
        paths += _plots(res, kpis, folder, objectives, front)
    print(f"report: {folder}")
    return paths
