"""The chunked transform equals the plain one and keeps memory to the output plus one chunk."""

import tracemalloc

import numpy as np
import pandas as pd
import pytest

from glove_estimators import comparison_pipelines
from glove_estimators.calibrators import transform_in_chunks


@pytest.fixture(scope="module")
def fitted(simulated_session):
    X, y = simulated_session(seed=6, n_repetitions=1)
    return X, {name: pipe.fit(X, y) for name, pipe in comparison_pipelines(lut_resolution=32).items()}


@pytest.mark.parametrize("method", ["linear", "regression", "isosurface"])
@pytest.mark.parametrize("chunk_rows", [1, 997, 10**6])
def test_chunked_equals_plain_transform(fitted, method, chunk_rows):
    X, pipes = fitted
    # One row at a time is a transform per row: 250 rows from across the session, not 3,000 in a row (7 s).
    part = X.iloc[::len(X) // 250][:250] if chunk_rows == 1 else X.iloc[:3000]
    pd.testing.assert_frame_equal(transform_in_chunks(pipes[method], part, chunk_rows), pipes[method].transform(part))


def test_float32_stays_float32(fitted):
    X, pipes = fitted
    part = X.iloc[:2000].astype(np.float32)
    out = transform_in_chunks(pipes["isosurface"], part, 512)
    assert (out.dtypes == np.float32).all()
    np.testing.assert_array_equal(out.to_numpy(), pipes["isosurface"].transform(part).to_numpy())


def test_progress_sees_every_row(fitted):
    X, pipes = fitted
    seen = []
    transform_in_chunks(pipes["linear"], X.iloc[:2500], 1000, progress=seen.append)
    assert seen == [1000, 1000, 500]


def test_memory_above_the_input_stays_within_twice_the_output(fitted):
    X, pipes = fitted
    big = pd.DataFrame(np.tile(X.to_numpy(), (8, 1)), columns=X.columns)  # ~430k frames, 76 MB
    output_bytes = big.shape[0] * big.shape[1] * 8
    tracemalloc.start()
    try:
        transform_in_chunks(pipes["isosurface"], big, chunk_rows=8192)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    chunk_bytes = 8192 * big.shape[1] * 8
    # The output, plus a few chunk-sized temporaries (each step's output and the look-up's scratch).
    assert peak <= output_bytes + 6 * chunk_bytes
    assert peak <= 2 * output_bytes


def test_bad_arguments_are_refused(fitted):
    X, pipes = fitted
    with pytest.raises(TypeError, match="DataFrame"):
        transform_in_chunks(pipes["linear"], X.to_numpy())
    with pytest.raises(ValueError, match="chunk_rows"):
        transform_in_chunks(pipes["linear"], X, 0)
