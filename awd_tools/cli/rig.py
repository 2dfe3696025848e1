"""``awd rig``: the differential test rig (thesis Fig. 3-16), one point, a sweep, or the
thesis's layouts beside its figures."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from typing import Any

from awd_plant.physics.driveline.rig import RigResult, run_rig, sweep
from awd_plant.physics.yaml_io import read_yaml
from awd_plant.runner.paths import config_dir, find_layout

from ..outputs import check_new_files
from .options import UsageError, assignment_type, check_commands, number_type
from .tables import to_json

THESIS_LAYOUTS = ("open_ideal", "open_real", "open_real2", "lsd_zf_1", "lsd_zf_2", "lsd_zf_3",
                  "torsen_1", "torsen_2", "torsen_3", "torsen")

MAX_SWEEP = 1000  # points of one rig sweep
_TORQUE = number_type(-1e5, 1e5, "N*m")
_DW = number_type(-1e4, 1e4, "rad/s")

# `--sweep-dw -60:60:13`: values that start with '-' (joined by the command line)
VALUE_OPTIONS = ("--sweep-torque", "--sweep-dw", "--dw", "--input-torque")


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


def register(sub: Any) -> None:
    """Add this module's commands to the ``awd`` subparsers ``sub``."""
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
    p.add_argument("--command", action="append", type=assignment_type, default=[],
                   metavar="ACTUATOR=VALUE", help="set an actuator (Pa or N*m); repeatable")
    p.add_argument("--json", action="store_true", help="print JSON: one object, or a list")
    p.add_argument("--plot", metavar="FILE.png",
                   help="write the figure (a new file, never overwritten): b and TBR vs input "
                        "torque (torque sweep), dT vs dw (speed sweep), or the split bars")
    p.set_defaults(func=cmd_rig)


def cmd_rig(args: argparse.Namespace) -> int:
    if args.plot:
        check_new_files([args.plot], "--plot")
    results = _rig_runs(args)
    if args.json:
        out = [_jsonable(r.as_dict()) for r in results]
        print(to_json(out[0] if len(out) == 1 else out, indent=2))
    else:
        reference = _reference() if args.thesis else {}
        print(_table(results, reference))
    if args.plot:
        from ..plots.rig import plot_rig  # noqa: PLC0415 - matplotlib only when plotting

        plot_rig(results, args.plot, by="dw" if args.sweep_dw else
                 ("torque" if args.sweep_torque else "split"))
        if not args.json:
            print(f"wrote {args.plot}")
    return 0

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
        check_commands(args.command, layout.actuators, f" of layout {layout.name!r}")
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
