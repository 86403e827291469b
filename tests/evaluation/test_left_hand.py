"""A left-hand recording goes through every comparison pipeline, the thumb's and the contact gaps as a left hand.

The recording's metadata (``X.attrs``) must reach every step: in the pandas
output of the step before it, and, when the steps give arrays (no
``set_output``), through the ``y.attrs`` every step is fitted with.
"""

import numpy as np
import pytest

from glove_estimators import comparison_pipelines, read_recording, write_recording
from glove_estimators.calibrators import transform_in_chunks
from glove_estimators.evaluation import contact_gaps, fitted_hand, recording_handedness
from glove_estimators.plotting import plot_thumb_contacts
from glove_estimators.hand import HandModel

METHODS = ("linear", "regression", "isosurface", "thumb")


def _pipelines():
    """The comparison pipelines, the thumb's fitted on 10 frames a step: the hand, not the gaps, is tested here."""
    pipelines = comparison_pipelines(lut_resolution=8, include_thumb=True)
    pipelines["thumb"].set_params(thumbcontactcalibrator__max_frames_per_step=10)
    return pipelines


@pytest.fixture(scope="module")
def left_session(simulated_session):
    return simulated_session(seed=5, n_repetitions=1, handedness="left")


@pytest.fixture(scope="module")
def left_recording(tmp_path_factory, left_session):
    """The left-hand session written and read back: its metadata in X.attrs and y.attrs, as the file holds it."""
    path = write_recording(tmp_path_factory.mktemp("left") / "left.csv", *left_session)
    recording = read_recording(path)
    return recording.X, recording.y


@pytest.fixture(scope="module")
def thumb_pipeline(left_session):
    return _pipelines()["thumb"].fit(*left_session)


@pytest.mark.parametrize("method", METHODS)
def test_every_step_of_every_pipeline_passes_the_recording_metadata_on(left_session, thumb_pipeline, method):
    X, y = left_session
    pipe = thumb_pipeline if method == "thumb" else _pipelines()[method].fit(X, y)
    data = X
    for step in pipe:
        data = step.transform(data)
        assert data.attrs == X.attrs and data.attrs is not X.attrs, type(step).__name__
    assert pipe.transform(X).attrs["handedness"] == "left"
    if method != "thumb":  # fit_transform fits again: once is enough for the slow one
        assert pipe.fit_transform(X, y).attrs["handedness"] == "left"
    assert transform_in_chunks(pipe, X, chunk_rows=500).attrs == X.attrs


@pytest.mark.parametrize("output", ["pandas", "default"])
@pytest.mark.parametrize("source", ["simulated", "read back"])
def test_the_thumb_pipeline_fits_a_left_hand_with_and_without_pandas_output(left_session, left_recording, output,
                                                                            source):
    X, y = left_session if source == "simulated" else left_recording
    pipe = _pipelines()["thumb"].set_output(transform=output).fit(X, y)
    thumb = pipe[-1]
    assert thumb.handedness_ == "left"
    assert thumb.hand_model().handedness == "left" and fitted_hand(pipe).handedness == "left"
    assert all(step.layout_ == "cyberglove_22" for step in pipe)
    angles = pipe.transform(X)
    assert isinstance(angles, np.ndarray) == (output == "default")


def test_a_step_given_an_array_without_a_hand_in_y_takes_the_layouts(left_session):
    X, y = left_session
    pipe = _pipelines()["thumb"].set_output(transform="default")
    y_without = y.copy()
    y_without.attrs = {}
    assert pipe.fit(X, y_without)[-1].handedness_ == "right"  # nothing says left: the layout's hand


def test_the_contact_gaps_of_a_left_hand_are_measured_in_the_left_fitted_hand(left_session, thumb_pipeline):
    X, y = left_session
    angles = thumb_pipeline.transform(X)
    assert recording_handedness(y, angles) == "left"
    hand = fitted_hand(thumb_pipeline)
    assert hand.handedness == "left" and hand == thumb_pipeline[-1].hand_model()
    measured = contact_gaps(angles, y, hand=hand)
    assert np.isfinite(measured["mean_gap_mm"]).all() and (measured["n"] > 0).all()
    # The labels without their metadata: the angles' attrs still say which hand.
    y_without = y.copy()
    y_without.attrs = {}
    assert recording_handedness(y_without, angles) == "left"
    by_default = contact_gaps(angles, y_without)
    in_left = contact_gaps(angles, y_without, hand=HandModel(handedness="left"))
    np.testing.assert_array_equal(by_default["mean_gap_mm"].to_numpy(), in_left["mean_gap_mm"].to_numpy())


def test_a_left_hand_is_drawn_as_a_left_hand(left_session, thumb_pipeline):
    X, y = left_session
    angles = thumb_pipeline.transform(X)

    def thumb_side(fig):
        """Per panel, the mean of the thumb chain's first plot coordinate: the palm's y, + towards a right thumb."""
        sides = []
        for ax in fig.axes:
            thumb = next(line for line in ax.lines if line.get_color() == "tab:red")
            sides.append(float(np.mean(thumb.get_data_3d()[0])))
        return np.array(sides)

    left = thumb_side(plot_thumb_contacts({"thumb": angles}, y, fingers=("index", "ring")))
    fitted = thumb_side(plot_thumb_contacts({"thumb": angles}, y, hand=fitted_hand(thumb_pipeline),
                                            fingers=("index", "ring")))
    right = thumb_side(plot_thumb_contacts({"thumb": angles}, y, hand=HandModel(), fingers=("index", "ring")))
    assert (left < 0).all() and (fitted < 0).all() and (right > 0).all()
