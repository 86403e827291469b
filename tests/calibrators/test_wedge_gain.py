"""The two-surface gain (gain="wedge"), its choice per pair, the extrapolation margin, and the
paper's configuration (gain="spread", extrapolation_margin=0) reproducing the earlier fit bit for bit."""

from pathlib import Path

import numpy as np
import pytest

from glove_estimators import IsosurfaceAbductionCalibrator
from glove_estimators.calibrators import CalibrationError, rezero
from glove_estimators.calibrators._isosurface import DENOMINATOR_FLOOR
from glove_estimators.io import LiveCalibrator
from glove_estimators.maths import lut_lookup
from glove_estimators.protocol import WEDGE_MOTIONS, select

DATA = Path(__file__).parent / "data"
SENSORS = ["middle_index_abduction", "ring_middle_abduction", "pinky_ring_abduction"]


@pytest.fixture(scope="module")
def session(simulated_session):
    # The physics the reference fit below was written on (the default then).
    return simulated_session(seed=0, n_repetitions=1, physics="v2")


@pytest.fixture(scope="module")
def wedge_fit(session):
    X, y = session
    return IsosurfaceAbductionCalibrator(lut_resolution=32, gain="wedge").set_output(transform="pandas").fit(X, y)


def test_the_paper_configuration_reproduces_the_earlier_fit_bit_for_bit(session):
    # Written by the calibrator before gain= and extrapolation_margin= existed (seed 0, one repetition, 16 nodes).
    reference = np.load(DATA / "isosurface_paper_reference.npz")
    X, y = session
    train = ~y["motion"].isin(WEDGE_MOTIONS).to_numpy()
    calib = IsosurfaceAbductionCalibrator(lut_resolution=16, gain="spread", extrapolation_margin=0.0)
    calib.set_output(transform="pandas").fit(X[train], y[train])
    np.testing.assert_array_equal(calib.luts_, reference["luts"])
    np.testing.assert_array_equal(calib.domains_, reference["domains"])
    np.testing.assert_array_equal(calib.gains_, reference["gains"])
    np.testing.assert_array_equal(calib.transform(X)[calib.sensors_].to_numpy()[::5], reference["angles"])
    assert calib.gain_sources_ == ["spread"] * 3 and calib.wedge_luts_.shape == (0, 16, 16)


def test_the_margin_widens_the_domain_by_its_fraction(session):
    X, y = session
    train = ~y["motion"].isin(WEDGE_MOTIONS).to_numpy()
    paper = IsosurfaceAbductionCalibrator(lut_resolution=16, extrapolation_margin=0.0).fit(X[train], y[train])
    wide = IsosurfaceAbductionCalibrator(lut_resolution=16, extrapolation_margin=0.2).fit(X[train], y[train])
    span = paper.domains_[:, 1::2] - paper.domains_[:, 0::2]
    np.testing.assert_allclose(wide.domains_[:, 0::2], paper.domains_[:, 0::2] - 0.2 * span)
    np.testing.assert_allclose(wide.domains_[:, 1::2], paper.domains_[:, 1::2] + 0.2 * span)
    inside = paper.count_out_of_domain(X)
    assert all(wide.count_out_of_domain(X)[s] <= inside[s] for s in inside)


def test_auto_chooses_per_pair_from_the_training_labels(session):
    X, y = session
    no_ring_pinky_wedge = ~(y["motion"].isin(WEDGE_MOTIONS) & (y["pair"] == "ring_pinky")).to_numpy()
    calib = IsosurfaceAbductionCalibrator(lut_resolution=16).fit(X[no_ring_pinky_wedge], y[no_ring_pinky_wedge])
    assert calib.gain_sources_ == ["wedge", "wedge", "spread"]
    assert list(calib.wedge_sensors_) == [0, 1] and list(calib.wedge_angles_) == [25.0, 25.0]


def test_wedge_without_its_three_trajectories_names_what_to_record(session):
    X, y = session
    keep = ~select(y, "wedge_right", pair="middle_ring")
    with pytest.raises(CalibrationError, match=r"'wedge_right' is missing; record the protocol step "
                                               r"'wedge_right middle_ring'"):
        IsosurfaceAbductionCalibrator(lut_resolution=16, gain="wedge").fit(X[keep], y[keep])


def test_wedge_does_not_read_the_spread_posture(session, wedge_fit):
    X, y = session
    unmeasured = y.copy()
    unmeasured.loc[select(y, "spread"), SENSORS] = np.nan
    calib = IsosurfaceAbductionCalibrator(lut_resolution=32, gain="wedge").fit(X, unmeasured)
    np.testing.assert_array_equal(calib.luts_, wedge_fit.luts_)
    no_spread = ~select(y, "spread")
    calib = IsosurfaceAbductionCalibrator(lut_resolution=32, gain="wedge").fit(X[no_spread], y[no_spread])
    np.testing.assert_array_equal(calib.wedge_luts_, wedge_fit.wedge_luts_)
    with pytest.raises(CalibrationError, match="non-zero nominal angle"):
        IsosurfaceAbductionCalibrator(lut_resolution=32, gain="spread").fit(X, unmeasured)


def test_wedges_at_several_angles_are_refused_with_the_way_out(simulated_session):
    X, y = simulated_session(seed=1, n_repetitions=1, wedge_angles=(25.0, 12.5))
    with pytest.raises(CalibrationError, match=r"found 12.5, 25.*learned_wedge_deg=25"):
        IsosurfaceAbductionCalibrator(lut_resolution=16, gain="wedge").fit(X, y)


def test_transform_is_the_two_surface_formula_with_its_bounded_denominator(session, wedge_fit):
    X, _ = session
    calib = wedge_fit
    frames = X.iloc[::41]
    angles = calib.transform(frames)
    for k, sensor in enumerate(calib.sensors_):
        left, right = (frames.iloc[:, c].to_numpy() for c in calib.neighbour_columns_[k])
        s0 = lut_lookup(calib.luts_[k], calib.domains_[k], left, right)
        sw = lut_lookup(calib.wedge_luts_[k], calib.domains_[k], left, right)
        floor = calib.denominator_floors_[k]
        expected = 25.0 * (s0 - frames[sensor].to_numpy()) / np.maximum(s0 - sw, floor)
        np.testing.assert_allclose(angles[sensor], expected, rtol=1e-12, atol=1e-9)
        # The floor is DENOMINATOR_FLOOR of S0 - S_w at posture A, where the gain is gains_[k].
        assert floor == pytest.approx(DENOMINATOR_FLOOR * 25.0 / calib.gains_[k])


def test_where_the_surfaces_cross_the_gain_is_held_at_its_bound(session, wedge_fit):
    import copy
    X, _ = session
    calib = copy.deepcopy(wedge_fit)
    calib.denominator_floors_ = np.full(3, 1e6)  # every denominator below the floor
    frames = X.iloc[::97]
    angles = calib.transform(frames)
    for k, sensor in enumerate(calib.sensors_):
        left, right = (frames.iloc[:, c].to_numpy() for c in calib.neighbour_columns_[k])
        s0 = lut_lookup(calib.luts_[k], calib.domains_[k], left, right)
        np.testing.assert_allclose(angles[sensor], 25.0 * (s0 - frames[sensor].to_numpy()) / 1e6, rtol=1e-12)


@pytest.mark.parametrize("mode", ["clamp", "extrapolate", "nan"])
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_single_frames_and_few_rows_equal_the_long_transform(session, mode, dtype):
    X, y = session
    calib = IsosurfaceAbductionCalibrator(lut_resolution=32, gain="wedge", out_of_domain=mode).fit(X, y)
    frames = X.iloc[::29].astype(dtype)
    whole = calib.transform(frames.to_numpy())
    for start in range(0, 40, 3):
        np.testing.assert_array_equal(calib.transform(frames.to_numpy()[start:start + 3]), whole[start:start + 3])
    if dtype is np.float64:  # a live frame is float64
        live = LiveCalibrator(calib)
        got = np.array([live.transform_frame(frame) for frame in frames.to_numpy()[:40]])
        np.testing.assert_array_equal(got, whole[:40])


def test_rezero_moves_both_surfaces(session, wedge_fit):
    X, y = session
    flat = select(y, "flat")
    X_moved = X.copy()
    X_moved[SENSORS] -= 6.0  # the glove slipped: every abduction reading shifted
    fixed, _ = rezero(wedge_fit, X_moved[flat])
    unmoved, _ = rezero(wedge_fit, X[flat])
    zero = select(y, ("zero_left", "zero_both", "zero_right"))
    # A pure offset: both surfaces move with the readings, so the gain and every angle stay.
    np.testing.assert_allclose(fixed.transform(X_moved[zero]), unmoved.transform(X[zero]), atol=1e-9)
    for k in range(3):
        np.testing.assert_allclose(fixed.wedge_luts_[k] - wedge_fit.wedge_luts_[k],
                                   fixed.luts_[k] - wedge_fit.luts_[k])


def test_a_calibration_saved_before_the_wedge_gain_transforms_and_rezeroes_as_before():
    import warnings

    import pandas as pd

    from glove_estimators import load

    data = Path(__file__).parents[1] / "deploy" / "data"
    expected = np.load(data / "format1_isosurface_expected.npz")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".* was written with ", category=UserWarning)
        pipeline = load(data / "format1_isosurface.skops")
    step = pipeline.steps[0][1]
    assert step.gain_sources_ == ["spread"] * 3 and step.wedge_luts_.shape[0] == 0
    np.testing.assert_array_equal(step.origins_, [s["plane_origin"] for s in step.surfaces_.values()])
    counts = pd.DataFrame(expected["counts"], columns=list(expected["columns"]))
    np.testing.assert_array_equal(pipeline.transform(counts).to_numpy(), expected["angles"])
    fixed, drift = rezero(pipeline, counts.iloc[:20])
    assert len(drift) and np.isfinite(fixed.transform(counts).to_numpy()).all()
