"""``glove-calibrate``: calibrate a dataglove from the command line.

Run ``glove-calibrate --help`` or ``glove-calibrate COMMAND --help``.
"""

from __future__ import annotations

import argparse
import sys

from .._persistence import CalibrationFileError
from ..calibrators import CalibrationError
from ..io import GloveError
from ..recordings import LabelError, RecordingError
from ._commands import CommandError, command_apply, command_fit, command_inspect, command_rezero


def _resolutions(text):
    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers such as 16,32,64; got {text!r}")
    if not values or min(values) < 2:
        raise argparse.ArgumentTypeError("LUT resolutions must be integers >= 2")
    return values


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="glove-calibrate",
        description="Visual-fidelity dataglove calibration (Kahlesz, Zachmann, Klein 2004): record the protocol, "
                    "fit, deploy and stream calibrated joint angles.")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    demo = commands.add_parser("demo", help="run the whole story on the built-in simulated glove",
                               description="Record the paper's protocol from the emulated glove, compare the "
                                           "linear, regression and isosurface calibrations by cross-validation, "
                                           "and write a calibration file and the figures.")
    demo.add_argument("-o", "--output", default="demo-output", help="output folder (default: %(default)s)")
    demo.add_argument("--seed", type=int, default=0, help="simulated user and donning (default: %(default)s)")
    demo.add_argument("--layout", default="cyberglove_22", choices=["cyberglove_18", "cyberglove_22"],
                      help="glove layout (default: %(default)s)")
    demo.add_argument("--repetitions", type=int, default=5, help="protocol repetitions (default: %(default)s)")
    demo.set_defaults(handler=_command_demo)

    fit = commands.add_parser("fit", help="turn a labelled recording into a calibration file",
                              description="Fit a calibration on a labelled recording (CSV + JSON sidecar), "
                                          "cross-validated over its repetitions, and save it (skops).")
    fit.add_argument("recording", help="the recording's .csv (its .json sidecar beside it)")
    fit.add_argument("-o", "--output", default="calibration.skops", help="calibration file (default: %(default)s)")
    fit.add_argument("--method", default="isosurface", choices=["isosurface", "linear", "regression"],
                     help="calibration method (default: %(default)s)")
    fit.add_argument("--grid-lut", type=_resolutions, metavar="R1,R2,...",
                     help="grid-search the isosurface LUT resolution over these values")
    fit.add_argument("--cv", type=int, default=5, help="cross-validation folds over repetitions (default: 5)")
    fit.add_argument("--jobs", type=int, default=None, help="parallel jobs for CV and the grid search")
    fit.set_defaults(handler=command_fit)

    apply = commands.add_parser("apply", help="calibrate a recording of raw counts into a CSV of angles",
                                description="Apply a calibration file to a recording of raw counts. A vendor "
                                            "capture log is already calibrated and is refused.")
    apply.add_argument("calibration", help="calibration file (.skops)")
    apply.add_argument("recording", help="recording .csv (with sidecar) or a CSV with sensor-named columns")
    apply.add_argument("-o", "--output", default="calibrated.csv", help="output CSV (default: %(default)s)")
    apply.add_argument("--units", default="deg", choices=["deg", "rad"], help="angle units (default: deg)")
    apply.add_argument("--chunk", type=int, default=100_000, help="frames per chunk (default: %(default)s)")
    apply.set_defaults(handler=command_apply)

    rezero = commands.add_parser("rezero", help="update a calibration's offsets after re-donning the glove",
                                 description="From a few seconds of the flat posture, move the offsets of a saved "
                                             "calibration and report how far they had drifted.")
    rezero.add_argument("calibration", help="calibration file (.skops)")
    rezero.add_argument("flat", help="recording of the flat posture (CSV)")
    rezero.add_argument("-o", "--output", help="write here instead of updating the calibration file in place")
    rezero.set_defaults(handler=command_rezero)

    inspect = commands.add_parser("inspect", help="show what a calibration file holds",
                                  description="Method, sensors, LUT size, fit date, versions and CV score.")
    inspect.add_argument("calibration", help="calibration file (.skops)")
    inspect.set_defaults(handler=command_inspect)

    _add_glove_commands(commands)
    return parser


def _glove_options(command, default_time_scale):
    where = command.add_mutually_exclusive_group()
    where.add_argument("--port", help="the glove's serial port or pyserial URL (/dev/ttyUSB0, socket://host:port)")
    where.add_argument("--emulate", action="store_true",
                       help="use an emulated glove on a pseudo-terminal, driven by the simulated user")
    command.add_argument("--layout", default="cyberglove_22", choices=["cyberglove_18", "cyberglove_22"],
                         help="emulated glove layout (default: %(default)s)")
    command.add_argument("--seed", type=int, default=0, help="emulated user (default: %(default)s)")
    command.add_argument("--time-scale", type=float, default=default_time_scale,
                         help="emulated seconds per wall second (default: %(default)s)")
    command.add_argument("--rate", type=float, default=100.0, help="sample rate in Hz (default: %(default)s)")


def _add_glove_commands(commands):
    from ._record import command_record
    from ._stream import command_stream

    record = commands.add_parser("record", help="record the calibration protocol, guided and checked",
                                 description="Guide a user through the calibration protocol motion by motion, "
                                             "check each one (glove answering, workspace covered, still finger "
                                             "still), offer to redo a failed one, and save the recording.")
    _glove_options(record, default_time_scale=10.0)
    record.add_argument("-o", "--output", default="session.csv", help="recording to write (default: %(default)s)")
    record.add_argument("--repetitions", type=int, default=5, help="protocol repetitions (default: %(default)s)")
    record.add_argument("--wedge-deg", type=float, default=25.0, help="the wedge's angle (default: %(default)s)")
    record.add_argument("--hold-seconds", type=float, default=1.5, help="seconds per held posture (default: 1.5)")
    record.add_argument("--motion-seconds", type=float, default=4.0, help="seconds per trajectory (default: 4)")
    record.add_argument("--yes", action="store_true", help="answer every prompt with yes (scripted runs)")
    record.add_argument("--emulate-mistake", action="append", default=[], metavar="MOTION",
                        help="with --emulate: the simulated user gets this motion wrong the first time")
    record.set_defaults(handler=command_record)

    stream = commands.add_parser("stream", help="stream calibrated angles from a glove, live",
                                 description="Read the glove, calibrate every frame and write CSV lines to "
                                             "stdout or a file, or UDP datagrams to HOST:PORT. Ctrl-C stops.")
    stream.add_argument("calibration", help="calibration file (.skops)")
    _glove_options(stream, default_time_scale=1.0)
    stream.add_argument("--units", default="deg", choices=["deg", "rad"], help="angle units (default: deg)")
    target = stream.add_mutually_exclusive_group()
    target.add_argument("-o", "--output", help="write CSV lines to this file instead of stdout")
    target.add_argument("--udp", metavar="HOST:PORT", help="send one datagram per frame to HOST:PORT")
    stream.add_argument("--frames", type=int, default=0, help="stop after this many frames (default: never)")
    stream.set_defaults(handler=command_stream)


def _command_demo(args):
    from ._demo import run_demo

    run_demo(args.output, seed=args.seed, layout=args.layout, n_repetitions=args.repetitions)
    return 0


def main(argv=None) -> int:
    """Entry point of ``glove-calibrate``; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except (CommandError, CalibrationError, CalibrationFileError, GloveError, LabelError, RecordingError) as error:
        print(f"glove-calibrate {args.command}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"glove-calibrate {args.command}: stopped", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
