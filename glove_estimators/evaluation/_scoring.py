"""Errors and scorers of the paper's section 6, in sklearn's ``(estimator, X, y) -> float`` convention."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .._pipeline import pipeline_steps
from ..hand._layouts import FINGERS, PAIR_SENSORS, PAIRS
from ..hand._model import DEFAULT_LIMITS, HandModel
from ..protocol._labels import (
    CONTACT_MOTIONS, TRUE_PREFIX, WEDGE_MOTIONS, ZERO_MOTIONS, check_labels, contact_rows, motion_angles,
    nominal_angles, require_labels, select,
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
    if truth in require_labels(y, (), "reference_angles").columns:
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
    _same_rows(angles, require_labels(y, ("motion", "pair"), "abduction_errors"), "abduction_errors")
    rows = []
    for pair in PAIRS:
        if PAIR_SENSORS[pair] not in angles.columns:
            continue
        for motion in motions:
            for angle, mask in angle_masks(y, select(y, motion, pair=pair)):
                rows.append({"pair": pair, "motion": motion, "angle": angle,
                             **error_statistics(signed_abduction_error(angles, y, pair, mask))})
    return pd.DataFrame(rows, columns=["pair", "motion", "angle", "rmse", "max_error", "std", "n"])


def angle_masks(y: pd.DataFrame, mask: np.ndarray, angles=None) -> list[tuple[float, np.ndarray]]:
    """``mask`` split by the rows' nominal motion angle (:func:`~glove_estimators.protocol.motion_angles`, or
    ``angles`` when the caller has them already).

    An unknown angle is one group, NaN; an empty ``mask`` gives no group.
    """
    require_labels(y, ("pair",), "angle_masks")
    if not mask.any():
        return []
    angles = motion_angles(y) if angles is None else angles
    unknown = mask & np.isnan(angles)
    out = [(float(a), mask & (angles == a)) for a in np.unique(angles[mask & ~unknown])]
    return out + ([(np.nan, unknown)] if unknown.any() else [])


def pooled_rmse(table: pd.DataFrame) -> float:
    """The RMSE of all the errors behind rows of ``rmse`` and ``n``, as if they were one sample."""
    return float(np.sqrt(np.sum(table["rmse"] ** 2 * table["n"]) / table["n"].sum()))


def signed_abduction_error(angles: pd.DataFrame, y: pd.DataFrame, pair: str, mask) -> np.ndarray:
    """Calibrated minus reference abduction of ``pair`` on the ``mask`` samples, unknown references dropped."""
    _same_rows(angles, require_labels(y, (), "signed_abduction_error"), "signed_abduction_error")
    sensor = PAIR_SENSORS[pair]
    if sensor not in angles.columns:
        raise ValueError(f"signed_abduction_error: the angles have no column {sensor!r}, the abduction of pair "
                         f"{pair!r}; pass the calibrated angles of every sensor")
    error = angles[sensor].to_numpy(dtype=float)[mask] - reference_angles(y, sensor)[mask]
    return error[np.isfinite(error)]


def error_statistics(error) -> dict:
    """RMSE, maximum absolute error, standard deviation and count of signed errors."""
    if not len(error):
        return {"rmse": np.nan, "max_error": np.nan, "std": np.nan, "n": 0}
    return {"rmse": float(np.sqrt(np.mean(error ** 2))), "max_error": float(np.max(np.abs(error))),
            "std": float(np.std(error)), "n": int(len(error))}


# -- the virtual contact gap: thumb tip to fingertip, no ground truth needed ----------------------------------

#: The columns of :func:`contact_gaps`; the gaps are in mm.
GAP_COLUMNS = ("finger", "motion", "mean_gap_mm", "median_gap_mm", "max_gap_mm", "n")


def recording_handedness(y: pd.DataFrame, X=None) -> str:
    """The hand a recording was made on: ``y.attrs["handedness"]``, else ``X.attrs``'s, else ``"right"``."""
    for frame in (y, X):
        handedness = getattr(frame, "attrs", {}).get("handedness")
        if handedness:
            return handedness
    return "right"


def fitted_hand(estimator, handedness=None) -> HandModel:
    """The hand a fitted calibration works in: its last step's ``hand_model(handedness)``, else the default hand.

    A calibrator that fits the hand (a per-user hand size, for example)
    offers a method ``hand_model(handedness=None) -> HandModel``. In a
    pipeline the last step offering one decides; a calibration without any
    works in ``HandModel(handedness=handedness)``.

    Parameters
    ----------
    estimator : estimator or Pipeline
        Fitted.
    handedness : {"right", "left"}, optional
        The recording's hand (see :func:`recording_handedness`), passed on to
        ``hand_model``; the default hand is a right one when it is None.

    Returns
    -------
    HandModel

    Examples
    --------
    >>> from sklearn.preprocessing import FunctionTransformer
    >>> from glove_estimators.evaluation import fitted_hand
    >>> fitted_hand(FunctionTransformer(), "left").handedness
    'left'
    """
    for step in reversed(pipeline_steps(estimator)):
        method = getattr(step, "hand_model", None)
        if callable(method):
            hand = method(handedness=handedness)
            if not isinstance(hand, HandModel):
                raise TypeError(f"{type(step).__name__}.hand_model() returned {type(hand).__name__}; it must "
                                f"return the glove_estimators.HandModel the calibration fitted")
            return hand
    return HandModel(handedness=handedness or "right")


def contact_gaps(angles: pd.DataFrame, y: pd.DataFrame, hand=None, motions=CONTACT_MOTIONS) -> pd.DataFrame:
    """The virtual contact gap per finger and motion: how far the virtual thumb tip stays from the fingertip.

    On every frame whose motion is a contact motion (the thumb tip held on
    the tip of the labelled ``finger``), the distance between the two tips
    in the virtual hand, by forward kinematics of the calibrated angles. A
    calibration with visual fidelity closes it. No ground truth is needed,
    so a real recording can be scored.

    Parameters
    ----------
    angles : pandas.DataFrame
        Calibrated angles in degrees, with the rows of ``y``.
    y : pandas.DataFrame
        Labels of the same samples.
    hand : HandModel, optional
        The hand the angles drive; by default ``HandModel`` with the
        recording's handedness (:func:`recording_handedness` of ``y`` and
        ``angles``, which a calibrator's pandas output gives the recording's
        ``attrs``). For a fitted calibration pass :func:`fitted_hand`.
    motions : sequence of str, default=CONTACT_MOTIONS
        Some of :data:`~glove_estimators.protocol.CONTACT_MOTIONS`.

    Returns
    -------
    pandas.DataFrame
        One row per finger (index to pinky) and motion, with the mean,
        median and maximum gap in mm over its frames and their number
        ``n``; a finger without frames of a motion has ``n = 0`` and NaN gaps.

    Examples
    --------
    >>> import pandas as pd
    >>> from glove_estimators.evaluation import contact_gaps
    >>> y = pd.DataFrame({"motion": ["contact"], "pair": [""], "finger": ["index"], "repetition": [0]})
    >>> flat = pd.DataFrame({"thumb_mpj": [0.0], "index_mpj": [0.0]})
    >>> table = contact_gaps(flat, y)
    >>> table.loc[0, "finger"], table.loc[0, "motion"], round(float(table.loc[0, "mean_gap_mm"]), 1)
    ('index', 'contact', 81.7)
    >>> int(table["n"].sum()), bool(table.loc[1:, "mean_gap_mm"].isna().all())
    (1, True)
    """
    motions = _contact_motions(motions)
    fingers, frame_motions, gaps = _frame_gaps(angles, y, hand, motions)
    rows = [{"finger": finger, "motion": motion,
             **gap_statistics(gaps[(fingers == finger) & (frame_motions == motion)])}
            for finger in FINGERS for motion in motions]
    return pd.DataFrame(rows, columns=list(GAP_COLUMNS))


def gap_statistics(gaps) -> dict:
    """Mean, median and maximum of gaps in mm, and their count (NaN and 0 without gaps)."""
    gaps = np.asarray(gaps, dtype=float)
    if not len(gaps):
        return {"mean_gap_mm": np.nan, "median_gap_mm": np.nan, "max_gap_mm": np.nan, "n": 0}
    return {"mean_gap_mm": float(np.mean(gaps)), "median_gap_mm": float(np.median(gaps)),
            "max_gap_mm": float(np.max(gaps)), "n": int(len(gaps))}


def pooled_mean_gap(table: pd.DataFrame, by=None):
    """The mean gap of all the frames behind rows of ``mean_gap_mm`` and ``n`` (NaN when they hold none).

    With ``by`` (a column name or a list of them, such as ``["finger", "method"]``), the same per group of
    rows, as a Series indexed by the groups in their order of first appearance.

    Examples
    --------
    >>> import pandas as pd
    >>> from glove_estimators.evaluation import pooled_mean_gap
    >>> table = pd.DataFrame({"finger": ["index", "index", "ring"], "mean_gap_mm": [2.0, 5.0, float("nan")],
    ...                       "n": [3, 1, 0]})
    >>> pooled_mean_gap(table)
    2.75
    >>> pooled_mean_gap(table, by="finger").to_dict()
    {'index': 2.75, 'ring': nan}
    """
    if by is not None:
        return table.groupby(by, sort=False)[["mean_gap_mm", "n"]].apply(pooled_mean_gap)
    n = table["n"].to_numpy(dtype=float)
    if not n.sum():
        return np.nan
    held = n > 0
    return float(np.sum(table["mean_gap_mm"].to_numpy(dtype=float)[held] * n[held]) / n.sum())


def _contact_motions(motions) -> tuple[str, ...]:
    motions = (motions,) if isinstance(motions, str) else tuple(motions)
    unknown = [m for m in motions if m not in CONTACT_MOTIONS]
    if unknown or not motions:
        raise ValueError(f"contact gaps are measured on the motions where the thumb touches a fingertip, "
                         f"{', '.join(repr(m) for m in CONTACT_MOTIONS)}; got {motions!r}")
    return motions


def _same_rows(angles, y, who):
    """Refuse angles that are no DataFrame of the rows of ``y``."""
    if not isinstance(angles, pd.DataFrame):
        raise TypeError(f"{who}: the angles must be a DataFrame of calibrated angles with sensor-named columns, got "
                        f"{type(angles).__name__}; use calibrated_frame(estimator, X)")
    if len(angles) != len(y):
        raise ValueError(f"{who}: the angles have {len(angles)} rows but y has {len(y)}; pass the calibrated angles "
                         f"of the labelled samples")


def _frame_gaps(angles, y, hand, motions, who="contact_gaps"):
    """Finger, motion and thumb-tip-to-fingertip distance (mm) of each labelled contact frame of ``motions``."""
    _same_rows(angles, require_labels(y, ("motion", "finger"), who), who)
    if not any(c in angles.columns for c in _THUMB_ANGLES):
        raise ValueError(f"contact gaps need the thumb's calibrated angles ({', '.join(_THUMB_ANGLES)}); the angles "
                         f"have none of them: calibrate a glove with thumb sensors")
    rows, fingers = contact_rows(y, motions, who)
    hand = hand or HandModel(handedness=recording_handedness(y, angles))
    fingers = fingers.astype(str)
    if not len(rows):
        return fingers, fingers, np.empty(0)
    pose = hand.forward_kinematics(angles.iloc[rows])
    column = np.array([FINGERS.index(f) for f in fingers])
    gaps = pose.thumb_tip_distances()[np.arange(len(column)), column]
    return fingers, y["motion"].to_numpy(dtype=object)[rows].astype(str), gaps


#: The thumb's joint angles, as the hand model names them.
_THUMB_ANGLES = tuple(a for a in DEFAULT_LIMITS if a.startswith("thumb_"))


class CalibrationScorer:
    """A scorer for ``cross_val_score``, ``cross_validate`` and ``GridSearchCV``: greater is better.

    Parameters
    ----------
    metric : {"abduction_rmse", "joint_angle_rmse", "fingertip_error_mm", "contact_error_mm", "contact_gap_mm"}
        ``"contact_gap_mm"`` is the virtual contact gap (:func:`contact_gaps`),
        which needs no ground truth; the two other ``_mm`` metrics compare the
        virtual hand with the true one.
    motions : sequence of str, optional
        The motions scored: for ``"abduction_rmse"`` the trajectories (by
        default the zero trajectories), for ``"contact_gap_mm"`` some of the
        contact motions (by default all of them).
    pair : str, optional
        For ``"abduction_rmse"``: score one finger pair only.
    hand : HandModel, optional
        For the visual-fidelity metrics. ``"contact_gap_mm"`` otherwise takes
        the calibration's fitted hand (:func:`fitted_hand`), the other two
        the default hand.
    finger : {"index", "middle", "ring", "pinky"}, optional
        For ``"contact_gap_mm"``: score one finger only; the score is NaN
        when the scored samples hold no contact of that finger (sklearn's
        ``cross_validate`` keeps NaN scores). Without it, the score is the
        mean over the fingers that have contact frames.

    Notes
    -----
    The score is minus the error, so that a better calibration scores
    higher, as sklearn expects. ``y`` must be the label frame; errors are
    taken against the ground truth when ``y`` has ``true_*`` columns. A
    score that finds nothing to score raises, except a one-finger contact
    gap, which is NaN.

    Examples
    --------
    >>> from glove_estimators.evaluation import get_scorer
    >>> get_scorer("neg_pinch_gap_mm_ring")
    CalibrationScorer('contact_gap_mm', motions=('pinch',), finger='ring')
    """

    def __init__(self, metric, motions=None, pair=None, hand=None, finger=None):
        if metric not in _METRICS:
            raise ValueError(f"unknown metric {metric!r}; choose one of {', '.join(_METRICS)}")
        if finger is not None and (metric != "contact_gap_mm" or finger not in FINGERS):
            raise ValueError(f"finger={finger!r} needs metric='contact_gap_mm' and one of {', '.join(FINGERS)}")
        if motions is None:
            motions = CONTACT_MOTIONS if metric == "contact_gap_mm" else ZERO_MOTIONS
        elif metric == "contact_gap_mm":
            motions = _contact_motions(motions)
        self.metric, self.motions, self.pair, self.hand, self.finger = metric, tuple(motions), pair, hand, finger

    def __call__(self, estimator, X, y) -> float:
        y = check_labels(y, len(X))
        angles = calibrated_frame(estimator, X)
        if self.metric == "contact_gap_mm":
            hand = self.hand or fitted_hand(estimator, recording_handedness(y, X))
            error = self._contact_gap(angles, y, hand)
            if self.finger is not None:
                return -float(error)
        else:
            error = _METRICS[self.metric](self, angles, y)
        if not np.isfinite(error):
            raise ValueError(f"the scored samples hold nothing for {self!r}: the recording has none of those "
                             f"motions, or a cross-validation fold lost them (split by repetition, "
                             f"cv=RepetitionSplit(...); sklearn's cv=k cuts through the motions)")
        return -float(error)

    def __repr__(self):
        extra = f", motions={self.motions}" if self.metric in ("abduction_rmse", "contact_gap_mm") else ""
        extra += f", pair={self.pair!r}" if self.pair else ""
        extra += f", finger={self.finger!r}" if self.finger else ""
        return f"CalibrationScorer({self.metric!r}{extra})"

    def _contact_gap(self, angles, y, hand):
        """Mean gap over the finger's contact frames, or the mean of the per-finger means (NaN without frames)."""
        fingers, _, gaps = _frame_gaps(angles, y, hand, self.motions)
        per_finger = [gaps[fingers == f].mean() for f in ([self.finger] if self.finger else FINGERS)
                      if (fingers == f).any()]
        return float(np.mean(per_finger)) if per_finger else np.nan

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
        hand = self.hand or HandModel(handedness=recording_handedness(y, angles))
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
    "contact_gap_mm": CalibrationScorer._contact_gap,
}


def _named_scorers():
    scorers = {
        "neg_zero_abduction_rmse": CalibrationScorer("abduction_rmse", ZERO_MOTIONS),
        "neg_wedge_abduction_rmse": CalibrationScorer("abduction_rmse", WEDGE_MOTIONS),
        "neg_joint_angle_rmse": CalibrationScorer("joint_angle_rmse"),
        "neg_fingertip_error_mm": CalibrationScorer("fingertip_error_mm"),
        "neg_contact_error_mm": CalibrationScorer("contact_error_mm"),
    }
    for name, motions in (("contact_gap_mm", CONTACT_MOTIONS), ("pinch_gap_mm", ("pinch",))):
        scorers[f"neg_{name}"] = CalibrationScorer("contact_gap_mm", motions)
        for finger in FINGERS:
            scorers[f"neg_{name}_{finger}"] = CalibrationScorer("contact_gap_mm", motions, finger=finger)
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
