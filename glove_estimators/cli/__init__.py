"""``glove-calibrate``: calibrate a dataglove from the command line.

Run ``glove-calibrate --help`` or ``glove-calibrate COMMAND --help``.

Every error ends the command with one line on stderr,
``glove-calibrate COMMAND: error: MESSAGE``, and the exit status 2 for a
usage error (a bad argument) or 1 for a failure (a bad file, the glove, the
calibration); ``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import warnings

from .._extras import MissingExtraError
from .._persistence import CalibrationFileError
from ..calibrators import DEFAULT_CHUNK_ROWS, CalibrationError
from ..evaluation import FoldError
from ..hand import LAYOUTS
from ..io import GloveEmulator, GloveError
from ..protocol import FINGER_SPREAD_LABELS, ProtocolTiming
from ..recordings import LabelError, RecordingError
from ._arguments import host_port, lut_resolutions, positive_number, stream_name, whole_number
from ._commands import (
    METHODS, CommandError, UsageError, check_output_folder, command_apply, command_fit, command_rezero,
)
from ._inspect import command_inspect

#: Errors whose message says all a user needs: printed as they are, without the hint to rerun with --debug.
EXPECTED_ERRORS = (CommandError, CalibrationError, CalibrationFileError, FoldError, GloveError, LabelError,
                   RecordingError, MissingExtraError, OSError)

EPILOG = ("exit status: 0 on success, 1 when the command fails (a bad file, the glove, the calibration), 2 for a "
          "usage error (a bad argument), 130 when stopped with Ctrl-C. Errors are one line on stderr; "
          "--debug shows the traceback.")


class _Parser(argparse.ArgumentParser):
    """An argparse parser whose usage errors are one line on stderr, exit status 2."""

    commands = None  # the sub-parsers' action, on the top-level parser

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")

    def parse_args(self, args=None, namespace=None):
        args, extras = self.parse_known_args(args, namespace)
        if extras:  # argparse blames the top level; the command's own parser names the command
            command = self.commands.choices.get(args.command) if self.commands else None
            (command or self).error(f"unrecognized arguments: {' '.join(extras)}")
        for dest, (option, default) in getattr(args, "emulator_options", {}).items():
            if getattr(args, dest) is None:
                setattr(args, dest, default)
            elif args.port:
                self.commands.choices[args.command].error(
                    f"{option} shapes the emulated glove and goes with --emulate, not with --port")
        return args


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="glove-calibrate", epilog=EPILOG,
        description="Visual-fidelity dataglove calibration (Kahlesz, Zachmann, Klein 2004): record the protocol, "
                    "fit, deploy and stream calibrated joint angles.")
    parser.add_argument("--debug", action="store_true", help="on an error, show the traceback instead of one line")
    # Also after the command name; SUPPRESS keeps a sub-command from resetting the global value.
    debug = _Parser(add_help=False)
    debug.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="on an error, show the traceback instead of one line")
    commands = parser.commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    def add_command(name, **kwargs):
        return commands.add_parser(name, parents=[debug], epilog=EPILOG, **kwargs)

    for add in COMMANDS:
        add(add_command)
    return parser


def _glove_options(command, default_time_scale, layout_default):
    where = command.add_mutually_exclusive_group(required=True)
    where.add_argument("--port", help="the glove's serial port or pyserial URL (/dev/ttyUSB0, socket://host:port), "
                                      "or auto to find the one port where the glove answers")
    where.add_argument("--emulate", action="store_true",
                       help="use an emulated glove on a pseudo-terminal, driven by the simulated user")
    command.add_argument("--layout", choices=list(LAYOUTS),
                         help=f"the glove: which source reads the port, and the emulated glove (default: "
                              f"{layout_default})")
    rates = {name: f"{1 / GloveEmulator(name).period:g}" for name in LAYOUTS}  # the glove models' own rates
    command.add_argument("--rate", type=positive_number("Hz"),
                         help=f"sample rate in Hz (default: the glove's, {rates['cyberglove_22']} for a CyberGlove, "
                              f"which is set to it; a real 5DT sends at its own rate, which must be given, an "
                              f"emulated one at {rates['5dt_16']})")
    emulated = command.add_argument_group("the emulated glove (only with --emulate)")
    # Default None, so that giving one with --port is told apart from not giving it (see _Parser.parse_args).
    emulated.add_argument("--seed", type=whole_number(0), help="the simulated user (default: 0)")
    emulated.add_argument("--time-scale", type=positive_number("emulated seconds per wall second"),
                          help=f"emulated seconds per wall second (default: {default_time_scale:g})")
    command.set_defaults(emulator_options={"seed": ("--seed", 0), "time_scale": ("--time-scale", default_time_scale)})
    return emulated


def _add_record(add_command):
    """``record``: the protocol, paced for a person, each step checked."""
    from ._pacing import COUNTDOWN_S, START_MODES
    from ._record import command_record, spread_degrees, wedge_degrees

    record = add_command("record", help="record the calibration protocol, guided and checked",
                         description="Guide a person through the calibration protocol motion by motion: each "
                                     "instruction, time to read it and a countdown (or Enter), the hold with a "
                                     "timer, a bell at its end. Check each motion (glove answering, workspace "
                                     "covered, still finger still) and offer to redo a failed one; Ctrl-C pauses "
                                     "(a step again, the one before again, or stop and keep what is recorded). "
                                     "Prints the protocol's time before it starts, and saves the recording.")
    emulated = _glove_options(record, default_time_scale=10.0, layout_default="a CyberGlove I/II, its sensor "
                                                                              "count asked of the glove; "
                                                                              "cyberglove_22 emulated")
    record.add_argument("-o", "--output", default="session.csv",
                        help="recording to write: .csv (with a .json sidecar) or .parquet (default: %(default)s)")
    record.add_argument("--repetitions", type=whole_number(1), default=5,
                        help="protocol repetitions, at least 1; fit cross-validates over 2 or more "
                             "(default: %(default)s)")
    record.add_argument("--wedge-deg", type=wedge_degrees, default=25.0,
                        help=f"the wedge's angle, above 0 and at most {FINGER_SPREAD_LABELS[1]:g} degrees "
                             f"(default: %(default)s)")
    record.add_argument("--spread-deg", type=spread_degrees, metavar="DEG[,DEG,DEG]",
                        help=f"the measured spread of each pair (index-middle, middle-ring, ring-pinky), or one for "
                             f"all, each above 0 and at most {FINGER_SPREAD_LABELS[1]:g} degrees; without it the "
                             f"spread posture's angle is left unknown")
    record.add_argument("--hold-seconds", type=positive_number("seconds"), default=ProtocolTiming.hold,
                        help="seconds per held posture (default: %(default)g)")
    record.add_argument("--motion-seconds", type=positive_number("seconds"), default=ProtocolTiming.trajectory,
                        help="seconds per trajectory (default: %(default)g)")
    record.add_argument("--start", choices=START_MODES,
                        help="how each step starts: countdown (time to read the instruction, then --countdown "
                             "seconds counted down), enter (when you press Enter), or at-once (default: countdown "
                             "on a --port without --yes, at-once otherwise; with --emulate, at --time-scale)")
    record.add_argument("--countdown", type=positive_number("seconds", allow_zero=True), default=COUNTDOWN_S,
                        metavar="SECONDS", help="with --start countdown: seconds counted down after the reading "
                                                "time (default: %(default)g)")
    record.add_argument("--yes", action="store_true",
                        help="unattended: answer every prompt with yes and start each step at once (scripted runs)")
    emulated.add_argument("--emulate-mistake", action="append", metavar="MOTION",
                          help="the simulated user gets this motion wrong the first time")
    record.set_defaults(emulator_options={**record.get_default("emulator_options"),
                                          "emulate_mistake": ("--emulate-mistake", [])})
    record.set_defaults(handler=command_record)


def _add_fit(add_command):
    """``fit``: a labelled recording in, a calibration file out."""
    fit = add_command("fit", help="turn a labelled recording into a calibration file",
                      description="Fit a calibration on a labelled recording (CSV + JSON sidecar, or Parquet), "
                                  "cross-validated over its repetitions, and save it (skops).")
    fit.add_argument("recording", help="the recording: its .csv (the .json sidecar beside it) or its .parquet")
    fit.add_argument("-o", "--output", default="calibration.skops", help="calibration file (default: %(default)s)")
    fit.add_argument("--method", default="isosurface", choices=METHODS,
                     help="calibration method: linear (two-point, the vendor's), regression, isosurface (the "
                          "paper's abduction calibration), or thumb (isosurface, then the thumb fitted on the "
                          "contact and pinch steps) (default: %(default)s)")
    fit.add_argument("--grid-lut", type=lut_resolutions, metavar="R1,R2,...",
                     help="grid-search the isosurface LUT resolution over these values")
    fit.add_argument("--cv", type=whole_number(2, "cross-validation needs at least 2 folds"), default=5,
                     help="cross-validation folds over repetitions, at least 2; fewer when the recording has fewer "
                          "repetitions, none with a single one (default: 5)")
    fit.add_argument("--jobs", type=whole_number(1, allow_all_cores=True), default=None,
                     help="parallel jobs for CV and the grid search, or -1 for all cores (default: 1)")
    fit.add_argument("--protocol", default="auto", choices=["auto", "ours", "paper"],
                     help="ours learns the wedge trajectories (no measured spread needed); paper keeps them "
                          "unlearned and takes the gain from the measured spread; auto: ours when the recording "
                          "holds the wedges (default: %(default)s)")
    fit.add_argument("--learned-wedge-deg", type=positive_number("degrees"), metavar="DEGREES",
                     help="with wedges recorded at several angles: the one our protocol learns, the others only "
                          "tested (default: the recording's only wedge angle)")
    fit.add_argument("--accept-failed-checks", action="store_true",
                     help="fit a recording whose record checks failed for some steps (kept as they were); without "
                          "it fit refuses such a recording and names the steps")
    fit.set_defaults(handler=command_fit)


def _add_inspect(add_command):
    """``inspect``: what a file holds."""
    inspect = add_command("inspect", help="describe a calibration file, a recording or a vendor log",
                          description="Describe a file, told apart by its content. A calibration file: method, "
                                      "sensors, LUT size, fit date, versions and CV score. A recording (CSV + JSON "
                                      "sidecar, or a CSV of counts): layout, sensors, frames, duration, sample rate, "
                                      "motions and repetitions, per-sensor range. A vendor ASCII capture log: the "
                                      "same, with its rate and gaps.")
    inspect.add_argument("file", help="calibration file (.skops), recording (.csv or .json, or .parquet), or vendor "
                                      "log (.txt)")
    inspect.set_defaults(handler=command_inspect)


def _add_apply(add_command):
    """``apply``: a recording of counts in, a recording of angles out."""
    apply = add_command("apply", help="calibrate a recording of raw counts into a recording of angles",
                        description="Apply a calibration file to a recording of raw counts. A vendor capture log "
                                    "is already calibrated and is refused.")
    apply.add_argument("calibration", help="calibration file (.skops)")
    apply.add_argument("recording", help="recording .csv (with sidecar) or .parquet, or a CSV with sensor-named "
                                          "columns")
    apply.add_argument("-o", "--output", default="calibrated.csv",
                       help="the angles, as a recording: .csv (with a .json sidecar) or .parquet "
                            "(default: %(default)s)")
    apply.add_argument("--units", default="deg", choices=["deg", "rad"], help="angle units (default: deg)")
    apply.add_argument("--out-of-range", default="raise", choices=["raise", "clip"],
                       help="a count outside the glove's range: refuse the recording, naming it, or clip it to the "
                            "range and say how many were (default: %(default)s)")
    apply.add_argument("--chunk", type=whole_number(1), default=DEFAULT_CHUNK_ROWS,
                       help="frames per chunk, at least 1 (default: %(default)s)")
    apply.set_defaults(handler=command_apply)


def _add_convert(add_command):
    """``convert``: a calibration between other programs' files and the library's own."""
    from ..interop import FORMATS
    from ._convert import SKOPS, command_convert

    formats = [*FORMATS, SKOPS]
    convert = add_command("convert", help="convert a calibration between other programs' files and .skops",
                          description="Read a calibration file of Shadow Robot's tools (XML or YAML), KIT's glove "
                                      "server (.cal) or GraspIt! (linear matrix), or the library's own .skops, and "
                                      "write it in another of those formats, following the reading rules of the "
                                      "program that reads it. A calibration a format cannot hold (the isosurface "
                                      "in a two-point file) is refused, saying what can be written instead.")
    convert.add_argument("input", metavar="IN", help="the calibration file to read")
    convert.add_argument("output", metavar="OUT", help="the file to write")
    convert.add_argument("--from", dest="source_format", default="auto", choices=["auto", *formats],
                         help="IN's format (default: auto, decided by its content)")
    convert.add_argument("--to", choices=formats,
                         help="OUT's format (default: from OUT's suffix: .skops, .yaml/.yml for shadow-yaml, .xml "
                              "for shadow-xml; .cal and .txt need --to)")
    convert.add_argument("--layout", default="cyberglove_22", choices=["cyberglove_22", "cyberglove3_22"],
                         help="the glove IN calibrates, for another program's file: cyberglove3_22 for a Shadow file "
                              "of a CyberGlove III (default: %(default)s)")
    convert.set_defaults(handler=command_convert)


def _add_stream(add_command):
    """``stream``: calibrated frames from a glove as they arrive."""
    from ._stream import LSL_WAIT_S, command_stream

    stream = add_command("stream", help="stream calibrated angles from a glove, live",
                         description="Read the glove, calibrate every frame and write CSV lines to stdout or a "
                                     "file, UDP datagrams to HOST:PORT (a header naming the columns every "
                                     "second, a sequence number in every frame), or a Lab Streaming Layer "
                                     "outlet. Ctrl-C stops.")
    stream.add_argument("calibration", help="calibration file (.skops)")
    _glove_options(stream, default_time_scale=1.0, layout_default="the calibration file's layout")
    stream.add_argument("--units", default="deg", choices=["deg", "rad"], help="angle units (default: deg)")
    target = stream.add_mutually_exclusive_group()
    target.add_argument("-o", "--output", help="write CSV lines to this file instead of stdout")
    target.add_argument("--udp", metavar="HOST:PORT", type=host_port,
                        help="send one datagram per frame to HOST:PORT ([::1]:PORT for an IPv6 address)")
    target.add_argument("--lsl", metavar="NAME", type=stream_name,
                        help="publish a Lab Streaming Layer outlet of this name (content type MoCap; needs the "
                             "lsl extra)")
    stream.add_argument("--lsl-wait", type=positive_number("seconds", allow_zero=True), metavar="SECONDS",
                        help="with --lsl: seconds to wait for a consumer before streaming, 0 for none "
                             f"(default: {LSL_WAIT_S:g})")
    stream.add_argument("--keypoints", action="store_true",
                        help="send the hand's 21 keypoints instead of the angles: 63 columns wrist_x .. pinky_tip_z, "
                             "in metres in the wrist frame, MediaPipe's order (the docs' page 'Driving a robot hand')")
    stream.add_argument("--with-angles", action="store_true",
                        help="with --keypoints: send the angles too, before the keypoints")
    stream.add_argument("--frames", type=whole_number(0), default=0,
                        help="stop after this many frames (default: 0, never)")
    stream.set_defaults(handler=command_stream)


def _add_rezero(add_command):
    """``rezero``: a calibration's offsets moved after the glove is put on again."""
    rezero = add_command("rezero", help="update a calibration's offsets after re-donning the glove",
                         description="From a few seconds of the flat posture, move the offsets of a saved "
                                     "calibration and report how far they had drifted. A labelled recording (such "
                                     "as one of 'glove-calibrate record') gives its flat steps; an unlabelled one "
                                     "must hold the flat posture alone, held still. The calibration file records "
                                     "when and from what it was re-zeroed ('glove-calibrate inspect' shows it).")
    rezero.add_argument("calibration", help="calibration file (.skops)")
    rezero.add_argument("flat", help="a labelled recording (.csv or .parquet), or a recording or CSV of the flat "
                                     "posture alone")
    rezero.add_argument("-o", "--output", help="write here instead of updating the calibration file in place")
    rezero.set_defaults(handler=command_rezero)


def _add_demo(add_command):
    """``demo``: the whole story on the simulated glove."""
    demo = add_command("demo", help="run the whole story on the built-in simulated glove",
                       description="Record the calibration protocol from the emulated glove (wedges at 12.5, 25 "
                                   "and 30 degrees), compare the linear, regression and isosurface calibrations and "
                                   "the thumb calibration by cross-validation (abduction errors and thumb-finger "
                                   "contact gaps) under our protocol, the 25-degree wedge learned, with the paper's "
                                   "single-gain isosurface beside them, and write a calibration file and the "
                                   "figures.")
    demo.add_argument("-o", "--output", default="demo-output", help="output folder (default: %(default)s)")
    demo.add_argument("--seed", type=whole_number(0), default=0,
                      help="simulated user and donning (default: %(default)s)")
    demo.add_argument("--layout", default="cyberglove_22", choices=list(LAYOUTS),
                      help="the emulated glove (default: %(default)s)")
    demo.add_argument("--repetitions", type=whole_number(2, "the comparison cross-validates over repetitions"),
                      default=5, help="protocol repetitions, at least 2 (default: %(default)s)")
    demo.add_argument("--protocol", default="ours", choices=["ours", "paper"],
                      help="ours: the library's best (the 25-degree wedge learned, two-surface gain) with the "
                           "paper's single-gain fit as a comparison row; paper: the paper alone (one 25-degree "
                           "wedge, unlearned, the gain from the spread) (default: %(default)s)")
    demo.add_argument("--jobs", type=whole_number(1, allow_all_cores=True), default=-1,
                      help="parallel jobs for the cross-validation, or -1 for all cores (default: all cores)")
    demo.set_defaults(handler=_command_demo)


#: The commands in the order a user meets them, which is the order ``--help`` lists them in.
COMMANDS = (_add_record, _add_fit, _add_inspect, _add_apply, _add_convert, _add_stream, _add_rezero, _add_demo)


def _command_demo(args):
    from ._demo import run_demo

    check_output_folder(args.output)  # before the recording, not after it
    run_demo(args.output, seed=args.seed, layout=args.layout, n_repetitions=args.repetitions, protocol=args.protocol,
             n_jobs=args.jobs)
    return 0


def main(argv=None) -> int:
    """Entry point of ``glove-calibrate``; returns the exit status (0, 1 for a failure, 2 for a usage error)."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as stop:  # --help, or a usage error argparse has already printed on one line
        return stop.code
    command = f"glove-calibrate {args.command}"
    with contextlib.nullcontext() if args.debug else _warnings_on_one_line(command):
        try:
            return args.handler(args)
        except KeyboardInterrupt:
            print(f"{command}: stopped", file=sys.stderr)
            return 130
        except BrokenPipeError:
            # The reader of stdout went away (``| head``): that ends the output, and Python's last flush stays quiet.
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 0
        except Exception as error:
            if args.debug:
                raise
            message = _one_line(error)
            if isinstance(error, ImportError) and not isinstance(error, MissingExtraError):
                message += "; a dependency of glove_estimators is missing: reinstall it (pip install glove_estimators)"
            elif not isinstance(error, EXPECTED_ERRORS):
                message = f"{message} (unexpected {type(error).__name__}: rerun with --debug for the traceback)"
            print(f"{command}: error: {message}", file=sys.stderr)
            return getattr(error, "exit_status", 1)


def _one_line(error) -> str:
    return "; ".join(part.strip() for part in str(error).splitlines() if part.strip()) or type(error).__name__


@contextlib.contextmanager
def _warnings_on_one_line(command):
    def show(message, category, filename, lineno, file=None, line=None):
        print(f"{command}: warning: {_one_line(message)}", file=sys.stderr)

    with warnings.catch_warnings():
        warnings.showwarning = show
        yield


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
