"""Per-sensor linear calibrations: the two-point calibrators and the regression baseline."""

from __future__ import annotations

from numbers import Real

import numpy as np
from sklearn.base import _fit_context
from sklearn.utils._param_validation import Interval, StrOptions

from ..protocol._labels import nominal_angles, select
from ._base import BaseCalibrator, CalibrationError, reading_resolution

#: A two-point calibration is refused when its points lie closer than this many noise deviations.
MIN_SEPARATION_IN_NOISE = 3.0
#: From this many rows on, transform works column by column in place instead of gathering the owned columns.
_COLUMNWISE_FROM_ROWS = 4096
#: A sensor whose readings span fewer reading steps (counts, on a quantised glove) never moved.
MIN_SPAN_IN_STEPS = 5


class _LinearCalibrator(BaseCalibrator):
    """A line ``angle = intercept + slope * reading`` per owned column."""

    def _transform_array(self, X):
        # order="K" keeps a DataFrame's column-major layout, so the copy is one memcpy.
        out = X.copy(order="K")
        if X.shape[0] < _COLUMNWISE_FROM_ROWS:
            out[:, self.columns_] = self.slope_ * X[:, self.columns_].astype(np.float64) + self.intercept_
            return out
        # Long inputs: column by column, in place, to stay in cache; the same operations as above.
        scratch = np.empty(X.shape[0], dtype=np.float64) if X.dtype != np.float64 else None
        for position, slope, intercept in zip(self.columns_, self.slope_, self.intercept_, strict=True):
            column = out[:, position]
            if scratch is None:
                np.multiply(column, slope, out=column)
                np.add(column, intercept, out=column)
            else:
                np.multiply(column, slope, out=scratch, dtype=np.float64)
                np.add(scratch, intercept, out=scratch)
                column[:] = scratch
        return out

    def _store_lines(self, owned, lines):
        self._record_ownership(owned)
        self.slope_ = np.array([slope for slope, _ in lines], dtype=np.float64)
        self.intercept_ = np.array([intercept for _, intercept in lines], dtype=np.float64)


class _TwoPointCalibrator(_LinearCalibrator):
    """Two-point linear calibration (paper section 5.1, Fig. 3)."""

    _postures: tuple[str, str]

    _parameter_constraints: dict = {
        **BaseCalibrator._parameter_constraints,
        "limits": [dict, None],
        "quantile": [Interval(Real, 0.0, 0.5, closed="left")],
    }

    def __init__(self, sensors=None, layout="auto", limits=None, quantile=0.01, out_of_range="raise"):
        self.sensors = sensors
        self.layout = layout
        self.limits = limits
        self.quantile = quantile
        self.out_of_range = out_of_range

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y=None):
        """Find each owned sensor's two points and the line through them.

        Parameters
        ----------
        X : array-like or DataFrame of shape (n_samples, n_features)
            Raw readings.
        y : DataFrame, optional
            Labels (DESIGN.md section 3). When they hold the two postures,
            their nominal angles and median readings are the two points;
            a sensor whose nominal angles are unknown there, or equal, falls
            back to the observed extremes. An array ``y`` is ignored.

        Returns
        -------
        self
        """
        X, labels, owned = self._validate_fit_data(X, y)
        if X.shape[0] < 2:
            raise ValueError(f"{type(self).__name__} needs more than 1 sample to find two points, got 1 sample")
        if labels is not None:
            for posture in self._postures:
                if not select(labels, posture).any():
                    raise CalibrationError(
                        f"y labels no '{posture}' posture, which {type(self).__name__} needs; record it, "
                        f"or fit without y to map the observed extremes to the static hand constraints")
        lines, self.points_ = [], {}
        for col in owned:
            values = X[:, col.position].astype(np.float64)
            point = None if labels is None else self._labelled_points(col, values, labels)
            if point is None:
                point = extreme_points(col, values, self.quantile)
            lines.append(_line_through(*point["readings"], *point["angles"]))
            self.points_[col.column] = point
        self._store_lines(owned, lines)
        return self

    def _labelled_points(self, col, values, labels):
        readings, angles, spreads = [], [], []
        for posture in self._postures:
            mask = select(labels, posture)
            nominal = nominal_angles(labels, col.sensor or col.column)[mask]
            nominal = nominal[np.isfinite(nominal)]
            if not len(nominal):
                return None
            angle = np.median(nominal)
            readings.append(float(np.median(values[mask])))
            angles.append(float(angle))
            spreads.append(float(np.std(values[mask])))
        if abs(angles[1] - angles[0]) < 1.0:
            return None  # the postures do not move this joint (e.g. the wrist): use the extremes
        noise = max(max(spreads), 0.5)
        if abs(readings[1] - readings[0]) < MIN_SEPARATION_IN_NOISE * noise:
            raise CalibrationError(
                f"sensor {col.column!r}: its '{self._postures[0]}' and '{self._postures[1]}' readings "
                f"({readings[0]:g} and {readings[1]:g}) lie closer than {MIN_SEPARATION_IN_NOISE:g}x its noise "
                f"({noise:.2g} counts), so they cannot set its gain; record the '{self._postures[1]}' posture "
                f"again, moving that joint fully")
        return {"source": "labels", "postures": list(self._postures), "readings": readings, "angles": angles}

def extreme_points(col, values, quantile):
    """The two points of an unlabelled calibration: robust extremes mapped to the static constraints."""
    low, high = np.quantile(values, [quantile, 1.0 - quantile])
    step = reading_resolution(values)
    if high - low < MIN_SPAN_IN_STEPS * step or high == low:
        raise CalibrationError(
            f"sensor {col.column!r} barely moved: its {quantile:g} and {1 - quantile:g} quantiles are {low:g} and "
            f"{high:g}, less than {MIN_SPAN_IN_STEPS} reading steps ({step:.2g}) apart; record a session in "
            f"which that joint moves through its whole range")
    # Counts that fall as the joint bends map the high extreme to the low limit.
    readings = [float(low), float(high)] if col.direction > 0 else [float(high), float(low)]
    return {"source": "extremes", "quantile": float(quantile), "readings": readings, "angles": list(col.limits)}


def _equal_motion_weights(labels):
    """Per sample, 1 / the size of its recorded motion, so that each motion weighs the same."""
    groups = labels.groupby(["motion", "pair", "finger", "repetition"], sort=False, observed=True).ngroup()
    sizes = groups.map(groups.value_counts())
    return 1.0 / sizes.to_numpy(dtype=float)


def _line_through(s1, s2, a1, a2):
    slope = (a2 - a1) / (s2 - s1)
    return slope, a1 - slope * s1


class LinearFlexCalibrator(_TwoPointCalibrator):
    """Two-point linear calibration of the flex sensors (paper section 5.1, Fig. 3).

    Each owned sensor gets the line through two (reading, angle) points. With
    labels, they are the median readings of the ``flat`` and ``fist``
    postures and those postures' nominal angles. Without labels, or for a
    sensor the postures do not move (the wrist), they are the robust extremes
    of the readings mapped to the static hand constraints, the direction of
    the sensor (from the layout) deciding which extreme is which.

    It owns every sensor but the three finger abduction sensors: the flex,
    thumb (including ``thumb_abduction``), palm-arch and wrist sensors.

    Parameters
    ----------
    sensors : list of str or int, optional
        The columns to calibrate, by name or position. By default every
        column that the layout names as a flex-type sensor.
    layout : str or GloveLayout, default="auto"
        The glove layout. ``"auto"`` reads it from the column names, or
        from the width of an unnamed array.
    limits : dict, optional
        Per-user static constraints ``{sensor: (low, high)}`` in degrees,
        overriding :data:`~glove_estimators.hand.DEFAULT_LIMITS`.
    quantile : float, default=0.01
        The robust extremes are the ``quantile`` and ``1 - quantile``
        quantiles of each sensor's readings: a few spikes must not set the
        gain, and 1% of a session is a couple of seconds.
    out_of_range : {"raise", "clip"}, default="raise"
        What a reading outside the layout's count range (a spike of 300 or 0
        on an 8-bit glove) does in ``fit`` and ``transform``: ``"raise"``
        refuses it with a :class:`~glove_estimators.calibrators.ReadingError`
        naming the column, the row and the range; ``"clip"`` clips it to the
        range and emits a
        :class:`~glove_estimators.calibrators.CountRangeWarning` that counts
        the clipped readings. Only the columns it converts are checked.
        Without a known layout (an unnamed array whose width is no glove's),
        no reading is out of range.

    Attributes
    ----------
    columns_ : ndarray of int
        Positions of the calibrated columns.
    sensors_ : list of str
        Their names (``"x<j>"`` for an unnamed array).
    layout_ : str or None
        The layout used.
    slope_, intercept_ : ndarray of float
        The lines, in degrees per count and degrees.
    points_ : dict
        Per sensor, the two points and where they came from.
    n_features_in_ : int
        Number of features seen during fit.
    feature_names_in_ : ndarray of str
        Names of features seen during fit, when X has string column names.

    See Also
    --------
    LinearAbductionCalibrator : the same for the abduction sensors.
    RegressionCalibrator : a line through every labelled sample.

    Examples
    --------
    >>> from glove_estimators import LinearFlexCalibrator, simulate_session
    >>> X, y = simulate_session("cyberglove_18", seed=0, n_repetitions=1)
    >>> calib = LinearFlexCalibrator().set_output(transform="pandas").fit(X, y)
    >>> angles = calib.transform(X)
    >>> fist = (y["motion"] == "fist").to_numpy()
    >>> round(float(angles["index_mpj"][fist].median()))
    90
    >>> calib.points_["wrist_pitch"]["source"]
    'extremes'
    """

    _owner = "flex"
    _postures = ("flat", "fist")


class LinearAbductionCalibrator(_TwoPointCalibrator):
    """Two-point linear calibration of the abduction sensors: the vendor baseline.

    This is the VirtualHand method: the ``flat`` posture maps to its nominal
    abduction (0 degrees) and the ``spread`` posture to its nominal spread.
    Without labels, the robust extremes map to the static constraints. It
    ignores the cross-coupling with the neighbouring flex sensors, which is
    what the paper's Table 3 shows to be wrong.

    Parameters
    ----------
    sensors : list of str or int, optional
        The abduction columns to calibrate. By default the three finger
        abduction sensors of the layout.
    layout : str or GloveLayout, default="auto"
    limits : dict, optional
        Per-user static constraints ``{sensor: (low, high)}`` in degrees.
    quantile : float, default=0.01
        Quantile of the robust extremes.
    out_of_range : {"raise", "clip"}, default="raise"
        Readings outside the layout's count range, as in
        :class:`LinearFlexCalibrator`.

    Attributes
    ----------
    columns_, sensors_, layout_, slope_, intercept_, points_, n_features_in_, feature_names_in_
        As in :class:`LinearFlexCalibrator`.

    See Also
    --------
    IsosurfaceAbductionCalibrator : the paper's method.

    Examples
    --------
    >>> from glove_estimators import LinearAbductionCalibrator, simulate_session
    >>> X, y = simulate_session(seed=0, n_repetitions=1)
    >>> calib = LinearAbductionCalibrator().set_output(transform="pandas").fit(X, y)
    >>> calib.sensors_
    ['middle_index_abduction', 'ring_middle_abduction', 'pinky_ring_abduction']
    >>> spread = (y["motion"] == "spread").to_numpy()
    >>> bool(abs(calib.transform(X)["middle_index_abduction"][spread].median()
    ...          - y["middle_index_abduction"][spread].median()) < 1)
    True
    """

    _owner = "abduction"
    _postures = ("flat", "spread")


class RegressionCalibrator(_LinearCalibrator):
    """The linear-regression baseline (Chou et al.; Menon et al.; paper sections 2 and 6.2, Fig. 8).

    For each owned sensor, an ordinary least-squares line of nominal angle on
    reading, through every labelled sample of the recording: the postures,
    the zero-abduction trajectories, the abduction sweep and so on. Like the
    two-point method it treats the sensors independently; it just uses more
    than two points. The paper's Fig. 8 shows why that does not help the
    abduction sensors: the zero-abduction samples of a flexed hand are
    outliers to any line.

    It owns every sensor, flex and abduction alike.

    Parameters
    ----------
    sensors : list of str or int, optional
        The columns to calibrate. By default every sensor of the layout.
    layout : str or GloveLayout, default="auto"
    limits : dict, optional
        Static constraints ``{sensor: (low, high)}`` for the fallback below.
    quantile : float, default=0.01
        A sensor whose labelled samples all share one nominal angle (no
        posture of the protocol moves it, like the wrist) cannot be
        regressed; it falls back to the two-point line from its robust
        extremes (these quantiles) to its static constraints, and
        ``points_`` says so.
    weighting : {"sample", "motion"}, default="sample"
        ``"sample"`` weighs every labelled sample alike, as the baseline is
        described (a line through every angle/sensor pair). ``"motion"``
        gives every recorded motion (motion, pair, finger, repetition) the
        same total weight, closer to the handful of posture points of the
        paper's Fig. 8: long trajectories then no longer outvote a short
        posture such as ``spread``.
    out_of_range : {"raise", "clip"}, default="raise"
        Readings outside the layout's count range, as in
        :class:`LinearFlexCalibrator`.

    Attributes
    ----------
    columns_, sensors_, layout_, n_features_in_, feature_names_in_
        As in :class:`LinearFlexCalibrator`.
    slope_, intercept_ : ndarray of float
        The fitted lines.
    n_points_ : dict
        Per sensor, how many labelled samples it had.
    points_ : dict
        Per sensor, ``{"source": "regression", ...}`` or the fallback's two points.

    See Also
    --------
    LinearFlexCalibrator, IsosurfaceAbductionCalibrator

    Examples
    --------
    >>> from glove_estimators import RegressionCalibrator, simulate_session
    >>> X, y = simulate_session(seed=0, n_repetitions=1)
    >>> calib = RegressionCalibrator().fit(X, y)
    >>> len(calib.sensors_)
    22
    >>> calib.n_points_["middle_index_abduction"] > 1000
    True
    """

    _owner = "all"
    _requires_labels = True

    _parameter_constraints: dict = {
        **BaseCalibrator._parameter_constraints,
        "limits": [dict, None],
        "quantile": [Interval(Real, 0.0, 0.5, closed="left")],
        "weighting": [StrOptions({"sample", "motion"})],
    }

    def __init__(self, sensors=None, layout="auto", limits=None, quantile=0.01, weighting="sample",
                 out_of_range="raise"):
        self.sensors = sensors
        self.layout = layout
        self.limits = limits
        self.quantile = quantile
        self.weighting = weighting
        self.out_of_range = out_of_range

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y):
        """Fit one least-squares line per owned sensor.

        Parameters
        ----------
        X : array-like or DataFrame of shape (n_samples, n_features)
            Raw readings.
        y : DataFrame
            Labels with nominal angles (DESIGN.md section 3).

        Returns
        -------
        self
        """
        X, labels, owned = self._validate_fit_data(X, y)
        lines, self.n_points_, self.points_ = [], {}, {}
        motion_weights = _equal_motion_weights(labels) if self.weighting == "motion" else None
        for col in owned:
            values = X[:, col.position].astype(np.float64)
            angles = nominal_angles(labels, col.sensor or col.column)
            known = np.isfinite(angles)
            self.n_points_[col.column] = int(known.sum())
            if not known.any() or np.ptp(angles[known]) < 1.0:
                # No labelled posture moves this joint (the wrist, say): fall back to the extremes.
                point = extreme_points(col, values, self.quantile)
                lines.append(_line_through(*point["readings"], *point["angles"]))
                self.points_[col.column] = point
                continue
            readings = values[known]
            if np.ptp(readings) < MIN_SPAN_IN_STEPS * reading_resolution(readings) or np.ptp(readings) == 0:
                raise CalibrationError(
                    f"sensor {col.column!r}: its labelled samples span {np.ptp(angles[known]):g} degrees but its "
                    f"readings barely change ({np.ptp(readings):g} counts), so the sensor did not follow the joint; "
                    f"check that it is plugged in and record the labelled postures again")
            # polyfit weighs residuals, so the square root of a sample's weight.
            weights = np.sqrt(motion_weights[known]) if motion_weights is not None else None
            intercept, slope = np.polynomial.polynomial.polyfit(readings, angles[known], 1, w=weights)
            lines.append((float(slope), float(intercept)))
            self.points_[col.column] = {"source": "regression", "n_points": int(known.sum())}
        self._store_lines(owned, lines)
        return self
