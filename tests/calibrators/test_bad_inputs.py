"""Bad inputs to the calibrators, each with the answer it must get: counts outside the glove's range,
labels of other rows, spikes in the training data, NaN from an earlier step, errors inside chunks."""

from __future__ import annotations

import copy
import pickle
import warnings

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_array_equal
from sklearn.pipeline import Pipeline

from glove_estimators import (
    IsosurfaceAbductionCalibrator, LabelError, LinearFlexCalibrator, comparison_pipelines, make_calibration_pipeline,
    rezero, transform_in_chunks,
)
from glove_estimators.calibrators import CountRangeWarning, ReadingError
from glove_estimators.io import LiveCalibrator

from .conftest import CALIBRATORS

ABDUCTION = ("middle_index_abduction", "ring_middle_abduction", "pinky_ring_abduction")
#: A column each calibrator converts, where a bad count must be caught.
CONVERTS = {"LinearFlexCalibrator": "index_pij", "LinearAbductionCalibrator": "ring_middle_abduction",
            "RegressionCalibrator": "index_pij", "IsosurfaceAbductionCalibrator": "ring_middle_abduction"}


@pytest.fixture(scope="module")
def session(simulated_session):
    X, y = simulated_session(seed=5, n_repetitions=1)
    learned = ~y["motion"].str.startswith("wedge").to_numpy()
    return X[learned], y[learned]


@pytest.fixture(scope="module")
def fitted(session):
    X, y = session
    return {name: make(out_of_range="raise").fit(X, y) for name, make in CALIBRATORS.items()}


def with_count(X, row, column, value):
    X = X.copy()
    X.iloc[row, X.columns.get_loc(column)] = value
    return X


# -- counts outside the layout's range ------------------------------------------------

OUT_OF_RANGE = [
    pytest.param(1e6, id="spike-1e6"), pytest.param(300.0, id="300"), pytest.param(-50.0, id="minus-50"),
    pytest.param(0.0, id="zero"), pytest.param(255.0, id="255"),
]


@pytest.mark.parametrize("value", OUT_OF_RANGE)
@pytest.mark.parametrize("stage", ["fit", "transform"])
@pytest.mark.parametrize("name", list(CALIBRATORS))
def test_a_count_outside_the_range_is_refused_naming_column_row_and_range(session, fitted, name, stage, value):
    X, y = session
    column = CONVERTS[name]
    bad = with_count(X, 17, column, value)
    with pytest.raises(ReadingError) as error:
        if stage == "fit":
            CALIBRATORS[name]().fit(bad, y)
        else:
            fitted[name].transform(bad)
    message = str(error.value)
    for part in (repr(column), f"reads {value:g}", "row 17", f"index {X.index[17]}", "1..254", "cyberglove_22",
                 "out_of_range='clip'"):
        assert part in message, f"{part!r} not in: {message}"
    assert error.value.row == 17


@pytest.mark.parametrize("value, refused", [(4096.0, True), (-1.0, True), (4095.0, False), (0.0, False)])
def test_the_range_is_the_layouts_own_12_bit_on_a_5dt_glove(simulated_session, value, refused):
    X, y = simulated_session("5dt_16", seed=2, n_repetitions=1)
    calibrator = LinearFlexCalibrator().set_output(transform="default").fit(X, y)
    bad = with_count(X, 3, "index_mpj", value)
    if refused:
        with pytest.raises(ReadingError, match=r"0\.\.4095 of the 5dt_16 layout"):
            calibrator.transform(bad)
    else:
        assert np.isfinite(calibrator.transform(bad)[3]).all()


@pytest.mark.parametrize("name", list(CALIBRATORS))
def test_clip_clips_to_the_range_and_warns_counting_the_clipped_readings(session, fitted, name):
    X, y = session
    column = CONVERTS[name]
    bad = with_count(with_count(X, 4, column, 1e6), 9, column, -50.0)
    clipped = with_count(with_count(X, 4, column, 254.0), 9, column, 1.0)
    calibrator = copy.deepcopy(fitted[name]).set_params(out_of_range="clip")
    with pytest.warns(CountRangeWarning, match=rf"clipped 2 reading\(s\) outside the count range 1\.\.254.*"
                                               rf"'{column}': 2; first at row 4"):
        got = calibrator.transform(bad)
    assert_array_equal(got, fitted[name].transform(clipped))
    with pytest.warns(CountRangeWarning, match="clipped 2 reading"):
        refit = CALIBRATORS[name](out_of_range="clip").fit(bad, y)
    assert_array_equal(refit.transform(X), CALIBRATORS[name]().fit(clipped, y).transform(X))


def test_clipping_copies_and_leaves_the_callers_array_alone(session, fitted):
    X, _ = session
    bad = with_count(X, 0, "index_pij", 999.0).to_numpy()
    before = bad.copy()
    calibrator = copy.deepcopy(fitted["LinearFlexCalibrator"]).set_params(out_of_range="clip")
    with pytest.warns(CountRangeWarning):
        calibrator.transform(pd.DataFrame(bad, columns=X.columns))
    assert_array_equal(bad, before)


def test_without_a_known_layout_no_count_is_out_of_range():
    # sklearn's checks feed such data: random columns, no names, a width no glove has.
    X = np.random.default_rng(0).uniform(-1e6, 1e6, (60, 4))
    out = LinearFlexCalibrator(sensors=[0]).fit(X).transform(X)
    assert np.isfinite(out).all() and not np.array_equal(out[:, 0], X[:, 0])


def test_in_a_pipeline_only_the_raw_counts_a_step_converts_are_range_checked(session):
    # After the flex calibrator the isosurface reads its flex neighbours in degrees, negative ones included.
    X, y = session
    pipe = make_calibration_pipeline(LinearFlexCalibrator(), IsosurfaceAbductionCalibrator(lut_resolution=16))
    degrees = pipe.fit(X, y)[:1].transform(X)
    assert (degrees[["index_mpj", "middle_mpj"]].to_numpy() < 1).any()
    angles = pipe.transform(X)
    assert np.isfinite(angles.to_numpy()).all()
    with pytest.raises(ReadingError, match="'pinky_ring_abduction' reads 300 at row 2"):
        pipe.transform(with_count(X, 2, "pinky_ring_abduction", 300.0))


def test_the_live_fast_path_refuses_what_transform_refuses(session):
    X, y = session
    pipe = comparison_pipelines(lut_resolution=16)["isosurface"].fit(X, y)
    live = LiveCalibrator(pipe)
    frame = X.iloc[0].to_numpy().copy()
    assert_array_equal(live.transform_frame(frame), pipe.transform(X.iloc[:1]).to_numpy()[0])
    frame[X.columns.get_loc("ring_pij")] = 0.0
    with pytest.raises(ReadingError, match="column 'ring_pij' reads 0 at row 0"):
        live.transform_frame(frame)


FRAME_FAULTS = [(name, bad, expected) for name in ("LinearFlexCalibrator", "IsosurfaceAbductionCalibrator")
                for bad, expected in [(np.nan, "NaN or inf in column 'index_mpj'"), (np.inf, "NaN or inf"),
                                      (-np.inf, "NaN or inf"), (255.0, "'index_mpj' reads 255 at")]
                if not (name == "IsosurfaceAbductionCalibrator" and bad == 255.0)]  # a neighbour, not converted


@pytest.mark.parametrize("n_rows", [1, 4, 5, 300])  # a live frame is checked in Python floats, longer X in numpy
@pytest.mark.parametrize("name, bad, expected", FRAME_FAULTS)
def test_few_and_many_rows_are_checked_alike(session, fitted, name, n_rows, bad, expected):
    X, _ = session
    frame = with_count(X.iloc[:n_rows], n_rows - 1, "index_mpj", bad)
    with pytest.raises(ReadingError, match=rf"{expected}.*row {n_rows - 1}\b"):
        fitted[name].transform(frame)
    assert_array_equal(fitted[name].transform(X.iloc[:n_rows]), fitted[name].transform(X)[:n_rows])


@pytest.mark.parametrize("n_rows", [1, 50])
def test_without_a_layout_inf_is_still_refused(n_rows):
    X = np.random.default_rng(1).uniform(0, 200, (n_rows, 4))
    calibrator = LinearFlexCalibrator(sensors=[0]).fit(np.random.default_rng(2).uniform(0, 200, (60, 4)))
    X[-1, 0] = np.inf
    with pytest.raises(ReadingError, match=f"NaN or inf in column 0 .first at row {n_rows - 1}"):
        calibrator.transform(X)


def test_a_reading_error_survives_pickling_and_shifts_its_row():
    error = ReadingError("column {column} is bad at row {row}", 3, {"column": "'a'"})
    again = pickle.loads(pickle.dumps(error))
    assert str(again) == "column 'a' is bad at row 3" and again.row == 3
    assert str(error.shifted(1000)) == "column 'a' is bad at row 1003"


# -- spikes in the training data ------------------------------------------------------

@pytest.mark.parametrize("column", ["index_mpj", "middle_mpj"])
@pytest.mark.parametrize("value", [1e6, 300.0, 254.0, -50.0])
def test_a_spike_in_the_training_data_moves_no_clean_angle(session, column, value):
    X, y = session
    zero_left = np.flatnonzero(((y["motion"] == "zero_left") & (y["pair"] == "index_middle")).to_numpy())
    spiked = with_count(X, int(zero_left[len(zero_left) // 2]), column, value)
    clean = IsosurfaceAbductionCalibrator(lut_resolution=32).fit(X, y)
    robust = IsosurfaceAbductionCalibrator(lut_resolution=32).fit(spiked, y)  # the neighbours are not its own
    assert_array_equal(robust.domains_, clean.domains_)
    assert robust.surfaces_["middle_index_abduction"]["n_spikes"]["zero_left"] == 1
    assert clean.surfaces_["middle_index_abduction"]["n_spikes"] == {"zero_left": 0, "zero_both": 0, "zero_right": 0}
    moved = np.abs(robust.transform(X) - clean.transform(X)).to_numpy()
    assert moved.max() < 0.05, f"a spike of {value:g} in {column} moved a clean angle by {moved.max():.3f} deg"


def test_the_comparison_pipeline_refuses_a_training_spike_or_clips_it(session):
    X, y = session
    spiked = with_count(X, 100, "index_mpj", 1e6)
    with pytest.raises(ReadingError, match="'index_mpj' reads 1e\\+06 at row 100"):
        comparison_pipelines(lut_resolution=16)["isosurface"].fit(spiked, y)
    with pytest.warns(CountRangeWarning, match="LinearFlexCalibrator clipped 1 reading"):
        clip = comparison_pipelines(lut_resolution=16, out_of_range="clip")["isosurface"].fit(spiked, y)
    clean = comparison_pipelines(lut_resolution=16)["isosurface"].fit(X, y)
    assert np.abs(clip.transform(X) - clean.transform(X)).to_numpy().max() < 0.05


# -- labels of other rows --------------------------------------------------------------

def _shuffled(y):
    return y.sample(frac=1.0, random_state=0)


def _shifted(y):
    return y.set_axis(y.index + 1000.0)


def _one_row_swapped(y):
    order = np.arange(len(y))
    order[[10, 11]] = order[[11, 10]]
    return y.iloc[order]


def _relabelled_positions(y):
    return y.reset_index(drop=True)


MISALIGNED = [
    pytest.param(_shuffled, "the same index values in another order", id="shuffled"),
    pytest.param(_one_row_swapped, "another order, 2 of", id="two-rows-swapped"),
    pytest.param(_shifted, "another index", id="other-time-stamps"),
    pytest.param(_relabelled_positions, "another index", id="positions-not-time-stamps"),
]


@pytest.mark.parametrize("misalign, expected", MISALIGNED)
@pytest.mark.parametrize("name", list(CALIBRATORS))
def test_labels_whose_index_is_not_xs_are_refused(session, name, misalign, expected):
    X, y = session
    with pytest.raises(LabelError) as error:
        CALIBRATORS[name]().fit(X, misalign(y))
    message = str(error.value)
    assert "y's index does not match X's" in message and expected in message and "y.loc[X.index]" in message


def test_shared_time_stamps_are_compared_element_by_element(session):
    # Frames read together may repeat a time stamp (two frames in one host tick): that is no misalignment.
    X, y = session
    repeated = np.repeat(X.index.to_numpy()[::2], 2)[: len(X)]
    X2, y2 = X.set_axis(repeated), y.set_axis(repeated)
    assert not X2.index.is_unique
    LinearFlexCalibrator().fit(X2, y2)
    reversed_pair = y2.iloc[np.r_[1, 0, 2:len(y2)]]  # the same stamp twice: no index can tell them apart
    LinearFlexCalibrator().fit(X2, reversed_pair)
    with pytest.raises(LabelError, match="another order"):
        LinearFlexCalibrator().fit(X2, y2.iloc[np.r_[2, 1, 0, 3:len(y2)]])


def test_no_index_check_when_either_is_an_array(session):
    X, y = session
    a = LinearFlexCalibrator().fit(X.to_numpy(), _shifted(y)).transform(X.to_numpy())
    b = LinearFlexCalibrator().fit(X, y).transform(X)
    assert_array_equal(a, b)
    LinearFlexCalibrator().fit(X, y.to_numpy())  # an array y carries no labels, as in sklearn's transformers


# -- NaN and inf ------------------------------------------------------------------------

@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf], ids=["nan", "inf", "-inf"])
def test_nan_in_a_column_a_step_does_not_read_passes_through(session, fitted, bad):
    X, _ = session
    frame = with_count(X, 7, "index_pij", bad)  # not read by the abduction calibrators
    for name in ("LinearAbductionCalibrator", "IsosurfaceAbductionCalibrator"):
        out = fitted[name].transform(frame)
        assert_array_equal(out[7, X.columns.get_loc("index_pij")], bad)
        assert np.isfinite(np.delete(out, X.columns.get_loc("index_pij"), axis=1)).all()
    with pytest.raises(ReadingError, match="NaN or inf in column 'index_mpj' .first at row 7"):
        fitted["IsosurfaceAbductionCalibrator"].transform(with_count(X, 7, "index_mpj", bad))  # a neighbour


def test_out_of_domain_nan_works_with_a_flex_calibrator_after_it(session):
    X, y = session
    nan_pipe = make_calibration_pipeline(IsosurfaceAbductionCalibrator(lut_resolution=16, out_of_domain="nan"),
                                         LinearFlexCalibrator()).fit(X, y)
    clamp_pipe = comparison_pipelines(lut_resolution=16)["isosurface"].fit(X, y)
    iso = nan_pipe[0]
    far = with_count(X.iloc[:50], 5, "index_mpj", float(iso.domains_[0][1]) + 30.0)
    got = nan_pipe.transform(far)
    nan = np.isnan(got.to_numpy())
    assert nan[5, X.columns.get_loc("middle_index_abduction")]
    assert not nan[:, [X.columns.get_loc(c) for c in X.columns if c not in ABDUCTION]].any()
    assert_array_equal(got.to_numpy()[~nan], clamp_pipe.transform(far).to_numpy()[~nan])
    assert_array_equal(transform_in_chunks(nan_pipe, far, chunk_rows=7).to_numpy(), got.to_numpy())
    assert_array_equal(LiveCalibrator(nan_pipe).transform_frames(far.to_numpy()), got.to_numpy())


# -- chunks, rezero -----------------------------------------------------------------------

@pytest.mark.parametrize("bad, expected", [(np.nan, "NaN or inf in column 'ring_mpj' (first at row 2345"),
                                           (400.0, "'ring_mpj' reads 400 at row 2345")])
def test_transform_in_chunks_names_the_row_of_the_whole_input(session, bad, expected):
    X, y = session
    pipe = comparison_pipelines(lut_resolution=16)["linear"].fit(X, y)
    frame = with_count(X, 2345, "ring_mpj", bad)
    with pytest.raises(ReadingError) as error:
        transform_in_chunks(pipe, frame, chunk_rows=1000)
    assert expected in str(error.value) and error.value.row == 2345
    with pytest.raises(ReadingError, match=f"row 2345, index {frame.index[2345]}"):
        pipe.transform(frame)  # the same words as without chunks


def test_rezero_skips_passthrough_steps(session):
    X, y = session
    flat = X[(y["motion"] == "flat").to_numpy()] + 4.0
    plain = comparison_pipelines(lut_resolution=16)["isosurface"].fit(X, y)
    with_skip = Pipeline([("skip", "passthrough"), *plain.steps, ("none", None)]).set_output(transform="pandas")
    fixed_plain, drift_plain = rezero(plain, flat)
    fixed_skip, drift_skip = rezero(with_skip, flat)
    pd.testing.assert_frame_equal(drift_skip, drift_plain)
    assert_array_equal(fixed_skip.transform(X).to_numpy(), fixed_plain.transform(X).to_numpy())


def test_rezero_refuses_out_of_range_flat_readings(session):
    X, y = session
    pipe = comparison_pipelines(lut_resolution=16)["linear"].fit(X, y)
    flat = with_count(X[(y["motion"] == "flat").to_numpy()], 0, "thumb_mpj", 0.0)
    with pytest.raises(ReadingError, match="'thumb_mpj' reads 0 at row 0"):
        rezero(pipe, flat)


# -- calibrations saved before a parameter existed -------------------------------------------

@pytest.mark.parametrize("name", list(CALIBRATORS))
def test_a_state_without_a_newer_parameter_gets_its_default(session, fitted, name):
    X, _ = session
    state = copy.deepcopy(fitted[name].__getstate__())
    del state["out_of_range"]
    old = type(fitted[name]).__new__(type(fitted[name]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        old.__setstate__(state)
    assert old.get_params()["out_of_range"] == "raise"
    assert_array_equal(old.transform(X), fitted[name].transform(X))


class _WithANewerAttribute(LinearFlexCalibrator):
    """A calibrator of a later version, which stores one more fitted attribute."""

    _fitted_attribute_defaults = {"gain_scale_": 1.0}


def test_a_fitted_state_without_a_newer_attribute_gets_its_old_behaviour(session, fitted):
    X, _ = session
    state = copy.deepcopy(fitted["LinearFlexCalibrator"].__getstate__())
    newer = _WithANewerAttribute.__new__(_WithANewerAttribute)
    newer.__setstate__(state)
    assert newer.gain_scale_ == 1.0
    unfitted = _WithANewerAttribute.__new__(_WithANewerAttribute)
    unfitted.__setstate__(copy.deepcopy(LinearFlexCalibrator().__getstate__()))
    assert not hasattr(unfitted, "gain_scale_")  # an unfitted estimator gets no fitted attribute
