"""LinearMapCalibrator: a full cross-coupled linear map, recovered by least squares, checked when loaded."""

import numpy as np
import pandas as pd
import pytest

from glove_estimators import (
    CYBERGLOVE_22, CalibrationWarning, LinearMapCalibrator, comparison_pipelines, load, make_calibration_pipeline, save,
)
from glove_estimators.evaluation import RepetitionSplit, compare


def test_a_cross_coupled_map_is_recovered_exactly_from_noise_free_angles():
    rng = np.random.default_rng(0)
    counts = pd.DataFrame(rng.uniform(20, 230, (400, 22)), columns=CYBERGLOVE_22.names)
    true_coef = rng.normal(0, 0.5, (3, 22)) * (rng.uniform(size=(3, 22)) < 0.3)
    true_intercept = np.array([-40.0, 10.0, 3.5])
    targets = pd.DataFrame(counts.to_numpy() @ true_coef.T + true_intercept, columns=["d0", "d1", "d2"])
    calib = LinearMapCalibrator().set_output(transform="pandas").fit(counts, targets)
    np.testing.assert_allclose(calib.coef_, true_coef, atol=1e-9)
    np.testing.assert_allclose(calib.intercept_, true_intercept, atol=1e-7)
    assert calib.output_names_ == ["d0", "d1", "d2"] and list(calib.get_feature_names_out()) == ["d0", "d1", "d2"]
    out = calib.transform(counts)
    assert list(out.columns) == ["d0", "d1", "d2"] and out.index.equals(counts.index)


def test_each_output_is_fitted_on_the_samples_that_know_it():
    rng = np.random.default_rng(1)
    counts = rng.uniform(0, 100, (60, 2))
    targets = np.column_stack([2 * counts[:, 0] + 1, counts[:, 1] - 5])
    targets[:30, 1] = np.nan  # the second angle is known only on the last 30 samples
    calib = LinearMapCalibrator(sensors=[0, 1]).fit(counts, targets)
    np.testing.assert_allclose(calib.coef_, [[2, 0], [0, 1]], atol=1e-10)
    assert calib.metadata_ == {"source": "fit", "n_points": {"angle_0": 60, "angle_1": 30}}


def test_an_output_no_sample_knows_maps_to_nan_and_is_named():
    counts = np.random.default_rng(2).uniform(0, 100, (20, 2))
    targets = np.column_stack([counts[:, 0], np.full(20, np.nan)])
    with pytest.warns(CalibrationWarning, match="angle_1"):
        calib = LinearMapCalibrator(sensors=[0, 1]).fit(counts, targets)
    assert np.isnan(calib.transform(counts)[:, 1]).all() and (calib.coef_[1] == 0).all()


def test_the_ridge_penalty_shrinks_the_slopes():
    rng = np.random.default_rng(3)
    counts = rng.uniform(0, 100, (50, 2))
    targets = 0.8 * counts[:, 0] + rng.normal(0, 1, 50)
    plain = LinearMapCalibrator(sensors=[0, 1]).fit(counts, targets).coef_
    shrunk = LinearMapCalibrator(sensors=[0, 1], alpha=100.0).fit(counts, targets).coef_
    assert np.abs(shrunk).sum() < np.abs(plain).sum()


def test_a_label_frame_fits_every_sensors_angle_and_saves(simulated_session, tmp_path):
    X, y = simulated_session(seed=0, n_repetitions=1)
    calib = make_calibration_pipeline(LinearMapCalibrator()).fit(X, y)
    step = calib[-1]
    assert step.output_names_ == list(X.columns) and step.coef_.shape == (22, 22)
    assert step.metadata_["n_points"]["index_mpj"] > 100
    loaded = load(save(calib, tmp_path / "map.skops"))
    np.testing.assert_array_equal(loaded.transform(X).to_numpy(), calib.transform(X).to_numpy())


def test_fit_needs_targets():
    with pytest.raises(ValueError, match="requires y to be passed"):
        LinearMapCalibrator(sensors=[0]).fit(np.ones((5, 2)), None)
    with pytest.raises(ValueError, match="y has 3 rows but X has 5"):
        LinearMapCalibrator(sensors=[0]).fit(np.ones((5, 2)), np.ones(3))


def test_a_map_from_a_file_must_say_where_it_came_from(tmp_path):
    counts = pd.DataFrame(np.random.default_rng(5).uniform(1, 254, (50, 22)), columns=CYBERGLOVE_22.names)
    calib = LinearMapCalibrator().fit(counts, counts[["index_mpj"]])
    calib.metadata_ = {"n_points": {}}
    with pytest.raises(ValueError, match="metadata_ says neither that a fit made the map"):
        save(calib, tmp_path / "edited.skops")


def test_a_full_matrix_closes_the_zero_trajectories_that_two_points_leave_open(simulated_session):
    # The method page's comparison, on one seed: the full matrix learns the flexion's pull on the abduction
    # sensors that the two-point line ignores, but not the isosurface's curvature.
    X, y = simulated_session(seed=0, n_repetitions=2, physics="v4")  # the physics the method page measured
    ready = comparison_pipelines(lut_resolution=32)
    pipelines = {"isosurface": ready["isosurface"], "two-point": ready["linear"],
                 "linear map": make_calibration_pipeline(LinearMapCalibrator())}
    table = compare(pipelines, X, y, cv=RepetitionSplit(n_splits=2))
    zero = table[table["motion"].str.startswith("zero")].groupby("method")["rmse"].mean()
    assert zero["isosurface"] < zero["linear map"] < zero["two-point"] / 3


