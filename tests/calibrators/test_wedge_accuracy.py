"""Issue 11's targets on the simulator (physics "v3"), fit on repetitions 0-1 and judged on repetition 2.

Our protocol: the 25-degree wedge is learned, the spread angle is not measured, and the test holds the
zero trajectories, the 25-degree wedge and the 12.5- and 30-degree wedges never trained on. Every baseline
gets the same training data; the regression is judged with the stronger of its two weightings per cell.
The paper's protocol: wedges unlearned, the gain from the measured spread.
"""

import numpy as np
import pytest

from glove_estimators import (
    IsosurfaceAbductionCalibrator, LinearFlexCalibrator, RegressionCalibrator, comparison_pipelines,
    make_calibration_pipeline,
)
from glove_estimators.evaluation import abduction_errors, calibrated_frame, pooled_rmse, without_measured_spread
from glove_estimators.hand import PAIRS
from glove_estimators.protocol import TEST_MOTIONS, WEDGE_MOTIONS, ZERO_MOTIONS, motion_angles

SEEDS = range(5)
#: The simulator physics these figures were measured on; a new physics gets its own measurement.
PHYSICS = "v3"
ANGLES = (0.0, 12.5, 25.0, 30.0)
BASELINES = ("linear", "regression", "regression_motion")
#: The calibrator's default extrapolation margin, chosen by cross-validation on the standard trajectories only.
DEFAULT_MARGIN = IsosurfaceAbductionCalibrator().extrapolation_margin


def pipelines(**isosurface):
    pipes = comparison_pipelines()
    pipes["isosurface"] = make_calibration_pipeline(IsosurfaceAbductionCalibrator(**isosurface),
                                                    LinearFlexCalibrator())
    pipes["regression_motion"] = make_calibration_pipeline(RegressionCalibrator(weighting="motion"))
    return pipes


def scores(X, y, train, test, labels, pipes):
    """{method: {(pair, angle): RMSE}} on the zero trajectories (angle 0) and the wedges (their angle)."""
    out = {}
    for name, pipeline in pipes.items():
        pipeline.fit(X[train], labels[train])
        table = abduction_errors(calibrated_frame(pipeline, X[test]), y[test], ZERO_MOTIONS + WEDGE_MOTIONS)
        out[name] = {(pair, angle): pooled_rmse(group) for (pair, angle), group in table.groupby(["pair", "angle"])}
    return out


@pytest.fixture(scope="module")
def ours(simulated_session):
    per_seed = []
    for seed in SEEDS:
        X, y = simulated_session(seed=seed, n_repetitions=3, wedge_angles=(25.0, 12.5, 30.0), physics=PHYSICS)
        assert X.attrs["simulator"]["physics"] == PHYSICS
        wedge = y["motion"].isin(WEDGE_MOTIONS).to_numpy()
        train = (y["repetition"] <= 1).to_numpy() & (~wedge | (motion_angles(y) == 25.0))
        train &= ~y["motion"].isin(TEST_MOTIONS).to_numpy()
        per_seed.append(scores(X, y, train, (y["repetition"] == 2).to_numpy(), without_measured_spread(y),
                               pipelines(gain="wedge")))
    return per_seed


@pytest.fixture(scope="module")
def paper(simulated_session):
    per_seed = []
    for seed in SEEDS:
        X, y = simulated_session(seed=seed, n_repetitions=3, physics=PHYSICS)
        train = (y["repetition"] <= 1).to_numpy() & ~y["motion"].isin(WEDGE_MOTIONS + TEST_MOTIONS).to_numpy()
        test = (y["repetition"] == 2).to_numpy()
        pipes = pipelines()
        pipes["isosurface_earlier"] = make_calibration_pipeline(
            IsosurfaceAbductionCalibrator(gain="spread", extrapolation_margin=0.0), LinearFlexCalibrator())
        per_seed.append(scores(X, y, train, test, y, pipes))
    return per_seed


@pytest.mark.parametrize("angle", ANGLES)
@pytest.mark.parametrize("pair", PAIRS)
def test_our_protocol_is_within_a_degree_at_every_angle(ours, pair, angle):
    rmse = np.array([seed["isosurface"][pair, angle] for seed in ours])
    assert rmse.mean() <= 1.0 and rmse.max() <= 1.5, rmse.round(2)


@pytest.mark.parametrize("angle", ANGLES)
@pytest.mark.parametrize("pair", PAIRS)
def test_our_protocol_is_at_or_below_every_baseline(ours, pair, angle):
    def mean(method):
        return np.mean([seed[method][pair, angle] for seed in ours])

    regression = min(mean("regression"), mean("regression_motion"))
    assert mean("isosurface") <= min(mean("linear"), regression)


@pytest.mark.parametrize("pair", PAIRS)
def test_the_paper_protocol_is_no_worse_than_before_on_the_zero_trajectories(paper, pair):
    now = np.mean([seed["isosurface"][pair, 0.0] for seed in paper])
    before = np.mean([seed["isosurface_earlier"][pair, 0.0] for seed in paper])
    assert now <= before + 0.02, (now, before)


@pytest.fixture(scope="module")
def single_repetition(simulated_session):
    """Per seed and pair, the zero-trajectory RMSE with ``zero_deep`` pooled in, fit on repetition 0 alone."""
    worst = {}
    for seed in SEEDS:
        X, y = simulated_session(seed=seed, n_repetitions=3, physics=PHYSICS)
        train = (y["repetition"] == 0).to_numpy() & ~y["motion"].isin(WEDGE_MOTIONS + TEST_MOTIONS).to_numpy()
        test = (y["repetition"] > 0).to_numpy()
        for margin in (0.0, 0.1, DEFAULT_MARGIN):
            pipeline = make_calibration_pipeline(IsosurfaceAbductionCalibrator(extrapolation_margin=margin),
                                                 LinearFlexCalibrator()).fit(X[train], y[train])
            table = abduction_errors(calibrated_frame(pipeline, X[test]), y[test], ZERO_MOTIONS + TEST_MOTIONS)
            for pair, group in table.groupby("pair"):
                worst[seed, pair, margin] = max(pooled_rmse(group), group["rmse"].max())
    return worst


def test_the_margin_cuts_the_single_repetition_worst_case(single_repetition):
    paper = max(v for (_, _, m), v in single_repetition.items() if m == 0.0)
    margin = max(v for (_, _, m), v in single_repetition.items() if m == 0.1)
    assert margin < 0.75 * paper, (margin, paper)


def test_single_repetition_worst_zero_trajectory_is_within_one_and_a_half_degrees(single_repetition):
    worst = max(v for (_, _, m), v in single_repetition.items() if m == DEFAULT_MARGIN)
    assert worst <= 1.5, worst
