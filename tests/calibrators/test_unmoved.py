"""Sensors the recording never moved: a documented fallback with one warning, or a refusal on request."""

import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.model_selection import GroupKFold

from glove_estimators import (
    CalibrationError, LinearAbductionCalibrator, LinearFlexCalibrator, RegressionCalibrator, comparison_pipelines,
    get_layout,
)
from glove_estimators.calibrators import CalibrationWarning
from glove_estimators.evaluation import RepetitionSplit
from glove_estimators.protocol import CONTACT_MOTIONS, PROTOCOL, WEDGE_MOTIONS, protocol_step

#: Everything but the fingers: what a user who follows the old protocol never moves.
STILL = ("wrist_pitch", "wrist_yaw", "thumb_rotation", "thumb_mpj", "thumb_ij", "thumb_abduction", "palm_arch")
NEW_STEPS = ("thumb_out", "thumb_across", "wrist_down", "wrist_sideways")


#: The still session's motions: the protocol but its thumb-fingertip contacts, which a thumb held still cannot make
#: (the simulator would search each frame in vain for a touching pose) and which none of these calibrators reads.
STILL_MOTIONS = tuple(dict.fromkeys(step.motion for step in PROTOCOL if step.motion not in CONTACT_MOTIONS))


@pytest.fixture(scope="module")
def still_session(simulated_recording):
    return simulated_recording(seed=3, n_repetitions=5, still=STILL, include=STILL_MOTIONS)


def calibration_warnings(caught):
    return [w for w in caught if issubclass(w.category, CalibrationWarning)]


def fit_warning(estimator, X, y):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        estimator.fit(X, y)
    return calibration_warnings(caught)


def folds(X, y):
    """Every fold of RepetitionSplit, and of GroupKFold over repetitions with the wedges taken out of training."""
    wedge = y["motion"].isin(WEDGE_MOTIONS).to_numpy()
    for k, (train, _) in enumerate(RepetitionSplit(5).split(X, y)):
        yield f"RepetitionSplit fold {k}", train
    for k, (train, _) in enumerate(GroupKFold(n_splits=5).split(X, y, groups=y["repetition"])):
        yield f"GroupKFold fold {k}", train[~wedge[train]]


@pytest.mark.parametrize("method", ["linear", "regression", "isosurface"])
def test_every_comparison_pipeline_fits_every_fold_of_a_session_without_wrist_thumb_or_palm(still_session, method):
    X, y = still_session
    pipeline = comparison_pipelines(lut_resolution=16)[method]
    n_folds = 0
    for fold, train in folds(X, y):
        fitted = clone(pipeline)
        caught = fit_warning(fitted, X.iloc[train], y.iloc[train])
        # One warning per fit, from the step that owns those sensors, naming each of them.
        assert len(caught) == 1, (fold, [str(w.message) for w in caught])
        message = str(caught[0].message)
        for sensor in STILL:
            assert sensor in message, (fold, sensor, message)
        assert "on_unmoved='raise'" in message and "'wrist_down'" in message
        owner = next(s for _, s in fitted.steps if isinstance(s, (LinearFlexCalibrator, RegressionCalibrator)))
        for sensor in STILL:
            assert owner.points_[sensor]["source"] == "default_gain", (fold, sensor)
        angles = fitted.transform(X.iloc[train])
        assert np.isfinite(angles.to_numpy()).all()
        # The still joints read about their rest angle, 0: the fallback line goes through the median reading.
        for sensor in STILL:
            assert abs(np.median(angles[sensor])) < 1.0, (fold, sensor)
        n_folds += 1
    assert n_folds == 10


@pytest.fixture(scope="module")
def old_protocol_session(simulated_session):
    """A recording without the thumb and wrist steps, like every recording made before them."""
    X, y = simulated_session(seed=5, n_repetitions=5)
    keep = ~y["motion"].isin(NEW_STEPS).to_numpy()
    return X[keep], y[keep]


@pytest.mark.parametrize("method", ["linear", "regression", "isosurface"])
def test_a_recording_without_the_thumb_and_wrist_steps_fits_every_fold(old_protocol_session, method):
    X, y = old_protocol_session
    for fold, train in folds(X, y):
        fitted = clone(comparison_pipelines(lut_resolution=16)[method])
        caught = fit_warning(fitted, X.iloc[train], y.iloc[train])
        # Only the wrist fell back: the rest of the hand moves in the fist, the contacts and free movement.
        assert len(caught) == 1, fold
        names = str(caught[0].message).split("cannot set a line: ")[1].split(".")[0]
        assert names == "wrist_pitch, wrist_yaw", (fold, names)
        assert np.isfinite(fitted.transform(X.iloc[train]).to_numpy()).all()


def test_the_fallback_line_is_the_default_gain_through_the_median_reading(still_session):
    X, y = still_session
    layout = get_layout("cyberglove_22")
    calib = LinearFlexCalibrator()
    fit_warning(calib, X, y)
    for sensor in STILL:
        point = calib.points_[sensor]
        k = calib.sensors_.index(sensor)
        assert point["source"] == "default_gain"
        assert point["gain_counts_per_degree"] == layout.default_gain_of(sensor)
        assert point["readings"] == [float(np.median(X[sensor]))]
        assert point["angles"] == [0.0]  # the flat posture's nominal angle
        assert calib.slope_[k] == pytest.approx(layout[sensor].direction / layout.default_gain_of(sensor))
        assert calib.slope_[k] * point["readings"][0] + calib.intercept_[k] == pytest.approx(0.0, abs=1e-9)
        assert "record the protocol step" in point["reason"]


def test_the_fallback_maps_the_median_to_the_flat_postures_own_nominal_angle(still_session):
    X, y = still_session
    y = y.copy()
    y.loc[(y["motion"] == "flat").to_numpy(), "wrist_pitch"] = 10.0  # a forearm rest that tilts the hand
    calib = LinearFlexCalibrator()
    fit_warning(calib, X, y)
    assert calib.points_["wrist_pitch"]["angles"] == [10.0]


def test_a_fit_that_needs_no_fallback_warns_nothing(simulated_session):
    X, y = simulated_session(seed=1, n_repetitions=1)
    for calib in (LinearFlexCalibrator(), LinearAbductionCalibrator(), RegressionCalibrator()):
        assert fit_warning(calib, X, y) == [], type(calib).__name__
    # The thumb and wrist steps give those joints their two labelled points.
    calib = LinearFlexCalibrator().fit(X, y)
    for sensor, step in (("thumb_abduction", "thumb_out"), ("thumb_rotation", "thumb_across"),
                         ("wrist_pitch", "wrist_down"), ("wrist_yaw", "wrist_sideways")):
        assert calib.points_[sensor]["source"] == "labels"
        assert calib.points_[sensor]["postures"] == ["flat", step]
        assert calib.points_[sensor]["angles"] == [0.0, protocol_step(step).nominal[sensor]]


# -- on_unmoved="raise": every place where the readings cannot set a line --------------------

def test_raise_refuses_a_sensor_that_barely_moved(still_session):
    X, _ = still_session
    with pytest.raises(CalibrationError, match=r"sensor 'wrist_pitch' barely moved.*record the protocol step "
                                               r"'wrist_down' \(Rest your forearm"):
        LinearFlexCalibrator(on_unmoved="raise", sensors=["wrist_pitch"]).fit(X)


def test_raise_refuses_two_labelled_postures_too_close_together(still_session):
    X, y = still_session
    with pytest.raises(CalibrationError, match=r"'flat' and 'fist' readings .* lie closer than 3x its noise"):
        LinearFlexCalibrator(on_unmoved="raise", sensors=["thumb_mpj"]).fit(X, y)


def test_raise_refuses_a_regression_with_no_spread_in_its_readings(still_session):
    X, y = still_session
    with pytest.raises(CalibrationError, match=r"sensor 'palm_arch': its labelled samples span 30 degrees but its "
                                               r"readings barely change"):
        RegressionCalibrator(on_unmoved="raise", sensors=["palm_arch"]).fit(X, y)


def test_raise_refuses_an_abduction_sensor_that_did_not_spread(simulated_session):
    X, y = simulated_session(seed=0, n_repetitions=1, still=("middle_index_abduction",))
    with pytest.raises(CalibrationError, match=r"'middle_index_abduction'.*'flat' and 'spread'.*record the "
                                               r"protocol step 'spread'"):
        LinearAbductionCalibrator(on_unmoved="raise").fit(X, y)
    calib = LinearAbductionCalibrator()
    caught = fit_warning(calib, X, y)
    assert len(caught) == 1 and "middle_index_abduction" in str(caught[0].message)
    assert calib.points_["middle_index_abduction"]["gain_counts_per_degree"] == 3.5
    assert calib.points_["ring_middle_abduction"]["source"] == "labels"


def test_on_unmoved_is_validated(simulated_session):
    X, y = simulated_session(seed=0, n_repetitions=1)
    with pytest.raises(ValueError, match="on_unmoved"):
        LinearFlexCalibrator(on_unmoved="ignore").fit(X, y)


# -- thresholds mean the same joint motion on 8-bit and 12-bit gloves ------------------------

def test_a_still_sensor_of_a_12_bit_glove_falls_back_as_on_an_8_bit_one(simulated_session):
    # On a 12-bit glove the noise alone spans dozens of counts, far more than 5 reading steps.
    for layout in ("cyberglove_22", "5dt_16"):
        X, y = simulated_session(layout, seed=0, n_repetitions=1, still=("wrist_pitch",))
        calib = LinearFlexCalibrator()
        caught = fit_warning(calib, X, None)
        assert len(caught) == 1, layout
        assert str(caught[0].message).split("cannot set a line: ")[1].startswith("wrist_pitch."), layout
        gain = get_layout(layout).default_gain_of("wrist_pitch")
        assert calib.points_["wrist_pitch"]["gain_counts_per_degree"] == gain
    assert get_layout("5dt_16").default_gain_of("wrist_pitch") == 16 * get_layout("cyberglove_22").default_gain_of(
        "wrist_pitch")


def test_every_protocol_step_a_two_point_fit_reads_has_a_nominal_angle_for_a_joint_it_moves():
    for step in PROTOCOL:
        if "LinearFlexCalibrator" in step.used_by and step.motion != "flat":
            assert set(step.moves) & set(step.nominal), step.name
