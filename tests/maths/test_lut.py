"""Step 4 (triangulation to LUT), the bilinear look-up, and the whole fit end to end."""

import warnings

import numpy as np
import pytest
from hypothesis import given, strategies as st
from hypothesis.extra.numpy import arrays
from scipy.interpolate import RegularGridInterpolator
from scipy.spatial import ConvexHull, Delaunay

from glove_estimators.maths import (
    count_outside, fit_zero_abduction_surface, lut_grid, lut_lookup, tabulate_surface,
)

DOMAIN = np.array([10.0, 200.0, 30.0, 250.0])


def reference_interpolator(lut, domain, fill_value=np.nan):
    return RegularGridInterpolator(lut_grid(domain, lut.shape), lut, method="linear",
                                   bounds_error=False, fill_value=fill_value)


def random_queries(rng, n, domain, margin=0.0):
    """Uniform readings over the domain widened by ``margin`` of its size on every side."""
    width, height = domain[1] - domain[0], domain[3] - domain[2]
    return (rng.uniform(domain[0] - margin * width, domain[1] + margin * width, n),
            rng.uniform(domain[2] - margin * height, domain[3] + margin * height, n))


def quadratic_surface(left, right):
    """S0 = 230 - 0.004 l^2 - 0.003 r^2 - 0.002 l r in centred readings; Hessian below."""
    dl, dr = left - 100.0, right - 140.0
    return 230 - 0.004 * dl ** 2 - 0.003 * dr ** 2 - 0.002 * dl * dr


QUADRATIC_HESSIAN = np.array([[-0.008, -0.002], [-0.002, -0.006]])


# --------------------------------------------------------------------------- tabulation


def test_lut_grid_nodes():
    left, right = lut_grid(DOMAIN, (3, 5))
    np.testing.assert_array_equal(left, [10.0, 105.0, 200.0])
    np.testing.assert_array_equal(right, np.linspace(30.0, 250.0, 5))
    with pytest.raises(ValueError):
        lut_grid(DOMAIN, 1)
    with pytest.raises(ValueError):
        lut_grid([0, 0, 0, 1], 4)


def test_a_plane_is_reproduced_exactly_from_scattered_points():
    rng = np.random.default_rng(0)
    corners = np.array([[10, 30], [10, 250], [200, 30], [200, 250]], dtype=float)
    flex = np.vstack([corners, np.column_stack(random_queries(rng, 300, DOMAIN))])
    plane = lambda l, r: 50 + 0.3 * l - 0.7 * r  # noqa: E731
    lut, domain = tabulate_surface(np.column_stack([flex, plane(*flex.T)]), DOMAIN, 33)
    left, right = lut_grid(domain, 33)
    np.testing.assert_allclose(lut, plane(left[:, None], right[None, :]), atol=1e-10)
    queries = random_queries(rng, 1000, domain)
    np.testing.assert_allclose(lut_lookup(lut, domain, *queries), plane(*queries), atol=1e-10)


def test_a_bilinear_surface_sampled_at_the_nodes_is_reproduced_exactly():
    bilinear = lambda l, r: 7.0 + 0.2 * l - 0.1 * r + 3e-3 * l * r  # noqa: E731
    left, right = np.meshgrid(*lut_grid(DOMAIN, (9, 12)), indexing="ij")
    points = np.column_stack([left.ravel(), right.ravel(), bilinear(left, right).ravel()])
    lut, domain = tabulate_surface(points, DOMAIN, (9, 12))
    queries = random_queries(np.random.default_rng(1), 2000, domain, margin=0.3)
    assert count_outside(domain, *queries) > 0  # extrapolation must be exact too
    np.testing.assert_allclose(lut_lookup(lut, domain, *queries, out_of_domain="extrapolate"),
                               bilinear(*queries), rtol=1e-12, atol=1e-10)


def bilinear_error_bound(resolution, domain=DOMAIN):
    """Max error of bilinear interpolation of quadratic_surface on the LUT grid.

    Bilinear interpolation reproduces 1, l, r and l r, so only the squares err:
    l^2 - I(l^2) = -h^2 t (1 - t) in a cell of width h, hence the error is
    0.004 h_l^2 t(1-t) + 0.003 h_r^2 u(1-u) <= (0.004 h_l^2 + 0.003 h_r^2) / 4,
    reached at cell centres.
    """
    h_left = (domain[1] - domain[0]) / (resolution - 1)
    h_right = (domain[3] - domain[2]) / (resolution - 1)
    return (0.004 * h_left ** 2 + 0.003 * h_right ** 2) / 4


def test_quadratic_surface_error_is_the_second_order_bilinear_bound():
    rng = np.random.default_rng(2)
    errors = []
    for resolution in (17, 33):  # h halves
        left, right = np.meshgrid(*lut_grid(DOMAIN, resolution), indexing="ij")
        points = np.column_stack([left.ravel(), right.ravel(), quadratic_surface(left, right).ravel()])
        lut, domain = tabulate_surface(points, DOMAIN, resolution)
        queries = random_queries(rng, 20000, domain)
        error = np.abs(lut_lookup(lut, domain, *queries) - quadratic_surface(*queries))
        bound = bilinear_error_bound(resolution)
        assert error.max() <= bound * (1 + 1e-9)
        nodes_l, nodes_r = lut_grid(domain, resolution)
        centres = np.meshgrid((nodes_l[:-1] + nodes_l[1:]) / 2, (nodes_r[:-1] + nodes_r[1:]) / 2)
        centre_error = np.abs(lut_lookup(lut, domain, *centres) - quadratic_surface(*centres))
        np.testing.assert_allclose(centre_error, bound, rtol=1e-9)
        errors.append(error.max())
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.05)


def test_scattered_quadratic_is_within_the_linear_triangle_bound():
    # On a triangle, I f(x) - f(x) = 1/2 sum_i w_i (v_i - x)^T H (v_i - x) for quadratic f,
    # so |error| <= ||H||_2 / 2 * max_i |v_i - x|^2 over the triangle's vertices v_i.
    rng = np.random.default_rng(3)
    corners = np.array([[10, 30], [10, 250], [200, 30], [200, 250]], dtype=float)
    flex = np.vstack([corners, np.column_stack(random_queries(rng, 400, DOMAIN))])
    lut, domain = tabulate_surface(np.column_stack([flex, quadratic_surface(*flex.T)]), DOMAIN, 40)
    nodes = np.stack(np.meshgrid(*lut_grid(domain, 40), indexing="ij"), axis=-1).reshape(-1, 2)
    triangulation = Delaunay(flex)
    vertices = flex[triangulation.simplices[triangulation.find_simplex(nodes)]]
    reach2 = np.max(np.sum((vertices - nodes[:, None, :]) ** 2, axis=-1), axis=1)
    bound = 0.5 * np.linalg.norm(QUADRATIC_HESSIAN, 2) * reach2
    error = np.abs(lut.ravel() - quadratic_surface(*nodes.T))
    assert np.all(error <= bound * (1 + 1e-9) + 1e-12)
    assert error.max() > 0.05 * bound.max()  # the bound is not vacuous here


def test_lut_has_no_nan_outside_the_hull_and_uses_the_nearest_hull_point():
    rng = np.random.default_rng(4)
    # a blob in the middle of the rectangle, far from covering it
    angle = rng.uniform(0, 2 * np.pi, 200)
    radius = np.sqrt(rng.uniform(0, 1, 200))
    flex = np.column_stack([105 + 60 * radius * np.cos(angle), 140 + 70 * radius * np.sin(angle)])
    values = quadratic_surface(*flex.T)
    lut, domain = tabulate_surface(np.column_stack([flex, values]), DOMAIN, 25)
    assert np.all(np.isfinite(lut))
    nodes = np.stack(np.meshgrid(*lut_grid(domain, 25), indexing="ij"), axis=-1).reshape(-1, 2)
    outside = Delaunay(flex).find_simplex(nodes) < 0
    assert outside.mean() > 0.5
    # brute force: the hull boundary sampled densely, values linear along each edge
    hull = ConvexHull(flex)
    fractions = np.linspace(0, 1, 2001)[:, None]
    boundary = np.vstack([flex[a] + fractions * (flex[b] - flex[a]) for a, b in hull.simplices])
    boundary_values = np.concatenate([values[a] + fractions[:, 0] * (values[b] - values[a])
                                      for a, b in hull.simplices])
    nearest = np.argmin(np.sum((nodes[outside][:, None, :] - boundary[None]) ** 2, axis=-1), axis=1)
    np.testing.assert_allclose(lut.ravel()[outside], boundary_values[nearest], atol=2e-3)


def test_tabulation_rejects_collinear_points():
    points = np.column_stack([np.arange(5.0), np.arange(5.0), np.ones(5)])
    with pytest.raises(ValueError, match="span"):
        tabulate_surface(points, [0, 4, 0, 4], 8)


# --------------------------------------------------------------------------- look-up


@pytest.fixture
def random_lut():
    return np.random.default_rng(5).normal(200.0, 20.0, size=(7, 11))  # non-square: catches transposes


def test_lookup_matches_regular_grid_interpolator_inside(random_lut):
    # more readings than one look-up block, with a partial last block
    queries = random_queries(np.random.default_rng(6), 100_003, DOMAIN)
    expected = reference_interpolator(random_lut, DOMAIN)(np.column_stack(queries))
    for mode in ("clamp", "extrapolate", "nan"):
        np.testing.assert_allclose(lut_lookup(random_lut, DOMAIN, *queries, out_of_domain=mode),
                                   expected, rtol=1e-12, atol=1e-12)


def test_lookup_at_nodes_and_edges_returns_the_table(random_lut):
    left, right = np.meshgrid(*lut_grid(DOMAIN, random_lut.shape), indexing="ij")
    np.testing.assert_allclose(lut_lookup(random_lut, DOMAIN, left, right), random_lut, rtol=1e-13)


def test_lookup_out_of_domain_modes(random_lut):
    queries = random_queries(np.random.default_rng(7), 5000, DOMAIN, margin=0.5)
    stacked = np.column_stack(queries)
    clipped = np.column_stack([np.clip(queries[0], DOMAIN[0], DOMAIN[1]), np.clip(queries[1], DOMAIN[2], DOMAIN[3])])
    assert count_outside(DOMAIN, *queries) > 2000
    np.testing.assert_allclose(lut_lookup(random_lut, DOMAIN, *queries, out_of_domain="clamp"),
                               reference_interpolator(random_lut, DOMAIN)(clipped), rtol=1e-12)
    np.testing.assert_allclose(lut_lookup(random_lut, DOMAIN, *queries, out_of_domain="extrapolate"),
                               reference_interpolator(random_lut, DOMAIN, fill_value=None)(stacked), rtol=1e-12)
    np.testing.assert_allclose(lut_lookup(random_lut, DOMAIN, *queries, out_of_domain="nan"),
                               reference_interpolator(random_lut, DOMAIN)(stacked), rtol=1e-12)


def test_lookup_accepts_float32_and_returns_float64(random_lut):
    domain = DOMAIN + 0.1  # not float32-representable: float32 arithmetic would show
    queries = [q.astype(np.float32) for q in random_queries(np.random.default_rng(8), 3000, domain)]
    result = lut_lookup(random_lut, domain, *queries)
    assert result.dtype == np.float64
    expected = reference_interpolator(random_lut, domain)(np.column_stack(queries).astype(np.float64))
    np.testing.assert_allclose(result, expected, rtol=1e-12)


def test_lookup_shapes_nan_and_empty_input(random_lut):
    grid = np.full((4, 5), 100.0)
    assert lut_lookup(random_lut, DOMAIN, grid, 60.0).shape == (4, 5)
    assert lut_lookup(random_lut, DOMAIN, 100.0, 60.0).shape == ()
    assert lut_lookup(random_lut, DOMAIN, [], []).shape == (0,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for mode in ("clamp", "extrapolate", "nan"):
            result = lut_lookup(random_lut, DOMAIN, [np.nan, 100.0, 50.0], [60.0, np.nan, 60.0], out_of_domain=mode)
            assert np.isnan(result[:2]).all() and np.isfinite(result[2])


def test_lookup_rejects_bad_arguments(random_lut):
    with pytest.raises(ValueError, match="out_of_domain"):
        lut_lookup(random_lut, DOMAIN, 1.0, 1.0, out_of_domain="wrap")
    with pytest.raises(ValueError, match="lut"):
        lut_lookup(np.ones(5), DOMAIN, 1.0, 1.0)
    with pytest.raises(ValueError, match="domain"):
        lut_lookup(random_lut, [1, 0, 0, 1], 1.0, 1.0)


@given(lut=arrays(np.float64, st.tuples(st.integers(2, 6), st.integers(2, 6)), elements=st.floats(-1e3, 1e3)),
       lo=st.tuples(st.floats(-100, 100), st.floats(-100, 100)),
       size=st.tuples(st.floats(0.5, 300), st.floats(0.5, 300)),
       unit=arrays(np.float64, (2, 20), elements=st.floats(-0.5, 1.5)))
def test_lookup_property(lut, lo, size, unit):
    domain = np.array([lo[0], lo[0] + size[0], lo[1], lo[1] + size[1]])
    s_left, s_right = domain[0] + unit[0] * size[0], domain[2] + unit[1] * size[1]
    clamped = lut_lookup(lut, domain, s_left, s_right)
    magnitude = 1 + np.abs(lut).max()
    assert np.all(clamped >= lut.min() - 1e-12 * magnitude) and np.all(clamped <= lut.max() + 1e-12 * magnitude)
    clipped = np.column_stack([np.clip(s_left, domain[0], domain[1]), np.clip(s_right, domain[2], domain[3])])
    np.testing.assert_allclose(clamped, reference_interpolator(lut, domain)(clipped), rtol=1e-9, atol=1e-9 * magnitude)
    np.testing.assert_allclose(
        lut_lookup(lut, domain, s_left, s_right, out_of_domain="extrapolate"),
        reference_interpolator(lut, domain, fill_value=None)(np.column_stack([s_left, s_right])),
        rtol=1e-9, atol=1e-9 * magnitude)
    inside = (s_left >= domain[0]) & (s_left <= domain[1]) & (s_right >= domain[2]) & (s_right <= domain[3])
    with_nan = lut_lookup(lut, domain, s_left, s_right, out_of_domain="nan")
    assert np.array_equal(np.isnan(with_nan), ~inside)
    np.testing.assert_array_equal(with_nan[inside], clamped[inside])


def test_count_outside():
    domain = [0.0, 1.0, 0.0, 1.0]
    left = [0.0, 1.0, 1.5, 0.5, -0.1, np.nan, 0.3]
    right = [1.0, 0.0, 0.5, 2.0, -3.0, 0.5, np.nan]
    assert count_outside(domain, left, right) == 3  # edges are inside; NaN is missing, not outside
    assert count_outside(domain, np.full((3, 4), 2.0), 0.5) == 12


# --------------------------------------------------------------------------- end to end

FLAT_LEFT, FLAT_RIGHT = 60.0, 200.0  # readings of the flat posture "A"


def synthetic_surface(left, right):
    dl, dr = left - FLAT_LEFT, right - FLAT_RIGHT
    return 230 - 0.004 * dl ** 2 - 0.003 * dr ** 2 - 0.002 * dl * dr


def synthetic_trajectories(rng, n=300, noise=0.4):
    """The paper's three zero-abduction trajectories on synthetic_surface.

    The left flex reading rises with flexion, the right one falls.
    """
    t = np.linspace(0.0, 1.0, n) ** 1.2

    def trajectory(left, right):
        left, right = left + rng.normal(0, noise, n), right + rng.normal(0, noise, n)
        return np.column_stack([left, right, synthetic_surface(left, right) + rng.normal(0, noise, n)])

    return (trajectory(FLAT_LEFT + 130 * t, FLAT_RIGHT + 0 * t), trajectory(FLAT_LEFT + 120 * t, FLAT_RIGHT - 125 * t),
            trajectory(FLAT_LEFT + 0 * t, FLAT_RIGHT - 130 * t))


@pytest.fixture(scope="module")
def synthetic_fit():
    trajectories = synthetic_trajectories(np.random.default_rng(9))
    surface = fit_zero_abduction_surface(*trajectories, n_arc_samples=16, n_rotations=1601,
                                         n_parabola_samples=16, lut_resolution=64)
    return trajectories, surface


def test_end_to_end_reproduces_a_known_surface(synthetic_fit):
    trajectories, surface = synthetic_fit
    assert surface["x_left"] == pytest.approx(FLAT_RIGHT, abs=0.3)
    assert surface["x_right"] == pytest.approx(FLAT_LEFT, abs=0.3)
    assert surface["cubic_coefficients"][0, 3] == pytest.approx(230.0, abs=0.5)
    assert surface["n_skipped_triplets"] == 0
    assert np.all(np.isfinite(surface["lut"]))
    rng = np.random.default_rng(10)
    queries = np.column_stack(random_queries(rng, 100_000, surface["domain"]))
    # The parabola spine is the paper's approximation: S0's true cross-section through a
    # triplet has no extremum exactly at the common point, and the mismatch grows with the
    # distance from "A". Near "A" the LUT is within noise; at the rim within ~8 % of S0's range.
    for fraction, max_error in ((0.6, 2.0), (1.0, 6.0)):
        n = int(fraction * len(trajectories[0]))
        region = Delaunay(np.concatenate([points[:n, :2] for points in trajectories]))
        inside = queries[region.find_simplex(queries) >= 0]
        error = lut_lookup(surface["lut"], surface["domain"], *inside.T) - synthetic_surface(*inside.T)
        assert np.abs(error).max() < max_error
        assert np.sqrt(np.mean(error ** 2)) < max_error / 3


def test_end_to_end_result_holds_only_plain_values(synthetic_fit):
    _, surface = synthetic_fit
    for name, value in surface.items():
        assert isinstance(value, (float, int, np.ndarray)), name
        if isinstance(value, np.ndarray):
            assert value.dtype.kind in "fi", name
    assert surface["lut"].shape == (64, 64)
    assert surface["curve_samples"].shape == (3, 16, 3)
    np.testing.assert_array_equal(surface["domain"], [
        min(p[:, 0].min() for p in synthetic_fit[0]), max(p[:, 0].max() for p in synthetic_fit[0]),
        min(p[:, 1].min() for p in synthetic_fit[0]), max(p[:, 1].max() for p in synthetic_fit[0])])


def test_a_wider_given_domain_stretches_the_cubics_to_its_edge():
    # S_w on the domain it shares with S0: past its own data it follows its cubics, not a flat fill.
    trajectories = synthetic_trajectories(np.random.default_rng(11), noise=0.0)
    fit = dict(n_arc_samples=16, n_rotations=401, n_parabola_samples=9, lut_resolution=64)
    own = fit_zero_abduction_surface(*trajectories, **fit)
    lo_left, hi_left, lo_right, hi_right = own["domain"]
    wider = [lo_left, hi_left + 30.0, lo_right - 30.0, hi_right]
    surface = fit_zero_abduction_surface(*trajectories, domain=wider, **fit)
    assert surface["curve_ends"][1] > own["curve_ends"][1]
    # Along the spine, 10-20 counts past the data (the fist's direction), the stretched surface tracks S0.
    t = np.array([0.08, 0.15])
    left, right = hi_left - 10.0 + 120.0 * t, lo_right + 5.0 - 125.0 * t
    stretched = np.abs(lut_lookup(surface["lut"], surface["domain"], left, right) - synthetic_surface(left, right))
    flat = np.abs(lut_lookup(own["lut"], own["domain"], left, right) - synthetic_surface(left, right))
    assert np.all(stretched < flat), (stretched, flat)
