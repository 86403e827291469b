"""``glove-calibrate demo``: the whole story on the built-in simulated glove, in about half a minute."""

from __future__ import annotations

import contextlib
import functools
import importlib
import io
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from .._extras import MissingExtraError, import_extra
from .._persistence import save
from ..calibrators import (
    IsosurfaceAbductionCalibrator, LinearFlexCalibrator, RegressionCalibrator, comparison_pipelines,
    make_calibration_pipeline,
)
from ..evaluation import (
    RepetitionSplit, compare, fitted_hand, held_out_angles, paper_coupling_comparison, pooled_mean_gap, pooled_rmse,
    without_measured_spread,
)
from ..protocol import WEDGE_MOTIONS, ZERO_MOTIONS, motion_angles
from ..recordings import write_recording
from ._commands import fit_calibration, log
from ._progress import ProgressBar
from ._record import glove_rate, guided_recording, open_glove, protocol_steps

#: The calibration the demo saves: the abduction calibration with the thumb fitted on the contacts.
DEPLOYED_METHOD = "thumb"
#: The wedges the simulated user holds between each pair (degrees). Our protocol learns the paper's 25-degree
#: wedge; 12.5 and 30 are never trained on: they test angles the calibration has not seen.
WEDGE_ANGLES = (12.5, 25.0, 30.0)
LEARNED_WEDGE_DEG = 25.0
#: What ``--protocol paper`` records: the paper's one wedge, unlearned (its section 6).
PAPER_WEDGE_ANGLES = (25.0,)
#: The emulated glove runs this many times faster than a person: 1012 s of glove time in about 5 s of streaming, a
#: pace the reader, not the glove, sets (a glove held up by a loaded machine skips ahead, and says how much).
TIME_SCALE = 400.0
#: The regression baseline's two weightings (RegressionCalibrator's ``weighting``), by method name.
REGRESSION_WEIGHTINGS = {"regression": "sample", "regression_motion": "motion"}
#: The abduction table's columns, in order; the thumb pipeline's abduction is its isosurface's, so not repeated.
ABDUCTION_METHODS = ("linear", "regression", "paper_isosurface", "isosurface")


def demo_pipelines(protocol="ours"):
    """The calibrations the demo cross-validates, as ``{training protocol: {method: pipeline}}``.

    Ours: the linear two-point calibration (its second point the learned
    wedge, the spread being unmeasured), the regression under both
    weightings (the table keeps the better), the isosurface with the
    two-surface gain and the thumb calibration, all trained on the learned
    wedge; beside them the paper's single-gain isosurface, trained as the
    paper does (wedges unlearned, the gain from the spread). The paper's
    protocol: its three calibrations and the thumb calibration.
    """
    pipelines = comparison_pipelines(include_thumb=True)
    if protocol == "paper":
        return {"paper": pipelines}
    single_gain = make_calibration_pipeline(IsosurfaceAbductionCalibrator(gain="spread"), LinearFlexCalibrator())
    return {"ours": {"linear": pipelines["linear"], "regression": pipelines["regression"],
                     "regression_motion": make_calibration_pipeline(RegressionCalibrator(weighting="motion")),
                     "isosurface": pipelines["isosurface"], "thumb": pipelines["thumb"]},
            "paper": {"paper_isosurface": single_gain}}


def trajectory_kind(table: pd.DataFrame, learned_wedge_deg=None) -> pd.Series:
    """``zero``, or ``wedge <angle> (learned)`` / ``(unlearned)``, per row of a :func:`compare` table."""
    wedge = table["motion"].isin(WEDGE_MOTIONS)
    learned = np.isclose(table["angle"], learned_wedge_deg) if learned_wedge_deg is not None else False
    angle = table["angle"].map(lambda a: f"{a:g}")
    kind = np.where(table["motion"].isin(ZERO_MOTIONS), "zero", table["motion"].astype(str))
    kind = np.where(wedge, "wedge " + angle + np.where(learned, " (learned)", " (unlearned)"), kind)
    return pd.Series(kind, index=table.index, name="kind")


def summary_table(table: pd.DataFrame, learned_wedge_deg=None) -> pd.DataFrame:
    """RMSE and maximum error per trajectory kind, pair and method, pooled over the folds and the kind's motions.

    The rows are the zero trajectories, then each wedge angle. With both
    regression weightings in ``table`` the ``regression`` column keeps, row by
    row, the one with the lower RMSE, and ``regression weighting`` names it.
    """
    kinds = trajectory_kind(table, learned_wedge_deg)
    order = list(dict.fromkeys(kinds[table.sort_values("angle", kind="stable").index]))
    grouped = table.assign(kind=pd.Categorical(kinds, categories=order)).groupby(["kind", "pair", "method"],
                                                                                 observed=True)
    summary = pd.DataFrame({"rmse": grouped.apply(pooled_rmse, include_groups=False),
                            "max_error": grouped["max_error"].max()}).unstack("method")
    weighting = None
    if set(REGRESSION_WEIGHTINGS) <= set(summary["rmse"].columns):
        use_motion = summary[("rmse", "regression_motion")] < summary[("rmse", "regression")]
        for stat in ("rmse", "max_error"):
            summary[(stat, "regression")] = summary[(stat, "regression_motion")].where(use_motion,
                                                                                      summary[(stat, "regression")])
        weighting = np.where(use_motion, "motion", "sample")
    methods = [m for m in ABDUCTION_METHODS if m in summary["rmse"].columns]
    summary = summary.loc[:, [(stat, m) for stat in ("rmse", "max_error") for m in methods]].round(2)
    if weighting is not None:
        summary[("regression weighting", "")] = weighting
    return summary


def gap_summary(gaps: pd.DataFrame) -> pd.DataFrame:
    """The mean contact gap (mm) per finger and method, pooled over folds and the contact and pinch frames.

    With both regression weightings, ``regression`` keeps the smaller gap per
    finger; ``paper_isosurface`` is left out (its thumb is the isosurface's
    two-point one).
    """
    pooled = pooled_mean_gap(gaps, by=["finger", "method"]).unstack("method")
    if set(REGRESSION_WEIGHTINGS) <= set(pooled.columns):
        pooled["regression"] = pooled[list(REGRESSION_WEIGHTINGS)].min(axis=1)
    methods = [m for m in ("linear", "regression", "isosurface", DEPLOYED_METHOD) if m in pooled.columns]
    return pooled[methods].round(1)


def record_over_serial(layout, seed, n_repetitions, wedge_angles=WEDGE_ANGLES, time_scale=TIME_SCALE, rate_hz=None,
                       on_streaming=None):
    """Record the protocol from an emulated glove on a pseudo-terminal, through the layout's serial source.

    The emulator plays a simulated user's motions, each wedge step at every
    angle of ``wedge_angles``; the recording carries only what a real one
    would (nominal angles, no ground truth). ``rate_hz`` defaults to the
    glove's own rate. ``on_streaming()`` is called once the glove streams.
    """
    rate_hz = glove_rate(layout, None, rate_hz)
    steps = protocol_steps(n_repetitions, rate_hz, wedge_deg=wedge_angles)
    log(f"simulating the user's {len(steps)} motions, {sum(s.n_frames for s in steps) / rate_hz:.0f} s of glove "
        f"time ...")
    with open_glove(emulate=True, layout=layout, seed=seed, time_scale=time_scale, rate_hz=rate_hz,
                    n_repetitions=n_repetitions, wedge_deg=wedge_angles, process=True) as (source, perform):
        if on_streaming is not None:
            on_streaming()
        fresh = _FromTheMotionOn(source, perform.__self__)  # perform is the emulated user's
        with ProgressBar(len(steps), "recording the protocol over the serial line", unit="motions") as bar:
            X, y = guided_recording(fresh, steps, perform=perform, out=io.StringIO(), quiet=True,
                                    on_done=lambda step: bar.update(1))
        counters = source.counters
    late = f", {fresh.skipped} skipped as late (the loaded machine held the emulated glove up)" if fresh.skipped else ""
    log(f"serial line: {counters.frames_received} records received, {counters.records_dropped} dropped "
        f"(partial records discarded between motions){late}, {counters.glove_errors} glove errors")
    X.index = pd.Index(np.arange(len(X)) / rate_hz, name="time_s")
    y.index = X.index
    X.attrs.update(layout=layout, glove_model=source.layout.model, handedness=source.layout.handedness,
                   sample_rate_hz=rate_hz)
    y.attrs.update(handedness=source.layout.handedness, sample_rate_hz=rate_hz)
    return X, y


class _FromTheMotionOn:
    """The demo's source: each read starts at the first record of the motion the emulated user plays now.

    On a loaded machine the emulated glove can fall behind and catch up later, so that records it took
    before the user moved on are still on the line after the recorder flushed it; a real glove samples in
    real time and has no such backlog. Those records are skipped and counted (``skipped``).
    """

    def __init__(self, source, user, max_late=20_000):
        self._source, self._user, self._max_late = source, user, max_late
        self.skipped = 0

    def __getattr__(self, name):
        return getattr(self._source, name)

    def read(self, n_frames):
        playing = {row.tobytes() for row in self._user.playing}
        late = 0
        while True:
            X = self._source.read(n_frames)
            own = np.flatnonzero([row.tobytes() in playing for row in np.rint(X.to_numpy())])
            if len(own):
                X = X.iloc[own[0]:]
                late += own[0]
                break
            late += len(X)
            if late > self._max_late:
                raise RuntimeError(f"the emulated glove sent {late} records without one of the motion it plays; "
                                   f"it has stopped following the simulated user")
        self.skipped += late
        rest = n_frames - len(X)
        return pd.concat([X, self._source.read(rest)]) if rest else X


def cross_validate(X, y, protocol="ours", n_jobs=None):
    """Every calibration of :func:`demo_pipelines` over the same folds of repetitions: ``(table, gaps, fits)``.

    The folds test the same repetitions under both training protocols; one
    fit per method and fold feeds the tables and the figures.
    """
    n_splits = min(5, int(y["repetition"].nunique()))
    groups = demo_pipelines(protocol)
    total = n_splits * sum(len(pipelines) for pipelines in groups.values())
    parts = []
    with ProgressBar(total, f"cross-validating over {n_splits} folds of repetitions", unit="fits") as bar:
        for training, pipelines in groups.items():
            cv = RepetitionSplit(n_splits, learned_wedge_deg=LEARNED_WEDGE_DEG if training == "ours" else None)
            parts.append(compare(pipelines, X, y, cv=cv, n_jobs=n_jobs, protocol=training,
                                 learned_wedge_deg=LEARNED_WEDGE_DEG, return_contact_gaps=True,
                                 return_fits=True, progress=bar.update))
    table = pd.concat([part[0] for part in parts], ignore_index=True)
    gaps = pd.concat([part[1] for part in parts], ignore_index=True)
    return table, gaps, [fit for part in parts for fit in part[2]]


def run_demo(output_dir, seed=0, layout="cyberglove_22", n_repetitions=5, protocol="ours", n_jobs=None,
             record=record_over_serial):
    """Record, compare, fit, save and plot; returns the paths written.

    ``protocol`` is ``"ours"`` (the library's best, with the paper's
    single-gain fit beside it) or ``"paper"`` (the paper alone). ``record``
    is a callable ``(layout, seed, n_repetitions, wedge_angles) -> (X, y)``:
    by default the protocol is recorded over a pseudo-terminal from the
    emulated glove (:func:`record_over_serial`).
    """
    started = time.monotonic()
    workers = _Workers(n_jobs)
    stages = _Stages()
    output_dir = Path(output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    learned = LEARNED_WEDGE_DEG if protocol == "ours" else None
    # The workers start once the glove streams (the recording then mostly waits for it), not while the user's
    # session is simulated, which would compete with them for the cores.
    recorder = functools.partial(record, on_streaming=workers.start) if record is record_over_serial else record
    X, y = recorder(layout, seed, n_repetitions, WEDGE_ANGLES if protocol == "ours" else PAPER_WEDGE_ANGLES)
    workers.start()
    stages.end("recording")
    recording = write_recording(output_dir / "session.csv", X, y)
    log(f"recorded {len(X)} frames ({len(X) / X.attrs.get('sample_rate_hz', 100.0):.0f} s of glove time), "
        f"saved to {recording}")

    print("\nCross-coupling (paper section 4; % of each sensor's workspace):")
    print(paper_coupling_comparison(X, y).round(1).to_string())

    stages.end("saving the recording and the coupling tables")
    workers.join()
    table, gaps, fits = cross_validate(X, y, protocol, n_jobs)
    stages.end("cross-validation")
    print(f"\nAbduction error on held-out repetitions, degrees, {_caption(protocol)}:")
    print(summary_table(table, learned).to_string())
    print("\nContact gap on held-out repetitions, mm: thumb tip to fingertip in the virtual hand on the contact and "
          "pinch frames (linear, regression and isosurface keep the two-point thumb; thumb fits it on the "
          "contacts):")
    print(gap_summary(gaps).to_string())
    table.to_csv(output_dir / "comparison.csv", index=False)
    gaps.to_csv(output_dir / "contact_gaps.csv", index=False)

    # The deployed calibration learns from every repetition, as the folds did from theirs. With several jobs it
    # is fitted in a worker while this process draws the folds' figures; the figure of its own S0 comes last.
    y_fit = without_measured_spread(y) if protocol == "ours" else y
    deployed = _Deployed(Parallel(n_jobs=n_jobs, return_as="generator")(
        [delayed(_fit_deployed)(X, y_fit, protocol, learned)]))
    figures = _write_figures(deployed, X, y, table, gaps, fits, protocol, output_dir / "figures")
    pipeline, info = deployed()
    # The comparison already cross-validated this pipeline: keep its pooled scores.
    zero = table[(table["method"] == DEPLOYED_METHOD) & table["motion"].isin(ZERO_MOTIONS)]
    info.update(cv_score=-pooled_rmse(zero), cv_scorer="neg_zero_abduction_rmse (pooled over the folds)",
                cv_contact_gap_mm=pooled_mean_gap(gaps[gaps["method"] == DEPLOYED_METHOD]),
                glove_model=X.attrs.get("glove_model"), handedness=X.attrs.get("handedness"), source="demo")
    calibration = save(pipeline, output_dir / "calibration.skops", metadata=info)
    stages.end(f"figures and the {DEPLOYED_METHOD} calibration's fit and save beside them")

    print(f"\nDone in {time.monotonic() - started:.1f} s ({stages}). Written to {output_dir}:")
    print(f"  calibration file   {calibration}   (glove-calibrate inspect {calibration})")
    print(f"  recording          {recording}")
    print(f"  comparison table   {output_dir / 'comparison.csv'}")
    print(f"  contact gaps       {output_dir / 'contact_gaps.csv'}")
    for figure in figures:
        print(f"  figure             {figure}")
    return {"calibration": calibration, "recording": recording, "figures": figures}


class _Workers:
    """The cross-validation's worker processes, started in the background (``start()``, once) so that they have
    imported the library by the time the recording is done; joblib hands the same pool to the next ``Parallel``
    of that size. The imports of the last stages (skops, matplotlib) follow."""

    def __init__(self, n_jobs):
        self._thread = threading.Thread(target=_warm_up, args=(n_jobs,), daemon=True)

    def start(self):
        if self._thread.ident is None:
            self._thread.start()

    def join(self):
        self._thread.join()


def _warm_up(n_jobs):
    if n_jobs not in (None, 1):
        try:
            Parallel(n_jobs=n_jobs)(delayed(_import_the_calibrations)() for _ in range(8))
        except Exception:  # noqa: BLE001 - a pool that did not start now starts in the cross-validation, saying why
            pass
    for module in ("skops.io", "matplotlib.figure", "matplotlib.backends.backend_agg"):
        with contextlib.suppress(ImportError):
            importlib.import_module(module)


def _import_the_calibrations():
    from .. import calibrators, evaluation  # noqa: F401 - what every fold's fit imports


def _fit_deployed(X, y, protocol, learned):
    """The deployed calibration's fit, perhaps in a worker process: ``(pipeline, info, log, warnings)``, its log
    lines and warnings kept for this process to show where the user sees them."""
    text = io.StringIO()
    with warnings.catch_warnings(record=True) as caught, contextlib.redirect_stderr(text):
        warnings.simplefilter("always")
        pipeline, info = fit_calibration(X, y, DEPLOYED_METHOD, cross_validate=False, protocol=protocol,
                                         learned_wedge_deg=learned)
    return pipeline, info, text.getvalue(), [(w.message, w.category) for w in caught]


class _Deployed:
    """The deployed calibration, once its fit (``_fit_deployed``'s one result) is in: ``deployed()`` waits for it,
    then shows its log and warnings, the first time only."""

    def __init__(self, results):
        self._results, self._fitted = results, None

    def __call__(self):
        if self._fitted is None:
            pipeline, info, text, caught = next(iter(self._results))
            sys.stderr.write(text)
            for message, category in caught:
                warnings.warn(message, category, stacklevel=2)
            self._fitted = pipeline, info
        return self._fitted


class _Stages:
    """The wall time of each stage, in order: ``recording 10.2 s, cross-validation 8.1 s, ...``."""

    def __init__(self):
        self._last, self._times = time.monotonic(), {}

    def end(self, name):
        now = time.monotonic()
        self._times[name], self._last = now - self._last, now

    def __str__(self):
        return ", ".join(f"{name} {seconds:.1f} s" for name, seconds in self._times.items())


def _caption(protocol):
    """What the abduction table's columns are, each baseline at its fairest, and how each was trained."""
    if protocol == "paper":
        return ("the paper's protocol (every wedge unlearned; linear: two points, flat and the spread posture; "
                "regression: a line through every labelled sample; isosurface: the single gain from the spread "
                "posture; thumb = isosurface plus the thumb calibration, same abduction)")
    return (f"our protocol (the {LEARNED_WEDGE_DEG:g}-degree wedge learned, no spread measured) and the paper's "
            f"beside it. Each baseline at its fairest: linear = two points, flat and the {LEARNED_WEDGE_DEG:g}-degree "
            f"wedge's known angle; regression = per row the better of its sample and motion weightings (named "
            f"in the last column); paper_isosurface = the paper's single-gain fit, trained as the paper does (no "
            f"wedge learned, gain from the spread posture); isosurface = ours, the two-surface gain (thumb = it "
            f"plus the thumb calibration, same abduction)")


def _best_regression(held, y, table, pair, motions, learned):
    """The regression's held-out angles at the weighting the table keeps for each of ``pair``'s rows that a figure
    of ``motions`` draws, and the label that says which."""
    if not set(REGRESSION_WEIGHTINGS) <= set(held):
        return held.get("regression"), "regression"
    rows = table[(table["pair"] == pair) & table["motion"].isin(motions)]
    rows = rows.assign(kind=trajectory_kind(rows, learned))
    pooled = rows.groupby(["kind", "method"]).apply(pooled_rmse, include_groups=False).unstack("method")
    better = (pooled["regression_motion"] < pooled["regression"]).to_dict()
    kinds = trajectory_kind(pd.DataFrame({"motion": y["motion"].to_numpy(), "angle": motion_angles(y)}), learned)
    use_motion = np.array([better.get(kind, False) for kind in kinds], dtype=bool)
    angles = held["regression"].copy()
    angles.iloc[use_motion] = held["regression_motion"].iloc[use_motion]
    chosen = {REGRESSION_WEIGHTINGS["regression_motion" if v else "regression"] for v in better.values()}
    label = f"regression ({chosen.pop()} weighting)" if len(chosen) == 1 else "regression (best weighting per row)"
    return angles, label


def _write_figures(deployed, X, y, table, gaps, fits, protocol, folder):
    """Draw and save :func:`demo_figures` (none, with a one-line note, without the ``plot`` extra); ``deployed()``
    gives the saved calibration, which only the last figure waits for."""
    try:
        import_extra("matplotlib.figure", extra="plot", purpose="the demo's figures")
    except MissingExtraError as error:
        warnings.warn(f"figures skipped: {error}", stacklevel=1)
        return []
    from ..plotting import save_figure

    folder.mkdir(parents=True, exist_ok=True)
    makers = demo_figures(deployed, X, y, table, gaps, fits, protocol)
    written = []
    with ProgressBar(len(makers), "drawing the figures", unit="figures") as bar:
        for name, make in makers.items():
            written.append(save_figure(make(), folder / name))
            bar.update(1)
    return written


def demo_figures(deployed, X, y, table, gaps, fits, protocol="ours") -> dict:
    """The paper's figures for the session, ``{file name: function drawing it}``, each from the fits behind the
    printed tables: Tables 1-3, Figs. 5/6 (S0 and S_w of the saved calibration, ``deployed()[0]``), 7/9 (every
    fold's held-out traces, so that their RMSEs are the table's), 8 (the last fold's regression) and 10 (the last
    fold's thumb contacts, two-point against the thumb calibration), and the contact gaps."""
    from .. import plotting

    learned = LEARNED_WEDGE_DEG if protocol == "ours" else None
    held = held_out_angles(fits, X)
    pair = "ring_pinky"

    def traces(motions):
        regression, label = _best_regression(held, y, table, pair, motions, learned)
        angles = {label if name == "regression" else name: regression if name == "regression" else held[name]
                  for name in ABDUCTION_METHODS if name in held}
        return plotting.plot_abduction_traces(angles, y, pair, motions=motions)

    last = {fit.method: fit for fit in fits if fit.fold == max(f.fold for f in fits)}
    test = last[DEPLOYED_METHOD].test
    handedness = X.attrs.get("handedness", "right")
    thumbs = {"two-point thumb": "isosurface", "thumb calibration": DEPLOYED_METHOD}
    regression_fit = last["regression"]
    y_regression = y.iloc[regression_fit.train]
    if protocol == "ours":
        y_regression = without_measured_spread(y_regression)  # as it was fitted: the spread not measured
    return {
        "coupling_tables.png": lambda: plotting.plot_coupling_tables(X, y),
        "traces_zero_ring_pinky.png": lambda: traces(ZERO_MOTIONS),
        "traces_wedge_ring_pinky.png": lambda: traces(WEDGE_MOTIONS),
        "thumb_contacts.png": lambda: plotting.plot_thumb_contacts(
            {label: held[name].iloc[test] for label, name in thumbs.items()}, y.iloc[test],
            hand={label: fitted_hand(last[name].estimator, handedness) for label, name in thumbs.items()}),
        "contact_gaps.png": lambda: plotting.plot_contact_gaps(
            gaps[gaps["method"].isin(thumbs.values())].replace({"method": {v: k for k, v in thumbs.items()}})),
        "regression_middle_index.png": lambda: plotting.plot_regression_fit(
            regression_fit.estimator, X.iloc[regression_fit.train], y_regression, "middle_index_abduction"),
        # Last: the saved calibration may still be fitting in a worker.
        "isosurface_ring_middle.png": lambda: plotting.plot_isosurface(deployed()[0], "ring_middle_abduction", X, y),
    }
