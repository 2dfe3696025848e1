"""The bag tools: ``awd info``, ``analyze``, ``compare``, ``regress`` and ``replay``."""

from __future__ import annotations

import argparse
import os
import signal
import sys
from pathlib import Path
from typing import Any

from ..outputs import check_directory, check_new_files
from .options import UsageError, namespace_type, number_type
from .tables import cell_text, error_text, kpi_table, percent_change, to_json


def register(sub: Any) -> None:
    """Add this module's commands to the ``awd`` subparsers ``sub``."""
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
    p.add_argument("--tolerance", type=number_type(0.0, 1e12, "Pa or N*m"), default=1e-6,
                   metavar="X",
                   help="largest allowed |difference| in actuator units, Pa or N·m "
                        "(default 1e-6)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_regress)
    p = sub.add_parser(
        "replay", help="republish a bag's topics with /clock",
        description="Republish the recorded topics, as recorded, with /clock in sim time, "
                    "at --rate times real time (as `ros2 bag play --clock` would), so "
                    "Foxglove, PlotJuggler or another node can consume them.")
    p.add_argument("bag", metavar="BAG", help="rosbag2 directory")
    p.add_argument("--rate", type=number_type(1e-3, 1000.0, "x real time"),
                   default=1.0, metavar="X",
                   help="playback speed, × real time (default 1)")
    p.add_argument("--topics", nargs="+", metavar="TOPIC",
                   help="only these recorded topics (default: all)")
    p.add_argument("--namespace", type=namespace_type, metavar="NAME",
                   help="publish in this ROS namespace (e.g. car1: /car1/sensors/...; default "
                        "the root, as recorded)")
    p.add_argument("--wait", type=number_type(0.0, 600.0, "s"), default=5.0, metavar="SECONDS",
                   help="wait up to this long for a first subscriber before the first message "
                        "(messages sent before a subscriber is discovered are lost to it; "
                        "default 5, 0: start at once)")
    p.set_defaults(func=cmd_replay)


def cmd_info(args: argparse.Namespace) -> int:
    from ..bags.info import BagError, format_info, read_info  # noqa: PLC0415

    try:
        info = read_info(args.bag)
    except BagError as exc:
        raise UsageError(str(exc)) from None
    print(to_json(info.as_dict(), indent=2) if args.json else format_info(info))
    _warn(args.bag, info.warning)
    return 0

def _warn(bag: str, warning: str | None) -> None:
    """The one warning line of a damaged or unfinished bag (awd_tools.bags.reading)."""
    from ..bags.reading import one_line  # noqa: PLC0415

    if warning:
        print(f"warning: {one_line(bag)}: {warning}", file=sys.stderr)

def cmd_analyze(args: argparse.Namespace) -> int:
    from ..bags.analysis import analyze, csv_path, write_csv  # noqa: PLC0415
    from ..bags.info import BagError  # noqa: PLC0415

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
        from ..plots.analysis import figure_paths  # noqa: PLC0415 - matplotlib when plotting

        paths = check_new_files([Path(args.plots) / "summary.png",
                                 *figure_paths(args.plots, result.columns)], "--plots")
    if args.csv:
        kpis["csv"] = str(write_csv(result, args.csv))
    if args.plots:
        from ..plots.analysis import plot_analysis  # noqa: PLC0415
        from ..plots.run import plot_run  # noqa: PLC0415

        title = " — ".join(result.metadata.get(k, "?") for k in ("scenario", "layout", "ecu"))
        plot_run(result.series, paths[0], title)
        plot_analysis(result.columns, args.plots, title)
        kpis["plots"] = [str(p) for p in paths]
    print(to_json(kpis, indent=2) if args.json else kpi_table(kpis, None))
    _warn(args.bag, result.warning)
    return 0

def cmd_compare(args: argparse.Namespace) -> int:
    from ..bags.analysis import analyze  # noqa: PLC0415
    from ..bags.info import BagError  # noqa: PLC0415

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
        from ..plots.analysis import plot_compare_driveline  # noqa: PLC0415
        from ..plots.run import plot_compare  # noqa: PLC0415

        plot_compare([r.series for r in results], labels, plots[0])
        plot_compare_driveline([r.columns for r in results], labels, plots[1])
    if args.json:
        print(to_json([{"bag": str(b), **r.kpis} for b, r in zip(args.bags, results,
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
            cell = cell_text(value)
            change = percent_change(value, first) if k else ""
            if change:
                cell += f" ({change})"
            cells.append(f"{cell:>{col}}")
        lines.append(f"{key:<{width}}  " + "  ".join(cells))
    return "\n".join(lines)

def cmd_regress(args: argparse.Namespace) -> int:
    from ..bags.info import BagError  # noqa: PLC0415
    from ..bags.regress import regress  # noqa: PLC0415

    def progress(done: int, total: int) -> None:
        if not args.json and sys.stderr.isatty():
            print(f"\rregress: frame {done} / {total}", end="", file=sys.stderr, flush=True)

    if args.calibration is not None and not Path(args.calibration).is_file():
        raise UsageError(f"--calibration {args.calibration}: no such file")
    try:
        result = regress(args.bag, ecu=args.ecu, calibration=args.calibration,
                         layout=args.layout, progress=progress)
    except (BagError, ValueError, KeyError) as exc:
        raise UsageError(error_text(exc)) from None
    if not args.json and sys.stderr.isatty():
        print(file=sys.stderr)
    _warn(args.bag, result.warning)
    ok = result.within(args.tolerance)
    if args.json:
        print(to_json({"bag": str(result.bag), "ecu": result.ecu,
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

def cmd_replay(args: argparse.Namespace) -> int:
    """Replay a bag; on this machine only unless ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise
    (as ``awd run``); SIGINT/SIGTERM end it within 0.05 s, exit 130."""
    import rclpy  # noqa: PLC0415
    from rclpy.signals import SignalHandlerOptions  # noqa: PLC0415

    from awd_plant.ros.executor import catch_signals, init_error  # noqa: PLC0415

    from ..bags.info import BagError  # noqa: PLC0415
    from ..bags.replay import replay  # noqa: PLC0415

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
