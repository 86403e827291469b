"""``glove-calibrate record``: a guided recording of the calibration protocol, checked motion by motion."""

from __future__ import annotations

import concurrent.futures
import contextlib
import inspect
import sys
from pathlib import Path
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from ..hand._layouts import FINGERS, PAIR_SENSORS, get_layout
from ..io import GloveDisconnected, GloveEmulator, GlovePortError, find_glove_port, record_session, source_for_layout
from ..io._source._errors import port_not_opened
from ..protocol import LabelError, MotionStep, ProtocolTiming, check_angle, motion_keys, motion_steps
from ..recordings import write_recording
from ..simulation import GloveSimulator
from ._commands import CommandError, UsageError, check_recording_output, log
from ._pacing import REDO_PREVIOUS, STOP, Pace, Terminal, let_ctrl_c_pause, plan_summary

#: A swept joint must cover at least this fraction of the glove's count range.
MIN_WORKSPACE_FRACTION = 0.2
#: A joint asked to stay still may move at most this fraction of what the swept joint did.
MAX_STILL_FRACTION = 0.25


def protocol_steps(n_repetitions=5, sample_rate_hz=100.0, wedge_deg=25.0, hold_s=ProtocolTiming.hold,
                   motion_s=ProtocolTiming.trajectory, spread_deg=None, motions=None):
    """The protocol's steps to record (:func:`~glove_estimators.protocol.motion_steps`), timed in seconds.

    Held postures last ``hold_s``, moving steps ``motion_s``; ``spread_deg``
    gives the measured spread per pair, defaulting to the static constraints;
    ``motions`` restricts the list (the order is the protocol's).
    """
    return motion_steps(n_repetitions, sample_rate_hz, wedge_deg, ProtocolTiming.from_seconds(hold_s, motion_s),
                        spread_deg, motions)


@dataclass
class CheckResult:
    ok: bool
    problems: list = field(default_factory=list)


def check_motion(step: MotionStep, X: pd.DataFrame, count_range, glove_errors=0) -> CheckResult:
    """Did the glove answer, did the swept joints cover their workspace, did the still ones stay still?

    The joints come from the step's protocol definition. An abduction sensor
    is not checked for stillness: its reading follows its neighbours'
    flexion even when the spread stays still, which is what the protocol measures.
    """
    problems = []
    if len(X) < step.n_frames:
        problems.append(f"the glove sent {len(X)} of {step.n_frames} frames")
    if glove_errors:
        problems.append(f"the glove reported {glove_errors} error(s)")
    definition = step.step
    span = count_range[1] - count_range[0]
    swept = [j for j in definition.swept if j in X.columns]
    sweeps = {j: _sweep(X, j) for j in swept}
    for joint in swept:
        if sweeps[joint] < MIN_WORKSPACE_FRACTION * span:
            problems.append(f"your {_body_part(joint)} moved only {sweeps[joint]:.0f} counts; bend it fully")
    moved = max(sweeps.values(), default=0.0)
    if swept and moved >= MIN_WORKSPACE_FRACTION * span:
        for joint in definition.still:
            if joint in X.columns and joint not in PAIR_SENSORS.values():
                sweep = _sweep(X, joint)
                if sweep > MAX_STILL_FRACTION * moved:
                    problems.append(f"your {_body_part(joint)} should stay still but moved {sweep:.0f} counts")
    return CheckResult(not problems, problems)


def _body_part(joint):
    """``"index finger"`` for ``index_mpj``; the joint's own name otherwise."""
    finger = joint.split("_")[0]
    return f"{finger} finger" if finger in FINGERS else joint.replace("_", " ")


def _sweep(X, column):
    if column not in X.columns:
        return 0.0
    low, high = np.quantile(X[column].to_numpy(dtype=float), [0.02, 0.98])
    return float(high - low)


class EmulatedUser:
    """Drives a :class:`GloveEmulator` with a simulated user performing each motion.

    The user records ``n_repetitions`` simulated repetitions, and each
    step plays the frames of its own motion and repetition. ``mistakes``
    names motions whose first attempt the user gets wrong (the hand stays
    flat), to show the recorder's checks.
    """

    def __init__(self, emulator, simulator: GloveSimulator, wedge_deg=25.0, mistakes=(), n_repetitions=1):
        self.emulator, self.simulator, self.wedge_deg = emulator, simulator, wedge_deg
        self.mistakes = set(mistakes)
        # One angle, or several (each wedge step once per angle, as protocol_steps lists them).
        wedges = tuple(float(angle) for angle in np.atleast_1d(wedge_deg))
        X, y = simulator.record_session(n_repetitions=n_repetitions, wedge_angles=wedges)
        keys = [_motion_key(*key) for key in motion_keys(y).itertuples(index=False)]
        rows = {}
        for row, key in enumerate(keys):
            rows.setdefault(key, []).append(row)
        counts = X.to_numpy()
        self._frames = {key: counts[positions] for key, positions in rows.items()}
        self._flat = self._frames[_motion_key("flat", "", "", 0, np.nan)]
        #: The counts the glove plays now, as the emulator sends them (rounded).
        self.playing = np.rint(self._flat)

    def perform(self, step: MotionStep):
        if step.motion in self.mistakes:
            self.mistakes.discard(step.motion)
            frames = self._flat
        else:
            key = _motion_key(step.motion, step.pair, step.finger, step.repetition % self.n_repetitions,
                              step.angles.get(PAIR_SENSORS.get(step.pair), np.nan))
            frames = self._frames[key]
        self.emulator.set_frames(frames)
        self.playing = np.rint(frames)

    @property
    def n_repetitions(self):
        return 1 + max(key[3] for key in self._frames)


def spread_degrees(text: str) -> dict:
    """``--spread-deg``: one angle for every pair or three (index-middle, middle-ring, ring-pinky), in degrees.

    Each must be a plausible measured spread (:data:`~glove_estimators.protocol.NOMINAL_ANGLE_RANGES`).
    """
    import argparse
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) not in (1, 3):
        raise argparse.ArgumentTypeError(f"expected one positive angle in degrees or three separated by commas "
                                         f"(index-middle, middle-ring, ring-pinky), got {text!r}")
    spread = dict(zip(PAIR_SENSORS.items(), values * 3 if len(values) == 1 else values))
    try:
        return {sensor: check_angle(sensor, value, "" if len(values) == 1 else f"the {pair} spread",
                                    "measured spread", positive=True) for (pair, sensor), value in spread.items()}
    except LabelError as error:
        raise argparse.ArgumentTypeError(f"{error} (got {text!r})") from None


def wedge_degrees(text: str) -> float:
    """``--wedge-deg``: the wedge's angle in degrees, plausible between every pair of fingers it goes between."""
    import argparse
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected the wedge's angle in degrees, such as 25; got {text!r}") from None
    try:
        for sensor in PAIR_SENSORS.values():
            check_angle(sensor, value, "", "wedge angle", positive=True)
    except LabelError as error:
        raise argparse.ArgumentTypeError(str(error)) from None
    return value


def _motion_key(motion, pair, finger, repetition, angle):
    """A hashable motion identity: a wedge's angle is part of it, and NaN (no angle) becomes None."""
    return motion, pair, finger, int(repetition), None if angle is None or np.isnan(angle) else float(angle)


class RecordingStopped(Exception):
    """The person stopped a guided recording (or Ctrl-C did); ``X`` and ``y`` hold the steps recorded so far.

    ``X`` and ``y`` are None when no step was recorded; ``interrupted`` says
    that Ctrl-C, not the person's choice at a prompt, ended it.
    """

    def __init__(self, X, y, n_recorded, n_planned, interrupted):
        super().__init__(f"stopped after {n_recorded} of {n_planned} steps")
        self.X, self.y, self.n_recorded, self.n_planned, self.interrupted = X, y, n_recorded, n_planned, interrupted


def guided_recording(source, steps, wedge_deg=25.0, ask=None, perform=None, max_attempts=3, out=None,
                     quiet=False, on_done=None, pace=None, terminal=None, sample_rate_hz=100.0, person=False):
    """Record ``steps`` from ``source``, telling the user what to do and checking every motion.

    Parameters
    ----------
    source : serial source
    steps : list of MotionStep
    wedge_deg : float
        The wedge angle the instructions name.
    ask : callable, optional
        ``ask(question) -> bool`` answers "record this motion again?" after a
        failed check; by default the terminal asks when a ``person`` is at it,
        else the answer is yes.
    perform : callable, optional
        ``perform(step)`` is called as a motion starts (the emulator hook).
    max_attempts : int
        Tries of one step whose check fails.
    out : file, optional
        Where the instructions go (stdout); ignored when ``terminal`` is given.
    quiet : bool
        No hold timer (the demo's recording).
    on_done : callable, optional
        ``on_done(step)`` after each step is kept.
    pace : Pace, optional
        How each step starts (:class:`~glove_estimators.cli._pacing.Pace`);
        by default at once.
    terminal : Terminal, optional
        The person's terminal; by default one on ``out``.
    sample_rate_hz : float
        The steps' sample rate, for the seconds the hold timer shows.
    person : bool
        Someone is at the terminal: Ctrl-C pauses (this step again, the
        previous one again, or stop and save) instead of stopping.

    Returns
    -------
    X, y : DataFrame
        The recording contract; ``X.attrs["frames_dropped"]`` counts the frames
        the serial line lost inside the recorded steps (those discarded
        between steps are not part of the recording), and
        ``X.attrs["failed_checks"]`` lists the steps kept although their check
        failed (:func:`failed_check`), which ``fit`` refuses unless told.

    Raises
    ------
    RecordingStopped
        When the person stops, or Ctrl-C stops an unattended recording; it
        carries the steps recorded so far.
    """
    terminal = terminal or Terminal(out)
    pace = pace or Pace("at-once")
    if ask is None:
        ask = terminal.confirm if person else (lambda question: True)
    # The protocol names every joint of the hand; a glove without DIJ sensors records the others.
    steps = [replace(step, angles={name: angle for name, angle in step.angles.items() if name in source.columns})
             for step in steps]
    kept = []  # (frames, frames dropped inside them, the problems of a failed check) of each step recorded, in order
    met = set()

    def lead_in(step, number):
        """The person's time before the motion; returns "" to go, or the person's "r" or "q"."""
        key = (step.motion, step.pair, step.finger)
        instruction = step.step.instruction(wedge_deg)
        terminal.say(f"\n[{number}/{len(steps)}] {step.step.name} (repetition {step.repetition}): {instruction}.")
        if pace.start == "enter":
            return terminal.start_prompt(number)
        terminal.countdown(pace.lead_in_s(instruction, key in met))
        return ""

    def record_step(step, number):
        """One step with its checks and redos: the frames kept, or the person's "r" or "q"."""
        for attempt in range(1, max_attempts + 1):
            choice = lead_in(step, number)
            if choice:
                return choice
            met.add((step.motion, step.pair, step.finger))
            if perform is not None:
                perform(step)
            source.reset_input_buffer()
            errors_before, dropped_before = source.counters.glove_errors, source.counters.records_dropped
            X = source.read(step.n_frames) if quiet else terminal.hold(source, step.n_frames, sample_rate_hz)
            dropped = source.counters.records_dropped - dropped_before
            result = check_motion(step, X, source.layout.count_range, source.counters.glove_errors - errors_before)
            if result.ok:
                break
            terminal.say("  check failed: " + "; ".join(result.problems) + ".")
            if attempt == max_attempts or not ask("  Record this motion again?"):
                terminal.say("  keeping it as it is.")
                break
        return X, dropped, result.problems

    def stop(interrupted):
        n_planned = len(steps)
        if not kept:
            raise RecordingStopped(None, None, 0, n_planned, interrupted)
        X, y = _labelled(source, steps[:len(kept)], kept)
        raise RecordingStopped(X, y, len(kept), n_planned, interrupted)

    while len(kept) < len(steps):
        number = len(kept) + 1
        try:
            outcome = record_step(steps[number - 1], number)
        except KeyboardInterrupt:
            if not person:
                stop(interrupted=True)
            try:
                outcome = terminal.pause_menu(number, len(kept))
            except KeyboardInterrupt:
                stop(interrupted=True)
            outcome = outcome or "again"
        if outcome == STOP:
            stop(interrupted=False)
        elif outcome == REDO_PREVIOUS:
            kept.pop()
        elif outcome != "again":
            kept.append(outcome)
            if on_done is not None:
                on_done(steps[number - 1])
    return _labelled(source, steps, kept)


def _labelled(source, steps, kept):
    """``(X, y)`` of the steps recorded, labelled by :func:`record_session` (the one labelling of a session)."""
    frames = iter(X for X, _, _ in kept)
    X, y = record_session(source, steps, read_step=lambda step: next(frames))
    X.attrs["frames_dropped"] = int(sum(dropped for _, dropped, _ in kept))
    X.attrs["failed_checks"] = [failed_check(number, step, problems)
                                for number, (step, (_, _, problems)) in enumerate(zip(steps, kept), start=1) if problems]
    return X, y


def failed_check(number, step, problems) -> dict:
    """What a recording keeps of a step whose check failed: its number, its motion's labels and the problems."""
    return {"step": number, "motion": step.motion, "pair": step.pair, "finger": step.finger,
            "repetition": step.repetition, "problems": list(problems)}


#: How a CLI user finds the glove's port (a Python user reads find_glove_port() instead).
CLI_FIND_THE_PORT = "--port auto finds it, and `python -m serial.tools.list_ports` lists the serial ports"


@contextlib.contextmanager
def open_glove(port=None, emulate=False, layout="cyberglove_22", seed=0, time_scale=10.0, mistakes=(),
               wedge_deg=25.0, rate_hz=100.0, n_repetitions=1, process=False):
    """A source on ``port``, or on an emulated glove driven by a simulated user; yields ``(source, perform)``.

    The source is the one ``layout`` names (a CyberGlove I/II when None, its
    sensor count asked of the glove); ``port="auto"`` finds the glove's port.
    With ``process`` the emulated glove runs in a child process, so that the
    reader's work never holds up its clock.
    """
    if port and emulate:
        raise CommandError("give either --port or --emulate, not both")
    if not port and not emulate:
        raise CommandError("say where the glove is: --port /dev/ttyUSB0 (or any pyserial URL, or auto), or --emulate")
    if port:
        if port == "auto":
            try:
                port = find_glove_port(layout=layout or "cyberglove_22")
            except GlovePortError as error:
                raise CommandError(error.describe(name_the_port="--port PORT")) from None
            log(f"found the glove on {port}")
        try:
            source = _open_source(port, layout, rate_hz)
        except GloveDisconnected as error:
            if error.opening_error is None:
                raise
            raise CommandError(str(port_not_opened(port, error.opening_error, CLI_FIND_THE_PORT))) from None
        with source:
            yield source, None
        return
    layout = layout or "cyberglove_22"
    simulator = GloveSimulator(layout, seed=seed, sample_rate_hz=rate_hz)
    glove = GloveEmulator(layout, rate_hz=simulator.sample_rate_hz, time_scale=time_scale)

    def simulated_user():
        return EmulatedUser(glove, simulator, wedge_deg=wedge_deg, mistakes=mistakes, n_repetitions=n_repetitions)

    user = None
    if process:
        # The child process spends seconds importing the library: it starts while the user's session is simulated
        # (the context below then only stops it).
        with concurrent.futures.ThreadPoolExecutor(1) as pool:
            started = pool.submit(glove.start, process=True)
            try:
                user = simulated_user()
            except BaseException:
                started.result()
                glove.stop()
                raise
            started.result()
    with glove:
        if user is None:
            user = simulated_user()
        user.perform(MotionStep("flat", 1))
        with _open_source(glove.url, layout, rate_hz) as source:
            log(f"emulated {layout} glove on {glove.url} (time x{time_scale:g})")
            yield source, user.perform


def glove_rate(layout, port, rate_hz=None) -> float:
    """``--rate``, or when not given the rate the glove runs at: the emulated glove's own, which a real
    CyberGlove is set to; a real glove whose rate the host cannot set (the 5DT) must be told it."""
    layout = layout or "cyberglove_22"
    if rate_hz is not None:
        return float(rate_hz)
    if port and "rate_hz" not in inspect.signature(source_for_layout(layout)).parameters:
        raise UsageError(f"the {get_layout(layout).model} sends at its own rate, which glove-calibrate can neither "
                         f"set nor ask: give it with --rate HZ")
    return 1.0 / GloveEmulator(layout).period


def _open_source(url, layout, rate_hz):
    """The source class ``layout`` names, opened on ``url`` at ``rate_hz`` where the glove takes a rate."""
    source_class = source_for_layout(layout or "cyberglove_22")
    options = {"rate_hz": rate_hz} if "rate_hz" in inspect.signature(source_class).parameters else {}
    return source_class(url, layout=layout, **options)


def command_record(args):
    # Every argument and the output are checked before the user performs a single motion.
    args.rate = glove_rate(args.layout, args.port, args.rate)
    for option, seconds in (("--hold-seconds", args.hold_seconds), ("--motion-seconds", args.motion_seconds)):
        if round(seconds * args.rate) < 1:
            raise UsageError(f"{option} {seconds:g} at --rate {args.rate:g} Hz is less than one frame; "
                             f"give at least {1 / args.rate:.3g} s")
    start = args.start or ("countdown" if args.port and not args.yes else "at-once")
    if start == "enter" and args.yes:
        raise UsageError("--start enter waits for a person's Enter and --yes runs unattended; drop one of them")
    output = check_recording_output(args.output)
    # Unmeasured, the spread posture's angle stays unknown rather than taking the static constraints.
    spread = getattr(args, "spread_deg", None) or {sensor: np.nan for sensor in PAIR_SENSORS.values()}
    steps = protocol_steps(args.repetitions, sample_rate_hz=args.rate, wedge_deg=args.wedge_deg,
                           motion_s=args.motion_seconds, hold_s=args.hold_seconds, spread_deg=spread)
    pace = Pace(start, countdown_s=args.countdown)
    terminal = Terminal(time_scale=args.time_scale if args.emulate else 1.0)
    if not args.yes:
        let_ctrl_c_pause()
    with open_glove(args.port, args.emulate, args.layout, args.seed, args.time_scale, args.emulate_mistake,
                    args.wedge_deg, args.rate, args.repetitions) as (source, perform):
        terminal.say(plan_summary(steps, args.rate, args.wedge_deg, pace, args.time_scale if args.emulate else None))
        if not args.yes:
            terminal.say("Ctrl-C pauses at any time: then take a step again, the one before it again, or stop and "
                         "keep what is recorded.")
            if perform is None:
                terminal.answer("Put the glove on, then press Enter to start ...")
        stopped = None
        try:
            X, y = guided_recording(source, steps, args.wedge_deg, perform=perform, pace=pace, terminal=terminal,
                                    sample_rate_hz=args.rate, person=not args.yes)
        except RecordingStopped as stop:
            stopped, X, y = stop, stop.X, stop.y
        # A CyberGlove III says nothing about itself; a 5DT's info is a packet, kept as text.
        info = getattr(source, "info", None)
        metadata = {"layout": source.layout.name, "handedness": source.layout.handedness,
                    "glove_model": source.layout.model, "glove_info": None if info is None else str(info),
                    "wedge_deg": args.wedge_deg, "sample_rate_hz": args.rate}
    if stopped is not None and stopped.X is None:
        terminal.say(f"\nstopped before the first step was recorded; nothing saved")
        return 130 if stopped.interrupted else 0
    metadata["frames_dropped"] = X.attrs.get("frames_dropped", 0)
    metadata["failed_checks"] = X.attrs.get("failed_checks", [])
    if stopped is not None:
        metadata.update(steps_recorded=stopped.n_recorded, steps_planned=stopped.n_planned)
    # Frames read together share a host receive time; the recording keeps the glove's sample clock instead.
    X.index = pd.Index(np.arange(len(X)) / args.rate, name="time_s")
    y.index = X.index
    path = write_recording(output, X, y, metadata=metadata)
    n_steps = len(steps) if stopped is None else stopped.n_recorded
    terminal.say(f"\nrecorded {len(X)} frames of {n_steps} motions; saved to {path}")
    if stopped is not None:
        terminal.say(f"stopped after {stopped.n_recorded} of {stopped.n_planned} steps: the recording holds the "
                     f"steps done so far")
        return 130 if stopped.interrupted else 0
    return 0
