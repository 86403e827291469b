"""Every fast path gives the numbers of the reference path, bit for bit."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from glove_estimators import comparison_pipelines, simulate_session
from glove_estimators.io import LiveCalibrator
from glove_estimators.maths import OUT_OF_DOMAIN_MODES, bilinear_coefficients, lut_lookup, lut_lookup_point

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
def fitted():
    X, y = simulate_session(seed=8, n_repetitions=1)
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
