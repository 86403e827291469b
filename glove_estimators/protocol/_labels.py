"""The label contract for calibration recordings (the docs page "Recordings and labels").

``y`` is a DataFrame aligned with ``X``: ``motion``, ``pair``, ``finger``,
``repetition`` and one column of nominal joint angles (degrees) per sensor.
The simulator adds ``true_<sensor>`` columns that calibrators never read.
"""

from __future__ import annotations

from numbers import Real
from types import MappingProxyType

import numpy as np
import pandas as pd

from ..hand._layouts import FINGERS, PAIR_SENSORS, PAIRS
from ..hand._model import DEFAULT_LIMITS, JointLimit

#: Every motion name a recording may carry.
MOTIONS = (
    "flat", "fist", "spread",
    "thumb_out", "thumb_across", "wrist_down", "wrist_sideways",
    "zero_left", "zero_both", "zero_right",
    "wedge_left", "wedge_both", "wedge_right",
    "abduct_sweep", "hold_still", "contact", "pinch", "free",
    "zero_deep",
)
ZERO_MOTIONS = ("zero_left", "zero_both", "zero_right")
WEDGE_MOTIONS = ("wedge_left", "wedge_both", "wedge_right")
#: Test-only motions: held out of every fit (``zero_deep`` flexes past the training range at zero abduction).
TEST_MOTIONS = ("zero_deep",)
#: Motions that need a ``pair`` label.
PAIR_MOTIONS = ZERO_MOTIONS + WEDGE_MOTIONS + TEST_MOTIONS
FINGER_MOTIONS = ("hold_still", "contact", "pinch")
#: Motions in which the thumb tip touches the tip of the labelled ``finger``: the frames a thumb calibration
#: closes and a contact gap is scored on.
CONTACT_MOTIONS = ("contact", "pinch")
LABEL_COLUMNS = ("motion", "pair", "finger", "repetition")
#: What identifies one recorded motion: its label columns and the nominal angle of a pair motion.
MOTION_KEY = LABEL_COLUMNS + ("angle",)
TRUE_PREFIX = "true_"

#: How far past its static constraint (:data:`~glove_estimators.hand.DEFAULT_LIMITS`) a nominal angle may lie, in
#: widths of that constraint, at either end: our margin. The constraints are typical adult ranges; a user's
#: measured fist or reach may pass them, while a label further out is a typo, another unit or another convention.
NOMINAL_ANGLE_MARGIN = 0.5
#: The angle between two adjacent fingers a label may give (a zero trajectory's 0, a wedge's angle, a measured
#: spread), in degrees: our bound, one and a half times the widest default spread (30 degrees). Never negative,
#: as the fingers would cross; one range for the three pairs, since one wedge serves them all.
FINGER_SPREAD_LABELS = (0.0, 45.0)


def _label_range(joint: str, limit: JointLimit) -> JointLimit:
    if joint in PAIR_SENSORS.values():
        return JointLimit(*FINGER_SPREAD_LABELS, "an angle between two adjacent fingers, never negative; our bound: "
                                                 "1.5 times the widest default spread")
    margin = NOMINAL_ANGLE_MARGIN * (limit.high - limit.low)
    return JointLimit(limit.low - margin, limit.high + margin,
                      f"the static constraint {limit.low:g}..{limit.high:g} widened by half its width at each end "
                      f"(our margin)")


#: The plausible range of each joint's nominal-angle labels, in degrees, with where it comes from. It bounds the
#: labels, not the hand: the default 25-degree wedge lies past the 20-degree static spread of the middle and ring
#: fingers. :func:`check_labels`, the calibrators, the simulator and ``glove-calibrate record`` refuse a label
#: outside it.
NOMINAL_ANGLE_RANGES = MappingProxyType({joint: _label_range(joint, limit) for joint, limit in DEFAULT_LIMITS.items()})


class LabelError(ValueError):
    """``y`` does not follow the label contract.

    ``column`` and ``row`` (a position, counted from 0) say where, when the
    problem is one value; else they are None. ``problem``, when given, is the
    message without the place, for a reader that names the place its own way
    (a file's line and column).
    """

    def __init__(self, message: str, column: str | None = None, row: int | None = None, problem: str | None = None):
        super().__init__(message)
        self.column, self.row, self.problem = column, row, problem

    def __reduce__(self):  # joblib sends a worker's error back by pickling it
        return type(self), (str(self), self.column, self.row, self.problem)


def check_angle(joint: str, value, where: str, what: str = "nominal angle", positive: bool = False) -> float:
    """``value`` as a float, or a :class:`LabelError` if it is no plausible label of ``joint``.

    Parameters
    ----------
    joint : str
        A joint of :data:`NOMINAL_ANGLE_RANGES`.
    value : float
    where : str
        What the message names as the value's place (``"wedge_angles[1]"``); nothing when empty.
    what : str, default="nominal angle"
        What the value is, in the message.
    positive : bool, default=False
        Also refuse 0 (a wedge's angle, a measured spread).

    Examples
    --------
    >>> check_angle("ring_middle_abduction", 25, "wedge_deg", "wedge angle", positive=True)
    25.0
    >>> check_angle("ring_middle_abduction", 360, "wedge_deg", "wedge angle", positive=True)
    Traceback (most recent call last):
    ...
    glove_estimators.protocol._labels.LabelError: wedge_deg: 360 is no plausible wedge angle: ...
    """
    bounds = NOMINAL_ANGLE_RANGES[joint]
    number = float(value) if isinstance(value, Real) and not isinstance(value, (bool, np.bool_)) else np.nan
    if not (bounds.low <= number <= bounds.high) or (positive and number <= 0):
        allowed = (f"it must be above {bounds.low:g} and at most {bounds.high:g} degrees" if positive else
                   f"{joint} labels lie in {bounds.low:g}..{bounds.high:g} degrees")
        shown = f"{number:g}" if isinstance(value, Real) and not np.isnan(number) else repr(value)
        raise LabelError(f"{f'{where}: ' if where else ''}{shown} is no plausible {what}: {allowed} ({bounds.source})")
    return number


def check_labels(y, n_samples: int | None = None) -> pd.DataFrame:
    """Check that ``y`` follows the label contract and return it.

    Parameters
    ----------
    y : pandas.DataFrame
        Labels, as described on :doc:`/recordings`.
    n_samples : int, optional
        The number of rows of ``X``; ``y`` must have as many.

    Returns
    -------
    pandas.DataFrame
        ``y`` itself (not copied).

    Raises
    ------
    LabelError
        Naming the column, the offending value and its first row.

    Examples
    --------
    >>> import pandas as pd
    >>> y = pd.DataFrame({"motion": ["flat", "fist"], "pair": ["", ""],
    ...                   "finger": ["", ""], "repetition": [0, 0]})
    >>> check_labels(y, 2) is y
    True
    >>> check_labels(y.assign(motion=["flat", "wave"]))
    Traceback (most recent call last):
    ...
    glove_estimators.protocol._labels.LabelError: y: unknown motion 'wave' at row 1; ...
    """
    require_labels(y)
    if n_samples is not None and len(y) != n_samples:
        raise LabelError(f"y has {len(y)} rows but X has {n_samples}; pass the labels of the same samples")
    _check_values(y, "motion", MOTIONS)
    _check_values(y, "pair", PAIRS + ("",))
    _check_values(y, "finger", FINGERS + ("",))
    rep = y["repetition"]
    if not pd.api.types.is_integer_dtype(rep) or (len(rep) and rep.min() < 0):
        bad = rep[~rep.apply(lambda v: isinstance(v, (int, np.integer)) and v >= 0)]
        first = bad.index[0] if len(bad) else rep.index[0]
        raise LabelError(f"y: column 'repetition' must hold integers >= 0; row {first} has {rep.loc[first]!r}")
    for joint in NOMINAL_ANGLE_RANGES:
        if joint in y.columns:
            _angle_values(y, joint)
    return y


def label_text(column: pd.Series) -> pd.Series:
    """A label column as strings, a missing value as ``""`` (also in a categorical column without that category)."""
    if isinstance(column.dtype, pd.StringDtype):
        # Already text (what the recorders, readers and simulator write): only the missing values to fill. The
        # general path below rebuilds every string, 100x slower, and select() runs it thousands of times per fit.
        return column.fillna("").astype(str)
    if isinstance(column.dtype, pd.CategoricalDtype):  # each category's text once, then taken by code
        text = np.append(label_text(pd.Series(column.cat.categories)).to_numpy(dtype=object), "")
        return pd.Series(text[column.cat.codes.to_numpy()], index=column.index, dtype=str, name=column.name)
    return column.astype(object).fillna("").astype(str)


def require_labels(y, columns=LABEL_COLUMNS, who: str | None = None) -> pd.DataFrame:
    """``y`` itself, when it is a DataFrame holding the label ``columns`` that ``who`` reads; else a LabelError.

    The quick check of a helper that reads a few label columns; :func:`check_labels` checks their values too.

    Examples
    --------
    >>> import pandas as pd
    >>> require_labels(pd.DataFrame({"motion": ["contact"]}), ("motion", "finger"), "contact_gaps")
    Traceback (most recent call last):
    ...
    glove_estimators.protocol._labels.LabelError: contact_gaps: y is missing the label column(s) finger; it has motion
    """
    prefix = f"{who}: " if who else ""
    if not isinstance(y, pd.DataFrame):
        raise LabelError(
            f"{prefix}y must be a pandas DataFrame of calibration labels with a 'motion' column, got "
            f"{type(y).__name__}; record the protocol with glove_estimators.simulate_session or "
            f"read one with read_recording")
    missing = [c for c in columns if c not in y.columns]
    if missing:
        raise LabelError(f"{prefix}y is missing the label column(s) {', '.join(missing)}; "
                         f"it has {', '.join(map(str, y.columns)) or 'no columns'}")
    return y


def _check_values(y, column, allowed):
    values = label_text(y[column])
    bad = ~values.isin(allowed)
    if bad.any():
        row = int(np.flatnonzero(bad.to_numpy())[0])
        raise LabelError(f"y: unknown {column} {values.iloc[row]!r} at row {row}; "
                         f"expected one of {', '.join(repr(a) for a in allowed)}", column, row)


def _angle_values(y: pd.DataFrame, column: str) -> np.ndarray:
    """A nominal-angle column as floats, NaN where unknown; text, and angles outside the joint's range, refused."""
    values = y[column]
    if pd.api.types.is_numeric_dtype(values.dtype) and not pd.api.types.is_bool_dtype(values.dtype):
        angles = values.to_numpy(dtype=np.float64, na_value=np.nan)
    else:
        cells = values.to_numpy(dtype=object)
        number = np.fromiter((isinstance(v, Real) and not isinstance(v, (bool, np.bool_)) for v in cells),
                             dtype=bool, count=len(cells))
        text = ~number & ~pd.isna(cells).astype(bool)
        if text.any():
            row = int(np.flatnonzero(text)[0])
            advice = ("a nominal angle is a number of degrees, NaN where unknown: convert the column with "
                      "pd.to_numeric, or drop it if it is no angle")
            raise LabelError(f"y: nominal-angle column {column!r} holds {cells[row]!r} at row {row}"
                             f"{_motion_at(y, row)}; {advice}", column, row,
                             f"{cells[row]!r}{_motion_at(y, row)} is text; {advice}")
        angles = np.where(number, cells, np.nan).astype(np.float64)
    bounds = NOMINAL_ANGLE_RANGES.get(column)
    if bounds is not None:
        outside = ~np.isnan(angles) & ~((angles >= bounds.low) & (angles <= bounds.high))
        if outside.any():
            row = int(np.flatnonzero(outside)[0])
            problem = (f"{_motion_at(y, row)} is outside the plausible range {bounds.low:g}..{bounds.high:g} degrees "
                       f"of its labels ({bounds.source}; glove_estimators.protocol.NOMINAL_ANGLE_RANGES); "
                       f"{int(outside.sum())} label(s) in all. Nominal angles are in degrees: check the "
                       f"recording's labels")
            raise LabelError(f"y: nominal angle {angles[row]:g} of {column!r} at row {row}{problem}", column, row,
                             f"nominal angle {angles[row]:g}{problem}")
    return angles


def _motion_at(y, row) -> str:
    return f" (motion {y['motion'].iloc[row]!r})" if "motion" in y.columns else ""


def contact_rows(y: pd.DataFrame, motions=CONTACT_MOTIONS, who: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The positions of the rows of ``motions`` (contact motions) and the finger each one's thumb touches.

    A contact row whose ``finger`` names no finger cannot say which tip the
    thumb touches: it is refused, not left out.

    Examples
    --------
    >>> import pandas as pd
    >>> y = pd.DataFrame({"motion": ["flat", "contact"], "pair": ["", ""], "finger": ["", "ring"],
    ...                   "repetition": [0, 0]})
    >>> contact_rows(y)
    (array([1]), array(['ring'], dtype=object))
    """
    contact = select(require_labels(y, ("motion", "finger"), who), motions)
    finger = label_text(y["finger"]).to_numpy(dtype=object)
    unnamed = contact & ~np.isin(finger, FINGERS)
    if unnamed.any():
        row = int(np.flatnonzero(unnamed)[0])
        raise LabelError(
            f"{f'{who}: ' if who else ''}y: {int(unnamed.sum())} contact or pinch row(s) name no finger (first at row "
            f"{row}, motion {y['motion'].iloc[row]!r}); label each with the finger whose tip the thumb touches in "
            f"y['finger'] ({', '.join(FINGERS)})", "finger", row)
    rows = np.flatnonzero(contact)
    return rows, finger[rows]


def has_labels(y) -> bool:
    """True when ``y`` looks like a label frame (a DataFrame with a ``motion`` column)."""
    return isinstance(y, pd.DataFrame) and "motion" in y.columns


def select(y: pd.DataFrame, motion=None, pair=None, finger=None) -> np.ndarray:
    """Boolean mask of the rows with the given motion(s), pair and finger."""
    require_labels(y, [c for c, v in (("motion", motion), ("pair", pair), ("finger", finger)) if v is not None],
                   "select")
    mask = np.ones(len(y), dtype=bool)
    for column, value in (("motion", motion), ("pair", pair), ("finger", finger)):
        if value is None:
            continue
        values = (value,) if isinstance(value, str) else tuple(value)
        mask &= _matches(y[column], values)
    return mask


def with_categorical_labels(y: pd.DataFrame) -> pd.DataFrame:
    """``y`` with its motion, pair and finger columns categorical: the same labels, which :func:`select` then finds
    several times faster (a fit that selects many times converts its labels once)."""
    text = [c for c in ("motion", "pair", "finger")
            if c in y.columns and not isinstance(y[c].dtype, pd.CategoricalDtype)]
    return y.astype({c: "category" for c in text}) if text else y


def _matches(column: pd.Series, values: tuple) -> np.ndarray:
    """The rows of a label column that read one of ``values`` (a missing label reads "")."""
    if isinstance(column.dtype, pd.CategoricalDtype):
        codes = column.cat.codes.to_numpy()
        wanted = np.flatnonzero(label_text(pd.Series(column.cat.categories)).isin(values).to_numpy())
        return np.isin(codes, np.append(wanted, -1) if "" in values else wanted)
    return label_text(column).isin(values).to_numpy()


def nominal_angles(y: pd.DataFrame, sensor: str) -> np.ndarray:
    """The nominal angle column of ``sensor`` in degrees, NaN where unknown or absent.

    Raises
    ------
    LabelError
        When the column holds text, or an angle outside its joint's
        plausible range (:data:`NOMINAL_ANGLE_RANGES`).
    """
    if sensor not in require_labels(y, (), "nominal_angles").columns:
        return np.full(len(y), np.nan)
    return _angle_values(y, sensor)


def motion_angles(y: pd.DataFrame) -> np.ndarray:
    """Per row, the nominal angle of a pair motion's abduction sensor (a wedge's angle, 0 at zero); NaN elsewhere.

    Examples
    --------
    >>> import pandas as pd
    >>> y = pd.DataFrame({"motion": ["flat", "wedge_both"], "pair": ["", "middle_ring"], "finger": ["", ""],
    ...                   "repetition": [0, 0], "ring_middle_abduction": [0.0, 12.5]})
    >>> motion_angles(y)
    array([ nan, 12.5])
    """
    out = np.full(len(require_labels(y, ("pair",), "motion_angles")), np.nan)
    pairs = label_text(y["pair"]).to_numpy()
    for pair, sensor in PAIR_SENSORS.items():
        rows = pairs == pair
        if rows.any():
            out[rows] = nominal_angles(y, sensor)[rows]
    return out


def motion_keys(y: pd.DataFrame) -> pd.DataFrame:
    """The :data:`MOTION_KEY` columns of ``y``: motion, pair, finger, repetition and :func:`motion_angles`.

    Two recordings of the same step at different wedge angles are different motions.
    """
    keys = require_labels(y, LABEL_COLUMNS, "motion_keys").loc[:, list(LABEL_COLUMNS)].copy()
    for column in ("pair", "finger"):
        keys[column] = label_text(keys[column])
    keys["angle"] = motion_angles(y)
    return keys


def motion_groups(y: pd.DataFrame) -> np.ndarray:
    """Per row, the number of its recorded motion (see :func:`motion_keys`), in order of first appearance.

    Examples
    --------
    >>> import pandas as pd
    >>> y = pd.DataFrame({"motion": ["wedge_both"] * 3, "pair": ["middle_ring"] * 3, "finger": [""] * 3,
    ...                   "repetition": [0, 0, 0], "ring_middle_abduction": [25.0, 12.5, 12.5]})
    >>> motion_groups(y)
    array([0, 1, 1])
    """
    keys = motion_keys(y)
    return keys.groupby(list(MOTION_KEY), sort=False, dropna=False, observed=True).ngroup().to_numpy()
