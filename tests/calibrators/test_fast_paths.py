"""Every fast path gives the numbers of the reference path, bit for bit."""

import numpy as np
import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sklearn.base import clone
from sklearn.preprocessing import FunctionTransformer

from glove_estimators import (
    IsosurfaceAbductionCalibrator, LinearAbductionCalibrator, LinearFlexCalibrator, comparison_pipelines,
    make_calibration_pipeline,
)
from glove_estimators.calibrators import CountRangeWarning, ReadingError
from glove_estimators.calibrators._base import TRANSFORM_BLOCK_ROWS
from glove_estimators.calibrators._frames import affine_conversion, clipped_affine_map, reading_test
from glove_estimators.io import LiveCalibrator
from glove_estimators.maths import (
    OUT_OF_DOMAIN_MODES, bilinear_coefficients, lut_lookup, lut_lookup_point, lut_point_function, numba_available,
    set_lookup_backend,
)

RNG = np.random.default_rng(11)
LUT = RNG.normal(200.0, 20.0, (17, 23))
DOMAIN = (30.0, 210.0, 45.0, 180.0)
COEFFICIENTS = bilinear_coefficients(LUT)

readings = st.floats(min_value=-100.0, max_value=400.0) | st.just(float("nan"))


@given(s_left=readings, s_right=readings, mode=st.sampled_from(OUT_OF_DOMAIN_MODES))
def test_point_lookup_is_the_vector_lookup(s_left, s_right, mode):
    vector = lut_lookup(LUT, DOMAIN, np.array([s_left]), np.array([s_right]), mode)[0]
    point = lut_lookup_point(COEFFICIENTS, LUT.shape, DOMAIN, s_left, s_right, mode)
    assert (np.isnan(vector) and np.isnan(point)) or vector == point


@pytest.mark.parametrize("mode", OUT_OF_DOMAIN_MODES)
def test_precomputed_coefficients_change_nothing(mode):
    s_left, s_right = RNG.uniform(0, 250, 5000), RNG.uniform(0, 250, 5000)
    plain = lut_lookup(LUT, DOMAIN, s_left, s_right, mode)
    np.testing.assert_array_equal(lut_lookup(LUT, DOMAIN, s_left, s_right, mode, coefficients=COEFFICIENTS), plain)


def test_edges_and_nodes_agree_exactly():
    nodes_left = np.linspace(DOMAIN[0], DOMAIN[1], LUT.shape[0])
    nodes_right = np.linspace(DOMAIN[2], DOMAIN[3], LUT.shape[1])
    grid_left, grid_right = (a.ravel() for a in np.meshgrid(nodes_left, nodes_right, indexing="ij"))
    vector = lut_lookup(LUT, DOMAIN, grid_left, grid_right)
    points = [lut_lookup_point(COEFFICIENTS, LUT.shape, DOMAIN, a, b) for a, b in zip(grid_left, grid_right)]
    np.testing.assert_array_equal(vector, points)


@pytest.fixture(scope="module")
def fitted(simulated_session):
    X, y = simulated_session(seed=8, n_repetitions=1)
    return X, {name: pipe.fit(X, y) for name, pipe in comparison_pipelines(lut_resolution=32).items()}


@pytest.mark.parametrize("method", ["linear", "regression", "isosurface"])
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_few_row_transforms_equal_the_rows_of_a_long_one(fitted, method, dtype):
    X, pipes = fitted
    frame = X.iloc[::37].astype(dtype)  # every motion, including readings outside the LUT domain
    whole = pipes[method].transform(frame).to_numpy()
    for start in range(0, 60, 3):
        part = pipes[method].transform(frame.iloc[start:start + 3]).to_numpy()
        np.testing.assert_array_equal(part, whole[start:start + 3])


@pytest.mark.parametrize("method", ["linear", "regression", "isosurface"])
def test_live_single_frame_path_equals_pipeline_transform(fitted, method):
    X, pipes = fitted
    live = LiveCalibrator(pipes[method])
    frames = X.to_numpy()[::53]
    expected = pipes[method].transform(X.iloc[::53]).to_numpy()
    got = np.array([live.transform_frame(frame) for frame in frames])
    np.testing.assert_array_equal(got, expected)


# -- the single-frame functions a stream prepares once ------------------------------------------------

values = st.floats(allow_nan=True, allow_infinity=True, width=64) | st.sampled_from([0.0, -0.0, 1.0, 254.0, 255.0])


@given(s_left=readings, s_right=readings, mode=st.sampled_from(OUT_OF_DOMAIN_MODES), copy_table=st.booleans())
def test_the_stream_point_function_is_the_vector_lookup(s_left, s_right, mode, copy_table):
    vector = lut_lookup(LUT, DOMAIN, np.array([s_left]), np.array([s_right]), mode)[0]
    point = lut_point_function(COEFFICIENTS, LUT.shape, DOMAIN, mode, copy_table=copy_table)(s_left, s_right)
    assert (np.isnan(vector) and np.isnan(point)) or vector == point


@given(row=st.lists(values, min_size=6, max_size=6))
def test_the_frame_reading_test_is_the_array_check(row):
    counted, also_read, low, high = (0, 2, 5), (1, 4), 1.0, 254.0
    X = np.array([row])
    expected = bool(((X[:, counted] >= low) & (X[:, counted] <= high)).all() and np.isfinite(X[:, also_read]).all())
    assert reading_test(counted, also_read, low, high)(row) is expected


@given(row=st.lists(values, min_size=4, max_size=4), coefficients=st.lists(st.floats(-3, 3), min_size=9, max_size=9),
       intercepts=st.lists(st.floats(-50, 50), min_size=3, max_size=3))
def test_the_frame_maps_are_the_numpy_arithmetic(row, coefficients, intercepts):
    positions, coef = [3, 0, 2], np.reshape(coefficients, (3, 3))
    limits = np.array([[-10.0, 10.0], [0.0, 90.0], [-0.0, 0.0]])
    X = np.array([row])
    x = X[:, positions]
    theta = np.broadcast_to(np.array(intercepts), x.shape).copy()
    for j in range(3):  # the thumb calibrator's numpy sums, in its order
        theta += coef[:, j] * x[:, j:j + 1]
    np.clip(theta, limits[:, 0], limits[:, 1], out=theta)
    mapped = list(row)
    clipped_affine_map(positions, coef, intercepts, limits)(mapped)
    expected = X[0].copy()
    expected[positions] = theta[0]
    np.testing.assert_array_equal(np.array(mapped), expected, strict=True)
    assert [np.signbit(v) for v in mapped] == list(np.signbit(expected))  # -0.0 stays -0.0, and 0.0 0.0

    lines = list(row)
    affine_conversion(positions, coef[0], intercepts)(lines)
    expected = X[0].copy()
    expected[positions] = coef[0] * x[0] + np.array(intercepts)
    np.testing.assert_array_equal(np.array(lines), expected)


@pytest.fixture(scope="module")
def thumb_pipeline(simulated_session):
    X, y = simulated_session(seed=2, n_repetitions=1)
    return X, comparison_pipelines(lut_resolution=32, include_thumb=True)["thumb"].fit(X, y)


def test_every_comparison_pipeline_and_the_thumb_runs_its_frame_functions(fitted, thumb_pipeline):
    _, pipes = fitted
    for pipe in [*pipes.values(), thumb_pipeline[1]]:
        live = LiveCalibrator(pipe)
        assert all(convert is not None for convert, _ in live._frame_steps)


def test_the_thumb_pipeline_frame_by_frame_is_the_pipeline(thumb_pipeline):
    X, pipe = thumb_pipeline
    live = LiveCalibrator(pipe)
    rows = X.iloc[::41]
    got = np.array([live.transform_frame(frame) for frame in rows.to_numpy()])
    np.testing.assert_array_equal(got, pipe.transform(rows).to_numpy(), strict=True)


@pytest.mark.parametrize("mode", OUT_OF_DOMAIN_MODES)
def test_frames_outside_the_domain_are_the_pipeline_numbers(simulated_session, fitted, mode):
    X, pipes = fitted
    pipe = clone(pipes["isosurface"]).set_params(isosurfaceabductioncalibrator__out_of_domain=mode)
    pipe.fit(*simulated_session(seed=8, n_repetitions=1))
    far = X.iloc[::61].copy()
    far[["index_mpj", "ring_mpj"]] = far[["index_mpj", "ring_mpj"]].to_numpy()[::-1] * 0.2 + 1.0  # past the LUT
    live = LiveCalibrator(pipe)
    got = np.array([live.transform_frame(frame) for frame in far.to_numpy()])
    np.testing.assert_array_equal(got, pipe.transform(far).to_numpy())
    assert (mode == "nan") == bool(np.isnan(got).any())


def test_a_frame_to_clip_is_clipped_with_the_warning_of_transform(simulated_session, fitted):
    X, _ = fitted
    pipe = comparison_pipelines(lut_resolution=32, out_of_range="clip")["isosurface"]
    pipe.fit(*simulated_session(seed=8, n_repetitions=1))
    frame = X.iloc[[100]].copy()
    frame["ring_middle_abduction"] = 300.0
    frame["index_pij"] = -4.0
    with pytest.warns(CountRangeWarning) as from_transform:
        expected = pipe.transform(frame).to_numpy()[0]
    live = LiveCalibrator(pipe)
    with pytest.warns(CountRangeWarning) as from_live:
        got = live.transform_frame(frame.to_numpy()[0])
    np.testing.assert_array_equal(got, expected)
    # the same words, but a frame has no index to name
    assert [str(w.message) for w in from_live] == [str(w.message).replace(f", index {frame.index[0]}", "")
                                                   for w in from_transform]
    np.testing.assert_array_equal(live.transform_frame(X.to_numpy()[100]), pipe.transform(X.iloc[[100]]).to_numpy()[0])


def test_a_foreign_step_between_two_calibrators_keeps_the_numbers(simulated_session, fitted):
    X, y = simulated_session(seed=8, n_repetitions=1)
    pipe = make_calibration_pipeline(
        LinearAbductionCalibrator(), FunctionTransformer(lambda Z: Z, feature_names_out="one-to-one"),
        LinearFlexCalibrator()).fit(X, y)
    live = LiveCalibrator(pipe)
    assert [convert is not None for convert, _ in live._frame_steps] == [True, False, True]
    rows = X.iloc[::97]
    for counts in (rows.to_numpy(), rows.to_numpy().astype(np.float32), rows.to_numpy().astype(np.uint8)):
        got = np.array([live.transform_frame(frame) for frame in counts])
        np.testing.assert_array_equal(got, pipe.transform(rows).to_numpy(), strict=True)
    with pytest.raises(ValueError, match="expected frames of 22 counts"):
        live.transform_frame(rows.to_numpy()[0, :20])


# -- the one-pass transform of a long X ----------------------------------------------------------------

BACKENDS = ["numpy", "numba"] if numba_available() else ["numpy"]


@pytest.fixture(scope="module")
def long_steps(simulated_session, fitted):
    """Every kind of step: the comparison pipelines' and a two-surface isosurface, with a long X in counts."""
    X, pipes = fitted
    steps = {f"{name}/{type(step).__name__}": step for name, pipe in pipes.items() for _, step in pipe.steps}
    X_v2, y_v2 = simulated_session(seed=0, n_repetitions=1, physics="v2")
    steps["two-surface"] = IsosurfaceAbductionCalibrator(lut_resolution=32, gain="wedge").fit(X_v2, y_v2)
    long = np.tile(X.to_numpy(), (int(np.ceil(2.5 * TRANSFORM_BLOCK_ROWS / len(X))), 1))  # three blocks
    return steps, long


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("order", ["F", "C"])
def test_the_one_pass_transform_is_the_check_then_convert_transform(long_steps, backend, dtype, order):
    steps, long = long_steps
    X = np.asarray(long, dtype=dtype, order=order)
    previous = set_lookup_backend(backend)
    try:
        for name, step in steps.items():
            once = step._transform_clean(X)
            if isinstance(step, (LinearFlexCalibrator, LinearAbductionCalibrator, IsosurfaceAbductionCalibrator)):
                assert once is not None, name
            reference = step._transform_array(step._check_fitted_readings(X))
            if once is not None:
                np.testing.assert_array_equal(once, reference, strict=True, err_msg=name)
            np.testing.assert_array_equal(step._transform_checked(X), reference, strict=True, err_msg=name)
    finally:
        set_lookup_backend(previous)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("column", ["index_pij", "ring_middle_abduction", "middle_mpj"])
def test_a_bad_reading_deep_in_a_long_input_is_refused_by_its_row(long_steps, backend, column):
    steps, long = long_steps
    step = steps["isosurface/IsosurfaceAbductionCalibrator" if column != "index_pij" else "linear/LinearFlexCalibrator"]
    names = list(step.feature_names_in_)
    row = len(long) - 17  # in the last block
    previous = set_lookup_backend(backend)
    try:
        for bad, words in [(np.nan, f"NaN or inf in column '{column}'"), (np.inf, "NaN or inf"),
                           (1e4, f"'{column}' reads 10000 at")]:
            if column == "middle_mpj" and bad == 1e4:
                continue  # a neighbour of the isosurface is read, not converted: only its finiteness is checked
            X = long.copy()
            X[row, names.index(column)] = bad
            assert step._transform_clean(X) is None
            with pytest.raises(ReadingError, match=rf"{words}.*row {row}\b"):
                step.transform(pd.DataFrame(X, columns=names))
    finally:
        set_lookup_backend(previous)


def test_a_long_input_to_clip_is_the_precise_path(simulated_session, fitted):
    X, _ = fitted
    X_long = pd.concat([X] * int(np.ceil(1.5 * TRANSFORM_BLOCK_ROWS / len(X))), ignore_index=True)
    pipe = comparison_pipelines(lut_resolution=32, out_of_range="clip")["isosurface"]
    pipe.fit(*simulated_session(seed=8, n_repetitions=1))
    X_long.iloc[-5, X_long.columns.get_loc("index_pij")] = 300.0
    X_long.iloc[-3, X_long.columns.get_loc("pinky_ring_abduction")] = -2.0
    with pytest.warns(CountRangeWarning):
        got = pipe.transform(X_long).to_numpy()
    clipped = X_long.copy()
    clipped.iloc[-5, X_long.columns.get_loc("index_pij")] = 254.0
    clipped.iloc[-3, X_long.columns.get_loc("pinky_ring_abduction")] = 1.0
    np.testing.assert_array_equal(got, pipe.transform(clipped).to_numpy())
