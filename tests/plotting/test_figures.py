"""Every figure renders with Agg to a real PNG of the promised size, without pyplot."""

import sys
from concurrent.futures import ThreadPoolExecutor

import matplotlib
import numpy as np
import pandas as pd
import pytest
from matplotlib.image import imread

from glove_estimators import MissingExtraError, comparison_pipelines
from glove_estimators.evaluation import calibrated_frame
from glove_estimators.plotting import (
    plot_abduction_traces, plot_coupling_tables, plot_hand_postures, plot_isosurface, plot_regression_fit,
    save_figure,
)

WEDGES = ("wedge_left", "wedge_both", "wedge_right")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def session(simulated_session):
    X, y = simulated_session(seed=0, n_repetitions=1)
    # One repetition: train on everything but the unlearned wedges, as RepetitionSplit would.
    train = np.flatnonzero(~np.isin(y["motion"], WEDGES))
    fitted = {name: pipe.fit(X.iloc[train], y.iloc[train])
              for name, pipe in comparison_pipelines(lut_resolution=16).items()}
    angles = {name: calibrated_frame(pipe, X) for name, pipe in fitted.items()}
    return X, y, train, fitted, angles


def _postures(y, angles):
    rows = {"flat": (y["motion"] == "flat"), "thumb-pinky contact": (y["motion"] == "contact") & (y["finger"] == "pinky"),
            "fist": (y["motion"] == "fist")}
    picks = [y.index[mask.to_numpy()][0] for mask in rows.values()]
    truth = y.loc[picks, [c for c in y.columns if c.startswith("true_")]].rename(columns=lambda c: c[5:])
    poses = {"true pose": truth, **{name: angles[name].loc[picks] for name in ("regression", "isosurface")}}
    return {name: frame.set_axis(list(rows), axis=0) for name, frame in poses.items()}


def _figures(session):
    X, y, train, fitted, angles = session
    return {
        "coupling_tables": lambda: plot_coupling_tables(X, y),
        "traces_zero": lambda: plot_abduction_traces(angles, y, "index_middle"),
        "traces_wedge": lambda: plot_abduction_traces(angles, y, "ring_pinky", WEDGES),
        "isosurface": lambda: plot_isosurface(fitted["isosurface"], "ring_middle_abduction", X, y),
        "isosurface_without_data": lambda: plot_isosurface(fitted["isosurface"], "pinky_ring_abduction"),
        "regression_fit": lambda: plot_regression_fit(fitted["regression"], X.iloc[train], y.iloc[train],
                                                      "middle_index_abduction"),
        "hand_postures": lambda: plot_hand_postures(_postures(y, angles)),
    }


FIGURES = ["coupling_tables", "traces_zero", "traces_wedge", "isosurface", "isosurface_without_data",
           "regression_fit", "hand_postures"]


@pytest.mark.parametrize("name", FIGURES)
def test_figure_renders_to_a_png_of_figsize_times_dpi(session, name, tmp_path):
    fig = _figures(session)[name]()
    assert isinstance(fig, matplotlib.figure.Figure)
    dpi = 40
    path = save_figure(fig, tmp_path / "out" / f"{name}.png", dpi=dpi)
    assert path.read_bytes()[:8] == PNG_MAGIC
    image = imread(path)
    width, height = fig.get_size_inches()
    assert image.shape[:2] == (round(height * dpi), round(width * dpi))
    pixels = image[..., :3].reshape(-1, 3)
    assert pixels.std(axis=0).max() > 0.05, "the image is (nearly) one colour"
    assert len(np.unique(pixels.round(2), axis=0)) > 20, "the image holds almost nothing"


def test_figures_do_not_touch_pyplot_state(session):
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    _figures(session)["traces_zero"]()
    assert plt.get_fignums() == before


def test_figures_can_be_made_from_several_threads(session, tmp_path):
    X, y, _, _, angles = session
    pairs = ("index_middle", "middle_ring", "ring_pinky")
    with ThreadPoolExecutor(max_workers=3) as pool:
        paths = list(pool.map(lambda pair: save_figure(plot_abduction_traces(angles, y, pair), tmp_path / f"{pair}.png",
                                                       dpi=30), pairs))
    assert all(p.read_bytes()[:8] == PNG_MAGIC for p in paths)


def test_traces_label_each_method_with_its_rmse(session):
    _, y, _, _, angles = session
    fig = plot_abduction_traces(angles, y, "index_middle", repetition=0)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[3] == "true angle"
    rmse = {}
    for label in labels[:3]:
        name, rest = label.split(" (RMSE ")
        rmse[name] = float(rest.removesuffix(" deg)"))
    assert list(rmse) == list(angles)
    assert rmse["isosurface"] < rmse["linear"]


def test_traces_fall_back_to_the_nominal_angle_without_ground_truth(session):
    _, y, _, _, angles = session
    nominal_only = y.drop(columns=[c for c in y.columns if c.startswith("true_")])
    fig = plot_abduction_traces({"linear": angles["linear"]}, nominal_only, "middle_ring")
    assert fig.legends[0].get_texts()[-1].get_text() == "nominal angle"


def test_isosurface_of_a_pipeline_draws_the_trajectories_in_the_units_it_was_fitted_in(session):
    X, y, train, _, _ = session
    from glove_estimators import IsosurfaceAbductionCalibrator, LinearFlexCalibrator, make_calibration_pipeline

    flex_first = make_calibration_pipeline(LinearFlexCalibrator(), IsosurfaceAbductionCalibrator(lut_resolution=8))
    flex_first.fit(X.iloc[train], y.iloc[train])
    fig = plot_isosurface(flex_first, "middle_index_abduction", X, y)
    drawn = np.concatenate([c.get_offsets() for c in fig.axes[0].collections if len(c.get_offsets())])
    # The flex neighbours arrive in degrees from the step before: no raw count near 200.
    assert drawn[:, 0].max() < 120


@pytest.mark.parametrize("call, message", [
    (lambda s: plot_abduction_traces(s[4], s[1].iloc[:10], "index_middle"), "rows but y has"),
    (lambda s: plot_abduction_traces(s[4], s[1], "thumb_index"), "unknown finger pair"),
    (lambda s: plot_abduction_traces(s[4], s[1], "index_middle", repetition=7), "in repetition 7"),
    (lambda s: plot_abduction_traces({}, s[1], "index_middle"), "is empty"),
    (lambda s: plot_isosurface(s[3]["isosurface"], "index_mpj"), "no isosurface for 'index_mpj'"),
    (lambda s: plot_isosurface(s[3]["linear"], "middle_index_abduction"), "no fitted IsosurfaceAbductionCalibrator"),
    (lambda s: plot_isosurface(s[3]["isosurface"], "middle_index_abduction", s[0]), "pass y with X"),
    (lambda s: plot_regression_fit(s[3]["regression"], s[0], s[1], "wrist_rolls"), "no line for 'wrist_rolls'"),
    (lambda s: plot_hand_postures({"a": pd.DataFrame({"index_mpj": [0.0]}),
                                   "b": pd.DataFrame({"index_mpj": [0.0, 1.0]})}), "same postures"),
])
def test_refusals_name_what_is_wrong(session, call, message):
    with pytest.raises(ValueError, match=message):
        call(session)


def test_a_missing_matplotlib_names_the_extra_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    with pytest.raises(MissingExtraError, match=r"pip install 'glove_estimators\[plot\]'"):
        plot_hand_postures({"flat": pd.DataFrame({"index_mpj": [0.0]})})


def _wedge_labels(angles=(12.5, 25.0), n=20, rate_hz=50.0):
    """Labels of the ring-pinky wedge trajectories at each angle, two repetitions, and a calibration 1 degree high."""
    rows = [{"motion": motion, "pair": "ring_pinky", "finger": "", "repetition": rep, "pinky_ring_abduction": angle}
            for rep in (0, 1) for angle in angles for motion in WEDGES for _ in range(n)]
    y = pd.DataFrame(rows, index=pd.Index(np.arange(len(rows)) / rate_hz, name="time_s"))
    return y, {"isosurface": y[["pinky_ring_abduction"]] + 1.0}


def test_wedge_traces_draw_a_row_per_angle_over_glove_time():
    y, angles = _wedge_labels()
    fig = plot_abduction_traces(angles, y, "ring_pinky", WEDGES)
    assert len(fig.axes) == 6
    assert [ax.get_title() for ax in fig.axes[::3]] == ["wedge_left at 12.5 deg", "wedge_left at 25 deg"]
    assert {ax.get_xlabel() for ax in fig.axes} == {"glove time (s)"}
    line = fig.axes[0].lines[-1]  # the nominal angle, two repetitions of 20 samples at 50 Hz
    np.testing.assert_allclose(line.get_xdata()[[0, -1]], [0.0, 39 / 50.0])
    assert [t.get_text() for t in fig.legends[0].get_texts()][0] == \
        "isosurface (RMSE 1.00 / 1.00 deg at 12.5 / 25 deg)"
    assert fig._suptitle.get_text() == "pinky_ring_abduction (pair ring_pinky) along its wedge trajectories"


def test_traces_count_samples_when_nothing_gives_the_rate():
    y, angles = _wedge_labels(angles=(25.0,))
    y, angles["isosurface"] = y.reset_index(drop=True), angles["isosurface"].reset_index(drop=True)
    fig = plot_abduction_traces(angles, y, "ring_pinky", WEDGES)
    assert fig.axes[0].get_xlabel() == "sample" and fig.axes[0].get_title() == "wedge_left"
    assert plot_abduction_traces(angles, y, "ring_pinky", WEDGES, sample_rate_hz=100).axes[0].get_xlabel() == \
        "glove time (s)"


def test_axes_name_the_units_the_step_saw(session):
    X, y, train, fitted, _ = session
    from glove_estimators import IsosurfaceAbductionCalibrator, LinearFlexCalibrator, make_calibration_pipeline

    ax = plot_isosurface(fitted["isosurface"], "ring_middle_abduction", X, y).axes[0]
    assert (ax.get_xlabel(), ax.get_zlabel()) == ("s_left: middle_mpj (counts)", "s_abd: ring_middle_abduction (counts)")
    flex_first = make_calibration_pipeline(LinearFlexCalibrator(), IsosurfaceAbductionCalibrator(lut_resolution=8))
    ax = plot_isosurface(flex_first.fit(X.iloc[train], y.iloc[train]), "ring_middle_abduction").axes[0]
    assert (ax.get_xlabel(), ax.get_zlabel()) == ("s_left: middle_mpj (deg)", "s_abd: ring_middle_abduction (counts)")
    regression = plot_regression_fit(fitted["regression"], X.iloc[train], y.iloc[train], "index_mpj").axes[0]
    assert regression.get_xlabel() == "index_mpj reading (counts)"
    assert "deg/count" in regression.get_legend_handles_labels()[1][-1]


def test_every_hand_has_a_scale(session):
    _, y, _, _, angles = session
    fig = plot_hand_postures(_postures(y, angles))
    assert all("50 mm" in [t.get_text() for t in ax.texts] for ax in fig.axes)
