"""The ``awd`` command line: layouts and scenarios, the differential rig, scenario runs on
every transport, the bag tools (info, analyze, compare, regress, replay) and the studies
(check, sweep, report, calibrate). Each command lives in the module named after what it does
and adds itself to the parser (``register``); this module parses, dispatches and turns the
errors a user can cause into one line and exit 2."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from awd_plant.physics.driveline.layout import LayoutError

from ..outputs import OutputError
from . import bag_tools, calibrate, catalog, rig, run, studies
from .options import UsageError


class _Parser(argparse.ArgumentParser):
    """argparse, with a usage error as one line on stderr (exit 2), as every other error."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} "
                     "--help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="awd", description="Virtual AWD driveline and ECU: layouts and scenarios, the "
                                "differential test rig, scenario runs over ROS 2 or direct, "
                                "the bag tools (info, analyze, compare, regress, replay) and "
                                "studies (check, sweep, report, calibrate).")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for commands in (catalog, rig, bag_tools, run, studies, calibrate):
        commands.register(sub)
    return parser


def _join_negative_values(argv: list[str]) -> list[str]:
    """``--sweep-dw -60:60:13`` would read "-60:60:13" as an option; join it as
    ``--sweep-dw=-60:60:13`` so negative ranges work without the ``=``."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        arg = argv[i]
        if arg in rig.VALUE_OPTIONS and i + 1 < len(argv) and argv[i + 1].startswith("-"):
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
    recording = args.func is run.cmd_run and not args.no_bag and not getattr(args, "waiting", False)
    print("interrupted" + (": the bag so far is closed and readable" if recording else ""),
          file=sys.stderr)
    return 130
