"""A calibration's keypoints come from its own fitted hand: the thumb pipeline's contacts close in them."""

import numpy as np
import pandas as pd
import pytest

from glove_estimators import calibrated_pose, comparison_pipelines
from glove_estimators.evaluation import contact_gaps, fitted_hand
from glove_estimators.hand import KEYPOINT_NAMES


@pytest.fixture(scope="module")
def thumb(simulated_session):
    X, y = simulated_session(seed=1, n_repetitions=1)
    return comparison_pipelines(lut_resolution=16, include_thumb=True)["thumb"].fit(X, y), X, y


def test_a_thumb_index_contact_frame_has_keypoints_4_and_8_as_far_apart_as_contact_gaps_says(thumb):
    calib, X, y = thumb
    rows = np.flatnonzero(((y["motion"] == "contact") & (y["finger"] == "index")).to_numpy())[::25]
    assert len(rows) >= 3
    points = calibrated_pose(calib, X.iloc[rows]).keypoints()
    apart_mm = 1000 * np.linalg.norm(points[:, 4] - points[:, 8], axis=-1)
    angles = calib.transform(X.iloc[rows])
    for k, row in enumerate(rows):
        table = contact_gaps(angles.iloc[[k]], y.iloc[[row]], hand=fitted_hand(calib))
        gap = table.loc[(table["finger"] == "index") & (table["motion"] == "contact"), "mean_gap_mm"].item()
        assert apart_mm[k] == pytest.approx(gap, abs=1e-9)
    assert apart_mm.max() < 15  # the thumb calibration closes the contact (to millimetres, not centimetres)


def test_the_keypoints_are_drawn_in_the_fitted_hand_not_the_default_one(thumb):
    _, X, y = thumb
    # The thumb step no longer fits a link scale (issue 17); one given to it makes its hand differ from the default.
    calib = comparison_pipelines(lut_resolution=16, include_thumb=True)["thumb"].set_params(
        thumbcontactcalibrator__hand_scale=1.05).fit(X, y)
    hand = fitted_hand(calib)
    points = calibrated_pose(calib, X.iloc[:20]).keypoints()
    index = KEYPOINT_NAMES.index("index_mcp")
    lengths = np.linalg.norm(np.diff(points[:, index:index + 4], axis=1), axis=-1) * 1000
    np.testing.assert_allclose(lengths[0], hand._links("index"), rtol=0, atol=1e-9)
    assert not np.allclose(hand._links("index"), np.array([46.6, 27.2, 18.4]))  # the thumb step's hand scaled the links


def test_a_left_recording_gives_left_hand_keypoints(simulated_session):
    X, y = simulated_session(seed=0, n_repetitions=1, handedness="left")
    calib = comparison_pipelines()["linear"].fit(X, y)
    points = calibrated_pose(calib, X.iloc[:5]).keypoints()
    assert (points[:, KEYPOINT_NAMES.index("index_mcp"), 1] < points[:, KEYPOINT_NAMES.index("pinky_mcp"), 1]).all()


def test_a_map_to_other_programs_dofs_has_no_keypoints(simulated_session):
    from glove_estimators import LinearMapCalibrator

    X = pd.DataFrame(np.random.default_rng(0).uniform(50, 200, (30, 22)),
                     columns=simulated_session(seed=0, n_repetitions=1)[0].columns)
    graspit_like = LinearMapCalibrator().set_output(transform="pandas").fit(
        X, pd.DataFrame({"d0": X["index_mpj"] * 0.5, "d1": X["ring_mpj"]}))
    with pytest.raises(ValueError, match="none of the hand model's angles"):
        calibrated_pose(graspit_like, X)
