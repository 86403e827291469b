"""The paper's tables and figures drawn from our recordings and fitted calibrators.

Every function builds a :class:`matplotlib.figure.Figure` directly, never
through ``pyplot``, so that figures can be made from several threads and on a
headless machine; :func:`save_figure` writes one to a file. matplotlib is an
optional dependency and is imported only when a figure is made.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .._extras import import_extra
from ..evaluation._coupling import PAPER_TABLES, paper_coupling_comparison
from ..evaluation._scoring import (
    GAP_COLUMNS, calibrated_frame, pooled_mean_gap, recording_handedness, reference_angles,
)
from ..hand._layouts import FINGERS, get_layout, layout_for_columns
from ..hand._model import HandModel
from ..maths import lut_grid
from ..protocol._labels import CONTACT_MOTIONS, MOTIONS, TRUE_PREFIX, ZERO_MOTIONS, check_labels, nominal_angles, select
from .._pipeline import pipeline_steps

#: Line colours of the methods the paper compares, the same in every figure.
METHOD_COLOURS = {"linear": "tab:blue", "regression": "tab:orange", "isosurface": "tab:green"}
_TRAJECTORY_COLOURS = {"zero_left": "tab:red", "zero_both": "tab:purple", "zero_right": "tab:cyan"}
_TABLE_TITLES = {
    "abduction": "Table 1: proximal flex during abduction",
    "free_fingers": "Table 2: proximal flex, other fingers moving",
    "neighbour_flex": "Table 3: abduction during neighbour flexion",
}


def _new_figure(figsize, layout="constrained"):
    """A pyplot-free Figure, or the MissingExtraError that names the extra when matplotlib is missing."""
    Figure = import_extra("matplotlib.figure", extra="plot", purpose="the figures of glove_estimators.plotting").Figure
    return Figure(figsize=figsize, layout=layout)


def _add_3d_axes(fig, *args):
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the "3d" projection on old matplotlib)

    return fig.add_subplot(*args, projection="3d")


def save_figure(fig, path, dpi=100) -> Path:
    """Write a figure to ``path``, creating its folder; the format follows the suffix.

    The image is ``figsize * dpi`` pixels: no tight bounding box crops it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or path-like
    dpi : float, default=100

    Returns
    -------
    pathlib.Path
        The file written.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from matplotlib.figure import Figure
    >>> from glove_estimators.plotting import save_figure
    >>> fig = Figure(figsize=(2, 1))
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = save_figure(fig, Path(folder) / "sub" / "empty.png", dpi=50)
    ...     path.read_bytes()[:4]
    b'\\x89PNG'
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path


# -- Tables 1-3 ---------------------------------------------------------------

def plot_coupling_tables(X: pd.DataFrame, y: pd.DataFrame, *, figsize=(12.0, 4.2)):
    """The paper's Tables 1-3 for a recording, beside the paper's own numbers.

    One panel per table: for each sensor, the total variation and standard
    deviation of readings that should stay constant, in percent of the
    sensor's workspace (see :func:`~glove_estimators.evaluation.coupling_table`),
    the recording's bars solid and the paper's hatched beside them.

    Parameters
    ----------
    X : pandas.DataFrame
        Raw counts.
    y : pandas.DataFrame
        Labels holding ``abduct_sweep``, ``hold_still`` of every finger, the
        ``zero_*`` trajectories of every pair and the ``flat``, ``fist`` and
        ``spread`` postures.
    figsize : (float, float), default=(12.0, 4.2)
        In inches.

    Returns
    -------
    matplotlib.figure.Figure

    See Also
    --------
    glove_estimators.evaluation.paper_coupling_comparison : the numbers drawn.

    Examples
    --------
    >>> from glove_estimators import simulate_session
    >>> from glove_estimators.plotting import plot_coupling_tables
    >>> X, y = simulate_session(seed=0, n_repetitions=1)
    >>> fig = plot_coupling_tables(X, y)
    >>> [ax.get_title() for ax in fig.axes][2]
    'Table 3: abduction during neighbour flexion'
    """
    comparison = paper_coupling_comparison(X, y)
    fig = _new_figure(figsize)
    axes = fig.subplots(1, len(PAPER_TABLES), sharey=False)
    width = 0.2
    bars = (("tv_%", "tv (this recording)", "tab:blue", None, -1.5),
            ("paper_tv_%", "tv (paper)", "tab:blue", "///", -0.5),
            ("sd_%", "sd (this recording)", "tab:orange", None, 0.5),
            ("paper_sd_%", "sd (paper)", "tab:orange", "///", 1.5))
    for ax, experiment in zip(axes, PAPER_TABLES, strict=True):
        table = comparison.loc[experiment]
        x = np.arange(len(table))
        for column, label, colour, hatch, offset in bars:
            solid = hatch is None
            drawn = ax.bar(x + offset * width, table[column].to_numpy(dtype=float), width, label=label,
                           color=colour if solid else "white", edgecolor=colour, hatch=hatch)
            ax.bar_label(drawn, fmt="%.0f", fontsize=7, padding=1)
        ax.set_xticks(x, [_short_sensor_name(s) for s in table.index])
        ax.set_title(_TABLE_TITLES[experiment], fontsize=10)
        ax.set_ylabel("% of the sensor's workspace")
        ax.margins(y=0.12)
    axes[0].legend(fontsize=8, loc="upper left")
    return fig


def _short_sensor_name(sensor):
    """``index_mpj`` -> ``index``; ``middle_index_abduction`` -> ``IM`` (the paper's table labels)."""
    if sensor.endswith("_abduction"):
        first, second = sensor.split("_")[:2]
        return (second[0] + first[0]).upper()
    return sensor.split("_")[0]


# -- Figs. 7 and 9 ------------------------------------------------------------

def _pair_sensor(pair, columns):
    layout = layout_for_columns(columns) or get_layout("cyberglove_22")
    for sensor in layout.sensors:
        if sensor.pair == pair:
            return sensor.name
    pairs = sorted({s.pair for s in layout.sensors if s.pair})
    raise ValueError(f"unknown finger pair {pair!r}; choose one of {', '.join(pairs)}")


def plot_abduction_traces(angles_by_method: dict, y: pd.DataFrame, pair: str, motions=ZERO_MOTIONS, *,
                          repetition=None, figsize=None):
    """Calibrated abduction against sample index along one pair's trajectories (the paper's Figs. 7 and 9).

    One panel per motion; in each, one line per method and the reference
    angle (the ground truth ``true_<sensor>`` when ``y`` has it, as the
    simulator writes, else the nominal angle of the protocol). The zero
    trajectories (the default) are Fig. 7a-c and Fig. 9a; pass
    ``motions=("wedge_left", "wedge_both", "wedge_right")`` for the unlearned
    25-degree wedge of Fig. 7d and Fig. 9b.

    Parameters
    ----------
    angles_by_method : dict of str to pandas.DataFrame
        Calibrated angles in degrees, each with the rows of ``y``, for
        example ``{name: pipeline.transform(X)}``. The names ``"linear"``,
        ``"regression"`` and ``"isosurface"`` keep their colours across
        figures.
    y : pandas.DataFrame
        Labels of the same samples.
    pair : {"index_middle", "middle_ring", "ring_pinky"}
    motions : sequence of str, default=("zero_left", "zero_both", "zero_right")
    repetition : int, optional
        Draw one repetition only; by default all of them, one after the
        other, with a dotted line where a new one starts.
    figsize : (float, float), optional
        In inches; by default 4 inches wide per panel.

    Returns
    -------
    matplotlib.figure.Figure
        Its legend gives each method's RMSE over the samples drawn.

    Raises
    ------
    ValueError
        When a frame does not have the rows of ``y`` or the pair's sensor,
        or ``y`` holds no sample of one of the motions.

    Examples
    --------
    >>> from glove_estimators import LinearAbductionCalibrator, simulate_session
    >>> from glove_estimators.plotting import plot_abduction_traces
    >>> X, y = simulate_session(seed=0, n_repetitions=1)
    >>> linear = LinearAbductionCalibrator().set_output(transform="pandas").fit(X, y)
    >>> fig = plot_abduction_traces({"linear": linear.transform(X)}, y, "index_middle")
    >>> [ax.get_title() for ax in fig.axes]
    ['zero_left', 'zero_both', 'zero_right']
    """
    y = _check_angles_by_method(angles_by_method, y)
    motions = (motions,) if isinstance(motions, str) else tuple(motions)
    sensor = _pair_sensor(pair, next(iter(angles_by_method.values())).columns)
    for name, angles in angles_by_method.items():
        if sensor not in angles.columns:
            raise ValueError(f"the angles of {name!r} have no column {sensor!r}, the abduction of {pair!r}")
    reference = reference_angles(y, sensor)
    reference_label = "true angle" if TRUE_PREFIX + sensor in y.columns else "nominal angle"
    chosen = np.ones(len(y), dtype=bool) if repetition is None else (y["repetition"] == repetition).to_numpy()

    fig = _new_figure(figsize or (4.0 * len(motions), 3.6))
    axes = np.atleast_1d(fig.subplots(1, len(motions), sharey=True, squeeze=False)[0])
    squared = {name: [] for name in angles_by_method}
    for ax, motion in zip(axes, motions, strict=True):
        mask = select(y, motion, pair=pair) & chosen
        if not mask.any():
            raise ValueError(f"y has no '{motion}' samples of pair {pair!r}"
                             + ("" if repetition is None else f" in repetition {repetition}"))
        index = np.arange(mask.sum())
        for start in np.flatnonzero(np.diff(y["repetition"].to_numpy()[mask]) != 0) + 1:
            ax.axvline(start, color="0.8", linestyle=":", linewidth=1)
        for k, (name, angles) in enumerate(angles_by_method.items()):
            values = angles[sensor].to_numpy(dtype=float)[mask]
            error = values - reference[mask]
            squared[name].append(error[np.isfinite(error)] ** 2)
            ax.plot(index, values, color=METHOD_COLOURS.get(name, f"C{k + 3}"), linewidth=1.2, label=name)
        ax.plot(index, reference[mask], color="black", linestyle="--", linewidth=1.0, label=reference_label)
        ax.set_title(motion, fontsize=10)
        ax.set_xlabel("sample")
    axes[0].set_ylabel(f"{sensor} (deg)")
    handles, labels = axes[0].get_legend_handles_labels()
    for i, name in enumerate(angles_by_method):
        labels[i] = f"{name} (RMSE {np.sqrt(np.mean(np.concatenate(squared[name]))):.1f} deg)"
    fig.legend(handles, labels, loc="outside lower center", ncols=len(labels), fontsize=8)
    kinds = {motion.split("_")[0] for motion in motions}
    along = {"zero": "zero-abduction", "wedge": "wedge"}.get(kinds.pop(), "") if len(kinds) == 1 else ""
    fig.suptitle(f"Abduction of the {pair.replace('_', '-')} pair along its {along} trajectories".replace("  ", " "),
                 fontsize=11)
    return fig


def _check_angles_by_method(angles_by_method, y):
    """``y`` checked, and every method's calibrated angles having its rows; refuse an empty dict."""
    y = check_labels(y)
    if not angles_by_method:
        raise ValueError("angles_by_method is empty; pass at least one {method: calibrated angles} entry")
    for name, angles in angles_by_method.items():
        if len(angles) != len(y):
            raise ValueError(f"the angles of {name!r} have {len(angles)} rows but y has {len(y)}; pass the "
                             f"calibrated angles of the labelled samples")
    return y


# -- Figs. 5 and 6 ------------------------------------------------------------

def _find_fitted_step(estimator, attribute, what):
    """The fitted step of ``estimator`` (itself or a Pipeline step) that has ``attribute``, and the steps before it."""
    steps = pipeline_steps(estimator)
    for k, step in enumerate(steps):
        if hasattr(step, attribute):
            return step, steps[:k]
    if steps == [estimator]:
        raise ValueError(f"expected a fitted {what} or a fitted Pipeline holding one, got {type(estimator).__name__}; "
                         f"fit it first")
    raise ValueError(f"the pipeline has no fitted {what} step (steps: {', '.join(n for n, _ in estimator.steps)}); "
                     f"fit it first")


def _what_the_step_saw(upstream, X):
    """``X`` as the step after ``upstream`` saw it in ``fit``: transformed by the steps before it."""
    for step in upstream:
        X = calibrated_frame(step, X)
    return X


def plot_isosurface(calibrator, sensor: str, X=None, y=None, *, figsize=(11.0, 9.0), view=None):
    """The zero-abduction isosurface S0 of one sensor, step by step (the paper's Figs. 5 and 6).

    Four 3D panels over ``(s_left, s_right, s_abd)``, in the order of Fig. 6:

    1. the recorded ``zero_left`` / ``zero_both`` / ``zero_right``
       trajectories (Fig. 5c; drawn when ``X`` and ``y`` are given) and the
       three vertical planes of step 1 (Eq. 3);
    2. the three cubics sharing their constant term, sampled equidistantly
       in arc length (step 2);
    3. the parabolas through each triplet of curve samples, their extrema on
       the ``both`` curve: the spine (step 3);
    4. the triangulated surface and, as a wireframe, the look-up table that
       ``transform`` reads (step 4).

    Parameters
    ----------
    calibrator : IsosurfaceAbductionCalibrator or Pipeline
        Fitted; a pipeline is searched for its isosurface step, and ``X`` is
        passed through the steps before it, so the trajectories are drawn in
        the units the surface was fitted in.
    sensor : str
        An abduction sensor the calibrator owns, e.g.
        ``"middle_index_abduction"``.
    X, y : pandas.DataFrame, optional
        Raw readings and labels holding that sensor's zero trajectories.
    figsize : (float, float), default=(11.0, 9.0)
        In inches.
    view : (float, float), optional
        Elevation and azimuth of the camera, in degrees. By default the
        camera looks across the ``both`` plane, 75 degrees off it, so that
        the spine is seen from the side rather than end-on.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from glove_estimators import IsosurfaceAbductionCalibrator, simulate_session
    >>> from glove_estimators.plotting import plot_isosurface
    >>> X, y = simulate_session(seed=0, n_repetitions=1)
    >>> calib = IsosurfaceAbductionCalibrator(lut_resolution=16).fit(X, y)
    >>> fig = plot_isosurface(calib, "middle_index_abduction", X, y)
    >>> len(fig.axes), fig.axes[0].get_xlabel()
    (4, 's_left: index_mpj')
    """
    step, upstream = _find_fitted_step(calibrator, "surfaces_", "IsosurfaceAbductionCalibrator")
    if sensor not in step.surfaces_:
        raise ValueError(f"the calibrator has no isosurface for {sensor!r}; it calibrated "
                         f"{', '.join(map(str, step.surfaces_))}")
    surface = step.surfaces_[sensor]
    left_name, right_name = surface["neighbours"]
    trajectories = {}
    if X is not None:
        if y is None:
            raise ValueError("pass y with X: the labels pick the zero trajectories out of X")
        y = check_labels(y, len(X))
        seen = _what_the_step_saw(upstream, X)
        pair = _pair_sensor_pair(sensor, X.columns)
        for motion in ZERO_MOTIONS:
            mask = select(y, motion, pair=pair)
            trajectories[motion] = seen[[left_name, right_name, sensor]].to_numpy(dtype=float)[mask]

    curves, parabolas = surface["curve_samples"], surface["parabola_samples"]
    k = step.sensors_.index(sensor)
    points, lut, domain, gain = surface["surface_points"], step.luts_[k], step.domains_[k], step.gains_[k]
    at = np.flatnonzero(getattr(step, "wedge_sensors_", np.empty(0, int)) == k)
    wedge = step.wedge_luts_[at[0]] if len(at) else None
    extra = [wedge.ravel()] if wedge is not None else []
    heights = np.concatenate([lut.ravel(), points[:, 2]] + extra + [t[:, 2] for t in trajectories.values()])
    z_range = (heights.min(), heights.max())

    fig = _new_figure(figsize, layout=None)
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.05, top=0.93, wspace=0.05, hspace=0.12)
    titles = ("1. zero trajectories and their planes", "2. shared cubics, sampled by arc length",
              "3. parabola spine through each triplet", "4. triangulated S0 and its look-up table")
    axes = [_add_3d_axes(fig, 2, 2, k + 1) for k in range(4)]
    view = view or _side_view(surface, domain)
    for k, ax in enumerate(axes):
        ax.view_init(*view)
        ax.set_title(titles[k], fontsize=10)
        ax.set_xlabel(f"s_left: {left_name}", fontsize=8)
        ax.set_ylabel(f"s_right: {right_name}", fontsize=8)
        ax.set_zlabel(f"s_abd: {sensor}", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_xlim(domain[0], domain[1])
        ax.set_ylim(domain[2], domain[3])
        ax.set_zlim(*z_range)

    for motion, data in trajectories.items():
        axes[0].scatter(*data.T, s=2, color=_TRAJECTORY_COLOURS[motion], alpha=0.5, label=motion)
    _draw_planes(axes[0], surface, z_range)
    for curve, motion in zip(curves, ZERO_MOTIONS, strict=True):
        for ax in axes[1:3]:
            ax.plot(*curve.T, marker="o", markersize=3, color=_TRAJECTORY_COLOURS[motion],
                    label=f"{motion.split('_')[1]} cubic")
    for ax in axes[1:2]:
        for data in trajectories.values():
            ax.scatter(*data.T, s=1, color="0.6", alpha=0.25)
    for parabola in parabolas:
        axes[2].plot(*parabola.T, color="0.3", linewidth=0.8, marker=".", markersize=2)
    axes[3].plot_trisurf(points[:, 0], points[:, 1], points[:, 2], cmap="viridis", alpha=0.8, linewidth=0.1,
                         edgecolor="0.3")
    left_nodes, right_nodes = lut_grid(domain, lut.shape)
    grid_left, grid_right = np.meshgrid(left_nodes, right_nodes, indexing="ij")
    axes[3].plot_wireframe(grid_left, grid_right, lut, color="black", linewidth=0.3,
                           rcount=min(lut.shape[0], 24), ccount=min(lut.shape[1], 24), label="S0")
    if wedge is not None:  # the two-surface gain: S_w beside S0, on the shared domain
        axes[3].plot_wireframe(grid_left, grid_right, wedge, color="tab:red", linewidth=0.3,
                               rcount=min(lut.shape[0], 24), ccount=min(lut.shape[1], 24),
                               label=f"S_w ({surface['wedge_angle']:g} deg wedge)")
        axes[3].set_title("4. S0 and the wedge surface S_w, as look-up tables", fontsize=10)
    for ax in axes[:2] + axes[3:] * (wedge is not None):
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper right")
    where = " at posture A" if wedge is not None else ""
    fig.suptitle(f"Zero-abduction isosurface S0 of {sensor} (gain {gain:.3g} deg per unit{where})",
                 fontsize=11)
    return fig


def plot_gain(calibrator, sensor, figsize=(6.0, 5.0), resolution=60):
    """The gain over the flex plane, degrees per reading unit: ``w / (S0 - S_w)`` or Eq. 2's constant.

    Parameters
    ----------
    calibrator : IsosurfaceAbductionCalibrator or Pipeline
        Fitted; in a pipeline the first isosurface step is used.
    sensor : str
        An abduction sensor it owns.
    figsize : (float, float), default=(6.0, 5.0)
    resolution : int, default=60
        Points per axis of the image.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from glove_estimators import IsosurfaceAbductionCalibrator, simulate_session
    >>> from glove_estimators.plotting import plot_gain
    >>> X, y = simulate_session(seed=0, n_repetitions=1)
    >>> calib = IsosurfaceAbductionCalibrator(lut_resolution=16, gain="wedge").fit(X, y)
    >>> fig = plot_gain(calib, "ring_middle_abduction")
    >>> fig.axes[0].get_title()[:27]
    'ring_middle_abduction: gain'
    """
    step, _ = _find_fitted_step(calibrator, "surfaces_", "IsosurfaceAbductionCalibrator")
    if sensor not in step.sensors_:
        raise ValueError(f"the calibrator has no isosurface for {sensor!r}; it calibrated {', '.join(step.sensors_)}")
    k = step.sensors_.index(sensor)
    lo_left, hi_left, lo_right, hi_right = step.domains_[k]
    left, right = np.linspace(lo_left, hi_left, resolution), np.linspace(lo_right, hi_right, resolution)
    gain = np.array([[step.gain_at(k, a, b) for a in left] for b in right])
    fig = _new_figure(figsize)
    ax = fig.add_subplot(1, 1, 1)
    image = ax.pcolormesh(left, right, gain, shading="auto", cmap="viridis")
    fig.colorbar(image, ax=ax, label="degrees per reading unit")
    left_name, right_name = step.surfaces_[sensor]["neighbours"]
    ax.plot(*step.origins_[k], marker="o", color="white", label="posture A")
    ax.set_xlabel(f"s_left: {left_name}")
    ax.set_ylabel(f"s_right: {right_name}")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"{sensor}: gain ({step.gain_sources_[k]})", fontsize=10)
    return fig


def _side_view(surface, domain):
    """Elevation and azimuth that see the ``both`` plane from the side, in the axes' own scaling."""
    lo_left, hi_left, lo_right, hi_right = domain
    d_left, d_right = surface["plane_directions"][1]
    along = np.degrees(np.arctan2(d_right / (hi_right - lo_right), d_left / (hi_left - lo_left)))
    return 25.0, float(along - 75.0)


def _pair_sensor_pair(sensor, columns):
    layout = layout_for_columns(columns) or get_layout("cyberglove_22")
    if sensor not in layout or layout[sensor].pair is None:
        raise ValueError(f"{sensor!r} is not a finger abduction sensor of the {layout.name} layout")
    return layout[sensor].pair


def _draw_planes(ax, surface, z_range):
    """The three vertical planes of step 1, from their common line to where each curve leaves the data."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    origin = np.asarray(surface["plane_origin"], dtype=float)
    for direction, end, motion in zip(surface["plane_directions"], surface["curve_ends"], ZERO_MOTIONS, strict=True):
        far = origin + end * np.asarray(direction, dtype=float)
        corners = [(*origin, z_range[0]), (*far, z_range[0]), (*far, z_range[1]), (*origin, z_range[1])]
        ax.add_collection3d(Poly3DCollection([corners], facecolor=_TRAJECTORY_COLOURS[motion], alpha=0.12,
                                             edgecolor=_TRAJECTORY_COLOURS[motion], linewidth=0.5))


# -- Fig. 8 -------------------------------------------------------------------

def plot_regression_fit(regression_calibrator, X: pd.DataFrame, y: pd.DataFrame, sensor: str, *, figsize=(7.0, 4.8)):
    """The labelled angle/sensor pairs of one sensor and the regression line through them (the paper's Fig. 8).

    Each labelled sample is drawn at (reading, nominal angle), coloured by
    its motion. For an abduction sensor the zero-abduction trajectories lie
    along the reading axis at 0 degrees: the paper's point that they are
    outliers to any line.

    Parameters
    ----------
    regression_calibrator : RegressionCalibrator or Pipeline
        Fitted; a pipeline is searched for its regression step.
    X, y : pandas.DataFrame
        Readings and labels, normally the samples it was fitted on.
    sensor : str
        A sensor it calibrated.
    figsize : (float, float), default=(7.0, 4.8)
        In inches.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from glove_estimators import RegressionCalibrator, simulate_session
    >>> from glove_estimators.plotting import plot_regression_fit
    >>> X, y = simulate_session(seed=0, n_repetitions=1)
    >>> regression = RegressionCalibrator().fit(X, y)
    >>> fig = plot_regression_fit(regression, X, y, "middle_index_abduction")
    >>> fig.axes[0].get_xlabel()
    'middle_index_abduction reading'
    """
    step, upstream = _find_fitted_step(regression_calibrator, "n_points_", "RegressionCalibrator")
    if sensor not in step.sensors_:
        raise ValueError(f"the regression calibrator has no line for {sensor!r}; it calibrated "
                         f"{', '.join(step.sensors_)}")
    y = check_labels(y, len(X))
    k = step.sensors_.index(sensor)
    slope, intercept = float(step.slope_[k]), float(step.intercept_[k])
    readings = _what_the_step_saw(upstream, X)[sensor].to_numpy(dtype=float)
    angles = nominal_angles(y, sensor)
    known = np.isfinite(angles)
    if not known.any():
        raise ValueError(f"y labels no nominal angle of {sensor!r}; pass the labelled samples the line was fitted on")

    fig = _new_figure(figsize)
    ax = fig.subplots()
    motions = y["motion"].to_numpy()
    for j, motion in enumerate(m for m in MOTIONS if (known & (motions == m)).any()):
        mask = known & (motions == motion)
        ax.scatter(readings[mask], angles[mask], s=8, alpha=0.5, color=f"C{j}", label=f"{motion} ({mask.sum()})")
    span = np.array([readings[known].min(), readings[known].max()])
    source = step.points_[sensor]["source"]
    line = "least-squares line" if source == "regression" else f"two-point line ({source})"
    ax.plot(span, intercept + slope * span, color="black", linewidth=1.5,
            label=f"{line}: {slope:.3g} deg/unit, {intercept:+.3g} deg")
    ax.axhline(0.0, color="0.7", linewidth=0.8, zorder=0)
    ax.set_xlabel(f"{sensor} reading")
    ax.set_ylabel("nominal angle (deg)")
    ax.set_title(f"Regression calibration of {sensor} over {int(known.sum())} labelled samples", fontsize=10)
    ax.legend(fontsize=7, loc="best")
    return fig


# -- Fig. 10 ------------------------------------------------------------------

def plot_hand_postures(poses: dict, hand=None, *, view=(25.0, -70.0), figsize=None):
    """Stick-figure virtual hands, one column per source of angles and one row per posture (the paper's Fig. 10).

    The hands come from :meth:`HandModel.forward_kinematics` and stand
    upright, fingers up, palm towards the camera. Under each one is the gap
    between the thumb tip and the nearest fingertip: a contact posture that
    the truth closes and a calibration leaves open is what visual fidelity is
    about.

    Parameters
    ----------
    poses : dict of str to pandas.DataFrame
        Joint angles in degrees, columns named like the glove sensors, one
        row per posture, the same rows in every frame; for example
        ``{"true pose": ..., "regression": ..., "isosurface": ...}``. The
        rows of the first frame name the postures (its index).
    hand : HandModel, optional
        By default ``HandModel()``, a right hand.
    view : (float, float), default=(25.0, -70.0)
        Elevation and azimuth of the camera in degrees; azimuth -90 faces
        the palm squarely, 0 looks from the little-finger side of a right hand.
    figsize : (float, float), optional
        In inches; by default 2.6 inches per hand.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import pandas as pd
    >>> from glove_estimators.plotting import plot_hand_postures
    >>> flat = pd.DataFrame({"index_mpj": [0.0, 80.0]}, index=["flat", "index bent"])
    >>> spread = flat.assign(middle_index_abduction=20.0)
    >>> fig = plot_hand_postures({"together": flat, "spread": spread})
    >>> len(fig.axes)
    4
    """
    if not poses:
        raise ValueError("poses is empty; pass at least one {name: DataFrame of joint angles} entry")
    frames = list(poses.values())
    n_rows = len(frames[0])
    for name, frame in poses.items():
        if len(frame) != n_rows:
            raise ValueError(f"every frame must hold the same postures: {name!r} has {len(frame)} rows, the "
                             f"first has {n_rows}")
    if n_rows == 0:
        raise ValueError("the frames hold no posture")
    hand = hand or HandModel()
    joints = {name: hand.forward_kinematics(frame) for name, frame in poses.items()}
    upright = {name: _upright(pose.joints) for name, pose in joints.items()}
    box = _hand_box(upright.values())
    fig = _hand_grid_figure(figsize, n_rows, len(poses))
    row_names = [str(label) for label in frames[0].index]
    for row in range(n_rows):
        for col, name in enumerate(poses):
            gaps = joints[name].thumb_tip_distances()[row]
            nearest = int(np.argmin(gaps))
            ax = _add_3d_axes(fig, n_rows, len(poses), row * len(poses) + col + 1)
            _hand_panel(ax, upright[name][row], box, view, f"thumb-{FINGERS[nearest]} gap {gaps[nearest]:.0f} mm",
                        title=name if row == 0 else None, row_name=row_names[row] if col == 0 else None)
    return fig


def plot_thumb_contacts(angles_by_method: dict, y: pd.DataFrame, hand=None, *, motion="contact", fingers=FINGERS,
                        view=(25.0, -70.0), figsize=None):
    """The virtual hand at a thumb-finger contact, one column per calibration and one row per finger (Fig. 10 style).

    For each finger the middle frame of its ``motion`` frames (the thumb tip
    held on that fingertip) is drawn in every calibration's virtual hand,
    with the gap between the two tips written under it: a calibration with
    visual fidelity closes it (see
    :func:`~glove_estimators.evaluation.contact_gaps`). No ground truth is
    needed; to show the true pose beside the calibrations, add the
    ``true_*`` columns of ``y`` as one more entry.

    Parameters
    ----------
    angles_by_method : dict of str to pandas.DataFrame
        Calibrated angles in degrees, each with the rows of ``y``, for
        example ``{"two-point": ..., "thumb": ...}``.
    y : pandas.DataFrame
        Labels of the same samples.
    hand : HandModel or dict of str to HandModel, optional
        The hand each calibration drives, one for all or one per method
        (for a fitted calibration
        :func:`~glove_estimators.evaluation.fitted_hand`); by default
        ``HandModel`` with the recording's handedness.
    motion : {"contact", "pinch"}, default="contact"
    fingers : sequence of str, default=("index", "middle", "ring", "pinky")
        One row each, in this order.
    view, figsize
        The camera and the size, as in :func:`plot_hand_postures`.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        When a frame does not have the rows of ``y``, a method has no hand,
        or ``y`` has no ``motion`` frame of one of the fingers.

    Examples
    --------
    >>> import pandas as pd
    >>> from glove_estimators.plotting import plot_thumb_contacts
    >>> y = pd.DataFrame({"motion": ["contact"], "pair": [""], "finger": ["index"], "repetition": [0]})
    >>> short = pd.DataFrame({"index_mpj": [50.0], "index_pij": [50.0], "thumb_rotation": [30.0], "thumb_mpj": [20.0]})
    >>> closed = short.assign(thumb_rotation=56.0, thumb_mpj=48.0, thumb_ij=34.0, thumb_abduction=20.0)
    >>> fig = plot_thumb_contacts({"two-point": short, "thumb": closed}, y, fingers="index")
    >>> [ax.texts[0].get_text() for ax in fig.axes]
    ['thumb-index gap 39.9 mm', 'thumb-index gap 0.7 mm']
    """
    y = _check_angles_by_method(angles_by_method, y)
    fingers = (fingers,) if isinstance(fingers, str) else tuple(fingers)
    hands = _hands_by_method(hand, angles_by_method, y)
    picks = []
    for finger in fingers:
        if finger not in FINGERS:
            raise ValueError(f"unknown finger {finger!r}; choose among {', '.join(FINGERS)}")
        rows = np.flatnonzero(select(y, motion, finger=finger))
        if not len(rows):
            raise ValueError(f"y has no '{motion}' frame of the {finger}; record that step or leave the finger "
                             f"out (fingers=...)")
        picks.append(rows[len(rows) // 2])
    joints = {name: hands[name].forward_kinematics(angles.iloc[picks]) for name, angles in angles_by_method.items()}
    upright = {name: _upright(pose.joints) for name, pose in joints.items()}
    box = _hand_box(upright.values())
    fig = _hand_grid_figure(figsize, len(fingers), len(angles_by_method))
    for row, finger in enumerate(fingers):
        for col, name in enumerate(angles_by_method):
            gap = joints[name].thumb_tip_distances()[row, FINGERS.index(finger)]
            ax = _add_3d_axes(fig, len(fingers), len(angles_by_method), row * len(angles_by_method) + col + 1)
            _hand_panel(ax, upright[name][row], box, view, f"thumb-{finger} gap {gap:.1f} mm",
                        title=name if row == 0 else None, row_name=f"{motion}: {finger}" if col == 0 else None)
    return fig


def _hands_by_method(hand, angles_by_method, y):
    """One HandModel per method, from one hand for all, a dict of them, or the recording's default hand."""
    if hand is None:
        hand = HandModel(handedness=recording_handedness(y))
    if isinstance(hand, HandModel):
        return dict.fromkeys(angles_by_method, hand)
    missing = [name for name in angles_by_method if name not in hand]
    if missing:
        raise ValueError(f"hand gives no HandModel for {', '.join(map(repr, missing))}; pass one hand for all "
                         f"methods or one per method")
    return hand


def _upright(joints):
    """Palm frame (x to the fingers, y to the thumb, z out of the back) to plot axes with the fingers up."""
    return joints[..., [1, 2, 0]]


def _hand_box(uprights):
    """Centre and half side of one cube holding the wrist and every joint, so that all panels share a scale."""
    everything = np.concatenate([np.zeros((1, 3))] + [j.reshape(-1, 3) for j in uprights])
    return (everything.max(axis=0) + everything.min(axis=0)) / 2, (everything.max(axis=0) - everything.min(axis=0)).max() / 2


def _hand_grid_figure(figsize, n_rows, n_cols):
    fig = _new_figure(figsize or (2.6 * n_cols, 2.6 * n_rows + 0.3), layout=None)
    fig.subplots_adjust(left=0.05, right=0.99, bottom=0.02, top=1.0 - 0.3 / (2.6 * n_rows + 0.3), wspace=0.0,
                        hspace=0.05)
    return fig


def _hand_panel(ax, joints, box, view, caption, title=None, row_name=None):
    """One hand in its 3D panel: drawn, captioned underneath, seen from ``view`` in the shared cube ``box``."""
    centre, half = box
    _draw_hand(ax, joints)
    ax.text2D(0.5, 0.02, caption, transform=ax.transAxes, ha="center", fontsize=8)
    ax.view_init(*view)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=1.3)
    ax.set_axis_off()
    if title is not None:
        ax.set_title(title, fontsize=10)
    if row_name is not None:
        ax.text2D(-0.02, 0.5, row_name, transform=ax.transAxes, rotation=90, ha="right", va="center", fontsize=9)


def _draw_hand(ax, joints):
    """One hand: the palm outline from the wrist through the finger bases, and each finger's links."""
    bases = joints[:, 0, :]
    palm = np.vstack([np.zeros(3), bases[1], bases[2], bases[3], bases[4], np.zeros(3), bases[0]])
    ax.plot(*palm.T, color="0.45", linewidth=1.2)
    for finger, chain in enumerate(joints):
        colour = "tab:red" if finger == 0 else "tab:brown"
        ax.plot(*chain.T, color=colour, linewidth=2.0, marker="o", markersize=2.5)
    ax.scatter(*joints[:, -1, :].T, s=10, color="black", depthshade=False)


# -- contact gaps -------------------------------------------------------------

def plot_contact_gaps(table, *, motion=None, figsize=(6.5, 3.8)):
    """The virtual contact gap per finger as a grouped bar chart, one bar per calibration.

    Each bar is the mean gap (mm) over all the frames behind its rows,
    pooled over folds and motions (:func:`~glove_estimators.evaluation.pooled_mean_gap`),
    and is labelled with its value; a finger without frames is marked
    ``no frames`` instead.

    Parameters
    ----------
    table : pandas.DataFrame or dict of str to pandas.DataFrame
        :func:`~glove_estimators.evaluation.contact_gaps` tables: one with a
        ``method`` column, such as the gaps of
        ``compare(..., return_contact_gaps=True)``, or a dict
        ``{method: table}``. A table without ``method`` is one calibration.
    motion : {"contact", "pinch"}, optional
        Draw one motion's frames only; by default both.
    figsize : (float, float), default=(6.5, 3.8)
        In inches.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import pandas as pd
    >>> from glove_estimators.plotting import plot_contact_gaps
    >>> two_point = pd.DataFrame({"finger": ["index", "pinky"], "motion": ["contact"] * 2,
    ...                           "mean_gap_mm": [30.0, 80.0], "n": [10, 10]})
    >>> thumb = two_point.assign(mean_gap_mm=[3.0, 4.5])
    >>> fig = plot_contact_gaps({"two-point": two_point, "thumb": thumb})
    >>> [t.get_text() for t in fig.axes[0].texts][-2:]
    ['3.0', '4.5']
    """
    table = _gap_table(table)
    if motion is not None:
        table = table[table["motion"] == motion]
        if table.empty:
            raise ValueError(f"the table holds no {motion!r} rows; pass motion='contact', 'pinch' or None")
    methods = list(dict.fromkeys(table["method"]))
    fingers = [f for f in FINGERS if f in set(table["finger"])]
    pooled = pooled_mean_gap(table, by=["method", "finger"])

    fig = _new_figure(figsize)
    ax = fig.subplots()
    width = 0.8 / len(methods)
    x = np.arange(len(fingers))
    for k, name in enumerate(methods):
        heights = np.array([pooled.get((name, f), np.nan) for f in fingers], dtype=float)
        at = x + (k - (len(methods) - 1) / 2) * width
        drawn = ax.bar(at, np.nan_to_num(heights), width, label=name, color=METHOD_COLOURS.get(name, f"C{k + 3}"))
        for position, height, bar in zip(at, heights, drawn, strict=True):
            text = "no frames" if np.isnan(height) else f"{height:.1f}"
            ax.text(position, bar.get_height(), text, ha="center", va="bottom", fontsize=7,
                    rotation=90 if np.isnan(height) else 0)
    ax.set_xticks(x, fingers)
    ax.set_ylabel("mean thumb-fingertip gap (mm)")
    ax.margins(y=0.15)
    recorded = set(table.loc[table["n"] > 0, "motion"]) or set(table["motion"])
    shown = " and ".join(m for m in CONTACT_MOTIONS if m in recorded)
    ax.set_title(f"Virtual contact gap on the {shown} frames", fontsize=10)
    ax.legend(fontsize=8)
    return fig


def _gap_table(table) -> pd.DataFrame:
    """One long gap table with a ``method`` column, from a table or a dict of tables."""
    if isinstance(table, dict):
        if not table:
            raise ValueError("the dict of gap tables is empty; pass at least one {method: contact_gaps(...)} entry")
        table = pd.concat([t.assign(method=name) for name, t in table.items()], ignore_index=True)
    if not isinstance(table, pd.DataFrame):
        raise ValueError(f"expected a contact-gap table (a DataFrame), got {type(table).__name__}")
    needed = ["finger", "motion", "mean_gap_mm", "n"]
    missing = [c for c in needed if c not in table.columns]
    if missing:
        raise ValueError(f"the table lacks the column(s) {', '.join(missing)}; pass the output of "
                         f"evaluation.contact_gaps (columns {', '.join(GAP_COLUMNS)}) or the gaps of "
                         f"compare(..., return_contact_gaps=True)")
    if table.empty:
        raise ValueError("the gap table has no rows")
    return table if "method" in table.columns else table.assign(method="calibration")
