"""``glove-calibrate record``: a guided recording of the calibration protocol, checked motion by motion."""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..hand._layouts import FINGERS, PAIR_SENSORS, PAIRS
from ..hand._model import DEFAULT_LIMITS
from ..io import CyberGloveSource, GloveEmulator, MotionStep
from ..recordings import RecordingError, check_labels, recording_paths, write_recording
from ..simulation import GloveSimulator
from ._commands import CommandError, UsageError, check_output_file, log
from ._progress import ProgressBar

#: A moving finger must sweep at least this fraction of the glove's count range.
MIN_WORKSPACE_FRACTION = 0.2
#: The finger asked to stay still may move at most this fraction of what the moving finger did.
MAX_STILL_FRACTION = 0.25


def instruction(step: MotionStep, wedge_deg: float) -> str:
    """What to do, in plain words."""
    first, second = step.pair.split("_") if step.pair else ("", "")
    wedge = f"With the {wedge_deg:g}-degree wedge held between your {first} and {second} fingers, "
    texts = {
        "flat": "Lay your hand flat on the table, fingers straight and together, thumb alongside, and hold still",
        "fist": "Make a tight fist and hold it",
        "spread": "Lay your hand flat with the fingers straight and spread them as far as they go; hold it",
        "zero_left": f"Lay your hand flat on the table edge and slowly bend only your {first} finger down and back, "
                     f"twice; keep your {second} finger flat and touching it",
        "zero_both": f"Keeping your {first} and {second} fingers together, slowly clench a fist and open it, twice",
        "zero_right": f"Lay your hand flat on the table edge and slowly bend only your {second} finger down and "
                      f"back, twice; keep your {first} finger flat and touching it",
        "abduct_sweep": "With your hand flat on the table and fingers straight, spread them wide and close them, "
                        "twice",
        "hold_still": f"Keep your {step.finger} finger flat on a CD case and move the other fingers freely",
        "contact": f"Touch the tip of your thumb to the tip of your {step.finger} finger and hold it",
        "free": "Move your fingers freely",
    }
    if step.motion.startswith("wedge_"):
        side = step.motion.split("_")[1]
        moves = {"left": f"bend only your {first} finger down and back, twice",
                 "both": "slowly clench a fist around it and open it, twice",
                 "right": f"bend only your {second} finger down and back, twice"}[side]
        return wedge + ("keep them pressed against it and " if side == "both" else "hand flat on the table edge, ") + moves
    return texts[step.motion]


def protocol_steps(n_repetitions=5, sample_rate_hz=100.0, wedge_deg=25.0, hold_s=1.5, motion_s=4.0,
                   spread_deg=None, motions=None):
    """The paper's protocol as MotionSteps, with the nominal angles a user can know.

    ``spread_deg`` gives the measured spread per pair, defaulting to the static
    constraints; ``motions`` restricts the list (the order is the protocol's).
    """
    spread_deg = {**{pair: DEFAULT_LIMITS[PAIR_SENSORS[pair]].high for pair in PAIRS}, **(spread_deg or {})}
    hold, motion = int(round(hold_s * sample_rate_hz)), int(round(motion_s * sample_rate_hz))
    flat = {name: 0.0 for name in DEFAULT_LIMITS}
    fist = {name: lim.high for name, lim in DEFAULT_LIMITS.items()
            if name.endswith(("_mpj", "_pij", "_dij", "thumb_ij")) or name == "palm_arch"}
    fist.update({sensor: 0.0 for sensor in PAIR_SENSORS.values()})
    spread = {PAIR_SENSORS[pair]: float(deg) for pair, deg in spread_deg.items()}
    spread.update({f"{f}_mpj": 0.0 for f in FINGERS})
    steps = []
    for rep in range(n_repetitions):
        steps += [MotionStep("flat", hold, repetition=rep, angles=flat),
                  MotionStep("fist", hold, repetition=rep, angles=fist),
                  MotionStep("spread", hold, repetition=rep, angles=spread)]
        for pair in PAIRS:
            for kind, angle in (("zero", 0.0), ("wedge", float(wedge_deg))):
                for side in ("left", "both", "right"):
                    steps.append(MotionStep(f"{kind}_{side}", motion, pair=pair, repetition=rep,
                                            angles={PAIR_SENSORS[pair]: angle}))
        steps.append(MotionStep("abduct_sweep", motion, repetition=rep, angles={f"{f}_mpj": 0.0 for f in FINGERS}))
        steps += [MotionStep("hold_still", motion, finger=f, repetition=rep, angles={f"{f}_mpj": 0.0})
                  for f in FINGERS]
        steps += [MotionStep("contact", hold, finger=f, repetition=rep) for f in FINGERS]
        steps.append(MotionStep("free", int(1.5 * motion), repetition=rep))
    return [s for s in steps if motions is None or s.motion in motions]


@dataclass
class CheckResult:
    ok: bool
    problems: list = field(default_factory=list)


def check_motion(step: MotionStep, X: pd.DataFrame, count_range, glove_errors=0) -> CheckResult:
    """Did the glove answer, did the moving finger cover its workspace, did the still finger stay still?"""
    problems = []
    if len(X) < step.n_frames:
        problems.append(f"the glove sent {len(X)} of {step.n_frames} frames")
    if glove_errors:
        problems.append(f"the glove reported {glove_errors} error(s)")
    span = count_range[1] - count_range[0]
    if step.motion in ("zero_left", "zero_right", "wedge_left", "wedge_right", "zero_both", "wedge_both"):
        first, second = step.pair.split("_")
        side = step.motion.split("_")[1]
        moving = {"left": [first], "right": [second], "both": [first, second]}[side]
        still = {"left": [second], "right": [first], "both": []}[side]
        sweeps = {f: _sweep(X, f"{f}_mpj") for f in (first, second)}
        for finger in moving:
            if sweeps[finger] < MIN_WORKSPACE_FRACTION * span:
                problems.append(f"your {finger} finger moved only {sweeps[finger]:.0f} counts; bend it fully")
        moved = max(sweeps[f] for f in moving)
        for finger in still if moved >= MIN_WORKSPACE_FRACTION * span else ():
            if sweeps[finger] > MAX_STILL_FRACTION * moved:
                problems.append(f"your {finger} finger should stay still but moved {sweeps[finger]:.0f} counts")
    return CheckResult(not problems, problems)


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
        X, y = simulator.record_session(n_repetitions=n_repetitions, wedge_deg=wedge_deg)
        keys = list(zip(y["motion"], y["pair"], y["finger"], y["repetition"], strict=True))
        rows = {}
        for row, key in enumerate(keys):
            rows.setdefault(key, []).append(row)
        counts = X.to_numpy()
        self._frames = {key: counts[positions] for key, positions in rows.items()}
        self._flat = self._frames[("flat", "", "", 0)]

    def perform(self, step: MotionStep):
        if step.motion in self.mistakes:
            self.mistakes.discard(step.motion)
            self.emulator.set_frames(self._flat)
            return
        key = (step.motion, step.pair, step.finger, step.repetition % self.n_repetitions)
        self.emulator.set_frames(self._frames[key])

    @property
    def n_repetitions(self):
        return 1 + max(key[3] for key in self._frames)


def guided_recording(source, steps, wedge_deg=25.0, ask=None, perform=None, max_attempts=3, out=None,
                     quiet=False, on_done=None):
    """Record ``steps`` from ``source``, telling the user what to do and checking every motion.

    ``ask(question) -> bool`` answers the prompts (``None``: answer yes);
    ``perform(step)`` is called as the user starts a motion (the emulator hook);
    ``quiet`` drops the per-motion progress bar and ``on_done(step)`` runs after
    each motion. Returns ``(X, y)`` in the recording contract.
    """
    ask = ask or (lambda question: True)
    out = out or sys.stdout
    recorded, labels = [], []
    sensors = list(source.columns)
    for number, step in enumerate(steps, start=1):
        for attempt in range(1, max_attempts + 1):
            print(f"\n[{number}/{len(steps)}] {step.motion}{' ' + step.pair if step.pair else ''}"
                  f"{' ' + step.finger if step.finger else ''} (repetition {step.repetition}): "
                  f"{instruction(step, wedge_deg)}.", file=out, flush=True)
            if perform is not None:
                perform(step)
            source.flush()
            errors_before = source.counters.glove_errors
            X = source.read(step.n_frames) if quiet else _read_with_progress(source, step.n_frames)
            result = check_motion(step, X, source.layout.count_range, source.counters.glove_errors - errors_before)
            if result.ok:
                break
            print("  check failed: " + "; ".join(result.problems) + ".", file=out, flush=True)
            if attempt == max_attempts or not ask("  Record this motion again?"):
                print("  keeping it as it is.", file=out, flush=True)
                break
        recorded.append(X)
        labels.append(step.labels(X.index, sensors))
        if on_done is not None:
            on_done(step)
    X = pd.concat(recorded)
    y = check_labels(pd.concat(labels), len(X))
    return X, y


def _read_with_progress(source, n_frames):
    parts, done = [], 0
    with ProgressBar(n_frames, "  recording") as bar:
        while done < n_frames:
            part = source.read(min(max(n_frames // 10, 1), n_frames - done))
            parts.append(part)
            done += len(part)
            bar.update(len(part))
    return pd.concat(parts)


@contextlib.contextmanager
def open_glove(port=None, emulate=False, layout="cyberglove_22", seed=0, time_scale=10.0, mistakes=(),
               wedge_deg=25.0, rate_hz=100.0, n_repetitions=1):
    """A source on ``port``, or on an emulated glove driven by a simulated user; yields ``(source, perform)``."""
    if port and emulate:
        raise CommandError("give either --port or --emulate, not both")
    if not port and not emulate:
        raise CommandError("say where the glove is: --port /dev/ttyUSB0 (or any pyserial URL), or --emulate")
    if port:
        with CyberGloveSource(port, rate_hz=rate_hz) as source:
            yield source, None
        return
    simulator = GloveSimulator(layout, seed=seed, sample_rate_hz=rate_hz)
    with GloveEmulator(layout, rate_hz=simulator.sample_rate_hz, time_scale=time_scale) as glove:
        user = EmulatedUser(glove, simulator, wedge_deg=wedge_deg, mistakes=mistakes, n_repetitions=n_repetitions)
        user.perform(MotionStep("flat", 1))
        with CyberGloveSource(glove.url, rate_hz=rate_hz) as source:
            log(f"emulated {layout} glove on {glove.url} (time x{time_scale:g})")
            yield source, user.perform


def command_record(args):
    # Every argument and the output are checked before the user performs a single motion.
    for option, seconds in (("--hold-seconds", args.hold_seconds), ("--motion-seconds", args.motion_seconds)):
        if round(seconds * args.rate) < 1:
            raise UsageError(f"{option} {seconds:g} at --rate {args.rate:g} Hz is less than one frame; "
                             f"give at least {1 / args.rate:.3g} s")
    try:
        output = recording_paths(args.output)[0]
    except RecordingError as error:
        raise UsageError(f"-o: {error}") from None
    check_output_file(output)
    check_output_file(output.with_suffix(".json"), "-o (its sidecar)")
    steps = protocol_steps(args.repetitions, sample_rate_hz=args.rate, wedge_deg=args.wedge_deg,
                           motion_s=args.motion_seconds, hold_s=args.hold_seconds)
    ask = None if args.yes else _ask_terminal
    with open_glove(args.port, args.emulate, args.layout, args.seed, args.time_scale, args.emulate_mistake,
                    args.wedge_deg, args.rate, args.repetitions) as (source, perform):
        if perform is None and not args.yes:
            input("Put the glove on, then press Enter to start ...")
        X, y = guided_recording(source, steps, args.wedge_deg, ask=ask, perform=perform)
        metadata = {"layout": source.layout.name, "handedness": source.layout.handedness,
                    "glove_model": source.layout.model, "glove_info": source.info, "wedge_deg": args.wedge_deg,
                    "sample_rate_hz": args.rate, "frames_dropped": source.counters.records_dropped}
    # Frames read together share a host receive time; the recording keeps the glove's sample clock instead.
    X.index = pd.Index(np.arange(len(X)) / args.rate, name="time_s")
    y.index = X.index
    path = write_recording(output, X, y, metadata=metadata)
    print(f"\nrecorded {len(X)} frames of {len(steps)} motions; saved to {path}")
    return 0


def _ask_terminal(question):
    answer = input(f"{question} [Y/n] ").strip().lower()
    return answer in ("", "y", "yes")
