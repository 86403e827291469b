"""LinearAbductionCalibrator(second_point=...): the spread posture when measured, else the wedge's zero-flex end."""

import numpy as np
import pytest

from glove_estimators import LinearAbductionCalibrator
from glove_estimators.calibrators import CalibrationError
from glove_estimators.protocol import WEDGE_MOTIONS, select

SENSORS = ["middle_index_abduction", "ring_middle_abduction", "pinky_ring_abduction"]


@pytest.fixture(scope="module")
def session(simulated_session):
    X, y = simulated_session(seed=2, n_repetitions=1)
    unmeasured = y.copy()
    unmeasured.loc[select(y, "spread"), SENSORS] = np.nan
    return X, y, unmeasured


def test_auto_takes_the_measured_spread_and_otherwise_the_wedge(session):
    X, y, unmeasured = session
    measured = LinearAbductionCalibrator().fit(X, y)
    assert all(measured.points_[s]["postures"] == ["flat", "spread"] for s in SENSORS)
    wedge = LinearAbductionCalibrator().fit(X, unmeasured)
    assert all(wedge.points_[s]["postures"] == ["flat", "wedge"] for s in SENSORS)
    assert all(wedge.points_[s]["angles"][1] == 25.0 for s in SENSORS)
    np.testing.assert_array_equal(LinearAbductionCalibrator(second_point="wedge").fit(X, y).slope_, wedge.slope_)


def test_the_wedge_point_maps_the_straight_fingers_in_the_wedge_to_its_angle(session):
    X, y, unmeasured = session
    calib = LinearAbductionCalibrator(second_point="wedge").set_output(transform="pandas").fit(X, unmeasured)
    angles = calib.transform(X)
    for sensor, pair in zip(SENSORS, ("index_middle", "middle_ring", "ring_pinky"), strict=True):
        rows = select(y, WEDGE_MOTIONS, pair=pair)
        truth = y.loc[rows, "true_" + sensor].to_numpy()
        straight = y.loc[rows, [c for c in y.columns if c.startswith("true_") and c.endswith("_mpj")]].max(axis=1) < 5
        assert abs(np.median(angles.loc[rows, sensor].to_numpy()[straight] - truth[straight])) < 1.5, sensor


def test_spread_without_a_measured_angle_falls_back_and_wedge_without_wedges_is_refused(session):
    X, y, unmeasured = session
    calib = LinearAbductionCalibrator(second_point="spread").fit(X, unmeasured)
    assert all(calib.points_[s]["source"] == "extremes" for s in SENSORS)
    keep = ~y["motion"].isin(WEDGE_MOTIONS).to_numpy()
    with pytest.raises(CalibrationError, match="second_point='wedge' needs the wedge trajectories"):
        LinearAbductionCalibrator(second_point="wedge").fit(X[keep], unmeasured[keep])
    assert not hasattr(calib, "_readings")
