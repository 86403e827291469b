"""Re-zeroing after a new donning: offsets move, gains stay, accuracy comes back."""

import numpy as np
import pandas as pd
import pytest

from glove_estimators import comparison_pipelines
from glove_estimators.calibrators import rezero
from glove_estimators.evaluation import abduction_errors
from glove_estimators.recordings import WEDGE_MOTIONS, ZERO_MOTIONS


@pytest.fixture(scope="module")
def session(simulated_session):
    X, y = simulated_session(seed=2, n_repetitions=2, physics="v2")  # the physics the thresholds were measured on
    train = ((y["repetition"] == 0) & ~y["motion"].isin(WEDGE_MOTIONS)).to_numpy()
    test = (y["repetition"] == 1).to_numpy()
    return X[train], y[train], X[test], y[test]


def shifted(X, rng):
    """The same hand in a glove that sits differently: every sensor offset moves by several counts.

    The abduction sensors read lower, which every calibration takes for more spread.
    """
    offsets = pd.Series(rng.uniform(-8, 8, X.shape[1]), index=X.columns)
    offsets[[c for c in X.columns if c.endswith("_abduction") and c != "thumb_abduction"]] = -20.0
    return (X + offsets).clip(1, 254), offsets


@pytest.mark.parametrize("method", ["linear", "regression", "isosurface"])
def test_rezero_recovers_the_offsets_and_the_accuracy(session, method):
    X_train, y_train, X_test, y_test = session
    pipe = comparison_pipelines(lut_resolution=32)[method].fit(X_train, y_train)
    baseline = abduction_errors(pipe.transform(X_test), y_test, ZERO_MOTIONS)["rmse"].mean()
    X_moved, offsets = shifted(X_test, np.random.default_rng(7))
    broken = abduction_errors(pipe.transform(X_moved), y_test, ZERO_MOTIONS)["rmse"].mean()
    flat = X_moved[(y_test["motion"] == "flat").to_numpy()]

    fixed, drift = rezero(pipe, flat)
    _, drift_before = rezero(pipe, X_test[(y_test["motion"] == "flat").to_numpy()])

    unshifted, _ = rezero(pipe, X_test[(y_test["motion"] == "flat").to_numpy()])

    repaired = abduction_errors(fixed.transform(X_moved), y_test, ZERO_MOTIONS)["rmse"].mean()
    assert broken > baseline + 1.0, "the shift must hurt, or the test proves nothing"
    # The shift is undone: the same accuracy as re-zeroing the glove that did not move.
    assert repaired == pytest.approx(
        abduction_errors(unshifted.transform(X_test), y_test, ZERO_MOTIONS)["rmse"].mean(), abs=0.05)
    # A line through every sample does not read the flat posture as 0, so re-zeroing it costs a little.
    assert repaired < baseline + (1.0 if method == "regression" else 0.5)
    first_step_sensors = [s for s in drift.index if drift.loc[s, "step"] == type(pipe.steps[0][1]).__name__]
    # The first step sees raw counts, so the shift adds the applied offset to the drift it reports
    # (which, unshifted, is how this repetition's flat differs from the training one).
    for sensor in first_step_sensors:
        measured = drift.loc[sensor, "drift"] - drift_before.loc[sensor, "drift"]
        assert abs(measured - offsets[sensor]) < 1.0


def test_rezero_leaves_the_original_untouched(session):
    X_train, y_train, X_test, _ = session
    pipe = comparison_pipelines(lut_resolution=16)["isosurface"].fit(X_train, y_train)
    before = pipe.transform(X_test).to_numpy().copy()
    rezero(pipe, X_test.iloc[:50] + 3.0)
    assert np.array_equal(pipe.transform(X_test).to_numpy(), before)


def test_rezero_refuses_an_empty_flat_recording(session):
    X_train, y_train, _, _ = session
    pipe = comparison_pipelines(lut_resolution=16)["linear"].fit(X_train, y_train)
    with pytest.raises(ValueError, match="flat posture"):
        rezero(pipe, X_train.iloc[:0])
