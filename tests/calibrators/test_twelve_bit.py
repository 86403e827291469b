"""The calibrators, the recordings and the simulator on the CyberGlove III's 12-bit counts.

The same seed simulates the same user, donning and motions at 8 and at 12 bits:
the counts differ only by a constant factor before rounding and clipping. So a
12-bit fit must do what the 8-bit one does (refuse, fall back, convert), as
accurately: what a threshold in 8-bit counts would break, these tests catch.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pandas as pd
import pytest
from sklearn.base import clone

from glove_estimators import (
    IsosurfaceAbductionCalibrator, LinearAbductionCalibrator, LinearFlexCalibrator, RegressionCalibrator,
    comparison_pipelines, read_recording, simulate_session, write_recording,
)
from glove_estimators.calibrators import CalibrationError, CountRangeWarning, ReadingError
from glove_estimators.evaluation import abduction_errors, calibrated_frame, pooled_rmse
from glove_estimators.hand import PAIR_SENSORS, get_layout
from glove_estimators.maths import lut_lookup
from glove_estimators.simulation import GloveSimulator

CALIBRATORS = {
    "LinearFlexCalibrator": LinearFlexCalibrator,
    "LinearAbductionCalibrator": LinearAbductionCalibrator,
    "RegressionCalibrator": RegressionCalibrator,
    "IsosurfaceAbductionCalibrator": lambda **kw: IsosurfaceAbductionCalibrator(lut_resolution=32, **kw),
}
#: Accuracy at 12 bits within this fraction of the same session's at 8 bits (the issue's 2%).
RELATIVE_TOLERANCE = 0.02
#: A median of 8-bit readings is an integer or a half: it may lie up to half a count from the 12-bit one.
HALF_AN_EIGHT_BIT_COUNT = 0.5


def session(layout, seed=0, n_repetitions=2, **kw):
    X, y = simulate_session(layout, seed=seed, n_repetitions=n_repetitions, **kw)
    learned = ~y["motion"].str.startswith("wedge").to_numpy()
    return X, y, learned


@pytest.fixture(scope="module")
def twelve_bit():
    return session("cyberglove3_22")


def without_attrs(X):
    X = X.copy()
    X.attrs = {}
    return X


# -- the simulator ---------------------------------------------------------------------


def test_the_simulator_quantises_and_clips_in_twelve_bit_counts(simulated_session):
    X8, _ = simulated_session("cyberglove_22", seed=5, n_repetitions=1)
    X12, y12 = simulated_session("cyberglove3_22", seed=5, n_repetitions=1)
    assert X12.attrs["layout"] == "cyberglove3_22" and list(X12.columns) == list(X8.columns)
    counts = X12.to_numpy()
    assert counts.min() >= 1 and counts.max() <= 4095
    assert np.array_equal(counts, np.round(counts))
    # One count of the 12-bit glove, not one of the 8-bit glove scaled: most readings are no multiple of 16.
    assert np.mean(counts % 16 != 0) > 0.8
    # The same samples, scaled: each 8-bit count is the 12-bit one at the 8-bit glove's resolution.
    scale = get_layout("cyberglove3_22").count_scale / get_layout("cyberglove_22").count_scale
    inside = (X8.to_numpy() > 1) & (X8.to_numpy() < 254)  # clipping differs at the ends of the ranges
    assert np.abs(counts / scale - X8.to_numpy())[inside].max() <= 0.5 + 0.5 / 16 + 1e-9
    # The electrical noise scales with the counts: 16 counts of the 12-bit glove per 8-bit count.
    sim = GloveSimulator("cyberglove3_22", seed=5)
    truth = {c[len("true_"):]: y12[c].to_numpy() for c in y12.columns if c.startswith("true_")}
    residual = X12.to_numpy() - sim.noise_free_counts(truth).to_numpy()
    noise = sim.physics.noise_counts * sim.count_scale
    assert abs(np.std(residual[inside]) - noise) < 0.05 * noise


# -- choosing the layout -----------------------------------------------------------------


#: A column each calibrator converts.
OWNED = {"LinearFlexCalibrator": "index_mpj", "LinearAbductionCalibrator": "ring_middle_abduction",
         "RegressionCalibrator": "wrist_pitch", "IsosurfaceAbductionCalibrator": "ring_middle_abduction"}


@pytest.mark.parametrize("name", list(CALIBRATORS))
def test_a_twelve_bit_session_without_attrs_fits_as_the_cyberglove_iii(name, twelve_bit):
    X, y, learned = twelve_bit
    X = without_attrs(X)
    named = CALIBRATORS[name]().fit(X[learned], y[learned])
    assert named.layout_ == "cyberglove3_22"
    # An unnamed array of the full width: the same layout, the same calibration.
    unnamed = CALIBRATORS[name]().fit(X[learned].to_numpy(), y[learned])
    assert unnamed.layout_ == "cyberglove3_22"
    out = np.asarray(named.transform(X))  # a DataFrame, as X is one; the unnamed fit gives an array
    assert np.isfinite(out).all()
    np.testing.assert_allclose(unnamed.transform(X.to_numpy()), out, rtol=1e-12)


@pytest.mark.parametrize("name", list(CALIBRATORS))
def test_a_spike_is_still_refused_at_either_resolution(name, twelve_bit):
    X12, y12, learned12 = twelve_bit
    X8, y8, learned8 = session("cyberglove_22", n_repetitions=1)
    for X, y, learned, spike, layout, high in [(X12, y12, learned12, 1e6, "cyberglove3_22", 4095),
                                               (X8, y8, learned8, 300.0, "cyberglove_22", 254)]:
        X = without_attrs(X)
        X.iloc[np.flatnonzero(learned)[10], X.columns.get_loc(OWNED[name])] = spike
        where = rf"reads {re.escape(f'{spike:g}')} .*outside the count range 1\.\.{high} of the {layout} layout"
        with pytest.raises(ReadingError, match=where):
            CALIBRATORS[name]().fit(X[learned], y[learned])
        with pytest.warns(CountRangeWarning, match=rf"1\.\.{high} of the {layout} layout"):
            assert CALIBRATORS[name](out_of_range="clip").fit(X[learned], y[learned]).layout_ == layout


def test_a_frame_names_its_layout_in_its_attrs():
    X, y, learned = session("cyberglove_22", n_repetitions=1)
    # Counts that fit either range: the attrs decide, and then decide the range too.
    X3 = X.copy()
    X3.attrs["layout"] = "cyberglove3_22"
    assert LinearAbductionCalibrator().fit(X3[learned], y[learned]).layout_ == "cyberglove3_22"
    assert LinearAbductionCalibrator().fit(without_attrs(X)[learned], y[learned]).layout_ == "cyberglove_22"
    # The range checked is the named layout's: 300 is a count of the CyberGlove III, a fault of the II.
    X3.iloc[np.flatnonzero(learned)[10], X3.columns.get_loc("ring_middle_abduction")] = 300.0
    assert LinearAbductionCalibrator().fit(X3[learned], y[learned]).layout_ == "cyberglove3_22"
    with pytest.raises(ReadingError, match=r"1\.\.254 of the cyberglove_22 layout"):
        LinearAbductionCalibrator(layout="cyberglove_22").fit(X3[learned], y[learned])
    # A fitted calibrator keeps its layout's range: 12-bit counts are no frames of an 8-bit calibration.
    eight_bit = LinearFlexCalibrator().fit(X[learned], y[learned])
    with pytest.raises(ReadingError, match=r"1\.\.254 of the cyberglove_22 layout"):
        eight_bit.transform(X * 16)


def test_attrs_that_name_no_layout_or_another_glove_are_refused():
    X, y, learned = session("cyberglove_22", n_repetitions=1)
    X = X[learned].copy()
    X.attrs["layout"] = "powerglove"
    with pytest.raises(ValueError, match=r"X.attrs\['layout'\] is 'powerglove', which is no built-in layout.*"
                                         r"pass layout="):
        LinearFlexCalibrator().fit(X, y[learned])
    X.attrs["layout"] = "5dt_16"
    with pytest.raises(ValueError, match=r"names the 5dt_16 layout, which has no sensor 'index_dij'"):
        LinearFlexCalibrator().fit(X, y[learned])
    # An explicit layout does not read the attrs.
    assert LinearFlexCalibrator(layout="cyberglove_22").fit(X, y[learned]).layout_ == "cyberglove_22"


def test_a_recording_keeps_its_twelve_bit_layout(tmp_path, twelve_bit):
    X, y, _ = twelve_bit
    for frame, path in [(X, tmp_path / "with_attrs.csv"), (without_attrs(X), tmp_path / "without.csv")]:
        write_recording(path, frame, y)
        recording = read_recording(path)
        assert recording.metadata["layout"] == "cyberglove3_22"
        assert recording.X.attrs["layout"] == "cyberglove3_22"
        assert np.array_equal(recording.X.to_numpy(), X.to_numpy())
    # 8-bit counts without attrs stay the CyberGlove I/II's.
    X8, y8, _ = session("cyberglove_22", n_repetitions=1)
    write_recording(tmp_path / "eight.csv", without_attrs(X8), y8)
    assert read_recording(tmp_path / "eight.csv").metadata["layout"] == "cyberglove_22"


# -- thresholds in 8-bit counts ----------------------------------------------------------------


def fallbacks(estimator):
    return sorted(k for k, p in estimator.points_.items() if p["source"] == "default_gain")


def test_the_unmoved_sensors_are_the_same_at_either_resolution():
    still = ("wrist_pitch", "middle_index_abduction", "ring_pij")
    found = {}
    for layout in ("cyberglove_22", "cyberglove3_22"):
        X, y, _ = session(layout, n_repetitions=1, still=still)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            found[layout] = [fallbacks(LinearFlexCalibrator().fit(X, y)), fallbacks(LinearFlexCalibrator().fit(X)),
                             fallbacks(RegressionCalibrator().fit(X, y)), fallbacks(LinearAbductionCalibrator().fit(X, y))]
    assert found["cyberglove_22"] == [["ring_pij", "wrist_pitch"]] * 3 + [["middle_index_abduction"]]
    assert found["cyberglove3_22"] == found["cyberglove_22"]
    # The fallback's gain is the layout's: 16 times the 8-bit figure.
    X, y, _ = session("cyberglove3_22", n_repetitions=1, still=still)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        point = LinearFlexCalibrator().fit(X, y).points_["wrist_pitch"]
    assert point["gain_counts_per_degree"] == get_layout("cyberglove3_22").default_gain_of("wrist_pitch")


def test_a_finger_that_never_moved_is_refused_by_the_isosurface_at_either_resolution():
    for layout, step in (("cyberglove_22", "1"), ("cyberglove3_22", "16")):
        X, y, _ = session(layout, n_repetitions=1, still=("index_mpj",))
        with pytest.raises(CalibrationError, match=rf"index finger never moved during 'zero_left'.*reading steps "
                                                   rf"\({step}\)"):
            IsosurfaceAbductionCalibrator(lut_resolution=16, sensors=["middle_index_abduction"]).fit(X, y)


def test_the_isosurface_refuses_a_finger_that_never_moved_in_degrees_too():
    # After a flex calibrator the neighbours are degrees: one 8-bit count is the 12-bit step times 16.
    X, y, _ = session("cyberglove3_22", n_repetitions=1, still=("index_mpj",))
    flex = LinearFlexCalibrator().set_output(transform="pandas")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        degrees = flex.fit(X, y).transform(X)
    with pytest.raises(CalibrationError, match="index finger never moved during 'zero_left'"):
        IsosurfaceAbductionCalibrator(lut_resolution=16, sensors=["middle_index_abduction"]).fit(degrees, y)
    X, y, _ = session("cyberglove3_22", n_repetitions=1)
    degrees = flex.fit(X, y).transform(X)
    assert IsosurfaceAbductionCalibrator(lut_resolution=16).fit(degrees, y).layout_ == "cyberglove3_22"


# -- accuracy: the same session at 8 and at 12 bits --------------------------------------------------


def held_out_rmse(pipeline, X, y):
    """Per (pair, zero or wedge): the pooled RMSE of the held-out trajectories, in degrees."""
    table = abduction_errors(calibrated_frame(pipeline, X), y)
    family = np.where(table["motion"].str.startswith("wedge"), "wedge", "zero")
    return {key: pooled_rmse(part) for key, part in table.groupby([table["pair"], family])}


def two_point_quantisation(pipeline, X, y):
    """Per (pair, family): the RMS change of the two-point abduction line's angles on these samples when its
    two median readings move by half an 8-bit count, the most that quantising them to 8 bits can move them."""
    step = dict(pipeline.steps)["linearabductioncalibrator"]
    bound = {}
    for pair, sensor in PAIR_SENSORS.items():
        (r1, r2), slope = step.points_[sensor]["readings"], step.slope_[step.sensors_.index(sensor)]
        for family in ("zero", "wedge"):
            mask = (y["pair"] == pair).to_numpy() & y["motion"].str.startswith(family).to_numpy()
            r = X[sensor].to_numpy()[mask]
            change = abs(slope) * HALF_AN_EIGHT_BIT_COUNT * (np.abs(r2 - r) + np.abs(r - r1)) / abs(r2 - r1)
            bound[pair, family] = float(np.sqrt(np.mean(change ** 2)))
    return bound


def test_twelve_bit_accuracy_is_within_two_percent_of_the_same_session_at_eight_bits(simulated_session):
    rmse, floor = {}, {}
    for layout in ("cyberglove_22", "cyberglove3_22"):
        X, y = simulated_session(layout, seed=0, n_repetitions=3)
        repetition = y["repetition"].to_numpy()
        train = (repetition < 2) & ~y["motion"].str.startswith("wedge").to_numpy()
        test = repetition == 2
        for name, pipeline in comparison_pipelines().items():
            pipeline.fit(X[train], y[train])
            assert all(step.layout_ == layout for _, step in pipeline.steps)
            rmse[name, layout] = held_out_rmse(pipeline, X[test], y[test])
            if name == "linear" and layout == "cyberglove_22":
                floor = two_point_quantisation(pipeline, X[test], y[test])
    for name in comparison_pipelines():
        eight, twelve = rmse[name, "cyberglove_22"], rmse[name, "cyberglove3_22"]
        assert set(eight) == set(twelve) and len(eight) == 6
        for key in eight:
            # The two-point line rests on two medians, which 8-bit counts round: that much may go either way.
            allowed = RELATIVE_TOLERANCE * eight[key] + (floor[key] if name == "linear" else 0.0)
            assert twelve[key] - eight[key] <= allowed, (name, key, eight[key], twelve[key], allowed)
            assert eight[key] - twelve[key] <= 0.05 * eight[key] + (floor[key] if name == "linear" else 0.0), \
                (name, key, eight[key], twelve[key])


def test_a_spread_within_an_eight_bit_count_of_zero_abduction_sets_no_gain_at_twelve_bits(twelve_bit):
    X, y, learned = twelve_bit
    X, y = X[learned].copy(), y[learned]
    sensor = "middle_index_abduction"
    # The gain of Eq. 2, from the spread posture, is what this test is about.
    calibrator = IsosurfaceAbductionCalibrator(lut_resolution=16, sensors=[sensor], gain="spread")
    fitted = calibrator.fit(X, y)
    spread = (y["motion"] == "spread").to_numpy()
    left, right = (X[name].to_numpy()[spread] for name in get_layout("cyberglove3_22")[sensor].neighbours)
    s0 = float(lut_lookup(fitted.luts_[0], fitted.domains_[0], np.median(left), np.median(right)))
    # A noiseless spread 10 counts from zero abduction: 0.6 of an 8-bit count, within the 8-bit noise floor.
    X.loc[spread, sensor] = np.round(s0) - 10.0
    with pytest.raises(CalibrationError, match=rf"{sensor}' reads the same in 'spread' as at zero abduction"):
        clone(calibrator).fit(X, y)
    # 10 8-bit counts from it is a spread.
    X.loc[spread, sensor] = np.round(s0) - 160.0
    assert clone(calibrator).fit(X, y).gains_[0] > 0
