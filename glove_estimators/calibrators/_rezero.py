"""Re-zeroing a saved calibration after the glove was taken off and put back on."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd
from sklearn.utils.validation import check_is_fitted

from ..maths import bilinear_coefficients, lut_lookup
from .._pipeline import pipeline_steps
from ._isosurface import IsosurfaceAbductionCalibrator
from ._linear import _LinearCalibrator
from ._thumb import ThumbContactCalibrator


def rezero(calibration, X_flat, flat_angles=None):
    """Update a calibration's offsets from a few seconds of the ``flat`` posture.

    A new donning shifts every sensor's offset while its gain stays nearly
    the same. ``rezero`` keeps the gains and moves the offsets so that the
    flat posture reads its flat angles again: for a linear calibrator, the
    line's intercept; for the isosurface, the LUT's domain by the drift of the
    two flex neighbours (the surface's origin is the flat posture) and its
    values by the abduction sensor's drift. A
    :class:`~glove_estimators.ThumbContactCalibrator` keeps its map: it
    maps the thumb's two-point angles, whose offsets the flex step before it
    re-zeroes (``flat_angles`` of a thumb sensor are that step's output);
    it adds no row to ``drift``.

    Parameters
    ----------
    calibration : fitted calibrator or Pipeline of calibrators
        Not changed; a re-zeroed copy is returned.
    X_flat : DataFrame
        Raw readings of the flat posture (fingers straight and together,
        thumb alongside, wrist straight), a few seconds are enough.
    flat_angles : dict, optional
        Angles of that posture in degrees, ``{sensor: angle}``; 0 for every
        sensor by default.

    Returns
    -------
    calibration : the re-zeroed copy
    drift : pandas.DataFrame
        Per sensor, the ``step`` that owns it and how far its flat reading had
        drifted (``drift``, in that step's input units: counts for the first
        step) and in degrees (``drift_deg``).

    Examples
    --------
    >>> from glove_estimators import comparison_pipelines, simulate_session
    >>> from glove_estimators.calibrators import rezero
    >>> X, y = simulate_session(seed=0, n_repetitions=1)
    >>> pipe = comparison_pipelines(lut_resolution=16)["linear"].fit(X, y)
    >>> flat = X[(y["motion"] == "flat").to_numpy()] + 6.0     # the glove sits differently now
    >>> fixed, drift = rezero(pipe, flat)
    >>> round(float(drift.loc["index_mpj", "drift"]), 1)
    6.0
    >>> bool(abs(fixed.transform(flat)["index_mpj"].median()) < 1e-9)
    True
    """
    check_is_fitted(calibration)
    if not isinstance(X_flat, pd.DataFrame) or len(X_flat) == 0:
        raise ValueError("X_flat must be a non-empty DataFrame of readings of the flat posture")
    flat_angles = flat_angles or {}
    updated = copy.deepcopy(calibration)
    data, rows = X_flat, []
    for step in pipeline_steps(updated):
        if isinstance(step, _LinearCalibrator):
            rows += _rezero_linear(step, _flat_medians(step, data), flat_angles)
        elif isinstance(step, IsosurfaceAbductionCalibrator):
            rows += _rezero_isosurface(step, _flat_medians(step, data), flat_angles)
        elif isinstance(step, ThumbContactCalibrator):
            pass  # its map acts on the thumb angles the step before it re-zeroed; a donning does not change it
        else:
            raise TypeError(f"rezero knows glove_estimators calibrators, not {type(step).__name__}")
        data = step.transform(data)
        if not isinstance(data, pd.DataFrame):
            data = pd.DataFrame(data, columns=X_flat.columns, index=X_flat.index)
    drift = pd.DataFrame(rows, columns=["sensor", "step", "drift", "drift_deg"]).set_index("sensor")
    return updated, drift


def _flat_medians(step, data):
    """Per column, the median reading of the flat posture as ``step`` sees it (its readings checked)."""
    return np.median(step._validate_X(data).astype(np.float64), axis=0)


def _rezero_linear(step, medians, flat_angles):
    rows = []
    for k, (position, sensor) in enumerate(zip(step.columns_, step.sensors_, strict=True)):
        reads_as = step.intercept_[k] + step.slope_[k] * medians[position]
        error = reads_as - flat_angles.get(sensor, 0.0)
        step.intercept_[k] -= error
        rows.append((sensor, type(step).__name__, error / step.slope_[k], error))
    return rows


def _rezero_isosurface(step, medians, flat_angles):
    rows = []
    for k, (position, sensor) in enumerate(zip(step.columns_, step.sensors_, strict=True)):
        left, right = step.neighbour_columns_[k]
        flex_drift = medians[[left, right]] - step.origins_[k]
        step.domains_[k] += np.repeat(flex_drift, 2)
        # At the flat posture's abduction, S0 - s_abd must equal angle / gain.
        s0 = float(lut_lookup(step.luts_[k], step.domains_[k], medians[left], medians[right]))
        target = flat_angles.get(sensor, 0.0) / step.gain_at(k, medians[left], medians[right])
        error = (s0 - medians[position]) - target
        step.luts_[k] -= error
        step.lut_coefficients_[k] = bilinear_coefficients(step.luts_[k])
        for j in np.flatnonzero(step.wedge_sensors_ == k):  # an offset moves the wedge surface with S0
            step.wedge_luts_[j] -= error
            step.wedge_lut_coefficients_[j] = bilinear_coefficients(step.wedge_luts_[j])
        step.origins_[k] += flex_drift
        rows.append((sensor, type(step).__name__, -error, error * step.gains_[k]))
    return rows
