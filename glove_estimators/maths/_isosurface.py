"""Zero-abduction isosurface fitting, steps 1-3 of Kahlesz et al. (2004), section 5.2.

Every point is a row ``(s_left, s_right, s_abd)``: the readings of the two
neighbouring MPJ flex sensors and of the abduction sensor between them. The
three zero-abduction trajectories are always passed, and returned, in the order
``left, common, right`` (only the left finger flexes; both flex; only the right
finger flexes). Nothing here assumes that flexion raises a reading: each plane's
``+x`` axis is oriented by where its trajectory's data lie.

Steps (section 5.2.1, details in 5.2.2):

1. :func:`fit_plane_projection` finds the three vertical planes of Eq. 3
   (parameters X_L, X_R, X_M); :func:`project_to_plane` gives plane coordinates.
2. :func:`fit_shared_cubics` fits the three cubics with a shared constant;
   :func:`sample_zero_abduction_curves` samples them equidistantly in arc length
   (:func:`sample_arc_length`) up to where they leave the data's bounding box
   (:func:`curve_exit_x`).
3. :func:`fit_parabola_spine` fits, through each triplet of corresponding curve
   samples, a parabola whose extremum sits at the common-curve point.

Step 4 (triangulation and look-up table) lives in :mod:`._lut`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

__all__ = [
    "PlaneFit", "CurveSamples", "ParabolaSpine", "DegenerateTripletWarning",
    "fit_plane_projection", "project_to_plane", "plane_to_points",
    "fit_shared_cubics", "sample_arc_length", "curve_exit_x",
    "sample_zero_abduction_curves", "fit_parabola_spine",
]

#: Order of every per-trajectory axis (rows of coefficients, planes, samples).
TRAJECTORY_ORDER = ("left", "common", "right")

# 8-point Gauss-Legendre: the arc-length integrand sqrt(1 + p'(x)^2) is analytic,
# so a few hundred panels of this rule are exact to rounding for our curves.
_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(8)


class DegenerateTripletWarning(UserWarning):
    """Some (left, common, right) triplets of step 3 defined no usable parabola."""


def _as_points(points, name, min_rows=1):
    """Validate an (n, 3) array of finite readings and return it as float64."""
    array = np.asarray(points, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"{name} must have shape (n, 3) (s_left, s_right, s_abd); got {array.shape}")
    if array.shape[0] < min_rows:
        raise ValueError(f"{name} needs at least {min_rows} points; got {array.shape[0]}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return array


# --------------------------------------------------------------------------- step 1


@dataclass(frozen=True, eq=False)
class PlaneFit:
    """The three vertical projection planes of step 1 (paper, Eq. 3).

    Attributes
    ----------
    x_left : float
        X_L: the left plane is ``{s_right = X_L}``.
    x_right : float
        X_R: the right plane is ``{s_left = X_R}``.
    x_middle_angle : float
        X_M: angle (radians, in ``(-pi, pi]``) of the common plane's ``+x``
        direction in the ``(s_left, s_right)`` plane, measured from the
        ``s_left`` axis towards the ``s_right`` axis.
    directions : ndarray of shape (3, 2)
        Unit ``+x`` direction of each plane (left, common, right) in the
        ``(s_left, s_right)`` plane, pointing from the common vertical line
        into the data of that plane's trajectory.
    cost : float
        Value of Eq. 3 (sum of squared orthogonal distances) at the optimum.
    """

    x_left: float
    x_right: float
    x_middle_angle: float
    directions: np.ndarray
    cost: float

    @property
    def origin(self):
        """``(s_left, s_right) = (X_R, X_L)``: the vertical line shared by the planes."""
        return np.array([self.x_right, self.x_left])


def _plane_residuals(params, left, common, right):
    """Signed orthogonal distances of Eq. 3 for parameters (X_L, X_R, X_M)."""
    x_left, x_right, angle = params
    common_distance = (-np.sin(angle) * (common[:, 0] - x_right)
                       + np.cos(angle) * (common[:, 1] - x_left))
    return np.concatenate([left[:, 1] - x_left, common_distance, right[:, 0] - x_right])


def _plane_jacobian(params, left, common, right):
    """Analytic Jacobian of :func:`_plane_residuals`, columns d/dX_L, d/dX_R, d/dX_M."""
    x_left, x_right, angle = params
    cos, sin = np.cos(angle), np.sin(angle)
    n_left, n_common = len(left), len(common)
    jacobian = np.zeros((n_left + n_common + len(right), 3))
    jacobian[:n_left, 0] = -1.0
    rows = slice(n_left, n_left + n_common)
    jacobian[rows, 0] = -cos
    jacobian[rows, 1] = sin
    jacobian[rows, 2] = -cos * (common[:, 0] - x_right) - sin * (common[:, 1] - x_left)
    jacobian[n_left + n_common:, 1] = -1.0
    return jacobian


def _initial_plane_parameters(left, common, right):
    """Paper's start: left/right planes through their c.o.g., common plane through
    the common c.o.g. and the initial left/right intersection line."""
    x_left = left[:, 1].mean()
    x_right = right[:, 0].mean()
    common_centre = common[:, :2].mean(axis=0)
    angle = np.arctan2(common_centre[1] - x_left, common_centre[0] - x_right)
    return np.array([x_left, x_right, angle])


def _oriented(direction, points, origin):
    """Flip ``direction`` so that the points lie, on average, on its ``+x`` side."""
    return direction if np.mean((points[:, :2] - origin) @ direction) >= 0 else -direction


def fit_plane_projection(left, common, right):
    """Fit the three vertical projection planes of step 1 (paper, Eq. 3).

    The left plane is ``{s_right = X_L}``, the right plane ``{s_left = X_R}``
    and the common plane is the vertical plane through their intersection line
    ``(s_left, s_right) = (X_R, X_L)`` at angle X_M. The parameters minimise
    the sum of squared orthogonal distances of each trajectory's points to its
    plane (Eq. 3) by Levenberg-Marquardt with the analytic Jacobian, started as
    section 5.2.2 prescribes.

    Parameters
    ----------
    left, common, right : array-like of shape (n_i, 3)
        Zero-abduction trajectories, rows ``(s_left, s_right, s_abd)``.

    Returns
    -------
    PlaneFit
        X_L, X_R, X_M, the oriented in-plane directions and the final cost.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 5)[:, None]
    >>> left = np.hstack([80 + 100 * t, 120 + 0 * t, 200 - 30 * t])
    >>> right = np.hstack([80 + 0 * t, 120 - 90 * t, 200 - 20 * t])
    >>> common = np.hstack([80 + 60 * t, 120 - 60 * t, 200 - 50 * t])
    >>> planes = fit_plane_projection(left, common, right)
    >>> round(planes.x_left, 6), round(planes.x_right, 6), round(float(np.degrees(planes.x_middle_angle)), 6)
    (120.0, 80.0, -45.0)
    >>> planes.directions.round(6) + 0.0
    array([[ 1.      ,  0.      ],
           [ 0.707107, -0.707107],
           [ 0.      , -1.      ]])
    """
    left = _as_points(left, "left")
    common = _as_points(common, "common")
    right = _as_points(right, "right")
    result = least_squares(_plane_residuals, _initial_plane_parameters(left, common, right),
                           jac=_plane_jacobian, method="lm", args=(left, common, right))
    x_left, x_right, angle = result.x
    origin = np.array([x_right, x_left])
    directions = np.array([
        _oriented(np.array([1.0, 0.0]), left, origin),
        _oriented(np.array([np.cos(angle), np.sin(angle)]), common, origin),
        _oriented(np.array([0.0, 1.0]), right, origin),
    ])
    return PlaneFit(x_left=float(x_left), x_right=float(x_right),
                    x_middle_angle=float(np.arctan2(directions[1, 1], directions[1, 0])),
                    directions=directions, cost=float(2.0 * result.cost))


def project_to_plane(points, origin, direction):
    """Plane coordinates of points projected onto a vertical plane (step 1, P_X of Eq. 3).

    Parameters
    ----------
    points : array-like of shape (n, 3)
        Rows ``(s_left, s_right, s_abd)``.
    origin : array-like of shape (2,)
        ``(s_left, s_right)`` of the plane's vertical origin line, normally
        :attr:`PlaneFit.origin`.
    direction : array-like of shape (2,)
        Unit ``+x`` direction of the plane in the ``(s_left, s_right)`` plane,
        normally a row of :attr:`PlaneFit.directions`.

    Returns
    -------
    x : ndarray of shape (n,)
        Signed distance along the plane from the origin line.
    y : ndarray of shape (n,)
        ``s_abd``, unchanged: the plane is vertical.

    Examples
    --------
    >>> x, y = project_to_plane([[3.0, 9.0, 7.0]], origin=[1.0, 1.0], direction=[1.0, 0.0])
    >>> x, y
    (array([2.]), array([7.]))
    """
    points = np.asarray(points, dtype=np.float64)
    x = (points[:, :2] - np.asarray(origin, dtype=np.float64)) @ np.asarray(direction, dtype=np.float64)
    return x, points[:, 2].copy()


def plane_to_points(x, y, origin, direction):
    """Map plane coordinates back to ``(s_left, s_right, s_abd)`` (inverse of :func:`project_to_plane`).

    Parameters
    ----------
    x, y : array-like of shape (n,)
        Plane coordinates: distance along the plane, and ``s_abd``.
    origin, direction : array-like of shape (2,)
        The plane, as in :func:`project_to_plane`.

    Returns
    -------
    ndarray of shape (n, 3)

    Examples
    --------
    >>> plane_to_points([2.0], [7.0], origin=[1.0, 1.0], direction=[0.0, -1.0])
    array([[ 1., -1.,  7.]])
    """
    x = np.asarray(x, dtype=np.float64)
    flex = np.asarray(origin, dtype=np.float64) + x[:, None] * np.asarray(direction, dtype=np.float64)
    return np.column_stack([flex, np.broadcast_to(np.asarray(y, dtype=np.float64), x.shape)])


# --------------------------------------------------------------------------- step 2


def _shared_cubic_residuals(params, xs, ys):
    """Residuals of the joint cubic fit; params are (A, B, C) per curve, then the shared D."""
    return _shared_cubic_jacobian(params, xs, ys) @ params - np.concatenate(ys)


def _shared_cubic_jacobian(params, xs, ys):
    """Analytic Jacobian of :func:`_shared_cubic_residuals`: the model is linear in
    its parameters, so this is its (constant) design matrix."""
    n_total = sum(len(x) for x in xs)
    jacobian = np.zeros((n_total, 3 * len(xs) + 1))
    start = 0
    for curve, x in enumerate(xs):
        rows = slice(start, start + len(x))
        jacobian[rows, 3 * curve:3 * curve + 3] = np.column_stack([x ** 3, x ** 2, x])
        start += len(x)
    jacobian[:, -1] = 1.0
    return jacobian


def _shared_constant_guess(xs, ys, fraction=0.1):
    """Initial shared constant D0: median s_abd of the points nearest x = 0.

    Takes the ``fraction`` of each curve's points with the smallest ``|x|`` (at
    least one per curve), pooled over the curves; the median keeps one
    noisy start sample from dragging D0.
    """
    nearest = [y[np.argsort(np.abs(x))[:max(1, int(np.ceil(fraction * len(x))))]]
               for x, y in zip(xs, ys)]
    return float(np.median(np.concatenate(nearest)))


def fit_shared_cubics(xs, ys):
    """Fit ``y = A_k x^3 + B_k x^2 + C_k x + D`` to each curve with a shared D (step 2).

    As in section 5.2.2: each curve is first fitted without a constant term
    by SVD least squares (to ``y - D0``, with D0 the median ``y`` of the points
    nearest ``x = 0``, see Notes), then all ``3 x 3 + 1`` parameters are fitted
    jointly by Levenberg-Marquardt with the analytic Jacobian. The shared D
    makes the curves meet at the common origin (posture "A" of Fig. 5a).

    Parameters
    ----------
    xs, ys : sequence of array-like of shape (n_k,)
        Plane coordinates of the projected trajectories (left, common, right),
        e.g. from :func:`project_to_plane`. Each curve needs at least 4 points.

    Returns
    -------
    ndarray of shape (n_curves, 4)
        Rows ``(A_k, B_k, C_k, D)``, highest power first (``numpy.polyval``
        order); the last column holds the same D in every row.

    Notes
    -----
    The paper does not say how the constant is handled in the SVD start. We
    subtract D0, the median ``y`` over the 10 % of each curve's points nearest
    ``x = 0`` (at least one per curve): a cubic without constant term cannot
    absorb the large ``s_abd`` offset. The coordinates are scaled by the
    largest ``|x|`` during the fit to keep the ``x^3`` column well conditioned
    for 12-bit readings.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(0.0, 10.0, 11)
    >>> ys = [200 - 2 * x, 200 - 3 * x + 0.1 * x ** 2, 200 + 0.01 * x ** 3]
    >>> (fit_shared_cubics([x, x, x], ys).round(6) + 0.0).tolist()
    [[0.0, 0.0, -2.0, 200.0], [0.0, 0.1, -3.0, 200.0], [0.01, 0.0, 0.0, 200.0]]
    """
    xs = [np.asarray(x, dtype=np.float64).ravel() for x in xs]
    ys = [np.asarray(y, dtype=np.float64).ravel() for y in ys]
    if len(xs) != len(ys) or not xs:
        raise ValueError("xs and ys must hold the same, non-zero number of curves")
    for k, (x, y) in enumerate(zip(xs, ys)):
        if x.shape != y.shape or len(x) < 4:
            raise ValueError(f"curve {k}: x and y need the same length, at least 4 points")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise ValueError(f"curve {k} contains NaN or infinite values")
    scale = max(np.max(np.abs(x)) for x in xs)
    if scale == 0:
        raise ValueError("all x are zero: the curves have no extent")
    ts = [x / scale for x in xs]
    shared_start = _shared_constant_guess(xs, ys)
    start = [np.linalg.lstsq(np.column_stack([t ** 3, t ** 2, t]), y - shared_start, rcond=None)[0]
             for t, y in zip(ts, ys)]
    result = least_squares(_shared_cubic_residuals, np.concatenate(start + [[shared_start]]),
                           jac=_shared_cubic_jacobian, method="lm", args=(ts, ys))
    scaled = result.x[:-1].reshape(len(xs), 3)
    coefficients = np.empty((len(xs), 4))
    coefficients[:, :3] = scaled / scale ** np.array([3.0, 2.0, 1.0])
    coefficients[:, 3] = result.x[-1]
    return coefficients


def _arc_length_between(derivative, start, stop):
    """Arc length of the graph (x, p(x)) from ``start`` to ``stop`` (arrays), by Gauss-Legendre."""
    half = 0.5 * (stop - start)
    x = (0.5 * (start + stop))[..., None] + half[..., None] * _GAUSS_NODES
    return half * (np.sqrt(1.0 + np.polyval(derivative, x) ** 2) @ _GAUSS_WEIGHTS)


def sample_arc_length(coefficients, x_end, n, x_start=0.0, n_panels=256):
    """Abscissae of ``n`` points equidistant in arc length along a polynomial graph.

    Used for the cubics of step 2 and the parabolas of step 3 alike. The arc
    length of ``(x, p(x))`` is integrated numerically (composite 8-point
    Gauss-Legendre on ``n_panels`` panels), inverted by interpolation and then
    polished by Newton steps, to about machine precision.

    Parameters
    ----------
    coefficients : array-like of shape (degree + 1,)
        Polynomial coefficients, highest power first (``numpy.polyval`` order).
    x_end : float
        Abscissa of the last sample; must exceed ``x_start``.
    n : int
        Number of samples, both ends included (at least 2).
    x_start : float, default=0.0
        Abscissa of the first sample.
    n_panels : int, default=256
        Quadrature panels of the arc-length table.

    Returns
    -------
    ndarray of shape (n,)
        Increasing abscissae from ``x_start`` to ``x_end``; consecutive points
        of the graph are an equal arc length apart.

    Examples
    --------
    A straight line is sampled uniformly; on ``y = x^2`` samples crowd towards
    the steep end:

    >>> sample_arc_length([2.0, 1.0], x_end=4.0, n=5)
    array([0., 1., 2., 3., 4.])
    >>> x = sample_arc_length([1.0, 0.0, 0.0], x_end=2.0, n=4)
    >>> bool(x[1] - x[0] > x[3] - x[2])
    True
    """
    coefficients = np.atleast_1d(np.asarray(coefficients, dtype=np.float64))
    x_start, x_end, n = float(x_start), float(x_end), int(n)
    if not x_end > x_start:
        raise ValueError(f"x_end ({x_end}) must exceed x_start ({x_start})")
    if n < 2:
        raise ValueError(f"n must be at least 2; got {n}")
    derivative = np.polyder(coefficients)
    edges = np.linspace(x_start, x_end, n_panels + 1)
    cumulative = np.concatenate([[0.0], np.cumsum(_arc_length_between(derivative, edges[:-1], edges[1:]))])
    targets = np.linspace(0.0, cumulative[-1], n)
    x = np.interp(targets, cumulative, edges)
    for _ in range(8):
        # Newton on s(x) - target, s(x) = table at the panel start + the rest of the panel.
        panel = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, n_panels - 1)
        length = cumulative[panel] + _arc_length_between(derivative, edges[panel], x)
        step = (length - targets) / np.sqrt(1.0 + np.polyval(derivative, x) ** 2)
        x = np.clip(x - step, x_start, x_end)
        if np.max(np.abs(step)) <= 1e-14 * (x_end - x_start):
            break
    x[0], x[-1] = x_start, x_end
    return x


def curve_exit_x(coefficients, origin, direction, box_lo, box_hi):
    """Plane abscissa where a plane curve first leaves an axis-aligned 3-D box (step 2).

    The curve is ``x -> (origin + x * direction, p(x))`` for ``x >= 0``; it
    leaves the box either through a flex face (the flex coordinates move
    linearly with ``x``) or through the top or bottom ``s_abd`` face (a real
    root of ``p(x) - bound`` where the curve heads outwards).

    Parameters
    ----------
    coefficients : array-like
        Polynomial ``p`` in the plane, highest power first.
    origin, direction : array-like of shape (2,)
        The vertical plane, as in :func:`project_to_plane`.
    box_lo, box_hi : array-like of shape (3,)
        Box corners in ``(s_left, s_right, s_abd)``. The curve's start
        ``(origin, p(0))`` must lie inside the box.

    Returns
    -------
    float
        The smallest ``x > 0`` at which the curve reaches the boundary heading
        out. A curve that starts on the boundary and heads inwards has not
        left there.

    Examples
    --------
    >>> curve_exit_x([-1.0, 10.0], origin=[0, 0], direction=[1.0, 0.0],
    ...              box_lo=[0, 0, 0], box_hi=[20, 5, 10])
    10.0
    >>> curve_exit_x([-0.5, 10.0], origin=[0, 0], direction=[1.0, 0.0],
    ...              box_lo=[0, 0, 0], box_hi=[8, 5, 10])
    8.0
    """
    coefficients = np.atleast_1d(np.asarray(coefficients, dtype=np.float64))
    origin = np.asarray(origin, dtype=np.float64)
    direction = np.asarray(direction, dtype=np.float64)
    box_lo = np.asarray(box_lo, dtype=np.float64)
    box_hi = np.asarray(box_hi, dtype=np.float64)
    start = np.append(origin, np.polyval(coefficients, 0.0))
    span = box_hi - box_lo
    if np.any(start < box_lo - 1e-9 * span) or np.any(start > box_hi + 1e-9 * span):
        raise ValueError(f"the curve starts at {start}, outside the box [{box_lo}, {box_hi}]")
    flex_exits = [((box_hi[axis] if direction[axis] > 0 else box_lo[axis]) - origin[axis]) / direction[axis]
                  for axis in (0, 1) if direction[axis] != 0]
    x_end = min(flex_exits)
    if not x_end > 0:
        raise ValueError("the plane direction points out of the box at the origin")
    derivative = np.polyder(coefficients)
    tolerance = 1e-9 * x_end  # a root this close to 0 is the start on the boundary
    for bound, outward in ((box_hi[2], 1.0), (box_lo[2], -1.0)):
        shifted = coefficients.copy()
        shifted[-1] -= bound
        roots = np.roots(shifted) if np.any(shifted[:-1] != 0) else np.empty(0)
        real = roots.real[np.abs(roots.imag) <= 1e-9 * (1.0 + np.abs(roots.real))]
        leaving = real[(real > tolerance) & (real < x_end) & (outward * np.polyval(derivative, real) > 0)]
        if leaving.size:
            x_end = float(leaving.min())
    return float(x_end)


@dataclass(frozen=True, eq=False)
class CurveSamples:
    """The three cubics of step 2, sampled equidistantly in arc length.

    Attributes
    ----------
    x : ndarray of shape (3, n_samples)
        Plane abscissae of the samples, from 0 to ``x_end``.
    points : ndarray of shape (3, n_samples, 3)
        The samples p_left^i, p_common^i, p_right^i as ``(s_left, s_right, s_abd)``;
        ``points[:, 0]`` is the shared origin "A".
    x_end : ndarray of shape (3,)
        Where each curve leaves the bounding box (:func:`curve_exit_x`).
    """

    x: np.ndarray
    points: np.ndarray
    x_end: np.ndarray


def sample_zero_abduction_curves(coefficients, planes, box_lo, box_hi, n_samples):
    """Sample the three cubics of step 2 at N points equidistant in arc length.

    Each curve runs from its plane's origin (``x = 0``, the shared point "A")
    to where it leaves the box in ``+x`` direction (:func:`curve_exit_x`).

    Parameters
    ----------
    coefficients : array-like of shape (3, 4)
        From :func:`fit_shared_cubics`, rows left, common, right.
    planes : PlaneFit
        From :func:`fit_plane_projection`.
    box_lo, box_hi : array-like of shape (3,)
        Bounding box of the data in ``(s_left, s_right, s_abd)``. It is
        enlarged to contain the shared origin ``(X_R, X_L, D)`` when noise puts
        that just outside, so that every curve starts inside.
    n_samples : int
        N, samples per curve including the origin (at least 2).

    Returns
    -------
    CurveSamples

    Examples
    --------
    >>> import numpy as np
    >>> planes = PlaneFit(x_left=0.0, x_right=0.0, x_middle_angle=np.pi / 4,
    ...                   directions=np.array([[1.0, 0.0], [0.5 ** 0.5, 0.5 ** 0.5], [0.0, 1.0]]), cost=0.0)
    >>> cubics = np.array([[0, 0, -1.0, 10.0], [0, 0, 0, 10.0], [0, 0, -2.0, 10.0]])
    >>> curves = sample_zero_abduction_curves(cubics, planes, [0, 0, 0], [4, 4, 10], n_samples=3)
    >>> curves.x_end                      # the common curve leaves through the corner (4, 4)
    array([4.        , 5.65685425, 4.        ])
    >>> curves.points[2]
    array([[ 0.,  0., 10.],
           [ 0.,  2.,  6.],
           [ 0.,  4.,  2.]])
    """
    coefficients = np.asarray(coefficients, dtype=np.float64)
    start = np.append(planes.origin, coefficients[0, -1])
    box_lo = np.minimum(np.asarray(box_lo, dtype=np.float64), start)
    box_hi = np.maximum(np.asarray(box_hi, dtype=np.float64), start)
    x_end = np.array([curve_exit_x(row, planes.origin, direction, box_lo, box_hi)
                      for row, direction in zip(coefficients, planes.directions)])
    x = np.array([sample_arc_length(row, end, n_samples) for row, end in zip(coefficients, x_end)])
    points = np.array([plane_to_points(xk, np.polyval(row, xk), planes.origin, direction)
                       for xk, row, direction in zip(x, coefficients, planes.directions)])
    return CurveSamples(x=x, points=points, x_end=x_end)


# --------------------------------------------------------------------------- step 3


@dataclass(frozen=True, eq=False)
class ParabolaSpine:
    """The parabolas of step 3, one per usable triplet.

    Attributes
    ----------
    points : ndarray of shape (n_parabolas, n_samples, 3)
        Each parabola sampled equidistantly in arc length from the left to the
        right point of its triplet, as ``(s_left, s_right, s_abd)``.
    triplet_index : ndarray of shape (n_parabolas,)
        Index i (0-based, so 1..N-1 for the paper's 2..N) of each triplet.
    rotation : ndarray of shape (n_parabolas,)
        Chosen frame rotation phi (radians) from the initial frame.
    coefficients : ndarray of shape (n_parabolas, 2)
        ``(a, b)`` of ``y = a x^2 + b x`` in the chosen frame.
    extremum_offset : ndarray of shape (n_parabolas,)
        ``|b / (2 a)|``: in-plane distance along ``x`` from the spine point to
        the parabola's extremum (0 when the extremum is exactly at the spine).
    n_skipped : int
        Degenerate triplets left out (see :func:`fit_parabola_spine`).
    """

    points: np.ndarray
    triplet_index: np.ndarray
    rotation: np.ndarray
    coefficients: np.ndarray
    extremum_offset: np.ndarray
    n_skipped: int


def _triplet_frames(left, common, right):
    """Initial in-plane frames of step 3 for every triplet.

    Returns the unit x and y axes (``(K, 3)`` each) and a mask of triplets whose
    plane is defined and not horizontal. y is ``s_abd`` projected into the
    plane; x is perpendicular to it, oriented from the left to the right point.
    """
    to_left, to_right = left - common, right - common
    normal = np.cross(to_left, to_right)
    normal_length = np.linalg.norm(normal, axis=1)
    # Collinear (or coincident) points span no plane: relative test on the sine of their angle.
    usable = normal_length > 1e-10 * np.linalg.norm(to_left, axis=1) * np.linalg.norm(to_right, axis=1)
    unit_normal = np.divide(normal, normal_length[:, None], out=np.zeros_like(normal),
                            where=usable[:, None])
    y_axis = np.array([0.0, 0.0, 1.0]) - unit_normal[:, 2:3] * unit_normal
    y_length = np.linalg.norm(y_axis, axis=1)
    usable &= y_length > 1e-10  # a horizontal plane has no "up" direction to start from
    y_axis = np.divide(y_axis, y_length[:, None], out=np.zeros_like(y_axis), where=usable[:, None])
    x_axis = np.cross(y_axis, unit_normal)
    x_axis *= np.where(np.einsum("ij,ij->i", right - left, x_axis) < 0, -1.0, 1.0)[:, None]
    return x_axis, y_axis, usable


def fit_parabola_spine(left_points, common_points, right_points, n_rotations, n_samples,
                       rotation_range=(-80.0, 80.0)):
    """Fit the spine parabolas of step 3 and sample them in arc length.

    For each triplet ``(p_left^i, p_common^i, p_right^i)``, ``i = 2..N`` (the
    first triplet is the shared origin "A"), a 2-D frame is put in the plane of
    the three points with its origin at ``p_common^i``, its initial y axis the
    ``s_abd`` direction projected into the plane and its x axis oriented from
    the left towards the right point. The parabola ``y = a x^2 + b x`` passes
    through the origin by construction and through the other two points (two
    equations, two unknowns). The frame is rotated in the plane by each angle
    phi of a grid of ``n_rotations`` angles over ``rotation_range``; only angles
    that keep the left point at ``x < 0`` and the right at ``x > 0`` count, and
    the one with the smallest ``|b|`` (the slope at the spine point) wins
    (section 5.2.2, step 3). The extremum therefore sits at ``p_common^i`` only
    to within the grid's resolution.

    Parameters
    ----------
    left_points, common_points, right_points : array-like of shape (N, 3)
        Corresponding arc-length samples of the three curves of step 2
        (:attr:`CurveSamples.points`).
    n_rotations : int
        Number of candidate rotations; the search resolution is
        ``(rotation_range[1] - rotation_range[0]) / (n_rotations - 1)``.
    n_samples : int
        M, samples per parabola, both end points (the left and right triplet
        points) included.
    rotation_range : (float, float), default=(-80.0, 80.0)
        Rotation search interval in degrees. Within +-80 degrees the
        parabola's axis stays within 80 degrees of the projected ``s_abd``
        direction, so the surface keeps opening along ``s_abd``.

    Returns
    -------
    ParabolaSpine

    Warns
    -----
    DegenerateTripletWarning
        Once, with the counts, when some triplets are skipped: collinear
        points (no plane; step 4's linear interpolation already reproduces a
        straight section), a horizontal plane (no projected ``s_abd``
        direction), or no rotation in the range that puts the left and right
        points on opposite sides of the spine point.

    Examples
    --------
    Three points on ``s_abd = 200 - (s_left - s_right)^2 / 2``, in the vertical
    plane ``s_left + s_right = 2``: the unrotated frame already has the extremum at
    the spine point.

    >>> import numpy as np
    >>> common = np.array([[0.0, 0.0, 200.0], [1.0, 1.0, 200.0]])
    >>> left = np.array([[0.0, 0.0, 200.0], [2.0, 0.0, 198.0]])
    >>> right = np.array([[0.0, 0.0, 200.0], [0.0, 2.0, 198.0]])
    >>> spine = fit_parabola_spine(left, common, right, n_rotations=161, n_samples=5)
    >>> spine.triplet_index, np.degrees(spine.rotation) + 0.0, spine.coefficients.round(6) + 0.0
    (array([1]), array([0.]), array([[-1.,  0.]]))
    >>> spine.points[0, [0, -1]].round(9) + 0.0
    array([[  2.,   0., 198.],
           [  0.,   2., 198.]])
    """
    left = _as_points(left_points, "left_points")
    common = _as_points(common_points, "common_points")
    right = _as_points(right_points, "right_points")
    if not left.shape == common.shape == right.shape:
        raise ValueError("the three point sets must have the same shape")
    n_rotations, n_samples = int(n_rotations), int(n_samples)
    if n_rotations < 1 or n_samples < 2:
        raise ValueError("n_rotations must be at least 1 and n_samples at least 2")
    left, common, right = left[1:], common[1:], right[1:]  # i = 2..N: triplet 1 is the shared origin

    x_axis, y_axis, spans_plane = _triplet_frames(left, common, right)
    to_left, to_right = left - common, right - common
    base_left = np.stack([np.einsum("ij,ij->i", to_left, x_axis), np.einsum("ij,ij->i", to_left, y_axis)])
    base_right = np.stack([np.einsum("ij,ij->i", to_right, x_axis), np.einsum("ij,ij->i", to_right, y_axis)])
    angles = np.radians(np.linspace(rotation_range[0], rotation_range[1], n_rotations))
    cos, sin = np.cos(angles)[None, :], np.sin(angles)[None, :]
    # Coordinates in the frame rotated by phi (x towards y for phi > 0): shape (triplets, rotations).
    x_left = cos * base_left[0][:, None] + sin * base_left[1][:, None]
    y_left = -sin * base_left[0][:, None] + cos * base_left[1][:, None]
    x_right = cos * base_right[0][:, None] + sin * base_right[1][:, None]
    y_right = -sin * base_right[0][:, None] + cos * base_right[1][:, None]
    straddles = (x_left < 0) & (x_right > 0) & spans_plane[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        # Cramer's rule for a x^2 + b x = y at the left and right points.
        determinant = x_left * x_right * (x_left - x_right)
        slope = (x_left ** 2 * y_right - x_right ** 2 * y_left) / determinant
        curvature = (y_left * x_right - y_right * x_left) / determinant
    best = np.argmin(np.where(straddles, np.abs(slope), np.inf), axis=1)
    kept = np.flatnonzero(straddles.any(axis=1))

    n_collinear = int(np.count_nonzero(~spans_plane))
    n_one_sided = int(np.count_nonzero(spans_plane & ~straddles.any(axis=1)))
    if n_collinear or n_one_sided:
        warnings.warn(
            f"skipped {n_collinear + n_one_sided} of {len(common)} spine triplets: {n_collinear} collinear "
            f"or in a horizontal plane, {n_one_sided} with left and right points on the same side of the "
            f"spine point for every rotation in {tuple(rotation_range)} degrees",
            DegenerateTripletWarning, stacklevel=2)

    rows = (kept, best[kept])
    a, b = curvature[rows], slope[rows]
    phi = angles[best[kept]]
    samples = np.empty((len(kept), n_samples, 3))
    for out, k, a_k, b_k, phi_k, x_lo, x_hi in zip(samples, kept, a, b, phi, x_left[rows], x_right[rows]):
        x = sample_arc_length([a_k, b_k, 0.0], x_end=x_hi, n=n_samples, x_start=x_lo)
        x_dir = np.cos(phi_k) * x_axis[k] + np.sin(phi_k) * y_axis[k]
        y_dir = -np.sin(phi_k) * x_axis[k] + np.cos(phi_k) * y_axis[k]
        out[:] = common[k] + x[:, None] * x_dir + np.polyval([a_k, b_k, 0.0], x)[:, None] * y_dir
    with np.errstate(divide="ignore", invalid="ignore"):
        offset = np.where(a != 0, np.abs(b / (2.0 * a)), np.where(b == 0, 0.0, np.inf))
    return ParabolaSpine(points=samples, triplet_index=kept + 1, rotation=phi,
                         coefficients=np.column_stack([a, b]).reshape(-1, 2),
                         extremum_offset=offset, n_skipped=n_collinear + n_one_sided)
