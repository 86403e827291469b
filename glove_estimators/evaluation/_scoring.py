"""Errors and scorers of the paper's section 6, in sklearn's ``(estimator, X, y) -> float`` convention."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..hand._layouts import PAIR_SENSORS, PAIRS
from ..hand._model import HandModel
from ..protocol._labels import (
    TRUE_PREFIX, WEDGE_MOTIONS, ZERO_MOTIONS, check_labels, motion_angles, nominal_angles, select,
)


def calibrated_frame(estimator, X) -> pd.DataFrame:
    """``estimator.transform(X)`` as a DataFrame with X's columns and index, whatever its output setting."""
    out = estimator.transform(X)
    if isinstance(out, pd.DataFrame):
        return out
    return pd.DataFrame(np.asarray(out), columns=X.columns, index=X.index)


def reference_angles(y: pd.DataFrame, sensor: str) -> np.ndarray:
    """What a calibrated angle is judged against: the ground truth when the recording has it, else the nominal angle.

    The simulator writes ``true_<sensor>``; a real recording has only the
    nominal angles of the protocol, NaN where unknown.
    """
    truth = TRUE_PREFIX + sensor
    if truth in y.columns:
        reference = y[truth].to_numpy(dtype=float).copy()
        reference[~np.isfinite(nominal_angles(y, sensor)) & ~np.isfinite(reference)] = np.nan
        return reference
    return nominal_angles(y, sensor)


def abduction_errors(angles: pd.DataFrame, y: pd.DataFrame, motions=ZERO_MOTIONS + WEDGE_MOTIONS) -> pd.DataFrame:
    """Abduction error statistics per pair, motion and nominal angle (the paper's Fig. 7 and Fig. 9 experiments).

    Parameters
    ----------
    angles : pandas.DataFrame
        Calibrated angles in degrees.
    y : pandas.DataFrame
        Labels of the same samples.
    motions : sequence of str
        The pair motions to score (by default the zero and wedge trajectories).

    Returns
    -------
    pandas.DataFrame
        One row per (pair, motion, angle) present, ``angle`` being the
        motion's nominal abduction (so that wedges of 12.5 and 25 degrees
        stay apart), with ``rmse``, ``max_error``, ``std`` (of the signed
        error) and ``n``, in degrees.
    """
    rows = []
    for pair in PAIRS:
        if PAIR_SENSORS[pair] not in angles.columns:
            continue
        for motion in motions:
            for angle, mask in angle_masks(y, select(y, motion, pair=pair)):
                rows.append({"pair": pair, "motion": motion, "angle": angle,
                             **error_statistics(signed_abduction_error(angles, y, pair, mask))})
    return pd.DataFrame(rows, columns=["pair", "motion", "angle", "rmse", "max_error", "std", "n"])


def angle_masks(y: pd.DataFrame, mask: np.ndarray) -> list[tuple[float, np.ndarray]]:
    """``mask`` split by the rows' nominal motion angle (:func:`~glove_estimators.protocol.motion_angles`).

    An unknown angle is one group, NaN; an empty ``mask`` gives no group.
    """
    if not mask.any():
        return []
    angles = motion_angles(y)
    unknown = mask & np.isnan(angles)
    out = [(float(a), mask & (angles == a)) for a in np.unique(angles[mask & ~unknown])]
    return out + ([(np.nan, unknown)] if unknown.any() else [])


def pooled_rmse(table: pd.DataFrame) -> float:
    """The RMSE of all the errors behind rows of ``rmse`` and ``n``, as if they were one sample."""
    return float(np.sqrt(np.sum(table["rmse"] ** 2 * table["n"]) / table["n"].sum()))


def signed_abduction_error(angles: pd.DataFrame, y: pd.DataFrame, pair: str, mask) -> np.ndarray:
    """Calibrated minus reference abduction of ``pair`` on the ``mask`` samples, unknown references dropped."""
    sensor = PAIR_SENSORS[pair]
    error = angles[sensor].to_numpy(dtype=float)[mask] - reference_angles(y, sensor)[mask]
    return error[np.isfinite(error)]


def error_statistics(error) -> dict:
    """RMSE, maximum absolute error, standard deviation and count of signed errors."""
    if not len(error):
        return {"rmse": np.nan, "max_error": np.nan, "std": np.nan, "n": 0}
    return {"rmse": float(np.sqrt(np.mean(error ** 2))), "max_error": float(np.max(np.abs(error))),
            "std": float(np.std(error)), "n": int(len(error))}


class CalibrationScorer:
    """A scorer for ``cross_val_score``, ``cross_validate`` and ``GridSearchCV``: greater is better.

    Parameters
    ----------
    metric : {"abduction_rmse", "joint_angle_rmse", "fingertip_error_mm", "contact_error_mm"}
    motions : sequence of str, optional
        For ``"abduction_rmse"``: the trajectories scored.
    pair : str, optional
        For ``"abduction_rmse"``: score one finger pair only.
    hand : HandModel, optional
        For the visual-fidelity metrics.

    Notes
    -----
    The score is minus the error, so that a better calibration scores
    higher, as sklearn expects. ``y`` must be the label frame; errors are
    taken against the ground truth when ``y`` has ``true_*`` columns.
    """

    def __init__(self, metric, motions=ZERO_MOTIONS, pair=None, hand=None):
        if metric not in _METRICS:
            raise ValueError(f"unknown metric {metric!r}; choose one of {', '.join(_METRICS)}")
        self.metric, self.motions, self.pair, self.hand = metric, tuple(motions), pair, hand

    def __call__(self, estimator, X, y) -> float:
        y = check_labels(y, len(X))
        angles = calibrated_frame(estimator, X)
        error = _METRICS[self.metric](self, angles, y)
        if not np.isfinite(error):
            raise ValueError(f"the scored samples hold nothing for {self!r}; does the test fold have those motions?")
        return -float(error)

    def __repr__(self):
        extra = f", motions={self.motions}" if self.metric == "abduction_rmse" else ""
        extra += f", pair={self.pair!r}" if self.pair else ""
        return f"CalibrationScorer({self.metric!r}{extra})"

    def _abduction_rmse(self, angles, y):
        table = abduction_errors(angles, y, self.motions)
        if self.pair is not None:
            table = table[table["pair"] == self.pair]
        return pooled_rmse(table) if not table.empty else np.nan

    def _joint_angle_rmse(self, angles, y):
        squared, count = 0.0, 0
        for sensor in angles.columns:
            labelled = np.isfinite(nominal_angles(y, sensor))
            error = angles[sensor].to_numpy(dtype=float)[labelled] - reference_angles(y, sensor)[labelled]
            error = error[np.isfinite(error)]
            squared, count = squared + float(np.sum(error ** 2)), count + len(error)
        return np.sqrt(squared / count) if count else np.nan

    def _true_and_calibrated_poses(self, angles, y, mask):
        truth = {s: y[TRUE_PREFIX + s].to_numpy(dtype=float)[mask] for s in angles.columns
                 if TRUE_PREFIX + s in y.columns}
        if not truth:
            raise ValueError("visual-fidelity scores need ground-truth joint angles (true_* columns, as the "
                             "simulator writes); a real recording has none")
        hand = self.hand or HandModel(handedness=y.attrs.get("handedness", "right"))
        calibrated = {s: angles[s].to_numpy(dtype=float)[mask] for s in truth}
        return hand.forward_kinematics(truth), hand.forward_kinematics(calibrated)

    def _fingertip_error(self, angles, y):
        true_pose, pose = self._true_and_calibrated_poses(angles, y, np.ones(len(y), dtype=bool))
        return float(np.mean(np.linalg.norm(pose.fingertips - true_pose.fingertips, axis=-1)))

    def _contact_error(self, angles, y):
        mask = select(y, "contact")
        if not mask.any():
            return np.nan
        true_pose, pose = self._true_and_calibrated_poses(angles, y, mask)
        fingers = y["finger"].to_numpy()[mask]
        column = np.array([("index", "middle", "ring", "pinky").index(f) for f in fingers])
        rows = np.arange(len(column))
        true_gap = true_pose.thumb_tip_distances()[rows, column]
        gap = pose.thumb_tip_distances()[rows, column]
        return float(np.mean(np.abs(gap - true_gap)))


_METRICS = {
    "abduction_rmse": CalibrationScorer._abduction_rmse,
    "joint_angle_rmse": CalibrationScorer._joint_angle_rmse,
    "fingertip_error_mm": CalibrationScorer._fingertip_error,
    "contact_error_mm": CalibrationScorer._contact_error,
}


def _named_scorers():
    scorers = {
        "neg_zero_abduction_rmse": CalibrationScorer("abduction_rmse", ZERO_MOTIONS),
        "neg_wedge_abduction_rmse": CalibrationScorer("abduction_rmse", WEDGE_MOTIONS),
        "neg_joint_angle_rmse": CalibrationScorer("joint_angle_rmse"),
        "neg_fingertip_error_mm": CalibrationScorer("fingertip_error_mm"),
        "neg_contact_error_mm": CalibrationScorer("contact_error_mm"),
    }
    for pair in PAIRS:
        scorers[f"neg_zero_abduction_rmse_{pair}"] = CalibrationScorer("abduction_rmse", ZERO_MOTIONS, pair)
        scorers[f"neg_wedge_abduction_rmse_{pair}"] = CalibrationScorer("abduction_rmse", WEDGE_MOTIONS, pair)
    return scorers


#: Our scorers by their ``neg_*`` name (see :func:`get_scorer`).
SCORERS = _named_scorers()


def get_scorer(name: str) -> CalibrationScorer:
    """Look up one of our scorers by its ``neg_*`` name.

    sklearn checks string scorer names against its own fixed set, so pass the
    object this returns (``scoring=get_scorer(...)``) instead of the string.

    Examples
    --------
    >>> from glove_estimators.evaluation import get_scorer
    >>> get_scorer("neg_wedge_abduction_rmse")
    CalibrationScorer('abduction_rmse', motions=('wedge_left', 'wedge_both', 'wedge_right'))
    """
    try:
        return SCORERS[name]
    except KeyError:
        raise ValueError(f"unknown scorer {name!r}; choose one of {', '.join(SCORERS)}") from None


def get_scorer_names() -> list[str]:
    """The names :func:`get_scorer` knows."""
    return sorted(SCORERS)


def make_scorers(*names) -> dict[str, CalibrationScorer]:
    """A dict of scorers for multi-metric ``cross_validate`` or ``GridSearchCV(refit=...)``.

    Without names: zero and wedge abduction RMSE and joint-angle RMSE.
    """
    names = names or ("neg_zero_abduction_rmse", "neg_wedge_abduction_rmse", "neg_joint_angle_rmse")
    return {name: get_scorer(name) for name in names}
