"""The compiled (numba) and numpy look-up kernels give the same float64 bits, and the backend switch works."""

import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from glove_estimators import MissingExtraError, comparison_pipelines
from glove_estimators.maths import (
    LOOKUP_BACKENDS, OUT_OF_DOMAIN_MODES, bilinear_coefficients, lookup_backend, lut_lookup, lut_lookup_point,
    numba_available, set_lookup_backend,
)
from glove_estimators.maths import _lut

needs_numba = pytest.mark.skipif(not numba_available(),
                                 reason="numba is not installed (pip install 'glove_estimators[fast]'): "
                                        "only the numpy kernel can run")

RNG = np.random.default_rng(23)
LUT = RNG.normal(200.0, 20.0, (17, 23))  # non-square: a transposed index would show
DOMAIN = np.array([30.0, 210.0, 45.0, 180.0])


@pytest.fixture
def every_size_compiled(monkeypatch):
    """Let the chosen backend run on inputs of any length (short ones normally stay on numpy)."""
    monkeypatch.setattr(_lut, "_COMPILED_FROM_READINGS", 0)


def lookup_with(backend, *args, **kwargs):
    previous = set_lookup_backend(backend)
    try:
        return lut_lookup(*args, **kwargs)
    finally:
        set_lookup_backend(previous)


def assert_same_bits(a, b):
    """Equal float64 bit patterns, NaN payloads and signed zeros included."""
    assert a.dtype == b.dtype == np.float64 and a.shape == b.shape
    np.testing.assert_array_equal(a.view(np.uint64), b.view(np.uint64))


def awkward_readings(rng, n, domain, dtype):
    """Readings inside, on the edges and nodes of, and outside the domain, with NaN, infinities and -0.0."""
    lo_l, hi_l, lo_r, hi_r = domain
    left = rng.uniform(lo_l - 80, hi_l + 80, n)
    right = rng.uniform(lo_r - 80, hi_r + 80, n)
    left[::7], right[::11] = lo_l, hi_r
    left[::13] = np.linspace(lo_l, hi_l, LUT.shape[0]).repeat(n)[: len(left[::13])]
    right[::17] = np.nan
    left[::19] = np.nan
    left[::23], right[::29] = np.inf, -np.inf
    left[::31], right[::37] = -0.0, -0.0
    return left.astype(dtype), right.astype(dtype)


@needs_numba
@pytest.mark.parametrize("mode", OUT_OF_DOMAIN_MODES)
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("layout", ["contiguous", "strided"])
def test_numba_kernel_gives_the_numpy_bits(every_size_compiled, mode, dtype, layout):
    left, right = awkward_readings(np.random.default_rng(1), 5003, DOMAIN, dtype)  # a partial last block
    if layout == "strided":  # columns of a row-major frame
        frame = np.column_stack([left, right, left])
        left, right = frame[:, 0], frame[:, 1]
    numpy = lookup_with("numpy", LUT, DOMAIN, left, right, mode)
    compiled = lookup_with("numba", LUT, DOMAIN, left, right, mode)
    assert_same_bits(compiled, numpy)
    assert np.isnan(numpy).any() and np.isfinite(numpy).any()


@needs_numba
@pytest.mark.parametrize("mode", OUT_OF_DOMAIN_MODES)
def test_numba_kernel_on_integer_and_broadcast_readings(every_size_compiled, mode):
    left = np.arange(-20, 260, dtype=np.int64)
    for right in (np.int16(100), np.full(len(left), 170.0)):
        assert_same_bits(lookup_with("numba", LUT, DOMAIN, left, right, mode),
                         lookup_with("numpy", LUT, DOMAIN, left, right, mode))


@needs_numba
@settings(max_examples=60, deadline=None)
@given(lut=arrays(np.float64, st.tuples(st.integers(2, 9), st.integers(2, 9)), elements=st.floats(-1e4, 1e4)),
       lo=st.tuples(st.floats(-300, 300), st.floats(-300, 300)),
       size=st.tuples(st.floats(1e-3, 500), st.floats(1e-3, 500)),
       unit=arrays(np.float64, (2, 40), elements=st.floats(-2.0, 3.0) | st.just(np.nan)),
       mode=st.sampled_from(OUT_OF_DOMAIN_MODES), as_float32=st.booleans())
def test_numba_kernel_gives_the_numpy_bits_on_any_table(lut, lo, size, unit, mode, as_float32):
    domain = np.array([lo[0], lo[0] + size[0], lo[1], lo[1] + size[1]])
    left, right = domain[0] + unit[0] * size[0], domain[2] + unit[1] * size[1]
    if as_float32:
        left, right = left.astype(np.float32), right.astype(np.float32)
    coefficients = bilinear_coefficients(lut)
    old = _lut._COMPILED_FROM_READINGS
    _lut._COMPILED_FROM_READINGS = 0
    try:
        assert_same_bits(lookup_with("numba", lut, domain, left, right, mode, coefficients=coefficients),
                         lookup_with("numpy", lut, domain, left, right, mode, coefficients=coefficients))
    finally:
        _lut._COMPILED_FROM_READINGS = old


@needs_numba
def test_a_long_recording_is_the_same_on_both_backends():
    """More readings than _COMPILED_FROM_READINGS: the default dispatch itself, float32 included."""
    left, right = awkward_readings(np.random.default_rng(2), 70_001, DOMAIN, np.float32)
    for mode in OUT_OF_DOMAIN_MODES:
        assert_same_bits(lookup_with("numba", LUT, DOMAIN, left, right, mode),
                         lookup_with("numpy", LUT, DOMAIN, left, right, mode))


@needs_numba
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_calibrated_recording_is_the_same_on_both_backends(simulated_session, dtype):
    X, y = simulated_session(seed=3, n_repetitions=1)
    pipe = comparison_pipelines(lut_resolution=32)["isosurface"].fit(X, y)
    frame = X.astype(dtype)
    numpy = np.asarray(_transform_with("numpy", pipe, frame))
    compiled = np.asarray(_transform_with("numba", pipe, frame))
    assert compiled.dtype == numpy.dtype == dtype
    bits = [np.ascontiguousarray(angles).view(np.uint8) for angles in (compiled, numpy)]
    np.testing.assert_array_equal(*bits)


def _transform_with(backend, pipe, X):
    previous = set_lookup_backend(backend)
    try:
        return pipe.transform(X).to_numpy()
    finally:
        set_lookup_backend(previous)


def test_auto_is_numba_when_installed_else_numpy(monkeypatch):
    previous = set_lookup_backend("auto")
    try:
        assert lookup_backend() == ("numba" if numba_available() else "numpy")
        monkeypatch.setattr(_lut, "numba_available", lambda: False)
        assert lookup_backend() == "numpy"
        np.testing.assert_array_equal(lut_lookup(LUT, DOMAIN, np.full(5000, 100.0), 90.0),
                                      lookup_with("numpy", LUT, DOMAIN, np.full(5000, 100.0), 90.0))
    finally:
        set_lookup_backend(previous)


def test_backend_choice_is_checked(monkeypatch):
    assert set(LOOKUP_BACKENDS) == {"auto", "numpy", "numba"}
    with pytest.raises(ValueError, match="backend must be one of"):
        set_lookup_backend("cuda")
    # As if the fast extra were not installed: not found, and not importable.
    monkeypatch.setattr(_lut, "numba_available", lambda: False)
    monkeypatch.setitem(sys.modules, "numba", None)
    with pytest.raises(MissingExtraError, match=r"pip install 'glove_estimators\[fast\]'"):
        set_lookup_backend("numba")
    assert lookup_backend() in ("numpy", "numba")  # the refused choice changed nothing


def test_short_inputs_stay_on_numpy(monkeypatch):
    """A fit or a few live frames never import numba."""
    calls = []
    monkeypatch.setitem(_lut._kernels, "numba", lambda *args: calls.append(args))
    previous = set_lookup_backend("auto")
    try:
        monkeypatch.setattr(_lut, "numba_available", lambda: True)
        lut_lookup(LUT, DOMAIN, np.full(_lut._COMPILED_FROM_READINGS - 1, 100.0), 90.0)
        assert not calls
        lut_lookup(LUT, DOMAIN, np.full(_lut._COMPILED_FROM_READINGS, 100.0), 90.0)
        assert len(calls) == 1
    finally:
        set_lookup_backend(previous)


@pytest.mark.parametrize("mode", OUT_OF_DOMAIN_MODES)
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_point_lookup_gives_the_vector_bits(mode, dtype):
    """The per-frame Python path on the same awkward readings (infinities and -0.0 included)."""
    left, right = awkward_readings(np.random.default_rng(4), 2000, DOMAIN, dtype)
    coefficients = bilinear_coefficients(LUT)
    vector = lookup_with("numpy", LUT, DOMAIN, left, right, mode)
    points = np.array([lut_lookup_point(coefficients, LUT.shape, DOMAIN, a, b, mode)
                       for a, b in zip(left.tolist(), right.tolist())])
    assert_same_bits(points, vector)
