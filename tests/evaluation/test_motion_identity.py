"""A motion is (motion, pair, finger, repetition, nominal angle): wedges at different angles stay apart."""

import numpy as np
import pytest

from glove_estimators import RegressionCalibrator
from glove_estimators.calibrators._linear import _equal_motion_weights
from glove_estimators.evaluation import RepetitionSplit, abduction_errors, calibrated_frame, compare
from glove_estimators.protocol import WEDGE_MOTIONS, ZERO_MOTIONS, motion_groups, select
from glove_estimators.calibrators import IsosurfaceAbductionCalibrator

ANGLES = (25.0, 12.5, 30.0)


@pytest.fixture(scope="module")
def session(simulated_session):
    return simulated_session(seed=3, n_repetitions=2, wedge_angles=ANGLES)


def test_each_wedge_angle_is_its_own_motion(session):
    _, y = session
    groups = motion_groups(y)
    wedge = select(y, "wedge_both", pair="middle_ring") & (y["repetition"] == 0).to_numpy()
    assert len(np.unique(groups[wedge])) == len(ANGLES)
    flat = select(y, "flat")
    assert len(np.unique(groups[flat])) == 2  # one per repetition


def test_equal_motion_weights_give_every_wedge_angle_the_same_weight(session):
    _, y = session
    weights = _equal_motion_weights(y)
    groups = motion_groups(y)
    np.testing.assert_allclose(np.bincount(groups, weights=weights), 1.0)


def test_the_wedge_scorers_and_compare_keep_the_angles_apart(session):
    X, y = session
    calib = IsosurfaceAbductionCalibrator(lut_resolution=32).set_output(transform="pandas")
    train = ~y["motion"].isin(WEDGE_MOTIONS).to_numpy()
    angles = calibrated_frame(calib.fit(X[train], y[train]), X)
    table = abduction_errors(angles, y, WEDGE_MOTIONS)
    assert sorted(table["angle"].unique()) == sorted(ANGLES)
    assert len(table) == 3 * 3 * len(ANGLES)
    both = compare({"iso": IsosurfaceAbductionCalibrator(lut_resolution=32)}, X, y, cv=RepetitionSplit(2))
    wedges = both[both["motion"].isin(WEDGE_MOTIONS)]
    assert sorted(wedges["angle"].unique()) == sorted(ANGLES)
    assert (both.loc[both["motion"].isin(ZERO_MOTIONS), "angle"] == 0.0).all()
