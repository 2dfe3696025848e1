"""``awd run``: a scenario on any transport, recorded to a new bag, with its KPI table (and a
baseline's), optionally served live to Foxglove."""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path
from typing import Any

from awd_plant.physics.driveline.layout import LayoutError
from awd_plant.runner.build import run_actuators, run_clutches
from awd_plant.runner.config import MAX_DURATION, MIN_DURATION
from awd_plant.runner.paths import config_dir, find_layout

from ..outputs import check_directory, safe_name
from .options import (
    UsageError,
    assignment_type,
    check_commands,
    domain_type,
    namespace_type,
    number_type,
)
from .tables import error_text, kpi_table, to_json


def register(sub: Any) -> None:
    """Add this module's commands to the ``awd`` subparsers ``sub``."""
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
                   help="the strategy's calibration (default config/ecu/<strategy>.yaml); "
                        "refused if it was made for another driveline than the run's layout "
                        "(its clutch pack, driven axle, torque or slip ratio)")
    p.add_argument("--command", action="append", type=assignment_type, default=[],
                   metavar="ACTUATOR=VALUE", help="a fixed command (with --ecu fixed)")
    p.add_argument("--transport", default="lockstep",
                   choices=("lockstep", "realtime", "direct"),
                   help="lockstep (default): plant, ECU and recorder nodes over ROS 2, the "
                        "plant waiting for each ECU answer (deterministic); realtime: the "
                        "plant on the wall clock, the ECU on its own timer; direct: "
                        "in-process without DDS (the lockstep numbers, faster)")
    p.add_argument("--processes", action="store_true",
                   help="run the ECU as a separate process over DDS on localhost")
    p.add_argument("--domain", type=domain_type, metavar="ID",
                   help="ROS transports: run on this ROS domain, to watch the run with other "
                        "nodes (default: a free domain reserved for this run, so concurrent "
                        "runs never see each other)")
    p.add_argument("--namespace", type=namespace_type, metavar="NAME",
                   help="ROS transports: run the plant, ECU and recorder in this ROS namespace "
                        "(car1 → /car1/vehicle/wheel_states, /car1/clock ...), so that cars in "
                        "other namespaces can share the --domain; the bag keeps the root "
                        "names and records the namespace")
    p.add_argument("--timeout", type=number_type(0.01, 600.0, "s"), default=5.0,
                   metavar="S",
                   help="lockstep: wall seconds to wait for each ECU answer")
    p.add_argument("--duration", type=number_type(MIN_DURATION, MAX_DURATION, "s"),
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
    p.add_argument("--rate", type=number_type(1e-3, 1000.0, "x real time"), metavar="X",
                   help="with --foxglove: the run's pace, × real time (default 1)")
    p.add_argument("--json", action="store_true", help="print the KPI summary as one object")
    p.set_defaults(func=cmd_run)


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
    check_commands(args.command, run_actuators(scenario, args.layout, args.vehicle))
    _check_calibration(scenario, args.layout, args.vehicle, args.ecu, args.calibration)
    if args.baseline is not None:
        try:
            find_layout(args.baseline[0])
        except LayoutError as exc:
            raise UsageError(f"--baseline: {exc}") from None
        _check_calibration(scenario, args.baseline[0], args.vehicle, args.baseline[1],
                           option="--baseline: ")
    view = _start_view(args, scenario) if args.foxglove else None
    try:
        out = None if args.no_bag else bag_folder(args, scenario.name, layout)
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

def _baseline(text: str) -> tuple[str, str]:
    layout, _, ecu = text.partition(":")
    if not layout:
        raise argparse.ArgumentTypeError(f"expected LAYOUT[:ECU], got {text!r}")
    return layout, ecu or "passive"

def _start_view(args: argparse.Namespace, scenario: Any) -> Any:
    """The ``--foxglove`` server, with the contract's topics advertised, once a viewer has
    subscribed (foxglove-sdk imported only here: the other commands start without it)."""
    from awd_plant.ros.contract import load_contract, run_topics  # noqa: PLC0415

    from ..live.foxglove_server import FoxgloveView, PortInUseError  # noqa: PLC0415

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
    from ..calibration_layout import UNCALIBRATED  # noqa: PLC0415

    if args.calibration is not None and args.ecu in UNCALIBRATED:
        raise UsageError(f"--calibration {args.calibration}: the {args.ecu} ECU takes no "
                         f"calibration (give --ecu with a strategy that has one, e.g. --ecu "
                         f"haldex)")
    if args.calibration is not None and not Path(args.calibration).is_file():
        raise UsageError(f"--calibration {args.calibration}: no such file")
    names = [name for name, _ in args.command]
    if args.command and args.ecu != "fixed":
        raise UsageError(f"--command is what the fixed ECU commands: give --ecu fixed "
                         f"(the {args.ecu} ECU decides its own commands)")
    if len(set(names)) < len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        raise UsageError(f"--command {', '.join(twice)}: given more than once")


def _check_calibration(scenario: Any, layout: str | None, vehicle: str | None, ecu: str,
                       calibration: str | None = None, option: str = "") -> None:
    """Refuse, before the run, a calibration of ``ecu`` made for another driveline than the
    run's (calibration_layout.check_files), after ``option``, the option the run is given
    by."""
    from ..calibration_layout import check_files  # noqa: PLC0415

    try:
        check_files(ecu, scenario, layout, vehicle, calibration)
    except (ValueError, KeyError) as exc:  # the ECU's refusals and the layout check's
        raise UsageError(f"{option}{error_text(exc)}") from None


def bag_folder(args: argparse.Namespace, scenario: str, layout: str | None) -> Path:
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

    from awd_plant.physics.vehicle_kernel import FIRST_RUN_NOTE, kernels_cached  # noqa: PLC0415
    from awd_plant.runner.series import RunSeries  # noqa: PLC0415

    if not kernels_cached():
        print(FIRST_RUN_NOTE, file=sys.stderr)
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
        raise UsageError(error_text(exc)) from None
    if not args.json and sys.stderr.isatty():
        print(file=sys.stderr)
    if out is not None:
        from ..plots.run import plot_run  # noqa: PLC0415 - matplotlib only when recording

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
            raise UsageError(f"--baseline: {error_text(exc)}") from None
    if args.json:
        print(to_json(kpis if base is None else {**kpis, "baseline": base}, indent=2))
    else:
        print(kpi_table(kpis, base))
    return 0 if kpis.get("finite", True) else 1
