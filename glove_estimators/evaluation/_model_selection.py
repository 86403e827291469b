"""Cross-validation over repetitions, and the comparison of calibrations on a labelled recording."""

from __future__ import annotations

from dataclasses import dataclass

import joblib
import numpy as np
import pandas as pd
from joblib import Parallel, delayed
from sklearn.base import clone
from sklearn.model_selection import BaseCrossValidator
from sklearn.pipeline import Pipeline

from ..hand._layouts import PAIR_SENSORS, PAIRS
from ..protocol._labels import (
    PAIR_MOTIONS, TEST_MOTIONS, WEDGE_MOTIONS, check_labels, motion_angles, require_labels, select,
    with_categorical_labels,
)
from ..protocol._steps import needed_motions
from ._scoring import (
    GAP_COLUMNS, angle_masks, calibrated_frame, contact_gaps, error_statistics, fitted_hand, recording_handedness,
    signed_abduction_error,
)

#: What the library's calibrators need in every training fold: the protocol's steps some calibrator
#: cannot fit without (the thumb and wrist steps are optional).
CALIBRATION_MOTIONS = needed_motions()


class FoldError(ValueError):
    """A cross-validation fold cannot keep what the calibrators need to fit."""


class RepetitionSplit(BaseCrossValidator):
    """K-fold cross-validation over the ``repetition`` label, keeping the wedge trajectories unlearned.

    Each fold tests on whole repetitions and trains on the others, so that no
    trajectory is cut in two. The ``wedge_*`` trajectories are left out of
    every training fold, as the paper's unlearned test (section 6); they stay
    in the test folds. sklearn's default ``cv=5`` would instead cut through
    the motions and train on the wedges: do not use it on a recording.

    Parameters
    ----------
    n_splits : int, default=5
        Number of folds; the recording needs at least as many repetitions.
    required_motions : sequence of str, optional
        Motions every training fold must keep; a pair motion (``zero_left``
        and so on) must be there for every pair. By default the motions the
        calibrators need (:data:`CALIBRATION_MOTIONS`); pass ``()`` to check
        nothing.
    exclude_from_train : sequence of str, default=WEDGE_MOTIONS
        Motions never trained on; the test-only motions
        (:data:`~glove_estimators.protocol.TEST_MOTIONS`) never are either.
    learned_wedge_deg : float, optional
        Our protocol: the wedge trajectories at this nominal angle are part
        of the calibration and stay in the training folds (every training
        fold must then hold all three for every pair), while wedges at other
        angles are only tested. By default none is learned (the paper's
        protocol).

    Examples
    --------
    >>> from glove_estimators import simulate_session
    >>> from glove_estimators.evaluation import RepetitionSplit
    >>> X, y = simulate_session(seed=0, n_repetitions=3)
    >>> cv = RepetitionSplit(n_splits=3)
    >>> train, test = next(cv.split(X, y))
    >>> sorted(set(y["repetition"].iloc[test])), sorted(set(y["repetition"].iloc[train]))
    ([0], [1, 2])
    >>> bool(y["motion"].iloc[train].str.startswith("wedge").any())
    False
    """

    def __init__(self, n_splits=5, required_motions=None, exclude_from_train=WEDGE_MOTIONS, learned_wedge_deg=None):
        self.n_splits = n_splits
        self.required_motions = required_motions
        self.exclude_from_train = exclude_from_train
        self.learned_wedge_deg = learned_wedge_deg

    def get_n_splits(self, X=None, y=None, groups=None):
        return self.n_splits

    def split(self, X, y, groups=None):
        """Yield ``(train, test)`` index arrays, checking each training fold first.

        Raises
        ------
        FoldError
            When the recording has fewer repetitions than folds, or a
            training fold would lack a required motion; it names the fold and
            the motion (and pair).
        """
        y = check_labels(y, None if X is None else len(X))
        repetitions = y["repetition"].to_numpy()
        unique = np.unique(repetitions)
        if len(unique) < self.n_splits:
            raise FoldError(f"RepetitionSplit(n_splits={self.n_splits}) needs at least {self.n_splits} repetitions; "
                            f"the recording has {len(unique)} ({list(unique)}); record more or use fewer splits")
        excluded = select(y, tuple(self.exclude_from_train) + TEST_MOTIONS)
        required = CALIBRATION_MOTIONS if self.required_motions is None else tuple(self.required_motions)
        if self.learned_wedge_deg is not None:
            learned = select(y, WEDGE_MOTIONS) & (motion_angles(y) == float(self.learned_wedge_deg))
            if not learned.any():
                raise FoldError(f"learned_wedge_deg={self.learned_wedge_deg!r}, but the recording holds no wedge "
                                f"trajectory at that angle; it has {_wedge_angles_text(y)}")
            excluded &= ~learned
            required = required + tuple(m for m in WEDGE_MOTIONS if m not in required)
        for k, test_reps in enumerate(np.array_split(unique, self.n_splits)):
            in_test = np.isin(repetitions, test_reps)
            train = np.flatnonzero(~in_test & ~excluded)
            self._check_fold(k, y.iloc[train], required, sorted(set(unique) - set(test_reps)))
            yield train, np.flatnonzero(in_test)

    @staticmethod
    def _check_fold(k, y_train, required, train_reps):
        for motion in required:
            pairs = PAIRS if motion in PAIR_MOTIONS else (None,)
            for pair in pairs:
                if not select(y_train, motion, pair=pair).any():
                    what = f"'{motion}'" + (f" of pair {pair!r}" if pair else "")
                    raise FoldError(f"fold {k}: the training repetitions {[int(r) for r in train_reps]} hold no "
                                    f"{what}, which the calibrators need; record it in more repetitions, or use "
                                    f"fewer splits")


def _wedge_angles_text(y) -> str:
    angles = np.unique(motion_angles(y)[select(y, WEDGE_MOTIONS)])
    angles = angles[np.isfinite(angles)]
    return "wedges at " + ", ".join(f"{a:g}" for a in angles) + " degrees" if len(angles) else "no labelled wedge"


#: The evaluation protocols of :func:`compare`.
PROTOCOLS = ("paper", "ours")


def without_measured_spread(y: pd.DataFrame) -> pd.DataFrame:
    """``y`` with the spread posture's abduction angles unknown (NaN): our protocol measures no spread.

    Examples
    --------
    >>> from glove_estimators import simulate_session
    >>> _, y = simulate_session(seed=0, n_repetitions=1)
    >>> bool(without_measured_spread(y).loc[y["motion"] == "spread", "ring_middle_abduction"].isna().all())
    True
    """
    out = require_labels(y, ("motion",), "without_measured_spread").copy()
    sensors = [s for s in PAIR_SENSORS.values() if s in out.columns]
    out.loc[select(y, "spread"), sensors] = np.nan
    return out


@dataclass(frozen=True)
class FoldFit:
    """One calibration fitted on one training fold of :func:`compare`, with the rows it was trained and tested on.

    Attributes
    ----------
    method : str
        The name the calibration had in ``pipelines``.
    fold : int
        The fold's number, in the order of ``cv.split``.
    train, test : ndarray of int
        Row positions in ``X`` of the training and the held-out samples.
    estimator : estimator
        The fitted calibration.
    """

    method: str
    fold: int
    train: np.ndarray
    test: np.ndarray
    estimator: object


def held_out_angles(fits, X) -> dict:
    """Every row of ``X`` calibrated by the fold that held it out: the cross-validated angles of each method.

    Parameters
    ----------
    fits : list of FoldFit
        The fits of ``compare(..., return_fits=True)``.
    X : pandas.DataFrame
        The recording they were fitted on.

    Returns
    -------
    dict of str to pandas.DataFrame
        Per method, the calibrated angles of the held-out rows in the order
        of ``X`` (every row, for :class:`RepetitionSplit`).

    Examples
    --------
    >>> from glove_estimators import comparison_pipelines, simulate_session
    >>> from glove_estimators.evaluation import RepetitionSplit, compare, held_out_angles
    >>> X, y = simulate_session(seed=0, n_repetitions=2)
    >>> pipelines = {"linear": comparison_pipelines()["linear"]}
    >>> table, fits = compare(pipelines, X, y, cv=RepetitionSplit(2), return_fits=True)
    >>> angles = held_out_angles(fits, X)["linear"]
    >>> angles.shape == X.shape, bool(angles.index.equals(X.index))
    (True, True)
    """
    by_method = {}
    for fit in fits:
        by_method.setdefault(fit.method, []).append(fit)
    out = {}
    for method, parts in by_method.items():
        rows = np.concatenate([fit.test for fit in parts])
        angles = pd.concat([calibrated_frame(fit.estimator, X.iloc[fit.test]) for fit in parts])
        out[method] = angles.iloc[np.argsort(rows, kind="stable")]
    return out


def _step_keys(estimator):
    """A Pipeline's steps as (name, hash of the unfitted step), to find one pipeline leading another; else None."""
    if not isinstance(estimator, Pipeline):
        return None
    return tuple((name, joblib.hash(clone(step) if hasattr(step, "get_params") else step))
                 for name, step in estimator.steps)


def _fitting_plan(pipelines: dict) -> list:
    """The fits one fold needs: a pipeline whose steps lead another's is not fitted again but read off the longer one.

    Returns ``[(pipeline to fit, [(method, number of its leading steps, or None for all of them), ...]), ...]``:
    ``comparison_pipelines(include_thumb=True)`` fits ``"thumb"`` once and reads ``"isosurface"`` (its first two
    steps) off it, the same fit of the same steps on the same rows.
    """
    keys = {name: _step_keys(pipeline) for name, pipeline in pipelines.items()}
    plan = {}
    for name, mine in keys.items():
        host = name
        for other, theirs in keys.items():
            if mine is not None and theirs is not None and len(theirs) > len(keys[host]) and theirs[:len(mine)] == mine:
                host = other
        plan.setdefault(host, []).append((name, None if host == name else len(mine)))
    return [(pipelines[host], members) for host, members in plan.items()]


def _fit_and_score(members, pipeline, X, y, train, test, fold, protocol="paper", gaps=False):
    """Fit one pipeline on one fold; for it and each leading part of it in ``members``, the signed abduction
    errors per (pair, motion, angle) of the test fold, its contact gaps there with ``gaps`` (else None) and the
    fitted part."""
    y_train = y.iloc[train] if protocol == "paper" else without_measured_spread(y.iloc[train])
    fitted = clone(pipeline).fit(X.iloc[train], y_train)
    y_test = with_categorical_labels(y.iloc[test])  # the same labels, selected many times below
    # The rows of each (pair, motion, angle) are the same for every member: found once.
    nominal = motion_angles(y_test)
    groups = [((pair, motion, angle), mask) for pair in PAIRS for motion in PAIR_MOTIONS
              for angle, mask in angle_masks(y_test, select(y_test, motion, pair=pair), nominal)]
    results = []
    for name, n_steps in members:
        part = fitted if n_steps is None else fitted[:n_steps]
        angles = calibrated_frame(part, X.iloc[test])
        errors = {key: signed_abduction_error(angles, y_test, key[0], mask) for key, mask in groups}
        gap_table = None
        if gaps:
            hand = fitted_hand(part, recording_handedness(y_test, X))
            gap_table = contact_gaps(angles, y_test, hand).assign(method=name, fold=fold)
        results.append((name, fold, errors, gap_table, part))
    return results


def compare(pipelines: dict, X: pd.DataFrame, y: pd.DataFrame, cv=None, n_jobs=None, protocol="paper",
            learned_wedge_deg=25.0, return_contact_gaps=False, return_fits=False, progress=None):
    """Cross-validate several calibrations on one recording and tabulate their abduction errors and contact gaps.

    Every pipeline is fitted on each training fold and scored on the held-out
    repetitions, the wedge trajectories being unlearned. The errors of all
    test folds are pooled per (method, pair, motion, angle), ``angle`` being
    the motion's nominal abduction, so that wedges at different angles stay apart.

    Parameters
    ----------
    pipelines : dict of str to estimator
        For example :func:`~glove_estimators.comparison_pipelines`.
    X, y : pandas.DataFrame
        A labelled recording.
    cv : cross-validator, optional
        By default ``RepetitionSplit(n_splits=min(5, repetitions))``.
    n_jobs : int, optional
        Fits run through joblib, so ``joblib.parallel_config(backend="dask")``
        spreads them over a Dask cluster.
    protocol : {"paper", "ours"}, default="paper"
        ``"paper"``: the wedges are never trained on and the gain comes from
        the measured spread (the paper's section 6). ``"ours"``: the wedges
        at ``learned_wedge_deg`` are part of the calibration, the spread
        angle is not measured (:func:`without_measured_spread`), and every
        other wedge angle is only tested. Every pipeline gets the same
        training data.
    learned_wedge_deg : float, default=25.0
        Our protocol's learned wedge angle (the default ``cv`` under ``"ours"``).
    return_contact_gaps : bool, default=False
        Also return the virtual contact gaps of the held-out ``contact`` and
        ``pinch`` frames (:func:`contact_gaps`), each pipeline in its own
        fitted hand (:func:`fitted_hand`); they need no ground truth.
    return_fits : bool, default=False
        Also return every fitted calibration (:class:`FoldFit`), for figures
        of the same fits as the table (:func:`held_out_angles`).
    progress : callable, optional
        Called in this process (in parallel too) each time a fit of one fold
        ends, with the number of (method, fold) results it gave: the calls add
        up to ``len(pipelines)`` times the number of folds.

    Returns
    -------
    errors : pandas.DataFrame
        Columns ``method``, ``pair``, ``motion``, ``angle``, ``rmse``,
        ``max_error``, ``std``, ``n`` (degrees), one row per method, pair,
        motion and angle, pooled over the folds.
    gaps : pandas.DataFrame
        Only with ``return_contact_gaps``: columns ``method``, ``fold``,
        ``finger``, ``motion``, ``mean_gap_mm``, ``median_gap_mm``,
        ``max_gap_mm``, ``n``, one row per method, test fold, finger and
        contact motion (NaN gaps and ``n = 0`` where the fold has no such
        frame). Pool rows with :func:`pooled_mean_gap`.
    fits : list of FoldFit
        Only with ``return_fits``: one per method and fold.

    Notes
    -----
    A pipeline whose steps (their names and parameters) are the leading
    steps of another pipeline's is not fitted on its own: it is read off the
    longer one, fitted once per fold. The thumb pipeline of
    :func:`~glove_estimators.comparison_pipelines` holds the isosurface
    pipeline's two steps, so comparing both fits the isosurface once per fold.

    Examples
    --------
    >>> from glove_estimators import comparison_pipelines, simulate_session
    >>> from glove_estimators.evaluation import RepetitionSplit, compare
    >>> X, y = simulate_session(seed=0, n_repetitions=2)
    >>> table, gaps = compare(comparison_pipelines(lut_resolution=32), X, y, cv=RepetitionSplit(2),
    ...                       return_contact_gaps=True)
    >>> sorted(table["method"].unique())
    ['isosurface', 'linear', 'regression']
    >>> table.groupby("method")["rmse"].mean().idxmin()
    'isosurface'

    The contact gaps of the same fits, per fold, finger and motion:

    >>> from glove_estimators.evaluation import pooled_mean_gap
    >>> gaps.columns.tolist()
    ['method', 'fold', 'finger', 'motion', 'mean_gap_mm', 'median_gap_mm', 'max_gap_mm', 'n']
    >>> per_finger = pooled_mean_gap(gaps, by=["method", "finger"])
    >>> bool(per_finger.loc["linear"].gt(5.0).all())  # the two-point thumb leaves every contact open
    True
    """
    y = check_labels(y, len(X))
    if protocol not in PROTOCOLS:
        raise ValueError(f"unknown protocol {protocol!r}; use 'paper' (wedges unlearned, the spread measured) or "
                         f"'ours' (the {learned_wedge_deg:g}-degree wedge learned, the spread not measured)")
    if cv is None:
        cv = RepetitionSplit(n_splits=min(5, y["repetition"].nunique()),
                             learned_wedge_deg=learned_wedge_deg if protocol == "ours" else None)
    folds = list(cv.split(X, y))
    tasks = Parallel(n_jobs=n_jobs, return_as="generator_unordered")(
        delayed(_fit_and_score)(members, pipeline, X, y, train, test, k, protocol, return_contact_gaps)
        for pipeline, members in _fitting_plan(pipelines) for k, (train, test) in enumerate(folds))
    results = []
    for task in tasks:
        results.extend(task)
        if progress is not None:
            progress(len(task))
    order = {name: k for k, name in enumerate(pipelines)}
    results.sort(key=lambda result: (order[result[0]], result[1]))  # the methods' order, then the folds'
    pooled = {}
    for name, _, errors, _, _ in results:
        for key, error in errors.items():
            pooled.setdefault((name, *key), []).append(error)
    rows = []
    for (name, pair, motion, angle), parts in pooled.items():
        rows.append({"method": name, "pair": pair, "motion": motion, "angle": angle,
                     **error_statistics(np.concatenate(parts))})
    table = pd.DataFrame(rows, columns=["method", "pair", "motion", "angle", "rmse", "max_error", "std", "n"])
    out = [table]
    if return_contact_gaps:
        gaps = pd.concat([result[3] for result in results], ignore_index=True)
        out.append(gaps[["method", "fold", *GAP_COLUMNS]])
    if return_fits:
        out.append([FoldFit(name, k, folds[k][0], folds[k][1], fitted) for name, k, _, _, fitted in results])
    return out[0] if len(out) == 1 else tuple(out)
