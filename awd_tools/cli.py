"""The ``awd`` command line: layouts and scenarios, the differential rig, scenario runs on
every transport, and the bag tools (info, analyze, compare, regress, replay)."""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from awd_plant.physics.driveline.elements import Actuator
from awd_plant.physics.driveline.layout import LayoutError
from awd_plant.physics.driveline.rig import RigResult, run_rig, sweep
from awd_plant.physics.yaml_io import read_yaml
from awd_plant.ros.domain import ros_namespace
from awd_plant.runner.build import command_problem, run_actuators, run_clutches
from awd_plant.runner.config import MAX_DURATION, MIN_DURATION
from awd_plant.runner.paths import config_dir, find_layout, layout_names

from .outputs import OutputError, check_directory, check_new_files, safe_name

THESIS_LAYOUTS = ("open_ideal", "open_real", "open_real2", "lsd_zf_1", "lsd_zf_2", "lsd_zf_3",
                  "torsen_1", "torsen_2", "torsen_3", "torsen")


class UsageError(Exception):
    """A command-line value that cannot be used; printed without a traceback, exit 2."""


class _Parser(argparse.ArgumentParser):
    """argparse, with a usage error as one line on stderr (exit 2), as every other error."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} "
                     "--help)\n")


def _number(lo: float, hi: float, unit: str, *, lo_open: bool = False
            ) -> Callable[[str], float]:
    """An option's type: a finite number in [lo, hi] (``(lo, hi]`` with ``lo_open``)."""
    bracket = "(" if lo_open else "["

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            x = math.nan
        if not (math.isfinite(x) and (x > lo if lo_open else x >= lo) and x <= hi):
            raise argparse.ArgumentTypeError(f"expected a finite number in {bracket}{lo:g}, "
                                             f"{hi:g}] {unit}, got {text[:40]!r}")
        return x

    return parse


MAX_SWEEP = 1000  # points of one rig sweep
_TORQUE = _number(-1e5, 1e5, "N*m")
_DW = _number(-1e4, 1e4, "rad/s")


def _range(parse: Callable[[str], float]) -> Callable[[str], tuple[float, float, int]]:
    """An option's type: A:B:N, N points from A to B, each read by ``parse``."""

    def read(text: str) -> tuple[float, float, int]:
        parts = text.split(":")
        count = parts[2].strip() if len(parts) == 3 else ""
        if not count.isdigit() or not 1 <= int(count) <= MAX_SWEEP:
            raise argparse.ArgumentTypeError(f"expected A:B:N (start:stop:count, N in 1.."
                                             f"{MAX_SWEEP}), got {text[:40]!r}")
        return parse(parts[0]), parse(parts[1]), int(count)

    return read


def _assignment(text: str) -> tuple[str, float]:
    """``NAME=VALUE``: the value a number (finite and in the actuator's range is checked
    against the layout before the run)."""
    name, sep, value = text.partition("=")
    try:
        if not sep or not name.strip():
            raise ValueError
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text[:40]!r}") from None


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="awd", description="Virtual AWD driveline and ECU: layouts and scenarios, the "
                                "differential test rig, scenario runs over ROS 2 or direct, and "
                                "the bag tools (info, analyze, compare, regress, replay).")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("layouts", help="list the driveline layouts, one line each",
                       description="List config/drivelines/*.yaml: name, actuators, modes, "
                                   "description.")
    p.set_defaults(func=cmd_layouts)

    p = sub.add_parser(
        "rig", help="differential test rig (thesis Fig. 3-16)",
        description="Drive the layout's input with a torque while its front and rear outputs "
                    "are held at a speed difference dw = w_front - w_rear; report T_F, T_R, "
                    "the split, the locking coefficient b = |T_F - T_R| / (T_F + T_R) and "
                    "TBR = max/min.")
    p.add_argument("layouts", nargs="*", metavar="LAYOUT",
                   help="layout names (see `awd layouts`) or paths to layout files")
    p.add_argument("--thesis", action="store_true",
                   help="run the thesis's rig layouts at 200 N*m, 20 rad/s and print the "
                        "thesis's figures beside ours")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--input-torque", type=_TORQUE, default=200.0, metavar="NM",
                   help="input torque in N*m (default 200)")
    g.add_argument("--sweep-torque", type=_range(_TORQUE), metavar="A:B:N",
                   help="sweep the input torque from A to B N*m in N steps")
    g2 = p.add_mutually_exclusive_group()
    g2.add_argument("--dw", type=_DW, default=20.0, metavar="RAD_S",
                    help="output speed difference w_front - w_rear in rad/s (default 20)")
    g2.add_argument("--sweep-dw", type=_range(_DW), metavar="A:B:N",
                    help="sweep the speed difference from A to B rad/s in N steps")
    p.add_argument("--mode", help="a mode of the layout (e.g. AWD for chain_tc)")
    p.add_argument("--command", action="append", type=_assignment, default=[],
                   metavar="ACTUATOR=VALUE", help="set an actuator (Pa or N*m); repeatable")
    p.add_argument("--json", action="store_true", help="print JSON: one object, or a list")
    p.add_argument("--plot", metavar="FILE.png",
                   help="write the figure (a new file, never overwritten): b and TBR vs input "
                        "torque (torque sweep), dT vs dw (speed sweep), or the split bars")
    p.set_defaults(func=cmd_rig)

    p = sub.add_parser("scenarios", help="list the scenarios, one line each",
                       description="List config/scenarios/*.yaml: name, duration, description.")
    p.set_defaults(func=cmd_scenarios)

    p = sub.add_parser(
        "info", help="what a recorded bag holds",
        description="Topics, message types and counts, time span and the run's metadata "
                    "(scenario, layout, ECU, calibration, vehicle, transport, version, config "
                    "hash) of a rosbag2 directory or an .mcap file. A recording that did not "
                    "finish is read as far as it goes, with a warning saying where it ends.")
    p.add_argument("bag", metavar="BAG", help="rosbag2 directory or .mcap file")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser(
        "analyze", help="KPIs, CSV and plots of a recorded run",
        description="The KPIs of a recorded run (the same as its `awd run` printed, from any "
                    "transport), its time series as CSV and a summary plot. A recording "
                    "killed mid-run is analysed as far as it goes, with a warning.")
    p.add_argument("bag", metavar="BAG", help="rosbag2 directory or .mcap file")
    p.add_argument("--json", action="store_true", help="print the KPIs as one JSON object")
    p.add_argument("--csv", metavar="DIR", help="write DIR/series.csv (never overwritten)")
    p.add_argument("--plots", metavar="DIR",
                   help="write DIR/summary.png and the figure set (powertrain, axles, slips, "
                        "vehicle, clutches .png); refused if any of them exists")
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser(
        "compare", help="KPIs of several bags side by side",
        description="The KPIs of several recorded runs side by side, each with its change "
                    "against the first bag, and overlaid plots (for example the transfer "
                    "cases on mu_transition).")
    p.add_argument("bags", nargs="+", metavar="BAG", help="rosbag2 directories or .mcap files")
    p.add_argument("--json", action="store_true", help="print a list of KPI objects")
    p.add_argument("--plots", metavar="DIR",
                   help="write DIR/compare.png (speed, slips, yaw rate, coupling torque) and "
                        "DIR/compare_driveline.png (engine speed, axle torques, front share)")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser(
        "regress", help="replay a bag's sensor frames into an ECU and compare its commands",
        description="Feed the recorded sensor frames, in order, to an ECU strategy (open "
                    "loop) and compare its commands with the recorded ones: the largest and "
                    "the RMS difference per actuator. Exit 0 within --tolerance, 1 beyond.")
    p.add_argument("bag", metavar="BAG", help="rosbag2 directory recorded by awd run")
    p.add_argument("--ecu", metavar="STRATEGY",
                   help="the strategy to test (default: the bag's own)")
    p.add_argument("--calibration", metavar="FILE",
                   help="its calibration (default: the bag's, or config/ecu/<strategy>.yaml)")
    p.add_argument("--layout", help="the layout whose actuators to command (default: the bag's)")
    p.add_argument("--tolerance", type=_number(0.0, 1e12, "Pa or N*m"), default=1e-6,
                   metavar="X",
                   help="largest allowed |difference| in actuator units, Pa or N·m "
                        "(default 1e-6)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_regress)

    p = sub.add_parser(
        "check", help="run the golden cases and compare their KPIs (CI regression)",
        description="Run each case of a golden file (a scenario, layout, ECU strategy and "
                    "calibration) on the direct transport, unrecorded, and compare its KPIs "
                    "with the golden values and their tolerances: a table, then one line per "
                    "regression naming the KPI, its value, the golden value and the "
                    "tolerance. Exit 0 when all pass, 1 on a regression or a failed run, 2 on "
                    "a golden file or option that cannot be used.")
    p.add_argument("golden", metavar="GOLDEN.yaml",
                   help="the golden file (e.g. config/golden/strategies.yaml)")
    p.add_argument("--junit", metavar="FILE",
                   help="also write the results as JUnit XML (one testcase per KPI), "
                        "replacing FILE atomically")
    p.add_argument("--update", action="store_true",
                   help="rewrite the golden values from the runs (tolerances and the header "
                        "comment kept; nothing written if a run fails) and print what changed")
    p.add_argument("--only", nargs="+", metavar="CASE", help="only these cases")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser(
        "replay", help="republish a bag's topics with /clock",
        description="Republish the recorded topics, as recorded, with /clock in sim time, "
                    "at --rate times real time (as `ros2 bag play --clock` would), so "
                    "Foxglove, PlotJuggler or another node can consume them.")
    p.add_argument("bag", metavar="BAG", help="rosbag2 directory")
    p.add_argument("--rate", type=_number(1e-3, 1000.0, "x real time"),
                   default=1.0, metavar="X",
                   help="playback speed, × real time (default 1)")
    p.add_argument("--topics", nargs="+", metavar="TOPIC",
                   help="only these recorded topics (default: all)")
    p.add_argument("--namespace", type=_namespace, metavar="NAME",
                   help="publish in this ROS namespace (e.g. car1: /car1/sensors/...; default "
                        "the root, as recorded)")
    p.add_argument("--wait", type=_number(0.0, 600.0, "s"), default=5.0, metavar="SECONDS",
                   help="wait up to this long for a first subscriber before the first message "
                        "(messages sent before a subscriber is discovered are lost to it; "
                        "default 5, 0: start at once)")
    p.set_defaults(func=cmd_replay)

    p = sub.add_parser(
        "run", help="run a scenario and record it",
        description="Run a scenario with a driveline layout, record a rosbag2/MCAP bag and "
                    "print a KPI summary. The direct transport couples the plant and a fixed "
                    "or passive command source in-process (no DDS).")
    p.add_argument("scenario", metavar="SCENARIO", help="scenario name or .yaml path")
    p.add_argument("--layout", help="driveline layout (default: the scenario's or vehicle's)")
    p.add_argument("--vehicle", help="vehicle name or .yaml path (default: the scenario's)")
    p.add_argument("--ecu", default="passive",
                   help="ECU strategy: passive (actuators at rest), fixed (the scenario's "
                        "commands and --command), haldex, ... (the installed awd.strategies)")
    p.add_argument("--calibration", metavar="FILE",
                   help="the strategy's calibration (default config/ecu/<strategy>.yaml)")
    p.add_argument("--command", action="append", type=_assignment, default=[],
                   metavar="ACTUATOR=VALUE", help="a fixed command (with --ecu fixed)")
    p.add_argument("--transport", default="lockstep",
                   choices=("lockstep", "realtime", "direct"),
                   help="lockstep (default): plant, ECU and recorder nodes over ROS 2, the "
                        "plant waiting for each ECU answer (deterministic); realtime: the "
                        "plant on the wall clock, the ECU on its own timer; direct: "
                        "in-process without DDS (the lockstep numbers, faster)")
    p.add_argument("--processes", action="store_true",
                   help="run the ECU as a separate process over DDS on localhost")
    p.add_argument("--domain", type=_domain, metavar="ID",
                   help="ROS transports: run on this ROS domain, to watch the run with other "
                        "nodes (default: a free domain reserved for this run, so concurrent "
                        "runs never see each other)")
    p.add_argument("--namespace", type=_namespace, metavar="NAME",
                   help="ROS transports: run the plant, ECU and recorder in this ROS namespace "
                        "(car1 → /car1/vehicle/wheel_states, /car1/clock ...), so that cars in "
                        "other namespaces can share the --domain; the bag keeps the root "
                        "names and records the namespace")
    p.add_argument("--timeout", type=_number(0.01, 600.0, "s"), default=5.0,
                   metavar="S",
                   help="lockstep: wall seconds to wait for each ECU answer")
    p.add_argument("--duration", type=_number(MIN_DURATION, MAX_DURATION, "s"),
                   metavar="S", help="override the duration (s, at most 3600; the same on "
                                     "every transport)")
    p.add_argument("--out", metavar="DIR",
                   help="bag directory, created before the run and refused if it exists "
                        "(default bags/<scenario>-<layout>-<ecu>-<time>[-N], the first free "
                        "name); the summary plot goes inside it, DIR/summary.png")
    p.add_argument("--no-bag", action="store_true", help="run without recording")
    p.add_argument("--sensors", choices=("production", "ideal"),
                   help="the ECU's sensors: production (tooth wheels, IMU bias and noise, "
                        "bus latency) or ideal (exact, undelayed); default: the scenario's, "
                        "else the vehicle's")
    p.add_argument("--baseline", metavar="LAYOUT[:ECU]", type=_baseline,
                   help="also run the scenario on this layout and ECU (default passive) over "
                        "the direct transport, unrecorded, and print the KPIs side by side "
                        "with the change in %% (e.g. --baseline fwd)")
    p.add_argument("--foxglove", nargs="?", const=("127.0.0.1", 8765), type=_endpoint,
                   metavar="[HOST:]PORT",
                   help="serve the run's recorded topics live over the Foxglove WebSocket "
                        "protocol on HOST:PORT (default 127.0.0.1:8765): the run waits for a "
                        "viewer to subscribe, goes at --rate times real time, and the server "
                        "stays up after it until Ctrl-C")
    p.add_argument("--rate", type=_number(1e-3, 1000.0, "x real time"), metavar="X",
                   help="with --foxglove: the run's pace, × real time (default 1)")
    p.add_argument("--json", action="store_true", help="print the KPI summary as one object")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser(
        "sweep", help="run a study: many headless runs on Dask, one Parquet table",
        description="Expand STUDY.yaml (config/studies/: grids, random and Latin-hypercube "
                    "samples, sensor-noise seeds, overrides by dotted path), check every run, "
                    "and run them headless (direct transport) on a local Dask cluster of one "
                    "worker per core, or on the cluster at --address. One row per run goes "
                    "to OUT/results.parquet; run the same command again to resume (finished "
                    "runs are skipped).")
    p.add_argument("study", metavar="STUDY", help="a study file (.yaml)")
    p.add_argument("--out", metavar="DIR",
                   help="the study's folder: new, or holding this study to resume it "
                        "(default studies/<name>)")
    p.add_argument("--address", metavar="tcp://HOST:PORT",
                   help="join the running Dask scheduler there instead of starting a local "
                        "cluster")
    p.add_argument("--workers", type=int, metavar="N",
                   help="the local cluster's worker processes (default one per core)")
    p.add_argument("--serial", action="store_true",
                   help="run in this process, one run after another, without Dask")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser(
        "report", help="a study's summary table and figures (KPI vs parameter, histograms, "
                       "Pareto front)",
        description="Read STUDY_DIR/results.parquet (awd sweep --out): print per numeric KPI "
                    "the count of ok runs, mean, std, min, median and max, and the failed "
                    "runs with their errors; write summary.csv and the figures into a new "
                    "folder (STUDY_DIR/report, else report-2, ...).")
    p.add_argument("study_dir", metavar="STUDY_DIR", help="a study's folder (awd sweep --out)")
    p.add_argument("--kpis", nargs="+", metavar="K",
                   help="the KPIs to tabulate and plot (default: every numeric KPI in the "
                        "table, those that vary in the figures)")
    p.add_argument("--pareto", nargs=2, metavar=("A[:min|max]", "B[:min|max]"),
                   help="two numeric KPIs and their senses (default min): print and plot "
                        "their Pareto front")
    p.add_argument("--out", metavar="DIR",
                   help="the report's folder: new (default STUDY_DIR/report, numbered if "
                        "taken)")
    p.set_defaults(func=cmd_report)
    return parser


_VALUE_OPTIONS = ("--sweep-torque", "--sweep-dw", "--dw", "--input-torque")


def _join_negative_values(argv: list[str]) -> list[str]:
    """``--sweep-dw -60:60:13`` would read "-60:60:13" as an option; join it as
    ``--sweep-dw=-60:60:13`` so negative ranges work without the ``=``."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        arg = argv[i]
        if arg in _VALUE_OPTIONS and i + 1 < len(argv) and argv[i + 1].startswith("-"):
            out.append(f"{arg}={argv[i + 1]}")
            i += 2
            continue
        out.append(arg)
        i += 1
    return out


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser().parse_args(_join_negative_values(argv))
    except SystemExit as exc:  # a usage error (2, one line on stderr: _Parser), or --help
        return exc.code if isinstance(exc.code, int) else 2
    try:
        return int(args.func(args) or 0)
    except (LayoutError, UsageError, FileExistsError, OutputError) as exc:
        print(f"error: {' '.join(str(exc).split())}", file=sys.stderr)  # one line
        return 2
    except BrokenPipeError:  # the reader went away (`awd scenarios | head`): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:  # the machine's: disk full, a name too long, stdout on /dev/full
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        print(f"error: {exc.strerror or type(exc).__name__}{where}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return _interrupted(args)
    except Exception as exc:
        if type(exc).__name__ == "ExternalShutdownException":  # rclpy on SIGINT/SIGTERM
            return _interrupted(args)
        raise


def _interrupted(args: argparse.Namespace) -> int:
    # not while `--foxglove` waits for its viewer: no bag is claimed before
    recording = args.func is cmd_run and not args.no_bag and not getattr(args, "waiting", False)
    print("interrupted" + (": the bag so far is closed and readable" if recording else ""),
          file=sys.stderr)
    return 130


def cmd_layouts(args: argparse.Namespace) -> int:
    if not layout_names():
        raise UsageError(f"no layouts in {config_dir() / 'drivelines'} (set AWD_CONFIG_DIR to "
                         "a config directory with drivelines/*.yaml)")
    rows = []
    for name in layout_names():
        layout = find_layout(name)
        acts = ",".join(layout.actuators) or "-"
        modes = ",".join(layout.modes) or "-"
        rows.append((name, acts, modes, layout.description))
    width = max(len(r[0]) for r in rows)
    for name, acts, modes, desc in rows:
        print(f"{name:<{width}}  actuators={acts:<9} modes={modes:<16} {desc}")
    return 0


def cmd_info(args: argparse.Namespace) -> int:
    from .bags.info import BagError, format_info, read_info  # noqa: PLC0415

    try:
        info = read_info(args.bag)
    except BagError as exc:
        raise UsageError(str(exc)) from None
    print(_to_json(info.as_dict(), indent=2) if args.json else format_info(info))
    _warn(args.bag, info.warning)
    return 0


def _warn(bag: str, warning: str | None) -> None:
    """The one warning line of a damaged or unfinished bag (awd_tools.bags.reading)."""
    from .bags.reading import one_line  # noqa: PLC0415

    if warning:
        print(f"warning: {one_line(bag)}: {warning}", file=sys.stderr)


def cmd_analyze(args: argparse.Namespace) -> int:
    from .bags.analysis import analyze, csv_path, write_csv  # noqa: PLC0415
    from .bags.info import BagError  # noqa: PLC0415

    # the outputs are checked before the work; the figure set's names depend on the bag
    if args.csv:
        check_new_files([csv_path(args.csv)], "--csv")
    if args.plots:
        check_directory(args.plots, "--plots")
    try:
        result = analyze(args.bag)
    except BagError as exc:
        raise UsageError(str(exc)) from None
    kpis = dict(result.kpis)
    paths = []
    if args.plots:
        from .plots.analysis import figure_paths  # noqa: PLC0415 - matplotlib when plotting

        paths = check_new_files([Path(args.plots) / "summary.png",
                                 *figure_paths(args.plots, result.columns)], "--plots")
    if args.csv:
        kpis["csv"] = str(write_csv(result, args.csv))
    if args.plots:
        from .plots.analysis import plot_analysis  # noqa: PLC0415
        from .plots.run import plot_run  # noqa: PLC0415

        title = " — ".join(result.metadata.get(k, "?") for k in ("scenario", "layout", "ecu"))
        plot_run(result.series, paths[0], title)
        plot_analysis(result.columns, args.plots, title)
        kpis["plots"] = [str(p) for p in paths]
    print(_to_json(kpis, indent=2) if args.json else _kpi_table(kpis, None))
    _warn(args.bag, result.warning)
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from .bags.analysis import analyze  # noqa: PLC0415
    from .bags.info import BagError  # noqa: PLC0415

    plots = []
    if args.plots:
        plots = check_new_files([Path(args.plots) / name for name in
                                 ("compare.png", "compare_driveline.png")], "--plots")
    try:
        results = [analyze(bag) for bag in args.bags]
    except BagError as exc:
        raise UsageError(str(exc)) from None
    labels = [" / ".join(r.metadata.get(k, "?") for k in ("layout", "ecu")) for r in results]
    if args.plots:
        # matplotlib only when plotting
        from .plots.analysis import plot_compare_driveline  # noqa: PLC0415
        from .plots.run import plot_compare  # noqa: PLC0415

        plot_compare([r.series for r in results], labels, plots[0])
        plot_compare_driveline([r.columns for r in results], labels, plots[1])
    if args.json:
        print(_to_json([{"bag": str(b), **r.kpis} for b, r in zip(args.bags, results,
                                                                     strict=True)], indent=2))
    else:
        print(_compare_table(labels, [r.kpis for r in results]))
    for bag, r in zip(args.bags, results, strict=True):
        _warn(bag, r.warning)
    return 0


def _compare_table(labels: list[str], runs: list[dict[str, object]]) -> str:
    """One KPI per line, one column per run; numbers after the first with their change
    against it in %."""
    width = max(len(k) for k in runs[0])
    col = max(14, *(len(label) for label in labels))
    lines = [f"{'':<{width}}  " + "  ".join(f"{label:>{col}}" for label in labels)]
    for key, first in runs[0].items():
        cells = []
        for k, run in enumerate(runs):
            value = run.get(key)
            cell = _cell(value)
            change = _change(value, first) if k else ""
            if change:
                cell += f" ({change})"
            cells.append(f"{cell:>{col}}")
        lines.append(f"{key:<{width}}  " + "  ".join(cells))
    return "\n".join(lines)


def cmd_regress(args: argparse.Namespace) -> int:
    from .bags.info import BagError  # noqa: PLC0415
    from .bags.regress import regress  # noqa: PLC0415

    def progress(done: int, total: int) -> None:
        if not args.json and sys.stderr.isatty():
            print(f"\rregress: frame {done} / {total}", end="", file=sys.stderr, flush=True)

    if args.calibration is not None and not Path(args.calibration).is_file():
        raise UsageError(f"--calibration {args.calibration}: no such file")
    try:
        result = regress(args.bag, ecu=args.ecu, calibration=args.calibration,
                         layout=args.layout, progress=progress)
    except (BagError, ValueError, KeyError) as exc:
        raise UsageError(_message(exc)) from None
    if not args.json and sys.stderr.isatty():
        print(file=sys.stderr)
    _warn(args.bag, result.warning)
    ok = result.within(args.tolerance)
    if args.json:
        print(_to_json({"bag": str(result.bag), "ecu": result.ecu,
                          "calibration": result.calibration, "tolerance": args.tolerance,
                          "within": ok,
                          "actuators": [d.as_dict() for d in result.differences]}, indent=2))
    else:
        print(f"ECU {result.ecu}, calibration {result.calibration or '-'} against {result.bag}")
        for d in result.differences:
            print(f"  {d.actuator:<10} frames {d.frames:>6}  max |Δ| {d.max_abs:.6g}  "
                  f"RMS {d.rms:.6g}")
        print(f"{'within' if ok else 'BEYOND'} tolerance {args.tolerance:g}")
    return 0 if ok else 1


def cmd_check(args: argparse.Namespace) -> int:
    from .check.command import check  # noqa: PLC0415 - the runner only when checking

    if args.update and args.junit:
        raise UsageError("--junit reports a check, --update rewrites the golden values: give "
                         "one")
    return check(args.golden, junit=args.junit, update=args.update, only=args.only)


def cmd_replay(args: argparse.Namespace) -> int:
    """Replay a bag; on this machine only unless ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise
    (as ``awd run``); SIGINT/SIGTERM end it within 0.05 s, exit 130."""
    import rclpy  # noqa: PLC0415
    from rclpy.signals import SignalHandlerOptions  # noqa: PLC0415

    from awd_plant.ros.executor import catch_signals, init_error  # noqa: PLC0415

    from .bags.info import BagError  # noqa: PLC0415
    from .bags.replay import replay  # noqa: PLC0415

    def progress(t: float, total: float) -> None:
        if sys.stderr.isatty():
            print(f"\rreplay: {t:7.2f} / {total:.2f} s", end="", file=sys.stderr, flush=True)

    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    try:
        rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # rclpy's RCLError: e.g. ROS_DOMAIN_ID=abc
        raise UsageError(f"ROS 2 could not start (check ROS_DOMAIN_ID and the ROS_* "
                         f"environment): {init_error(exc)}") from None
    previous = catch_signals()
    try:
        sent = replay(args.bag, rate=args.rate, topics=args.topics, progress=progress,
                      namespace=args.namespace or "/", wait=args.wait,
                      warning=lambda text: _warn(args.bag, text))
    except (BagError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    except KeyboardInterrupt:
        print("\ninterrupted: replay stopped" if sys.stderr.isatty()
              else "interrupted: replay stopped", file=sys.stderr)
        return 130
    finally:
        rclpy.shutdown()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if sys.stderr.isatty():
        print(file=sys.stderr)
    width = max(map(len, sent), default=0)
    for topic, count in sent.items():
        print(f"{topic:<{width}} {count:>7}")
    return 0


def cmd_scenarios(args: argparse.Namespace) -> int:
    from awd_plant.runner.config import load_scenario, scenario_names  # noqa: PLC0415

    for name in scenario_names():
        sc = load_scenario(name)
        print(f"{name:<20} {sc.duration:6.1f} s  {sc.description}")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from awd_plant.runner.config import load_scenario  # noqa: PLC0415

    def on_sigterm(signum: int, frame: object) -> None:
        raise KeyboardInterrupt  # unwinds through the recorder's close() (direct transport;
        # the ROS transports install their own flag-setting handlers while they run)

    for sig in (signal.SIGTERM, signal.SIGINT):  # SIGINT too: a background job ignores it
        signal.signal(sig, on_sigterm)
    _check_run_options(args)
    scenario = load_scenario(args.scenario)
    layout = args.layout or scenario.layout
    if layout is not None:
        find_layout(layout)  # fail before the run on an unknown layout
    _check_commands(args.command, run_actuators(scenario, args.layout, args.vehicle))
    if args.baseline is not None:
        try:
            find_layout(args.baseline[0])
        except LayoutError as exc:
            raise UsageError(f"--baseline: {exc}") from None
    view = _start_view(args, scenario) if args.foxglove else None
    try:
        out = None if args.no_bag else _claim_bag(args, scenario.name, layout)
        try:
            code = _run(args, scenario, layout, out, view)
            if view is not None:
                _serve_on(view)
            return code
        finally:
            if out is not None:
                from awd_plant.ros.recorder import release_claim  # noqa: PLC0415

                release_claim(out)  # nothing recorded: no empty directory left behind
    finally:
        if view is not None:
            view.close()


def cmd_sweep(args: argparse.Namespace) -> int:
    # dask and numba load here only: the other commands start without them
    from .studies.engine import Progress, claim, close, connect, run_study  # noqa: PLC0415
    from .studies.results import Journal, finished  # noqa: PLC0415
    from .studies.study import load_study  # noqa: PLC0415

    starting = {"now": False, "stopped": False}

    def on_signal(signum: int, frame: object) -> None:
        if starting["now"]:  # distributed cannot close a half-started cluster: stop after
            starting["stopped"] = True
            return
        raise KeyboardInterrupt  # Ctrl-C or a kill: stop, cancel, keep the rows (resumable)

    for sig in (signal.SIGTERM, signal.SIGINT):  # SIGINT too: a background job ignores it
        signal.signal(sig, on_signal)
    if args.workers is not None and (args.workers < 1 or args.address or args.serial):
        raise UsageError(f"--workers {args.workers}: expected a count ≥ 1 of local workers "
                         f"(not with --address or --serial)")
    study = load_study(args.study)
    out = Path(args.out or Path("studies") / safe_name(study.name))
    if claim(out, study):
        print(f"resuming {out}", file=sys.stderr)
    done = finished(Journal(out).rows()) & {spec["run_id"] for spec in study.runs}
    progress = Progress(study.name, len(study.runs), len(done))
    starting["now"] = True
    try:
        client = None if args.serial else connect(args.address, args.workers)
    except ConnectionError as exc:
        raise UsageError(str(exc)) from None
    starting["now"] = False
    try:
        if starting["stopped"]:
            raise KeyboardInterrupt
        summary = run_study(study, out, client, serial=args.serial, on_row=progress.update)
    except KeyboardInterrupt:
        print(f"\ninterrupted: the finished runs are kept in {out}; the same command "
              f"resumes", file=sys.stderr)
        return 130
    finally:
        if client is not None:
            close(client)
    progress.finish(summary)
    print(f"results: {summary.table}")
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from .studies.report import ReportError, report  # noqa: PLC0415 - pyarrow here only

    try:
        report(args.study_dir, args.out, args.kpis, args.pareto)
    except ReportError as exc:
        raise UsageError(str(exc)) from None
    return 0


def _endpoint(text: str) -> tuple[str, int]:
    """``[HOST:]PORT`` of ``--foxglove`` (HOST default 127.0.0.1: this machine only)."""
    host, _, port = text.rpartition(":")
    if not port.isdigit() or not 1 <= int(port) <= 65535 or (_ and not host):
        # `awd run --foxglove SCENARIO` hands the scenario to the option: say how to mean it
        hint = ("" if any(c.isdigit() for c in text) else
                " (a scenario? put --foxglove after it, or give the port)")
        raise argparse.ArgumentTypeError(f"expected [HOST:]PORT, PORT in 1..65535, got "
                                         f"{text[:40]!r}{hint}")
    return host or "127.0.0.1", int(port)


def _start_view(args: argparse.Namespace, scenario: Any) -> Any:
    """The ``--foxglove`` server, with the contract's topics advertised, once a viewer has
    subscribed (foxglove-sdk imported only here: the other commands start without it)."""
    from awd_plant.ros.contract import load_contract, run_topics  # noqa: PLC0415

    from .live.foxglove_server import FoxgloveView, PortInUseError  # noqa: PLC0415

    host, port = args.foxglove
    actuators = {name: "torque" if act.kind == "torque" else "pressure" for name, act in
                 run_actuators(scenario, args.layout, args.vehicle).items()}
    topics = run_topics(load_contract(), actuators,
                        run_clutches(scenario, args.layout, args.vehicle))
    try:
        view = FoxgloveView(host, port, rate=None if args.transport == "realtime"
                            else args.rate or 1.0, topics=topics)
    except PortInUseError as exc:
        raise UsageError(f"--foxglove: {exc}") from None
    except RuntimeError as exc:  # the SDK's: an address that cannot be bound
        raise UsageError(f"--foxglove {host}:{port}: {' '.join(str(exc).split())}") from None
    try:
        args.waiting = True  # before the line: a Ctrl-C right after it finds no bag
        print(f"foxglove: {view.url} (open it in Foxglove: Open connection → Foxglove "
              f"WebSocket; layout: {config_dir() / 'foxglove' / 'awd_layout.json'}); waiting "
              f"for a viewer to subscribe", file=sys.stderr, flush=True)
        view.wait_for_viewer()
        args.waiting = False
    except BaseException:
        view.close()
        raise
    return view


def _serve_on(view: Any) -> None:
    """After the run: the view stays up (the viewer keeps its plots) until Ctrl-C."""
    import time  # noqa: PLC0415

    try:  # from the line on: a Ctrl-C right after it ends the serving, not the run
        print("foxglove: the run is over; serving until Ctrl-C", file=sys.stderr, flush=True)
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        pass


def _check_run_options(args: argparse.Namespace) -> None:
    """What the options of ``awd run`` say together: one meaning each, or refused."""
    if args.no_bag and args.out is not None:
        raise UsageError("--out and --no-bag contradict each other: give one")
    if args.foxglove and args.no_bag:
        raise UsageError("--foxglove serves what the bag records: drop --no-bag")
    if args.rate is not None and not args.foxglove:
        raise UsageError("--rate paces the --foxglove live view: give --foxglove")
    if args.rate is not None and args.transport == "realtime":
        raise UsageError("--rate: the realtime transport runs at 1 × real time")
    if args.out is not None and (not args.out.strip() or any(
            ord(c) < 32 or ord(c) == 127 for c in args.out)):
        raise UsageError(f"--out {args.out!r}: expected a folder name without control "
                         f"characters")
    names = [name for name, _ in args.command]
    if args.command and args.ecu != "fixed":
        raise UsageError(f"--command is what the fixed ECU commands: give --ecu fixed "
                         f"(the {args.ecu} ECU decides its own commands)")
    if len(set(names)) < len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        raise UsageError(f"--command {', '.join(twice)}: given more than once")


def _claim_bag(args: argparse.Namespace, scenario: str, layout: str | None) -> Path:
    """The run's bag directory, created now (before the run): ``--out``, refused if it exists
    or cannot be created; else ``bags/<scenario>-<layout>-<ecu>-<time>``, its parts made safe
    (outputs.safe_name) and suffixed -2, -3 ... if taken (by a run started in the same second).
    """
    import time  # noqa: PLC0415

    from awd_plant.ros.recorder import claim_bag  # noqa: PLC0415 - rosbags

    if args.out:
        out, option = Path(args.out), "--out"
    else:
        stamp = time.strftime("%Y%m%d-%H%M%S")
        parts = (scenario, layout or "default", args.ecu, stamp)
        out, option = config_dir().parent / "bags" / "-".join(map(safe_name, parts)), "bag"
    if args.out and (out.exists() or out.is_symlink()):
        raise UsageError(f"--out {out} exists: refusing to overwrite a recording")
    check_directory(out.parent, option, out)
    try:
        return claim_bag(out, unique=not args.out)
    except FileExistsError as exc:
        raise UsageError(f"{option} {out}: {exc.strerror or 'exists'}: refusing to overwrite"
                         ) from None
    except OSError as exc:
        raise UsageError(f"{option} {out}: cannot create the bag directory "
                         f"({exc.strerror or type(exc).__name__})") from None


def _run(args: argparse.Namespace, scenario: Any, layout: str | None,
         out: Path | None, view: Any = None) -> int:
    """The run of ``cmd_run``, recorded to ``out`` (claimed) unless None, and served live to
    ``view`` (a recorder sink) when given."""
    sinks = [] if view is None else [view]
    from awd_plant.runner.direct import run_direct  # noqa: PLC0415

    def progress(t: float, total: float) -> None:
        if not args.json and sys.stderr.isatty():
            print(f"\r{scenario.name}: {t:6.2f} / {total:.2f} s", end="", file=sys.stderr,
                  flush=True)

    from awd_plant.physics.vehicle_kernel import kernels_cached  # noqa: PLC0415
    from awd_plant.runner.series import RunSeries  # noqa: PLC0415

    if not kernels_cached():
        print("note: first run here: compiling the physics kernels (about 10 s, cached "
              "afterwards)", file=sys.stderr)
    series = RunSeries()
    try:
        if args.transport == "direct":
            ros_only = [name for name, given in (("--processes", args.processes),
                                                 ("--domain", args.domain is not None),
                                                 ("--namespace", args.namespace is not None))
                        if given]
            if ros_only:
                raise UsageError(f"{ros_only[0]} needs a ROS transport (lockstep or realtime), "
                                 f"got --transport direct")
            from awd_plant.ros.recorder import BagRecorder  # noqa: PLC0415 - rosbags

            kpis = run_direct(scenario, layout=args.layout, vehicle=args.vehicle,
                              duration=args.duration,
                              recorder=(BagRecorder(out, sinks=sinks) if out is not None
                                        else None),
                              ecu=args.ecu, commands=dict(args.command), progress=progress,
                              series=series, calibration=args.calibration,
                              sensors=args.sensors)
        else:
            from awd_plant.ros.executor import LockstepTimeoutError  # noqa: PLC0415 - rclpy
            from awd_plant.ros.lockstep import run_lockstep  # noqa: PLC0415

            try:
                kpis = run_lockstep(args.scenario, transport=args.transport,
                                    processes=args.processes, layout=args.layout,
                                    vehicle=args.vehicle,
                                    duration=args.duration, out=out, ecu=args.ecu,
                                    commands=dict(args.command), timeout=args.timeout,
                                    progress=progress, series=series,
                                    calibration=args.calibration, sensors=args.sensors,
                                    domain=args.domain, sinks=sinks,
                                    namespace=args.namespace or "/")
            except LockstepTimeoutError as exc:
                print(f"error: {exc}", file=sys.stderr)
                return 1
    except (ValueError, KeyError) as exc:
        raise UsageError(_message(exc)) from None
    if not args.json and sys.stderr.isatty():
        print(file=sys.stderr)
    if out is not None:
        from .plots.run import plot_run  # noqa: PLC0415 - matplotlib only when recording

        plot = out / "summary.png"  # inside the bag's own directory: nothing else touched
        plot_run(series, plot, f"{scenario.name} — {kpis['layout']} — {args.ecu}")
        kpis["plot"] = str(plot)
    base = None
    if args.baseline is not None:
        base_layout, base_ecu = args.baseline
        try:
            base = run_direct(scenario, layout=base_layout, vehicle=args.vehicle,
                              duration=args.duration, ecu=base_ecu)
        except (ValueError, KeyError) as exc:
            raise UsageError(f"--baseline: {_message(exc)}") from None
    if args.json:
        print(_to_json(kpis if base is None else {**kpis, "baseline": base}, indent=2))
    else:
        print(_kpi_table(kpis, base))
    return 0 if kpis.get("finite", True) else 1


def _namespace(text: str) -> str:
    try:
        return ros_namespace(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _domain(text: str) -> int:
    if not text.isdigit() or not 0 <= int(text) <= 232:
        raise argparse.ArgumentTypeError(f"expected a ROS domain id, an integer in [0, 232], "
                                         f"got {text!r}")
    return int(text)


def _check_commands(commands: Sequence[tuple[str, float]], actuators: Mapping[str, Actuator],
                    where: str = "") -> None:
    """Every ``--command NAME=VALUE`` names an actuator of the run and is in its range (on
    every transport, before anything runs)."""
    for name, value in commands:
        problem = command_problem(name, value, actuators)
        if problem:
            raise UsageError(f"--command {name}={value:g}: actuator {name!r}{where}: {problem}")


def _baseline(text: str) -> tuple[str, str]:
    layout, _, ecu = text.partition(":")
    if not layout:
        raise argparse.ArgumentTypeError(f"expected LAYOUT[:ECU], got {text!r}")
    return layout, ecu or "passive"


_RUN_ONLY = ("wall_time", "real_time_factor", "bag", "plot", "refused_commands", "transport",
             "processes", "namespace", "frames", "published", "recorded", "energy")


def _message(exc: Exception) -> str:
    """The error's text (a KeyError's without the quotes its str() adds)."""
    if isinstance(exc, KeyError) and exc.args:
        return str(exc.args[0])
    return str(exc)


def _flat(kpis: dict[str, object]) -> dict[str, object]:
    """A nested block (the energy ledger) as ``block.key`` lines."""
    out: dict[str, object] = {}
    for key, value in kpis.items():
        if isinstance(value, dict) and key not in {"published", "recorded"}:
            out.update({f"{key}.{k}": v for k, v in value.items()})
        else:
            out[key] = value
    return out


def _kpi_table(kpis: dict[str, object], base: dict[str, object] | None) -> str:
    """One KPI per line; with a baseline, its value and the run's change against it in %."""
    kpis = _flat(kpis)
    base = None if base is None else _flat(base)
    width = max(len(k) for k in kpis)
    if base is None:
        return "\n".join(f"{key:<{width}}  {_cell(value)}" for key, value in kpis.items())
    lines = [f"{'':<{width}}  {'run':>14}  {'baseline':>14}  {'change':>8}"]
    for key, value in kpis.items():
        other = base.get(key)
        if key in _RUN_ONLY or key.startswith("energy."):
            lines.append(f"{key:<{width}}  {value}")
            continue
        change = _change(value, other)
        lines.append(f"{key:<{width}}  {_cell(value):>14}  {_cell(other):>14}  {change:>8}")
    return "\n".join(lines)


def _to_json(value: object, indent: int = 2) -> str:
    """JSON of ``value`` with every non-finite number as ``null`` (NaN and Infinity are not
    JSON)."""
    def clean(v: object) -> object:
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, list | tuple):
            return [clean(x) for x in v]
        return v

    return json.dumps(clean(value), indent=indent, allow_nan=False)


def _change(value: object, base: object) -> str:
    """The run's change against the baseline in %, where that means something: both numbers,
    and the baseline not near zero (at least 1 % of the run's magnitude; a KPI that the
    baseline car hardly has, like the slip of an undriven axle, shows ``n/a``)."""
    numbers = all(isinstance(x, int | float) and not isinstance(x, bool)
                  and math.isfinite(x) for x in (value, base))
    if not numbers:
        return ""
    if value == base:
        return "+0.0 %"
    if abs(base) < 0.01 * abs(value):  # type: ignore[arg-type]
        return "n/a"
    return f"{100.0 * (value - base) / abs(base):+.1f} %"  # type: ignore[operator]


def _cell(value: object) -> str:
    if isinstance(value, list):
        return ",".join(map(str, value)) or "-"
    return "-" if value is None else str(value)


def _rig_runs(args: argparse.Namespace) -> list[RigResult]:
    names = list(THESIS_LAYOUTS) if args.thesis else args.layouts
    if not names:
        raise UsageError("name at least one LAYOUT (see `awd layouts`), or use --thesis")
    torques = sweep(*args.sweep_torque) if args.sweep_torque else [args.input_torque]
    speeds = sweep(*args.sweep_dw) if args.sweep_dw else [args.dw]
    commands = dict(args.command)
    layouts = [find_layout(n) for n in names]
    total = len(layouts) * len(torques) * len(speeds)
    results = []
    for layout in layouts:
        if args.mode and args.mode not in layout.modes:
            raise UsageError(f"layout {layout.name!r} has no mode {args.mode!r}: expected one of "
                             f"{', '.join(layout.modes) or '(none)'}")
        _check_commands(args.command, layout.actuators, f" of layout {layout.name!r}")
        for t_in in torques:
            for dw in speeds:
                try:
                    results.append(run_rig(layout, t_in, dw, mode=args.mode, commands=commands))
                except ValueError as exc:
                    raise UsageError(str(exc)) from None
                if total > 1 and not args.json and sys.stderr.isatty():
                    print(f"\rrig {len(results)}/{total}", end="", file=sys.stderr, flush=True)
    if total > 1 and not args.json and sys.stderr.isatty():
        print(file=sys.stderr)
    return results


def cmd_rig(args: argparse.Namespace) -> int:
    if args.plot:
        check_new_files([args.plot], "--plot")
    results = _rig_runs(args)
    if args.json:
        out = [_jsonable(r.as_dict()) for r in results]
        print(_to_json(out[0] if len(out) == 1 else out, indent=2))
    else:
        reference = _reference() if args.thesis else {}
        print(_table(results, reference))
    if args.plot:
        from .plots.rig import plot_rig  # noqa: PLC0415 - matplotlib only when plotting

        plot_rig(results, args.plot, by="dw" if args.sweep_dw else
                 ("torque" if args.sweep_torque else "split"))
        if not args.json:
            print(f"wrote {args.plot}")
    return 0


def _jsonable(d: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in d.items()}


def _reference() -> dict[str, dict[str, float]]:
    return read_yaml(config_dir() / "rig_reference.yaml") or {}


def _fmt(x: float | None, spec: str) -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _table(results: list[RigResult], reference: dict[str, dict[str, float]]) -> str:
    head = (f"{'layout':<20} {'T_in':>7} {'dw':>6} {'T_F':>8} {'T_R':>8} "
            f"{'split F:R':>11} {'b':>6} {'TBR':>6}")
    if reference:
        head += f"   {'thesis F:R':>11} {'b':>5} {'TBR':>5}"
    lines = [head, "-" * len(head)]
    for r in results:
        split = f"{r.split_front_pct:5.1f}:{r.split_rear_pct:<5.1f}"
        line = (f"{r.layout:<20} {r.input_torque:7.1f} {r.dw:6.1f} {r.torque_front:8.2f} "
                f"{r.torque_rear:8.2f} {split:>11} {_fmt(r.b, '6.3f')} {_fmt(r.tbr, '6.2f')}")
        ref = reference.get(r.layout)
        if reference:
            if ref:
                s = ref.get("split")
                ref_split = f"{s:5.1f}:{100 - s:<5.1f}" if s is not None else "-"
                line += (f"   {ref_split:>11} {_fmt(ref.get('b'), '5.2f'):>5} "
                         f"{_fmt(ref.get('tbr'), '5.2f'):>5}")
            else:
                line += f"   {'-':>11} {'-':>5} {'-':>5}"
        lines.append(line)
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
