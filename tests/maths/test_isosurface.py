"""Steps 1-3 of the zero-abduction isosurface (paper, section 5.2) against analytic cases."""

import warnings

import numpy as np
import pytest
from hypothesis import given, strategies as st
from scipy.integrate import quad
from scipy.optimize import brentq

from glove_estimators.maths import (
    DegenerateTripletWarning, PlaneFit, curve_exit_x, fit_parabola_spine, fit_plane_projection,
    fit_shared_cubics, plane_to_points, project_to_plane, sample_arc_length,
    sample_zero_abduction_curves,
)
from glove_estimators.maths._isosurface import (
    _initial_plane_parameters, _plane_jacobian, _plane_residuals, _shared_cubic_jacobian,
    _shared_cubic_residuals,
)

X_LEFT, X_RIGHT = 120.0, 80.0


def central_difference_jacobian(function, params, step=1e-6):
    """Jacobian of ``function`` at ``params`` by central differences, column by column."""
    columns = []
    for k in range(len(params)):
        delta = np.zeros_like(params)
        delta[k] = step
        columns.append((function(params + delta) - function(params - delta)) / (2 * step))
    return np.column_stack(columns)


def plane_trajectories(rng, left_sign=1.0, right_sign=1.0, noise=0.5, n=150):
    """Trajectories on the planes s_right = X_LEFT, s_left = X_RIGHT and a common plane.

    ``left_sign``/``right_sign`` say whether each flex reading rises (+1) or falls (-1)
    with flexion. Returns the three trajectories and the common plane's true +x angle.
    """
    t = np.linspace(0.0, 1.0, n)
    angle = np.arctan2(right_sign * 0.8, left_sign * 1.0)
    along, normal = np.array([np.cos(angle), np.sin(angle)]), np.array([-np.sin(angle), np.cos(angle)])
    left = np.column_stack([X_RIGHT + left_sign * 110 * t, X_LEFT + rng.normal(0, noise, n), 200 - 40 * t])
    right = np.column_stack([X_RIGHT + rng.normal(0, noise, n), X_LEFT + right_sign * 100 * t, 200 - 30 * t])
    flex = (np.array([X_RIGHT, X_LEFT]) + (120 * t)[:, None] * along
            + rng.normal(0, noise, n)[:, None] * normal)
    common = np.column_stack([flex, 200 - 60 * t])
    return left, common, right, angle


def eq3_cost(params, left, common, right):
    """Eq. 3 written with explicit projections P y = y - (n . (y - p0)) n onto each vertical plane."""
    x_left, x_right, angle = params
    p0 = np.array([x_right, x_left, 0.0])
    total = 0.0
    for points, normal in ((left, [0.0, 1.0, 0.0]), (common, [-np.sin(angle), np.cos(angle), 0.0]),
                           (right, [1.0, 0.0, 0.0])):
        normal = np.asarray(normal)
        projected = points - ((points - p0) @ normal)[:, None] * normal
        total += np.sum((projected - points) ** 2)
    return total


# --------------------------------------------------------------------------- step 1


@pytest.mark.parametrize("left_sign", [1.0, -1.0])
@pytest.mark.parametrize("right_sign", [1.0, -1.0])
def test_plane_fit_recovers_known_planes(left_sign, right_sign):
    rng = np.random.default_rng(3)
    left, common, right, angle = plane_trajectories(rng, left_sign, right_sign)
    planes = fit_plane_projection(left, common, right)
    # noise 0.5 over 150 points: parameter errors ~0.05 counts, angle ~1e-3 rad
    assert planes.x_left == pytest.approx(X_LEFT, abs=0.25)
    assert planes.x_right == pytest.approx(X_RIGHT, abs=0.25)
    assert planes.x_middle_angle == pytest.approx(angle, abs=5e-3)
    np.testing.assert_allclose(planes.directions, [[left_sign, 0.0], [np.cos(angle), np.sin(angle)],
                                                   [0.0, right_sign]], atol=5e-3)
    np.testing.assert_array_equal(planes.origin, [planes.x_right, planes.x_left])


def test_plane_fit_is_exact_on_noise_free_planes():
    left, common, right, angle = plane_trajectories(np.random.default_rng(0), -1.0, 1.0, noise=0.0)
    planes = fit_plane_projection(left, common, right)
    np.testing.assert_allclose([planes.x_left, planes.x_right, planes.x_middle_angle],
                               [X_LEFT, X_RIGHT, angle], atol=1e-9)
    assert planes.cost == pytest.approx(0.0, abs=1e-12)


def test_plane_directions_point_into_the_data():
    left, common, right, _ = plane_trajectories(np.random.default_rng(1), -1.0, -1.0)
    planes = fit_plane_projection(left, common, right)
    for points, direction in zip((left, common, right), planes.directions):
        x, _ = project_to_plane(points, planes.origin, direction)
        assert np.mean(x > 0) > 0.9
        assert np.linalg.norm(direction) == pytest.approx(1.0)


def test_plane_jacobian_matches_finite_differences():
    rng = np.random.default_rng(7)
    left, common, right, _ = plane_trajectories(rng, 1.0, -1.0, n=20)
    for params in rng.normal([X_LEFT, X_RIGHT, -0.6], [5.0, 5.0, 0.3], size=(5, 3)):
        numeric = central_difference_jacobian(lambda p: _plane_residuals(p, left, common, right), params)
        np.testing.assert_allclose(_plane_jacobian(params, left, common, right), numeric, atol=1e-6)


def test_plane_fit_minimises_eq3():
    # The common trajectory is bent, so the joint optimum differs from the paper's start.
    rng = np.random.default_rng(11)
    left, common, right, _ = plane_trajectories(rng, 1.0, 1.0)
    common = common + np.column_stack([np.zeros(len(common)), 8 * np.sin(np.linspace(0, np.pi, len(common))),
                                       np.zeros(len(common))])
    planes = fit_plane_projection(left, common, right)
    best = np.array([planes.x_left, planes.x_right, planes.x_middle_angle])
    start = _initial_plane_parameters(left, common, right)
    assert eq3_cost(best, left, common, right) < eq3_cost(start, left, common, right)
    assert planes.cost == pytest.approx(eq3_cost(best, left, common, right), rel=1e-9)
    gradient = central_difference_jacobian(lambda p: np.atleast_1d(eq3_cost(p, left, common, right)), best, 1e-5)
    assert np.all(np.abs(gradient) < 1e-4 * eq3_cost(best, left, common, right))


def test_initial_planes_follow_the_paper():
    rng = np.random.default_rng(5)
    left, common, right, _ = plane_trajectories(rng, 1.0, -1.0, noise=2.0)
    x_left, x_right, angle = _initial_plane_parameters(left, common, right)
    assert x_left == pytest.approx(left[:, 1].mean())
    assert x_right == pytest.approx(right[:, 0].mean())
    towards_centre = common[:, :2].mean(axis=0) - [x_right, x_left]
    across = np.cos(angle) * towards_centre[1] - np.sin(angle) * towards_centre[0]
    assert across == pytest.approx(0.0, abs=1e-9)
    assert np.cos(angle) * towards_centre[0] + np.sin(angle) * towards_centre[1] > 0


def test_projection_round_trip_and_signed_distance():
    rng = np.random.default_rng(2)
    origin, direction = np.array([10.0, -4.0]), np.array([0.6, -0.8])
    x, y = rng.uniform(-50, 50, 30), rng.uniform(0, 255, 30)
    points = plane_to_points(x, y, origin, direction)
    np.testing.assert_allclose(np.linalg.norm(points[:, :2] - origin, axis=1), np.abs(x))
    back_x, back_y = project_to_plane(points, origin, direction)
    np.testing.assert_allclose(back_x, x, atol=1e-12)
    np.testing.assert_array_equal(back_y, y)


@pytest.mark.parametrize("bad", [np.zeros((5, 2)), np.zeros(3), np.full((4, 3), np.nan)])
def test_plane_fit_rejects_bad_input(bad):
    good = np.ones((4, 3))
    with pytest.raises(ValueError):
        fit_plane_projection(bad, good, good)


# --------------------------------------------------------------------------- step 2

TRUE_CUBICS = np.array([[2e-6, -3.5e-3, -0.05, 215.0],
                        [-1e-6, -2.5e-3, -0.02, 215.0],
                        [4e-6, -3e-3, 0.03, 215.0]])


def cubic_samples(rng, coefficients, noise, scale=1.0, n=200):
    xs = [np.sort(rng.uniform(0.0, 130.0 * scale, n)) for _ in coefficients]
    ys = [np.polyval(row, x) + rng.normal(0, noise, n) for row, x in zip(coefficients, xs)]
    return xs, ys


def test_shared_cubics_recover_noisy_coefficients():
    xs, ys = cubic_samples(np.random.default_rng(4), TRUE_CUBICS, noise=0.3)
    fitted = fit_shared_cubics(xs, ys)
    assert fitted.shape == (3, 4)
    assert np.all(fitted[:, 3] == fitted[0, 3])
    assert fitted[0, 3] == pytest.approx(215.0, abs=0.3)
    grid = np.linspace(0, 130, 50)
    for got, want in zip(fitted, TRUE_CUBICS):
        np.testing.assert_allclose(np.polyval(got, grid), np.polyval(want, grid), atol=0.4)


def test_shared_cubics_are_exact_on_noise_free_data_at_12_bit_scale():
    scaled = TRUE_CUBICS / np.array([16.0 ** 3, 16.0 ** 2, 16.0, 1.0]) * [1, 1, 1, 16.0]
    xs, ys = cubic_samples(np.random.default_rng(8), scaled, noise=0.0, scale=16.0)
    np.testing.assert_allclose(fit_shared_cubics(xs, ys), scaled, rtol=1e-7)


def test_shared_cubics_solve_the_joint_least_squares_problem():
    xs, ys = cubic_samples(np.random.default_rng(9), TRUE_CUBICS, noise=2.0, n=40)
    design = np.zeros((120, 10))
    for k, x in enumerate(xs):
        design[40 * k:40 * (k + 1), 3 * k:3 * k + 3] = np.column_stack([x ** 3, x ** 2, x])
    design[:, 9] = 1.0
    solution = np.linalg.lstsq(design, np.concatenate(ys), rcond=None)[0]
    fitted = fit_shared_cubics(xs, ys)
    np.testing.assert_allclose(fitted[:, :3].ravel(), solution[:9], rtol=1e-6, atol=1e-12)
    assert fitted[0, 3] == pytest.approx(solution[9], rel=1e-9)


def test_shared_cubic_jacobian_matches_finite_differences():
    rng = np.random.default_rng(10)
    xs, ys = cubic_samples(rng, TRUE_CUBICS, noise=1.0, n=15)
    xs = [x / 130.0 for x in xs]
    params = rng.normal(size=10)
    numeric = central_difference_jacobian(lambda p: _shared_cubic_residuals(p, xs, ys), params)
    np.testing.assert_allclose(_shared_cubic_jacobian(params, xs, ys), numeric, atol=1e-6)


def test_shared_cubics_need_four_points_per_curve():
    x = np.arange(3.0)
    with pytest.raises(ValueError, match="at least 4"):
        fit_shared_cubics([x, x, x], [x, x, x])


# --------------------------------------------------------------------------- arc length


def polyline_lengths(coefficients, x, points_per_segment=4001):
    """Length of the graph between consecutive abscissae, by a dense polyline."""
    lengths = []
    for lo, hi in zip(x[:-1], x[1:]):
        dense = np.linspace(lo, hi, points_per_segment)
        lengths.append(np.sum(np.hypot(np.diff(dense), np.diff(np.polyval(coefficients, dense)))))
    return np.array(lengths)


@pytest.mark.parametrize("coefficients, x_start, x_end", [
    (TRUE_CUBICS[0], 0.0, 130.0),
    ([1e-4, -0.03, 1.5, 200.0], 0.0, 150.0),
    ([0.8, -0.3, 0.0], -1.5, 2.0),
])
def test_arc_length_samples_are_equidistant(coefficients, x_start, x_end):
    x = sample_arc_length(coefficients, x_end, 12, x_start=x_start)
    assert x[0] == x_start and x[-1] == x_end
    assert np.all(np.diff(x) > 0)
    lengths = polyline_lengths(coefficients, x)
    # dense polyline underestimates each segment by O(h^2) ~ 1e-8 relative
    np.testing.assert_allclose(lengths, lengths.mean(), rtol=1e-6)


def test_arc_length_total_matches_quadrature():
    coefficients = [3e-5, -0.02, 0.7, 10.0]
    x = sample_arc_length(coefficients, 140.0, 8)
    derivative = np.polyder(coefficients)
    speed = lambda v: np.sqrt(1 + np.polyval(derivative, v) ** 2)  # noqa: E731
    segments = [quad(speed, lo, hi, epsabs=1e-13, epsrel=1e-13)[0] for lo, hi in zip(x[:-1], x[1:])]
    np.testing.assert_allclose(segments, quad(speed, 0, 140.0, epsrel=1e-13)[0] / 7, rtol=1e-9)


@given(coefficients=st.lists(st.floats(-2.0, 2.0), min_size=2, max_size=4),
       x_end=st.floats(0.1, 3.0), n=st.integers(2, 9))
def test_arc_length_property(coefficients, x_end, n):
    x = sample_arc_length(coefficients, x_end, n)
    derivative = np.polyder(coefficients)
    speed = lambda v: np.sqrt(1 + np.polyval(derivative, v) ** 2)  # noqa: E731
    segments = [quad(speed, lo, hi, epsabs=1e-13, epsrel=1e-12)[0] for lo, hi in zip(x[:-1], x[1:])]
    np.testing.assert_allclose(segments, np.mean(segments), rtol=1e-8)


def test_arc_length_of_a_line_is_uniform_and_bad_ranges_raise():
    np.testing.assert_allclose(sample_arc_length([-0.7, 3.0], 9.0, 10), np.arange(10.0), atol=1e-12)
    with pytest.raises(ValueError):
        sample_arc_length([1.0, 0.0], 0.0, 5)
    with pytest.raises(ValueError):
        sample_arc_length([1.0, 0.0], 1.0, 1)


# --------------------------------------------------------------------------- box exit


BOX_LO, BOX_HI = np.array([0.0, 0.0, 100.0]), np.array([50.0, 40.0, 200.0])


@pytest.mark.parametrize("coefficients, direction, expected", [
    ([-0.5, 180.0], [1.0, 0.0], 50.0),                # through the s_left face
    ([-0.5, 180.0], [0.0, 1.0], 40.0),                # through the s_right face
    ([-0.5, 180.0], [0.6, 0.8], 50.0),                # diagonal: s_right face at x = 40 / 0.8
    ([-4.0, 180.0], [1.0, 0.0], 20.0),                # through the bottom
    ([0.1, -2.0, 190.0], [1.0, 0.0], 10.0 + np.sqrt(200.0)),  # dips, then rises through the top
    ([-1.0, 0.0, 200.0], [1.0, 0.0], 10.0),           # starts on the top face heading in
])
def test_curve_exit_x(coefficients, direction, expected):
    origin = np.array([0.0, 0.0])
    x_end = curve_exit_x(coefficients, origin, direction, BOX_LO, BOX_HI)
    assert x_end == pytest.approx(expected, rel=1e-9)
    inside = np.linspace(0, x_end, 500)[1:-1]
    points = plane_to_points(inside, np.polyval(coefficients, inside), origin, direction)
    assert np.all((points >= BOX_LO) & (points <= BOX_HI))
    beyond = x_end * (1 + 1e-6)
    point = plane_to_points([beyond], [np.polyval(coefficients, beyond)], origin, direction)
    assert np.any((point < BOX_LO) | (point > BOX_HI))


def test_curve_starting_on_the_boundary_heading_out_has_not_left_there():
    # Documented choice: only the flex face can end such a curve.
    assert curve_exit_x([-2.0, 100.0], [0.0, 0.0], [1.0, 0.0], BOX_LO, BOX_HI) == pytest.approx(50.0)


def test_curve_exit_rejects_a_start_outside_the_box():
    with pytest.raises(ValueError, match="outside"):
        curve_exit_x([-1.0, 250.0], [0.0, 0.0], [1.0, 0.0], BOX_LO, BOX_HI)


def test_curve_samples_share_the_origin_and_end_on_the_box():
    planes = PlaneFit(x_left=30.0, x_right=5.0, x_middle_angle=np.arctan2(-0.8, 0.6),
                      directions=np.array([[1.0, 0.0], [0.6, -0.8], [0.0, -1.0]]), cost=0.0)
    box_lo, box_hi = np.array([5.0, 0.0, 120.0]), np.array([60.0, 30.0, 220.0])
    cubics = np.array([[0, -0.01, -0.5, 200.0], [0, 0, -1.0, 200.0], [1e-4, 0, -0.2, 200.0]])
    curves = sample_zero_abduction_curves(cubics, planes, box_lo, box_hi, 9)
    assert curves.points.shape == (3, 9, 3)
    np.testing.assert_allclose(curves.points[:, 0], [[5.0, 30.0, 200.0]] * 3)
    for points, x, direction, row in zip(curves.points, curves.x, planes.directions, cubics):
        plane_x, y = project_to_plane(points, planes.origin, direction)
        np.testing.assert_allclose(plane_x, x, atol=1e-12)       # on its plane, at the sampled x
        np.testing.assert_allclose(y, np.polyval(row, x), atol=1e-12)
        on_face = np.isclose(points[-1], box_lo) | np.isclose(points[-1], box_hi)
        assert on_face.any()


# --------------------------------------------------------------------------- step 3


def vertical_plane_triplet(angle_degrees, curvature=-0.02, x_left=-40.0, x_right=70.0):
    """A triplet on a known parabola with its vertex at the common point.

    The plane is vertical, so the initial frame's y axis is s_abd itself; the parabola's
    frame is that frame rotated by ``angle_degrees`` (x towards y).
    """
    centre = np.array([100.0, 80.0, 190.0])
    across = np.array([-0.6, 0.8, 0.0])
    up = np.array([0.0, 0.0, 1.0])
    phi = np.radians(angle_degrees)
    x_axis, y_axis = np.cos(phi) * across + np.sin(phi) * up, -np.sin(phi) * across + np.cos(phi) * up
    on_parabola = lambda x: centre + x * x_axis + curvature * x ** 2 * y_axis  # noqa: E731
    return [np.vstack([np.zeros(3), on_parabola(x)]) for x in (x_left, 0.0, x_right)]


def test_spine_recovers_a_known_unrotated_parabola():
    left, common, right = vertical_plane_triplet(0.0)
    spine = fit_parabola_spine(left, common, right, n_rotations=161, n_samples=7)
    np.testing.assert_array_equal(spine.triplet_index, [1])
    assert spine.rotation[0] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(spine.coefficients[0], [-0.02, 0.0], atol=1e-12)
    np.testing.assert_allclose(spine.points[0, [0, -1]], [left[1], right[1]], atol=1e-9)


@pytest.mark.parametrize("angle", [25.0, -37.0])
def test_spine_finds_the_rotation_of_a_tilted_parabola(angle):
    left, common, right = vertical_plane_triplet(angle)
    spine = fit_parabola_spine(left, common, right, n_rotations=1601, n_samples=5)
    assert np.degrees(spine.rotation[0]) == pytest.approx(angle, abs=0.1)  # grid step 0.1 degrees
    assert spine.coefficients[0, 0] == pytest.approx(-0.02, rel=1e-2)


def surface_triplets(n=12):
    """Corresponding samples of three cubics on planes as in the paper's Fig. 6."""
    planes = PlaneFit(x_left=200.0, x_right=60.0, x_middle_angle=np.arctan2(-1.0, 1.0),
                      directions=np.array([[1.0, 0.0], [0.5 ** 0.5, -(0.5 ** 0.5)], [0.0, -1.0]]), cost=0.0)
    cubics = np.array([[0, -4e-3, 0, 230.0], [1e-6, -2.5e-3, 0, 230.0], [0, -3e-3, 0, 230.0]])
    curves = sample_zero_abduction_curves(cubics, planes, [60, 60, 100], [200, 200, 240], n)
    return curves.points


def test_spine_extremum_is_at_the_spine_point_within_the_resolution():
    left, common, right = surface_triplets()
    n_rotations = 321
    step = 160.0 / (n_rotations - 1)
    spine = fit_parabola_spine(left, common, right, n_rotations=n_rotations, n_samples=5)
    assert spine.n_skipped == 0 and len(spine.rotation) == len(common) - 1

    def slope_at(index, degrees):
        one = fit_parabola_spine(left[[0, index]], common[[0, index]], right[[0, index]], 1, 2,
                                 rotation_range=(degrees, degrees))
        return one.coefficients[0, 1]

    for index, chosen in zip(spine.triplet_index, np.degrees(spine.rotation)):
        exact = brentq(lambda d: slope_at(index, d), chosen - step, chosen + step)
        assert abs(chosen - exact) <= 0.51 * step  # the grid point nearest the exact rotation


def test_spine_extremum_offset_shrinks_with_the_search_resolution():
    left, common, right = surface_triplets()
    offsets = [fit_parabola_spine(left, common, right, n, 3).extremum_offset.max() for n in (41, 401, 4001)]
    assert offsets[0] > 5 * offsets[1] > 25 * offsets[2]


def test_spine_samples_lie_in_the_triplet_plane_equidistantly():
    left, common, right = surface_triplets()
    spine = fit_parabola_spine(left, common, right, n_rotations=801, n_samples=200)
    for samples, index in zip(spine.points, spine.triplet_index):
        normal = np.cross(left[index] - common[index], right[index] - common[index])
        np.testing.assert_allclose((samples - common[index]) @ normal / np.linalg.norm(normal), 0.0, atol=1e-9)
        np.testing.assert_allclose(samples[[0, -1]], [left[index], right[index]], atol=1e-9)
        chords = np.linalg.norm(np.diff(samples, axis=0), axis=1)
        np.testing.assert_allclose(chords, chords.mean(), rtol=1e-4)  # chord = arc (1 - O(h^2))


def test_degenerate_triplets_are_skipped_with_a_counted_warning():
    origin = np.zeros(3)
    collinear = (np.array([[1.0, 0.0, 10.0]]), np.array([[0.5, 0.5, 10.0]]), np.array([[0.0, 1.0, 10.0]]))
    # in the vertical plane s_right = 5, both points beyond the spine point unless rotated past 84 degrees
    one_sided = (np.array([[1.0, 5.0, 0.1]]), np.array([[0.0, 5.0, 0.0]]), np.array([[2.0, 5.0, 0.3]]))
    good = vertical_plane_triplet(0.0)
    left, common, right = (np.vstack([origin, c[0], o[0], g[1]]) for c, o, g in zip(collinear, one_sided, good))
    with pytest.warns(DegenerateTripletWarning, match=r"skipped 2 of 3.*1 collinear.*1 with left and right"):
        spine = fit_parabola_spine(left, common, right, n_rotations=161, n_samples=4)
    assert spine.n_skipped == 2
    np.testing.assert_array_equal(spine.triplet_index, [3])
    assert np.all(np.isfinite(spine.points))


def test_no_warning_for_the_shared_origin_triplet():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        spine = fit_parabola_spine(*vertical_plane_triplet(0.0), n_rotations=11, n_samples=3)
    assert spine.n_skipped == 0
