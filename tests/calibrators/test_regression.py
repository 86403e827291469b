"""The regression baseline against least squares computed independently."""

import numpy as np
import pytest

from glove_estimators import RegressionCalibrator
from glove_estimators.protocol import TEST_MOTIONS


@pytest.fixture(scope="module")
def session(simulated_session):
    X, y = simulated_session(seed=9, n_repetitions=1)
    # No wedges, and no test motion: every fit holds those out (TEST_MOTIONS), so the independent lines must too.
    keep = ~(y["motion"].str.startswith("wedge") | y["motion"].isin(TEST_MOTIONS)).to_numpy()
    return X[keep], y[keep]


def least_squares_line(x, angle, weight):
    A = np.column_stack([x, np.ones_like(x)]) * np.sqrt(weight)[:, None]
    slope, intercept = np.linalg.lstsq(A, angle * np.sqrt(weight), rcond=None)[0]
    return slope, intercept


@pytest.mark.parametrize("weighting", ["sample", "motion"])
def test_lines_are_the_weighted_least_squares_lines(session, weighting):
    X, y = session
    calib = RegressionCalibrator(weighting=weighting).fit(X, y)
    groups = y.groupby(["motion", "pair", "finger", "repetition"]).ngroup().to_numpy()
    for sensor in ("middle_index_abduction", "index_mpj", "thumb_mpj"):
        known = np.isfinite(y[sensor].to_numpy(dtype=float))
        x, angle = X[sensor].to_numpy()[known], y[sensor].to_numpy(dtype=float)[known]
        if weighting == "sample":
            weight = np.ones_like(x)
        else:
            sizes = np.bincount(groups)[groups]  # samples in each sample's own motion
            weight = 1.0 / sizes[known]
        k = calib.sensors_.index(sensor)
        np.testing.assert_allclose((calib.slope_[k], calib.intercept_[k]), least_squares_line(x, angle, weight),
                                   rtol=1e-9, atol=1e-9)


def test_motion_weighting_lets_the_spread_posture_count(session):
    X, y = session
    k = RegressionCalibrator().fit(X, y).sensors_.index("pinky_ring_abduction")
    per_sample = RegressionCalibrator().fit(X, y).slope_[k]
    per_motion = RegressionCalibrator(weighting="motion").fit(X, y).slope_[k]
    # Abduction counts fall with spread: both slopes are negative, and the zero trajectories flatten
    # the per-sample line more.
    assert per_motion < per_sample < 0


def test_a_sensor_no_labelled_posture_moves_falls_back_to_its_extremes(session):
    # Without the thumb steps, no labelled posture moves thumb_rotation, though the fist and the contacts do.
    X, y = session
    keep = ~y["motion"].isin(("thumb_out", "thumb_across")).to_numpy()
    calib = RegressionCalibrator().fit(X[keep], y[keep])
    assert calib.points_["thumb_rotation"]["source"] == "extremes"
    assert calib.points_["index_mpj"]["source"] == "regression"


def test_the_thumb_and_wrist_steps_give_their_joints_a_regression_line(session):
    X, y = session
    calib = RegressionCalibrator().fit(X, y)
    for sensor in ("thumb_rotation", "thumb_abduction", "wrist_pitch", "wrist_yaw"):
        assert calib.points_[sensor]["source"] == "regression", sensor
