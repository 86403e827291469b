"""The offline commands of ``glove-calibrate``: fit, apply, rezero and inspect."""

from __future__ import annotations

import datetime as _dt
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.model_selection import GridSearchCV, cross_val_score

from .._persistence import load, save
from ..calibrators import comparison_pipelines, rezero, transform_in_chunks
from ..evaluation import RepetitionSplit, get_scorer
from ..hand._layouts import layout_for_columns
from ..recordings import WEDGE_MOTIONS, RecordingError, read_recording
from ..utils._steps import pipeline_steps
from ._progress import ProgressBar

#: The score the CLI reports and grid-searches on: the paper's headline figure.
CV_SCORER = "neg_zero_abduction_rmse"


class CommandError(Exception):
    """A command cannot go on; the message says why and what to do. The CLI prints it and exits 2."""


def log(message):
    print(message, file=sys.stderr, flush=True)


def training_rows(y):
    """Everything but the unlearned wedge trajectories (paper section 6)."""
    return ~y["motion"].isin(WEDGE_MOTIONS).to_numpy()


def fit_calibration(X, y, method="isosurface", lut_resolutions=None, n_splits=5, n_jobs=None,
                    cross_validate=True):
    """Fit one of the comparison pipelines on a recording; cross-validate it and optionally grid-search the LUT.

    Returns ``(pipeline, info)`` with the CV score and the chosen resolution in ``info``.
    """
    pipelines = comparison_pipelines()
    if method not in pipelines:
        raise CommandError(f"unknown method {method!r}; choose one of {', '.join(pipelines)}")
    pipeline = pipelines[method]
    info = {"method": method}
    n_reps = int(y["repetition"].nunique())
    cv = RepetitionSplit(n_splits=min(n_splits, n_reps)) if n_reps >= 2 else None
    scorer = get_scorer(CV_SCORER)
    if lut_resolutions:
        if method != "isosurface":
            raise CommandError("--grid-lut searches the isosurface LUT resolution; use it with --method isosurface")
        if cv is None:
            raise CommandError("a grid search needs at least 2 repetitions in the recording")
        log(f"grid search over lut_resolution {list(lut_resolutions)} with {cv.n_splits}-fold CV ...")
        search = GridSearchCV(pipeline, {"isosurfaceabductioncalibrator__lut_resolution": list(lut_resolutions)},
                              scoring=scorer, cv=cv, n_jobs=n_jobs, refit=False)
        search.fit(X, y)
        best = search.best_params_["isosurfaceabductioncalibrator__lut_resolution"]
        pipeline.set_params(isosurfaceabductioncalibrator__lut_resolution=best)
        info["grid"] = {str(r): float(s) for r, s in zip(lut_resolutions, search.cv_results_["mean_test_score"],
                                                         strict=True)}
        info["lut_resolution"] = int(best)
    if cv is not None and cross_validate:
        log(f"cross-validating {method} over {cv.n_splits} folds of repetitions ...")
        scores = cross_val_score(pipeline, X, y, cv=cv, scoring=scorer, n_jobs=n_jobs)
        info.update(cv_score=float(np.mean(scores)), cv_scorer=CV_SCORER, cv_folds=int(cv.n_splits))
    train = training_rows(y)
    log(f"fitting {method} on {int(train.sum())} samples ...")
    pipeline.fit(X[train], y[train])
    info["fitted_at"] = _dt.datetime.now(_dt.timezone.utc).isoformat()
    return pipeline, info


def command_fit(args):
    recording = _read(args.recording)
    if recording.y is None:
        raise CommandError(f"{args.recording} has no labels; fit needs a labelled calibration recording "
                           f"(record one with 'glove-calibrate record')")
    pipeline, info = fit_calibration(recording.X, recording.y, args.method, args.grid_lut, args.cv, args.jobs)
    info.update({k: recording.metadata.get(k) for k in ("glove_model", "handedness") if k in recording.metadata})
    info["recording"] = Path(args.recording).name
    path = save(pipeline, args.output, metadata=info)
    print(f"calibration written to {path}")
    if "cv_score" in info:
        print(f"cross-validated zero-abduction RMSE: {-info['cv_score']:.2f} deg")
    if "grid" in info:
        print(f"best lut_resolution: {info['lut_resolution']}")
    return 0


def command_apply(args):
    pipeline = load(args.calibration)
    X = _read_counts(args.recording)
    with ProgressBar(len(X), "calibrating") as bar:
        angles = transform_in_chunks(pipeline, X, chunk_rows=max(int(args.chunk), 1), progress=bar.update)
    if args.units == "rad":
        angles = np.deg2rad(angles)
    angles.to_csv(args.output, float_format="%.6g")
    print(f"{len(angles)} calibrated frames ({args.units}) written to {args.output}")
    return 0


def command_rezero(args):
    pipeline, info = load(args.calibration, return_metadata=True)
    flat = _read_counts(args.flat)
    updated, drift = rezero(pipeline, flat)
    print("offset drift since the calibration (counts for raw sensors, and degrees):")
    print(drift.round(2).to_string())
    info["rezeroed_at"] = _dt.datetime.now(_dt.timezone.utc).isoformat()
    info["rezero_max_drift_deg"] = float(drift["drift_deg"].abs().max())
    path = save(updated, args.output or args.calibration, metadata=info)
    print(f"re-zeroed calibration written to {path}")
    return 0


def command_inspect(args):
    pipeline, info = load(args.calibration, return_metadata=True)
    steps = pipeline_steps(pipeline)
    print(f"file:            {args.calibration}")
    print(f"method:          {info.get('method', ', '.join(type(s).__name__ for s in steps))}")
    print(f"steps:           {' -> '.join(type(s).__name__ for s in steps)}")
    print(f"layout:          {info.get('layout')}")
    print(f"glove model:     {info.get('glove_model', 'unknown')}")
    for step in steps:
        print(f"{type(step).__name__} sensors ({len(step.sensors_)}): {', '.join(step.sensors_)}")
        if hasattr(step, "luts_"):
            print(f"  LUT size:      {step.luts_.shape[1]} x {step.luts_.shape[2]} per sensor")
            print(f"  gains (deg/count): {', '.join(f'{g:.3f}' for g in step.gains_)}")
    print(f"fitted at:       {info.get('fitted_at', info.get('saved_at'))}")
    print(f"versions:        glove_estimators {info.get('library_version')}, "
          f"scikit-learn {info.get('sklearn_version')}")
    score = info.get("cv_score")
    measured = "not measured" if score is None else f"{score:.3f} ({info.get('cv_scorer')}, greater is better)"
    print(f"CV score:        {measured}")
    return 0


def _read(path):
    try:
        return read_recording(path)
    except RecordingError as error:
        raise CommandError(str(error)) from None
    except FileNotFoundError:
        raise CommandError(f"{path}: no such recording") from None


def _read_counts(path):
    """Raw counts from a recording (CSV + sidecar) or a plain CSV with sensor-named columns."""
    path = Path(path)
    if not path.is_file():
        raise CommandError(f"{path}: no such file")
    if _looks_like_vendor_log(path):
        raise CommandError(
            f"{path} is a vendor capture log: its joint angles are already the vendor's linear calibration of the "
            f"counts, not raw counts, so a glove_estimators calibration cannot be applied to it. Read it with "
            f"glove_estimators.read_vendor_log, or record raw counts with 'glove-calibrate record'")
    if path.with_suffix(".json").is_file():
        return _read(path).X
    frame = pd.read_csv(path, index_col=0)
    if layout_for_columns(frame.columns) is None:
        raise CommandError(f"{path}: its columns ({', '.join(map(str, frame.columns[:5]))}, ...) are not glove "
                           f"sensor names; write a recording with glove_estimators.write_recording")
    return frame


def _looks_like_vendor_log(path):
    with open(path, encoding="utf-8", errors="replace") as handle:
        first = handle.readline().split()
    if len(first) != 30:
        return False
    try:
        values = [float(v) for v in first]
    except ValueError:
        return False
    return 1990 <= values[0] <= 2100 and 1 <= values[1] <= 12
