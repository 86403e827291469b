"""Per-sensor linear calibrations: the two-point calibrators and the regression baseline."""

from __future__ import annotations

import warnings
from numbers import Real

import numpy as np
from sklearn.base import _fit_context
from sklearn.utils._param_validation import Interval, StrOptions

from ..hand._layouts import CYBERGLOVE_DEFAULT_GAIN
from ..maths import lookup_backend
from ..protocol._labels import (
    TEST_MOTIONS, WEDGE_MOTIONS, motion_groups, nominal_angles, select, with_categorical_labels,
)
from ..protocol._steps import (
    SPLIT_BY_REPETITION, how_to_move, how_to_record, motions_used_by, steps_that_move,
)
from ._base import (
    TRANSFORM_BLOCK_ROWS, BaseCalibrator, CalibrationError, CalibrationWarning, count_unit_of, output_like,
    reading_resolution, row_blocks,
)
from ._frames import affine_conversion

#: A two-point calibration is refused when its points lie closer than this many noise deviations.
MIN_SEPARATION_IN_NOISE = 3.0
#: From this many rows on, transform works column by column in place instead of gathering the owned columns.
_COLUMNWISE_FROM_ROWS = 4096
#: A sensor whose readings span fewer steps than this never moved. A step is the larger of the
#: observed reading step and one count of an 8-bit glove in this glove's counts (16 on a 12-bit glove),
#: so that the threshold means the same joint motion whatever the glove's resolution.
MIN_SPAN_IN_STEPS = 5
#: The smallest noise a posture's readings are taken to have, in 8-bit counts (quantisation alone gives 0.29).
MIN_NOISE_IN_COUNTS = 0.5
#: The wedge's second point: the frames of its trajectories whose flexion is in this nearest fraction to flat.
WEDGE_END_QUANTILE = 0.1
_ON_UNMOVED = StrOptions({"warn", "raise"})


class _Unmoved(CalibrationError):
    """The readings cannot set a sensor's line; ``on_unmoved`` decides between refusing and the fallback."""


def min_span(values, layout) -> float:
    """The span below which a sensor's readings count as unmoved (see :data:`MIN_SPAN_IN_STEPS`)."""
    return MIN_SPAN_IN_STEPS * max(reading_resolution(values), count_unit_of(layout))


class _LinearCalibrator(BaseCalibrator):
    """A line ``angle = intercept + slope * reading`` per owned column."""

    #: What ``points_[sensor]["source"]`` may say.
    #: ``"file"`` and ``"uncalibrated"`` are the lines of another program's file (import_calibration).
    _point_sources = ("labels", "extremes", "default_gain", "file", "uncalibrated")

    def _check_fitted_attributes(self, fitted):
        super()._check_fitted_attributes(fitted)
        n = len(self.columns_)
        points = fitted.mapping("points_", self.sensors_, "one per sensor of sensors_")
        # A sensor the imported file left uncalibrated transforms to NaN: slope 0, intercept NaN, and only it.
        blank = np.array([points[s].get("source") == "uncalibrated" if isinstance(points[s], dict) else False
                          for s in self.sensors_])
        fitted.array("slope_", "f", (n,), "one per column of columns_")
        intercept = fitted.array("intercept_", "f", (n,), "one per column of columns_", finite=not blank.any())
        if blank.any() and (not np.isfinite(intercept[~blank]).all() or not np.isnan(intercept[blank]).all()):
            k = int(np.flatnonzero(np.isfinite(intercept) == blank)[0])
            fitted.refuse("intercept_", f"is {intercept[k]} for {self.sensors_[k]!r}; a line's intercept is finite, "
                                        f"and NaN only for a sensor points_ says a file left uncalibrated")
        zero = (self.slope_ == 0) != blank
        if zero.any():
            sensor = self.sensors_[int(np.flatnonzero(zero)[0])]
            fitted.refuse("slope_", f"is {self.slope_[zero][0]:g} for {sensor!r}; a fit's line always rises or falls, "
                                    f"and only a sensor a file left uncalibrated has slope 0")
        for sensor, point in points.items():
            where = f"points_[{sensor!r}]"
            fitted.mapping(where, value=point)
            fitted.choice(f"{where}['source']", self._point_sources, point.get("source"))
            fitted.finite_leaves(where, point)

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

    def _transform_clean(self, X):
        # The long path of _transform_array, each reading checked before (numpy) or while (numba) it is converted.
        low, high = self._count_bounds()
        out = output_like(X, self.columns_.tolist())
        lines = list(zip(self.columns_.tolist(), self.slope_.tolist(), self.intercept_.tolist(), strict=True))
        if lookup_backend() == "numba":  # one loop per column: each reading read from memory once
            from ._linear_numba import checked_line

            clean = all(checked_line(X[:, position], out[:, position], slope, intercept, low, high)
                        for position, slope, intercept in lines)
            return out if clean else None
        # numpy: a block at a time, so that a column's block stays in cache from its check to its conversion
        scratch = np.empty(TRANSFORM_BLOCK_ROWS) if X.dtype != np.float64 else None
        for rows in row_blocks(X.shape[0]):
            for position, slope, intercept in lines:
                column = X[rows, position]
                if not (low <= float(column.min()) and float(column.max()) <= high):  # NaN fails
                    return None
                converted = out[rows, position]
                if scratch is None:
                    np.multiply(column, slope, out=converted)
                    np.add(converted, intercept, out=converted)
                else:
                    wide = scratch[:len(column)]
                    np.multiply(column, slope, out=wide, dtype=np.float64)
                    np.add(wide, intercept, out=wide)
                    converted[:] = wide
        return out

    def _frame_conversion(self):
        return affine_conversion(self.columns_, self.slope_, self.intercept_)

    def _store_lines(self, owned, lines):
        self._record_ownership(owned)
        self.slope_ = np.array([slope for slope, _ in lines], dtype=np.float64)
        self.intercept_ = np.array([intercept for _, intercept in lines], dtype=np.float64)

    def _line_or_fallback(self, col, values, labels, layout, find_points, unmoved):
        """``find_points()``'s line, or, when the readings cannot set one and ``on_unmoved="warn"``, the fallback."""
        try:
            point = find_points()
        except _Unmoved as problem:
            if self.on_unmoved == "raise":
                raise CalibrationError(str(problem)) from None
            if layout is not None and col.sensor is not None:
                gain = layout.default_gain_of(col.sensor)
            else:
                gain = dict(CYBERGLOVE_DEFAULT_GAIN)["abduction" if self._owner == "abduction" else "flex"]
            point = default_gain_point(col, values, labels, gain, str(problem))
            unmoved.append(col)
            return (point["slope"], point["intercept"]), point
        if point["source"] == "regression":
            return (point.pop("slope"), point.pop("intercept")), point
        return _line_through(*point["readings"], *point["angles"]), point

    def _warn_unmoved(self, unmoved, assumed=()):
        """One warning per fit, naming every sensor that fell back, every sensor whose direction the layout gave
        (``assumed``), and the protocol steps that would calibrate them."""
        if not unmoved and not assumed:
            return

        def steps_for(cols):
            steps = dict.fromkeys(f"'{step.name}'" for col in cols if col.sensor
                                  for step in steps_that_move(col.sensor, type(self).__name__))
            return ", ".join(steps)

        parts = []
        if unmoved:
            steps = steps_for(unmoved)
            record = (f" To calibrate them, record the protocol step(s) {steps} "
                      f"(glove_estimators.protocol.PROTOCOL says how), moving those joints fully." if steps else "")
            parts.append(
                f"the readings of {len(unmoved)} sensor(s) cannot set a line: "
                f"{', '.join(col.column for col in unmoved)}. Each maps its median reading to the flat posture's "
                f"angle with the layout's default gain (points_[sensor] gives the reason).{record} Pass "
                f"on_unmoved='raise' to refuse such a fit.")
        if assumed:
            parts.append(
                f"no labelled posture measures which way {len(assumed)} sensor(s) run: "
                f"{', '.join(col.column for col in assumed)}. Each maps its reading extremes to the static "
                f"constraints the way the layout says it runs; on a glove whose sensor runs the other way its "
                f"angles come out inverted. To measure them, record the protocol step(s) {steps_for(assumed)}.")
        warnings.warn(CalibrationWarning(f"{type(self).__name__}: " + " And ".join(parts)), stacklevel=4)


class _TwoPointCalibrator(_LinearCalibrator):
    """Two-point linear calibration (paper section 5.1, Fig. 3); its postures come from the protocol."""

    _parameter_constraints: dict = {
        **BaseCalibrator._parameter_constraints,
        "limits": [dict, None],
        "quantile": [Interval(Real, 0.0, 0.5, closed="left")],
        "on_unmoved": [_ON_UNMOVED],
    }

    def __init__(self, sensors=None, layout="auto", limits=None, quantile=0.01, on_unmoved="warn",
                 out_of_range="raise"):
        self.sensors = sensors
        self.layout = layout
        self.limits = limits
        self.quantile = quantile
        self.on_unmoved = on_unmoved
        self.out_of_range = out_of_range

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y=None):
        """Find each owned sensor's two points and the line through them.

        Parameters
        ----------
        X : array-like or DataFrame of shape (n_samples, n_features)
            Raw readings.
        y : DataFrame, optional
            Labels (:doc:`/recordings`). Per sensor, the two points are the median readings and
            nominal angles of the two protocol postures this calibrator reads
            whose nominal angles for that sensor are the lowest and the
            highest (``flat`` and ``fist`` for a finger); a sensor that no two
            recorded postures tell apart falls back to the observed extremes.
            An array ``y`` is ignored.

        Returns
        -------
        self

        Warns
        -----
        CalibrationWarning
            Once, naming every sensor whose readings could not set a line
            (with ``on_unmoved="warn"``), and, with labels, every sensor
            whose direction the layout gave because no recorded posture
            labels its second point (``thumb_out``, ``thumb_across``,
            ``wrist_down``, ``wrist_sideways``), with the steps to record.
        """
        try:
            return self._fit_two_points(X, y)
        finally:
            self.__dict__.pop("_rows_selected", None)

    def _select(self, labels, motion, pair=None):
        """``select(labels, motion, pair=pair)``, found once per fit: every sensor asks for the same rows."""
        memo = self.__dict__.setdefault("_rows_selected", {})
        key = (id(labels), motion if isinstance(motion, str) else tuple(motion), pair)
        if key not in memo:
            memo[key] = select(labels, motion, pair=pair)
        return memo[key]

    def _fit_two_points(self, X, y):
        X, labels, owned = self._validate_fit_data(X, y)
        labels = None if labels is None else with_categorical_labels(labels)  # selected per sensor and posture
        if X.shape[0] < 2:
            raise ValueError(f"{type(self).__name__} needs more than 1 sample to find two points, got 1 sample")
        if labels is not None:
            for posture in motions_used_by(type(self).__name__, needed_only=True):
                if not self._select(labels, posture).any():
                    raise CalibrationError(
                        f"y labels no '{posture}' posture, which {type(self).__name__} needs; record "
                        f"{how_to_record(posture)}, or fit without y to map the observed extremes to the static "
                        f"hand constraints{SPLIT_BY_REPETITION}")
        layout = self._fit_layout(X.shape[1])
        lines, self.points_, unmoved = [], {}, []
        for col in owned:
            values = X[:, col.position].astype(np.float64)

            def find_points(col=col, values=values):
                point = None if labels is None else self._labelled_points(col, values, labels, layout)
                return point if point is not None else extreme_points(col, values, self.quantile, layout,
                                                                      type(self).__name__)

            line, self.points_[col.column] = self._line_or_fallback(col, values, labels, layout, find_points, unmoved)
            lines.append(line)
        self._store_lines(owned, lines)
        self._warn_unmoved(unmoved, self._directions_assumed(owned, labels))
        return self

    def _directions_assumed(self, owned, labels):
        """The sensors of a labelled fit whose line came from their reading extremes for want of the protocol step
        that labels them (the thumb's and the wrist's optional postures): which way each runs was the layout's."""
        if labels is None:
            return []  # an unlabelled fit maps every sensor's extremes by its layout direction, as documented
        return [col for col in owned if col.sensor is not None and self.points_[col.column]["source"] == "extremes"
                and steps_that_move(col.sensor, type(self).__name__)]

    def _labelled_points(self, col, values, labels, layout):
        """The (reading, angle) points of the postures with the lowest and highest nominal angle, or None."""
        found = []
        angles = nominal_angles(labels, col.sensor or col.column)
        for posture in motions_used_by(type(self).__name__):
            mask = self._select(labels, posture)
            nominal = angles[mask]
            known = np.isfinite(nominal)
            if known.any():
                rows = np.flatnonzero(mask)[known]
                found.append((float(np.median(nominal[known])), posture, values[rows]))
        if len(found) < 2:
            return None
        low = min(found, key=lambda point: point[0])  # the first such posture in protocol order on ties
        high = max(found, key=lambda point: point[0])
        if high[0] - low[0] < 1.0:
            return None  # the postures do not move this joint: use the extremes
        readings = [float(np.median(low[2])), float(np.median(high[2]))]
        noise = max(float(np.std(low[2])), float(np.std(high[2])), MIN_NOISE_IN_COUNTS * count_unit_of(layout))
        if abs(readings[1] - readings[0]) < MIN_SEPARATION_IN_NOISE * noise:
            raise _Unmoved(
                f"sensor {col.column!r}: its '{low[1]}' and '{high[1]}' readings ({readings[0]:g} and "
                f"{readings[1]:g}) lie closer than {MIN_SEPARATION_IN_NOISE:g}x its noise ({noise:.2g} counts), so "
                f"they cannot set its gain; record {how_to_record(high[1])} again, moving that joint fully")
        return {"source": "labels", "postures": [low[1], high[1]], "readings": readings, "angles": [low[0], high[0]]}


def extreme_points(col, values, quantile, layout=None, calibrator="LinearFlexCalibrator"):
    """The two points of an unlabelled calibration: robust extremes mapped to the static constraints."""
    low, high = np.quantile(values, [quantile, 1.0 - quantile])
    least = min_span(values, layout)
    if high - low < least or high == low:
        raise _Unmoved(
            f"sensor {col.column!r} barely moved: its {quantile:g} and {1 - quantile:g} quantiles are {low:g} and "
            f"{high:g}, less than {least:g} counts ({MIN_SPAN_IN_STEPS} reading steps) apart; record "
            f"{how_to_move(col.sensor, calibrator) if col.sensor else 'a session in which that joint moves'}")
    # Counts that fall as the joint bends map the high extreme to the low limit.
    readings = [float(low), float(high)] if col.direction > 0 else [float(high), float(low)]
    return {"source": "extremes", "quantile": float(quantile), "readings": readings, "angles": list(col.limits)}


def default_gain_point(col, values, labels, gain, reason):
    """The fallback line of a sensor its readings cannot calibrate.

    The sensor's median reading maps to the flat posture's nominal angle
    (0 where the labels do not give it), with ``gain`` counts per degree (the
    layout's default gain for the sensor's kind) and the sign of the sensor's
    direction.
    """
    angle = 0.0
    if labels is not None:
        flat = nominal_angles(labels, col.sensor or col.column)[select(labels, "flat")]
        flat = flat[np.isfinite(flat)]
        angle = float(np.median(flat)) if len(flat) else 0.0
    reading = float(np.median(values))
    slope = col.direction / gain
    return {"source": "default_gain", "reason": reason, "readings": [reading], "angles": [angle],
            "gain_counts_per_degree": float(gain), "slope": float(slope), "intercept": float(angle - slope * reading)}


def _equal_motion_weights(labels):
    """Per sample, 1 / the size of its recorded motion (:func:`~glove_estimators.protocol.motion_groups`)."""
    groups = motion_groups(labels)
    return 1.0 / np.bincount(groups)[groups].astype(float)


def _line_through(s1, s2, a1, a2):
    slope = (a2 - a1) / (s2 - s1)
    return slope, a1 - slope * s1


class LinearFlexCalibrator(_TwoPointCalibrator):
    """Two-point linear calibration of the flex sensors (paper section 5.1, Fig. 3).

    Each owned sensor gets the line through two (reading, angle) points. With
    labels, they are the median readings and nominal angles of two protocol
    postures: ``flat`` and ``fist`` for the fingers, ``flat`` and the thumb
    and wrist steps (``thumb_out``, ``thumb_across``, ``wrist_down``,
    ``wrist_sideways``) for the thumb and wrist. Without labels, or for a
    sensor no recorded posture moves (the wrist of a recording without the
    wrist steps), they are the robust extremes of the readings mapped to the
    static hand constraints, the direction of the sensor (from the layout)
    deciding which extreme is which.

    A sensor whose readings cannot set a line (it barely moved, or its two
    postures read the same) falls back, with ``on_unmoved="warn"``, to the
    line through its median reading and the flat posture's angle with the
    layout's default gain (:attr:`GloveLayout.default_gain
    <glove_estimators.hand.GloveLayout.default_gain>`); one
    :class:`CalibrationWarning` per fit names every such sensor.

    It owns every sensor but the three finger abduction sensors: the flex,
    thumb (including ``thumb_abduction``), palm-arch and wrist sensors.

    Parameters
    ----------
    sensors : list of str or int, optional
        The columns to calibrate, by name or position. By default every
        column that the layout names as a flex-type sensor.
    layout : str or GloveLayout, default="auto"
        The glove layout, by name (``"cyberglove3_22"``) or as a
        :class:`~glove_estimators.hand.GloveLayout`. ``"auto"`` takes the
        layout a DataFrame's ``attrs["layout"]`` names (as
        :func:`~glove_estimators.read_recording`, the sources and the
        simulator set it); without one, it reads the layout from the column
        names, or from the width of an unnamed array. Where those fit
        layouts of several count ranges (the 8-bit ``cyberglove_22`` and the
        12-bit ``cyberglove3_22`` share their sensors), the counts choose:
        the first stands unless a count lies outside its range, else the one
        whose range holds the median count. So a 12-bit session fits, while
        a spike still falls outside the range and is refused.
    limits : dict, optional
        Per-user static constraints ``{sensor: (low, high)}`` in degrees,
        overriding :data:`~glove_estimators.hand.DEFAULT_LIMITS`.
    quantile : float, default=0.01
        The robust extremes are the ``quantile`` and ``1 - quantile``
        quantiles of each sensor's readings: a few spikes must not set the
        gain, and 1% of a session is a couple of seconds.
    on_unmoved : {"warn", "raise"}, default="warn"
        What a sensor whose readings cannot set a line gets: ``"warn"``
        falls back to the layout's default gain through its median reading
        and warns once per fit; ``"raise"`` refuses the fit with a
        :class:`CalibrationError` saying which protocol step to record.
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
        Per sensor, the two points and their ``source``: ``"labels"`` (with
        the two ``postures``), ``"extremes"`` (with the ``quantile``) or
        ``"default_gain"`` (the fallback, with its ``reason``, the median
        reading and ``gain_counts_per_degree``).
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
    >>> calib.points_["wrist_pitch"]["source"], calib.points_["wrist_pitch"]["postures"]
    ('labels', ['flat', 'wrist_down'])
    """

    _owner = "flex"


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
        As in :class:`LinearFlexCalibrator`.
    limits : dict, optional
        Per-user static constraints ``{sensor: (low, high)}`` in degrees.
    quantile : float, default=0.01
        Quantile of the robust extremes.
    on_unmoved : {"warn", "raise"}, default="warn"
        As in :class:`LinearFlexCalibrator`.
    out_of_range : {"raise", "clip"}, default="raise"
        Readings outside the layout's count range, as in
        :class:`LinearFlexCalibrator`.
    second_point : {"auto", "spread", "wedge"}, default="auto"
        Where the line's second point (beside ``flat``) comes from:
        ``"spread"``, the spread posture at its labelled angle; ``"wedge"``,
        the zero-flex end of the pair's wedge trajectories (the frames whose
        flexion is nearest the flat posture's, :data:`WEDGE_END_QUANTILE` of
        them) at the wedge's known angle, the largest if several; ``"auto"``
        the spread posture when its angle is labelled, else the wedge when it
        was recorded, else the observed extremes. ``"wedge"`` without wedge
        trajectories is refused.

    Attributes
    ----------
    columns_, sensors_, layout_, slope_, intercept_, points_, n_features_in_, feature_names_in_
        As in :class:`LinearFlexCalibrator`; ``points_[sensor]["postures"]``
        says which two points set the line.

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
    _parameter_constraints: dict = {
        **_TwoPointCalibrator._parameter_constraints,
        "second_point": [StrOptions({"auto", "spread", "wedge"})],
    }

    def __init__(self, sensors=None, layout="auto", limits=None, quantile=0.01, on_unmoved="warn",
                 out_of_range="raise", second_point="auto"):
        super().__init__(sensors=sensors, layout=layout, limits=limits, quantile=quantile, on_unmoved=on_unmoved,
                         out_of_range=out_of_range)
        self.second_point = second_point

    def fit(self, X, y=None):
        try:
            return super().fit(X, y)
        finally:
            self.__dict__.pop("_readings", None)  # the wedge point's flex readings, only while fitting

    fit.__doc__ = _TwoPointCalibrator.fit.__doc__

    def _validate_fit_data(self, X, y):
        X, labels, owned = super()._validate_fit_data(X, y)
        self._readings = X
        return X, labels, owned

    def _labelled_points(self, col, values, labels, layout):
        spread = nominal_angles(labels, col.sensor or col.column)[self._select(labels, "spread")]
        measured = bool(np.isfinite(spread).any() and np.nanmedian(np.abs(spread)) >= 1.0)
        if self.second_point == "spread" or (self.second_point == "auto" and measured):
            return super()._labelled_points(col, values, labels, layout)
        wedge = self._wedge_point(col, values, labels, layout)
        if wedge is None and self.second_point == "wedge":
            raise CalibrationError(
                f"second_point='wedge' needs the wedge trajectories of {col.column!r}'s pair with their nominal "
                f"angle; record {how_to_record('wedge_both', layout[col.sensor].pair if col.sensor else '')}")
        if wedge is None:
            return super()._labelled_points(col, values, labels, layout)
        flat = self._select(labels, "flat")
        if not flat.any():
            return None
        angle = nominal_angles(labels, col.sensor or col.column)[flat]
        flat_angle = float(np.nanmedian(angle)) if np.isfinite(angle).any() else 0.0
        return {"source": "labels", "postures": ["flat", "wedge"], "readings": [float(np.median(values[flat])),
                wedge[0]], "angles": [flat_angle, wedge[1]]}

    def _wedge_point(self, col, values, labels, layout):
        """(reading, angle) at the zero-flex end of the pair's wedge trajectories (posture A of the wedge), or None.

        Of several wedge angles the largest is used, the point furthest from ``flat``.
        """
        if col.sensor is None or layout is None or layout[col.sensor].pair is None:
            return None
        pair = layout[col.sensor].pair
        mask = self._select(labels, WEDGE_MOTIONS, pair=pair).copy()
        angles = nominal_angles(labels, col.sensor)
        mask &= np.isfinite(angles)
        if not mask.any():
            return None
        mask &= angles == np.max(angles[mask])
        names = [str(n) for n in getattr(self, "feature_names_in_", layout.names)]
        try:
            flex = np.column_stack([self._readings[:, names.index(n)] for n in layout[col.sensor].neighbours])
        except ValueError:
            return None
        flat = self._select(labels, "flat")
        rest = np.median(flex[flat], axis=0) if flat.any() else np.min(flex[mask], axis=0)
        # The wedge frames nearest the flat flexion: the fingers straight, the wedge between them.
        distance = np.abs(flex[mask] - rest).max(axis=1)
        nearest = distance <= np.quantile(distance, WEDGE_END_QUANTILE)
        return float(np.median(values[mask][nearest])), float(np.max(angles[mask]))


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
        As in :class:`LinearFlexCalibrator`.
    limits : dict, optional
        Static constraints ``{sensor: (low, high)}`` for the fallback below.
    quantile : float, default=0.01
        A sensor whose labelled samples all share one nominal angle (no
        posture of the recording moves it) cannot be
        regressed; it falls back to the two-point line from its robust
        extremes (these quantiles) to its static constraints, and
        ``points_`` says so.
    weighting : {"sample", "motion"}, default="sample"
        ``"sample"`` weighs every labelled sample alike, as the baseline is
        described (a line through every angle/sensor pair). ``"motion"``
        gives every recorded motion (motion, pair, finger, repetition and
        nominal angle, :func:`~glove_estimators.protocol.motion_groups`) the
        same total weight, one point's worth each, like the handful of
        posture points of the paper's Fig. 8: long trajectories then no
        longer outvote a short posture such as ``spread``, and wedges at two
        angles count twice. ``"sample"`` stays the default because it is the
        baseline as the literature states it; a comparison should report
        both and keep the stronger per case.
    on_unmoved : {"warn", "raise"}, default="warn"
        As in :class:`LinearFlexCalibrator`: a sensor whose labelled readings
        have no spread, or that barely moved at all, falls back to the
        layout's default gain through its median reading (``"warn"``) or
        refuses the fit (``"raise"``).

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
    _point_sources = _LinearCalibrator._point_sources + ("regression",)

    _parameter_constraints: dict = {
        **BaseCalibrator._parameter_constraints,
        "limits": [dict, None],
        "quantile": [Interval(Real, 0.0, 0.5, closed="left")],
        "weighting": [StrOptions({"sample", "motion"})],
        "on_unmoved": [_ON_UNMOVED],
    }

    def __init__(self, sensors=None, layout="auto", limits=None, quantile=0.01, weighting="sample",
                 on_unmoved="warn", out_of_range="raise"):
        self.sensors = sensors
        self.layout = layout
        self.limits = limits
        self.quantile = quantile
        self.weighting = weighting
        self.on_unmoved = on_unmoved
        self.out_of_range = out_of_range

    def _check_fitted_attributes(self, fitted):
        super()._check_fitted_attributes(fitted)
        counts = fitted.mapping("n_points_", self.sensors_, "one per sensor of sensors_")
        for sensor, count in counts.items():
            fitted.number(f"n_points_[{sensor!r}]", integer=True, low=0, value=count)

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y):
        """Fit one least-squares line per owned sensor.

        Parameters
        ----------
        X : array-like or DataFrame of shape (n_samples, n_features)
            Raw readings.
        y : DataFrame
            Labels with nominal angles (:doc:`/recordings`).

        Returns
        -------
        self
        """
        X, labels, owned = self._validate_fit_data(X, y)
        layout = self._fit_layout(X.shape[1])
        lines, self.n_points_, self.points_, unmoved = [], {}, {}, []
        motion_weights = _equal_motion_weights(labels) if self.weighting == "motion" else None
        trainable = ~select(labels, TEST_MOTIONS)  # test-only motions never set a line
        for col in owned:
            values = X[:, col.position].astype(np.float64)
            angles = nominal_angles(labels, col.sensor or col.column)
            known = np.isfinite(angles) & trainable
            self.n_points_[col.column] = int(known.sum())

            def find_points(col=col, values=values, angles=angles, known=known):
                if not known.any() or np.ptp(angles[known]) < 1.0:
                    # No labelled posture moves this joint: fall back to the extremes.
                    return extreme_points(col, values, self.quantile, layout, type(self).__name__)
                readings = values[known]
                # Robust quantiles: with many samples the noise alone spans several counts from min to max.
                low, high = np.quantile(readings, [self.quantile, 1.0 - self.quantile])
                if high - low < min_span(readings, layout) or np.ptp(readings) == 0:
                    raise _Unmoved(
                        f"sensor {col.column!r}: its labelled samples span {np.ptp(angles[known]):g} degrees but its "
                        f"readings barely change ({high - low:g} counts between their {self.quantile:g} and "
                        f"{1 - self.quantile:g} quantiles), so the sensor did not follow the "
                        f"joint; check that it is plugged in and record "
                        f"{how_to_move(col.sensor or col.column, type(self).__name__)} again")
                # polyfit weighs residuals, so the square root of a sample's weight.
                weights = np.sqrt(motion_weights[known]) if motion_weights is not None else None
                intercept, slope = np.polynomial.polynomial.polyfit(readings, angles[known], 1, w=weights)
                return {"source": "regression", "n_points": int(known.sum()), "slope": float(slope),
                        "intercept": float(intercept)}

            line, self.points_[col.column] = self._line_or_fallback(col, values, labels, layout, find_points, unmoved)
            lines.append(line)
        self._store_lines(owned, lines)
        self._warn_unmoved(unmoved)
        return self
