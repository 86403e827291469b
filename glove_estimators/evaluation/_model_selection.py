"""Cross-validation over repetitions, and the comparison of calibrations on a labelled recording."""

from __future__ import annotations

import numpy as np
import pandas as pd
from joblib import Parallel, delayed
from sklearn.base import clone
from sklearn.model_selection import BaseCrossValidator

from ..hand._layouts import PAIRS
from ..protocol._labels import PAIR_MOTIONS, WEDGE_MOTIONS, check_labels, select
from ..protocol._steps import needed_motions
from ._scoring import angle_masks, calibrated_frame, error_statistics, signed_abduction_error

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
        Motions never trained on.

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

    def __init__(self, n_splits=5, required_motions=None, exclude_from_train=WEDGE_MOTIONS):
        self.n_splits = n_splits
        self.required_motions = required_motions
        self.exclude_from_train = exclude_from_train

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
        excluded = select(y, self.exclude_from_train) if len(self.exclude_from_train) else np.zeros(len(y), bool)
        required = CALIBRATION_MOTIONS if self.required_motions is None else tuple(self.required_motions)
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


def _fit_and_score(name, pipeline, X, y, train, test, fold):
    """Fit one pipeline on one fold; return its signed abduction errors per (pair, motion, angle) of the test fold."""
    fitted = clone(pipeline).fit(X.iloc[train], y.iloc[train])
    y_test = y.iloc[test]
    angles = calibrated_frame(fitted, X.iloc[test])
    errors = {}
    for pair in PAIRS:
        for motion in PAIR_MOTIONS:
            for angle, mask in angle_masks(y_test, select(y_test, motion, pair=pair)):
                errors[(pair, motion, angle)] = signed_abduction_error(angles, y_test, pair, mask)
    return name, fold, errors


def compare(pipelines: dict, X: pd.DataFrame, y: pd.DataFrame, cv=None, n_jobs=None) -> pd.DataFrame:
    """Cross-validate several calibrations on one recording and tabulate their abduction errors.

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

    Returns
    -------
    pandas.DataFrame
        Columns ``method``, ``pair``, ``motion``, ``angle``, ``rmse``,
        ``max_error``, ``std``, ``n`` (degrees), one row per method, pair,
        motion and angle.

    Examples
    --------
    >>> from glove_estimators import comparison_pipelines, simulate_session
    >>> from glove_estimators.evaluation import RepetitionSplit, compare
    >>> X, y = simulate_session(seed=0, n_repetitions=2)
    >>> table = compare(comparison_pipelines(lut_resolution=32), X, y, cv=RepetitionSplit(2))
    >>> sorted(table["method"].unique())
    ['isosurface', 'linear', 'regression']
    >>> table.groupby("method")["rmse"].mean().idxmin()
    'isosurface'
    """
    y = check_labels(y, len(X))
    if cv is None:
        cv = RepetitionSplit(n_splits=min(5, y["repetition"].nunique()))
    folds = list(cv.split(X, y))
    results = Parallel(n_jobs=n_jobs)(
        delayed(_fit_and_score)(name, pipeline, X, y, train, test, k)
        for name, pipeline in pipelines.items() for k, (train, test) in enumerate(folds))
    pooled = {}
    for name, _, errors in results:
        for key, error in errors.items():
            pooled.setdefault((name, *key), []).append(error)
    rows = []
    for (name, pair, motion, angle), parts in pooled.items():
        rows.append({"method": name, "pair": pair, "motion": motion, "angle": angle,
                     **error_statistics(np.concatenate(parts))})
    return pd.DataFrame(rows, columns=["method", "pair", "motion", "angle", "rmse", "max_error", "std", "n"])
