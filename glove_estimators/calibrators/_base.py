"""What every calibrator shares: column ownership, input validation and the sklearn plumbing."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator, OneToOneFeatureMixin, TransformerMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from ..hand._layouts import LAYOUTS, GloveLayout, get_layout, layout_for_columns, layout_for_width
from ..hand._model import DEFAULT_LIMITS
from ..protocol._labels import LabelError, check_labels, has_labels

#: Stand-ins for a column the layout cannot name (an unnamed array of odd
#: width): a generic MPJ flex sensor, or a generic abduction sensor.
GENERIC_SENSOR = {"flex": ("index_mpj", 1), "abduction": ("middle_index_abduction", -1), "all": ("index_mpj", 1)}


class CalibrationError(ValueError):
    """The recording cannot calibrate a sensor; the message says which posture to record again."""


class CalibrationWarning(UserWarning):
    """A fit calibrated some sensors by a documented fallback instead of their readings; it names them."""


@dataclass(frozen=True)
class OwnedColumn:
    """A column a calibrator converts: its position in X and what the layout knows of it."""

    position: int
    column: str  # the feature name, or "x<position>" for an unnamed array
    sensor: str | None  # the layout's sensor name, None when unknown
    direction: int
    limits: tuple[float, float]


class BaseCalibrator(OneToOneFeatureMixin, TransformerMixin, BaseEstimator):
    """Base class: converts the columns it owns and passes the others through.

    Subclasses set ``_owner`` (``"flex"``, ``"abduction"`` or ``"all"``),
    ``_requires_labels``, and implement ``_fit_columns`` and
    ``_transform_array``.
    """

    _owner = "all"
    _requires_labels = False

    _parameter_constraints: dict = {
        "sensors": ["array-like", None],
        "layout": [str, GloveLayout],
    }

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = False
        tags.target_tags.required = self._requires_labels
        tags.transformer_tags.preserves_dtype = ["float64", "float32"]
        return tags

    # -- validation ---------------------------------------------------------

    def _validate_X(self, X, reset):
        index = X.index if isinstance(X, pd.DataFrame) else None
        X = validate_data(self, X, reset=reset, dtype=[np.float64, np.float32], ensure_all_finite=False)
        _refuse_non_finite(X, getattr(self, "feature_names_in_", None), index)
        return X

    def _validate_y(self, y, n_samples):
        """The label frame, or None when ``y`` carries no labels and the calibrator can do without."""
        if has_labels(y):
            return check_labels(y, n_samples)
        if self._requires_labels:
            if y is None:
                raise LabelError(
                    f"{type(self).__name__} requires y to be passed, but the target y is None: it needs labelled "
                    f"calibration motions; pass the recording's label DataFrame (see glove_estimators.check_labels)")
            if not isinstance(y, pd.DataFrame):
                raise LabelError(
                    f"{type(self).__name__} needs labelled calibration motions: y must be the label DataFrame of "
                    f"the recording (see glove_estimators.check_labels), got {type(y).__name__}")
        if isinstance(y, pd.DataFrame):
            check_labels(y, n_samples)  # a frame that tries to be labels but is not: say why
        return None  # as in sklearn's unsupervised transformers, a plain array y is ignored

    # -- ownership -----------------------------------------------------------

    def _resolve_layout(self, names, n_features) -> GloveLayout | None:
        if isinstance(self.layout, GloveLayout) or self.layout in LAYOUTS:
            return get_layout(self.layout)
        if self.layout != "auto":
            raise ValueError(f"layout must be 'auto', a GloveLayout or one of {', '.join(LAYOUTS)}; "
                             f"got {self.layout!r}")
        if names is not None:
            known = [n for n in names if any(n in lay for lay in LAYOUTS.values())]
            return layout_for_columns(known) if known else None
        return layout_for_width(n_features)

    def _owned_columns(self, n_features) -> list[OwnedColumn]:
        """Which columns this calibrator converts: its family's, as GloveLayout.owned_by says."""
        names = getattr(self, "feature_names_in_", None)
        names = None if names is None else [str(n) for n in names]
        layout = self._resolve_layout(names, n_features)

        def identity(j):
            if names is not None:
                return names[j] if layout is not None and names[j] in layout else None
            if layout is not None and layout.n_sensors == n_features:
                return layout.names[j]
            return None

        owned_kind = set(layout.owned_by(self._owner)) if layout is not None else set()
        if self.sensors is None:
            positions = [j for j in range(n_features) if identity(j) in owned_kind]
            if not positions:
                where = f"layout {layout.name!r}" if layout is not None else "any known glove layout"
                raise ValueError(
                    f"{type(self).__name__} found no column of X that is a {self._owner} sensor of {where}; "
                    f"name the columns after the sensors (e.g. 'index_mpj') or pass sensors=[...]")
        else:
            positions = [self._position_of(s, names, n_features) for s in self.sensors]
            if len(set(positions)) != len(positions):
                raise ValueError(f"sensors={list(self.sensors)!r} names a column twice")
            for j in positions:
                if identity(j) is not None and identity(j) not in owned_kind:
                    raise ValueError(
                        f"column {identity(j)!r} is not a {self._owner} sensor, so {type(self).__name__} does not "
                        f"own it; own sensors: {', '.join(sorted(owned_kind))}")
        overrides = getattr(self, "limits", None) or {}
        owned = []
        for j in positions:
            sensor = identity(j)
            column = names[j] if names is not None else f"x{j}"
            template, direction = (sensor, layout[sensor].direction) if sensor else GENERIC_SENSOR[self._owner]
            limits = overrides.get(sensor or column, overrides.get(j, (DEFAULT_LIMITS[template].low,
                                                                         DEFAULT_LIMITS[template].high)))
            owned.append(OwnedColumn(j, column, sensor, direction, (float(limits[0]), float(limits[1]))))
        return owned

    def _position_of(self, sensor, names, n_features):
        if isinstance(sensor, (int, np.integer)) and not isinstance(sensor, bool):
            if not 0 <= sensor < n_features:
                raise ValueError(f"sensors= position {sensor} is out of range for X with {n_features} columns")
            return int(sensor)
        if names is None:
            raise ValueError(f"sensors= names {sensor!r}, but X has no column names; pass a DataFrame or positions")
        if sensor not in names:
            raise ValueError(f"sensors= names {sensor!r}, which is not a column of X; columns: {', '.join(names)}")
        return names.index(sensor)

    def _record_ownership(self, owned):
        self.columns_ = np.array([c.position for c in owned], dtype=np.intp)
        self.sensors_ = [c.column for c in owned]
        layout = self._resolve_layout(getattr(self, "feature_names_in_", None), self.n_features_in_)
        self.layout_ = layout.name if layout is not None else None

    # -- transform -------------------------------------------------------------

    def transform(self, X):
        """Convert the owned columns to degrees; pass the others through.

        Parameters
        ----------
        X : array-like or DataFrame of shape (n_samples, n_features)
            Readings with the columns seen in ``fit``.

        Returns
        -------
        ndarray or DataFrame of shape (n_samples, n_features)
            float32 input gives float32 output (computed in float64, rounded
            once); any other input gives float64. A DataFrame with
            ``set_output(transform="pandas")``.
        """
        check_is_fitted(self)
        X = self._validate_X(X, reset=False)
        return self._transform_array(X)

    def _transform_array(self, X: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError


def _refuse_non_finite(X, names, index):
    """Name the column and row of the first NaN or inf, which sklearn's own message does not."""
    if X.size == 0 or np.isfinite(X.sum()):  # one pass: a NaN or inf makes the sum non-finite
        return
    bad = ~np.isfinite(X)  # the sum may also have overflowed: look properly
    if bad.any():
        row, col = np.argwhere(bad)[0]
        column = repr(str(names[col])) if names is not None else f"{col}"
        where = f"row {row}" + (f", index {index[row]!r}" if index is not None else "")
        raise ValueError(
            f"Input X contains NaN or inf in column {column} (first at {where}); {int(bad.sum())} value(s) in "
            f"all. Drop or interpolate those samples before calibrating")


def reading_resolution(values: np.ndarray) -> float:
    """The smallest difference between two distinct readings: one count of a quantised glove.

    It does not depend on the order of the samples, so neither do the fits
    that use it to refuse a sensor that never moved.
    """
    steps = np.diff(np.unique(values))
    return float(steps.min()) if len(steps) else 0.0
