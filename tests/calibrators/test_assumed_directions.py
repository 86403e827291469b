"""The two-point step names the sensors whose direction it took from the layout, and the steps that would measure it.

Without the protocol's optional thumb and wrist postures (a user who records only the paper's protocol), the
thumb rotation and abduction and the wrist get their second point from their reading extremes, and which extreme
is which comes from the layout: a glove whose sensor runs the other way would come out inverted. The fit's one
CalibrationWarning says so; a recording with those postures measures the directions and gets no such words.
"""

import warnings

import numpy as np
import pytest

from glove_estimators import CalibrationWarning, LinearFlexCalibrator
from glove_estimators.hand import get_layout

ASSUMED = ("thumb_rotation", "thumb_abduction", "wrist_pitch", "wrist_yaw")
STEPS = ("'thumb_out'", "'thumb_across'", "'wrist_down'", "'wrist_sideways'")


def fit_warnings(X, y, **params):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        calibrator = LinearFlexCalibrator(**params).fit(X, y)
    return calibrator, [str(w.message) for w in caught if issubclass(w.category, CalibrationWarning)]


@pytest.fixture(scope="module")
def paper_only(simulated_session):
    return simulated_session(seed=3, n_repetitions=1, thumb_and_wrist_steps=False)


def test_without_the_thumb_and_wrist_postures_one_warning_names_each_assumed_direction(paper_only):
    calibrator, messages = fit_warnings(*paper_only)
    assert len(messages) == 1
    message = messages[0]
    assert message.startswith("LinearFlexCalibrator: ")
    # The thumb's extremes mapped by the layout's direction; this user's wrist barely moved, so its line is the
    # layout's default gain (its direction the layout's too), named in the same warning.
    assumed = message[message.index("no labelled posture measures which way"):]
    for sensor in ("thumb_rotation", "thumb_abduction"):
        assert sensor in assumed and calibrator.points_[sensor]["source"] == "extremes"
    for sensor in ASSUMED:
        assert sensor in message and calibrator.points_[sensor]["source"] in ("extremes", "default_gain")
    for step in STEPS:
        assert step in message
    assert "angles come out inverted" in assumed
    # Sensors the labels do measure are not named.
    assert "palm_arch" not in message and "thumb_mpj" not in message


def test_with_the_postures_recorded_no_direction_is_assumed(simulated_session):
    X, y = simulated_session(seed=3, n_repetitions=1, thumb_and_wrist_steps=True)
    calibrator, messages = fit_warnings(X, y)
    assert messages == []
    assert {calibrator.points_[s]["source"] for s in ASSUMED} == {"labels"}


def test_an_unlabelled_fit_says_nothing_new(paper_only):
    X, _ = paper_only
    calibrator, messages = fit_warnings(X, None)
    # Without labels every line is the extremes by the layout's direction, as documented: nothing to say about
    # directions (this user's still wrist still falls back, and says so).
    assert calibrator.points_["thumb_rotation"]["source"] == "extremes"
    assert not any("no labelled posture measures" in message for message in messages)


def test_an_assumed_direction_and_an_unmoved_sensor_share_the_one_warning(paper_only):
    X, y = paper_only
    X = X.copy()
    X["index_dij"] = np.round(X["index_dij"].median())  # a sensor that never moved
    _, messages = fit_warnings(X, y)
    assert len(messages) == 1
    assert "cannot set a line: index_dij" in messages[0] and " And no labelled posture measures" in messages[0]


def test_a_reversed_thumb_sensor_on_a_paper_only_recording_is_named(simulated_session):
    """The glove of issue 17 whose thumb rotation runs the other way: never silently inverted."""
    X, y = simulated_session(seed=501, n_repetitions=1, physics="v5")
    corr = np.corrcoef(X["thumb_rotation"], y["true_thumb_rotation"])[0, 1]
    assert corr * get_layout("cyberglove_22")["thumb_rotation"].direction < 0  # it runs against the layout
    _, messages = fit_warnings(X, y)
    assert len(messages) == 1 and "thumb_rotation" in messages[0] and "'thumb_across'" in messages[0]
