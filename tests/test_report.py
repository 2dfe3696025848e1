"""`awd report`: a study's summary table equals the statistics computed from its Parquet table,
the Pareto front of hand-made points, the figures written into a new folder, bad requests
refused in one line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from awd_tools.cli import main
from awd_tools.studies.report import pareto_front, report

STUDY = """\
name: tiny
scenario: mu_transition
layout: haldex
ecu: haldex
duration: 0.5
grid:
  calibration.max_torque: [300, 1200]
  road.default: [ice, dry]
"""
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2 × 2 grid of 0.5 s runs, swept serially: a finished study's folder."""
    base = tmp_path_factory.mktemp("study")
    (base / "tiny.yaml").write_text(STUDY, encoding="utf-8")
    out = base / "out"
    assert main(["sweep", str(base / "tiny.yaml"), "--serial", "--out", str(out)]) == 0
    return out


def _summary_line(text: str, kpi: str) -> list[str]:
    return next(line.split() for line in text.splitlines() if line.split()[:1] == [kpi])


def test_table_statistics_equal_numpys_of_the_parquet_column(study: Path, tmp_path: Path,
                                                             capsys: pytest.CaptureFixture
                                                             ) -> None:
    column = pq.read_table(study / "results.parquet").column("distance_m").to_numpy()
    assert len(column) == 4 and np.ptp(column) > 0  # the grid changes the KPI
    assert main(["report", str(study), "--kpis", "distance_m", "peak_front_slip",
                 "--out", str(tmp_path / "r")]) == 0
    cells = _summary_line(capsys.readouterr().out, "distance_m")
    count, mean, std, lo, median, hi = (float(c) for c in cells[1:])
    assert count == 4
    assert mean == pytest.approx(np.mean(column), rel=1e-4)  # printed to 5 significant digits
    assert std == pytest.approx(np.std(column, ddof=1), rel=1e-4)
    assert (lo, median, hi) == pytest.approx(
        (column.min(), np.median(column), column.max()), rel=1e-4)
    csv_rows = (tmp_path / "r" / "summary.csv").read_text().splitlines()
    assert csv_rows[0] == "kpi,count,mean,std,min,median,max"
    assert float(csv_rows[1].split(",")[2]) == pytest.approx(np.mean(column), rel=1e-12)


def test_pareto_front_of_hand_made_points() -> None:
    points = [(1, 5), (2, 3), (3, 3), (4, 1), (2, 3), (5, 5), (1, 6)]
    # (3, 3) is dominated by (2, 3) (equal in one, better in the other); the two (2, 3) tie and
    # both stay; (1, 6) is dominated by (1, 5); (5, 5) by all the front
    assert pareto_front(points) == [0, 1, 3, 4]
    # maximising the second, (1, 6) is best in both: it alone dominates every other point
    assert pareto_front(points, ("min", "max")) == [6]
    assert pareto_front([(0, 0), (1, 1)], ("max", "max")) == [1]
    assert pareto_front([(0, 1), (1, 0)], ("max", "min")) == [1]
    assert pareto_front([(2, 2), (2, 2)]) == [0, 1]  # equal points: neither dominates
    assert pareto_front([]) == []


def test_figures_are_new_pngs_in_a_new_folder(study: Path, capsys: pytest.CaptureFixture
                                              ) -> None:
    paths = report(study, kpis=["distance_m"], pareto=("distance_m:max", "peak_front_slip"))
    out = capsys.readouterr().out
    folder = paths[0].parent
    assert folder.parent == study and folder.name.startswith("report")
    names = {p.name for p in paths}
    assert names == {"summary.csv", "distance_m_vs_calibration.max_torque.png",
                     "distance_m_vs_road.default.png", "hist_distance_m.png",
                     "pareto_distance_m_peak_front_slip.png"}
    for p in paths:
        if p.suffix == ".png":
            data = p.read_bytes()
            assert data.startswith(PNG) and len(data) > 5000
    # the front printed is the non-dominated set of the table's runs
    rows = [r for r in pq.read_table(study / "results.parquet").to_pylist()
            if r["status"] == "ok"]
    expected = pareto_front([(r["distance_m"], r["peak_front_slip"]) for r in rows],
                            ("max", "min"))
    assert f"{len(expected)} of {len(rows)} runs" in out
    for i in expected:
        assert f"run {rows[i]['index']}: " in out
    # a second report never overwrites the first: a new numbered folder
    again = report(study, kpis=["distance_m"])
    assert again[0].parent != folder and again[0].parent.name.startswith("report-")


def test_bad_requests_refused_in_one_line(study: Path, tmp_path: Path,
                                          capsys: pytest.CaptureFixture) -> None:
    def refused(*argv: str) -> str:
        assert main(["report", *argv]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("error: ")
        return err

    assert "no results.parquet" in refused(str(tmp_path))
    err = refused(str(study), "--kpis", "no_such_kpi")
    assert "no_such_kpi" in err and "available: " in err and "distance_m" in err
    assert "not numeric" in refused(str(study), "--pareto", "spun", "distance_m")
    assert "KPI:max" in refused(str(study), "--pareto", "distance_m:up", "spun")
    taken = tmp_path / "taken"
    taken.mkdir()
    assert "refusing to overwrite" in refused(str(study), "--out", str(taken))
    empty = tmp_path / "empty"
    empty.mkdir()
    pq.write_table(pq.read_table(study / "results.parquet").slice(0, 0),
                   empty / "results.parquet")
    (empty / "study.json").write_text(json.dumps({"varied": []}), encoding="utf-8")
    assert "empty study" in refused(str(empty))


def test_failed_runs_counted_apart_with_their_errors_first_line(
        study: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    table = pq.read_table(study / "results.parquet")
    rows = table.to_pylist()
    rows[0].update(status="failed", error="ValueError: diverged\nTraceback ...",
                   distance_m=None)
    folder = tmp_path / "failed"
    folder.mkdir()
    pq.write_table(pa.Table.from_pylist(rows, schema=table.schema), folder / "results.parquet")
    (folder / "study.json").write_text((study / "study.json").read_text(), encoding="utf-8")
    report(folder, kpis=["distance_m"])
    out = capsys.readouterr().out
    assert "4 runs, 3 ok, 1 failed" in out
    assert f"failed run {rows[0]['index']}: ValueError: diverged\n" in out
    assert "Traceback" not in out
    ok = [r["distance_m"] for r in rows[1:]]
    cells = _summary_line(out, "distance_m")
    assert int(cells[1]) == 3 and float(cells[2]) == pytest.approx(np.mean(ok), rel=1e-4)
