"""compare: one fit per fold serves every pipeline leading another; its fits, held-out angles and progress."""

import numpy as np
import pandas as pd
import pytest

from glove_estimators import LinearAbductionCalibrator, LinearFlexCalibrator, make_calibration_pipeline
from glove_estimators.evaluation import FoldFit, RepetitionSplit, calibrated_frame, compare, held_out_angles


@pytest.fixture(scope="module")
def session(simulated_session):
    return simulated_session(seed=2, n_repetitions=2, physics="v2")


def _flex():
    return make_calibration_pipeline(LinearFlexCalibrator())


def _flex_then_abduction(quantile=0.01):
    return make_calibration_pipeline(LinearFlexCalibrator(), LinearAbductionCalibrator(quantile=quantile))


def test_a_pipeline_leading_another_is_read_off_its_fit_with_the_same_numbers(session):
    X, y = session
    cv = RepetitionSplit(2)
    together, fits = compare({"flex": _flex(), "both": _flex_then_abduction()}, X, y, cv=cv, return_fits=True)
    alone = pd.concat([compare({"flex": _flex()}, X, y, cv=cv), compare({"both": _flex_then_abduction()}, X, y, cv=cv)],
                      ignore_index=True)
    pd.testing.assert_frame_equal(together, alone)
    by_key = {(fit.method, fit.fold): fit for fit in fits}
    assert sorted(by_key) == [("both", 0), ("both", 1), ("flex", 0), ("flex", 1)]
    for fold in (0, 1):
        flex, both = by_key[("flex", fold)].estimator, by_key[("both", fold)].estimator
        assert len(flex.steps) == 1 and len(both.steps) == 2
        assert flex.steps[0][1] is both.steps[0][1]  # one fit of the flex step, not two


def test_pipelines_whose_steps_differ_in_a_parameter_are_fitted_apart(session):
    X, y = session
    _, fits = compare({"a": _flex_then_abduction(0.01), "b": _flex_then_abduction(0.05)}, X, y, cv=RepetitionSplit(2),
                      return_fits=True)
    first = {fit.method: fit.estimator for fit in fits if fit.fold == 0}
    assert first["a"].steps[0][1] is not first["b"].steps[0][1]
    assert first["a"].steps[1][1].quantile == 0.01 and first["b"].steps[1][1].quantile == 0.05


def test_fits_say_their_rows_and_the_held_out_angles_are_theirs(session):
    X, y = session
    cv = RepetitionSplit(2)
    table, gaps, fits = compare({"both": _flex_then_abduction()}, X, y, cv=cv, return_contact_gaps=True,
                                return_fits=True)
    assert list(gaps["method"].unique()) == ["both"] and all(isinstance(fit, FoldFit) for fit in fits)
    for fit, (train, test) in zip(fits, cv.split(X, y), strict=True):
        np.testing.assert_array_equal(fit.train, train)
        np.testing.assert_array_equal(fit.test, test)
    angles = held_out_angles(fits, X)["both"]
    assert angles.index.equals(X.index)
    last = fits[1]
    pd.testing.assert_frame_equal(angles.iloc[last.test], calibrated_frame(last.estimator, X.iloc[last.test]))
    # The table's RMSE is the one of these angles: no other fit behind it.
    zero_left = (y["motion"] == "zero_left").to_numpy() & (y["pair"] == "index_middle").to_numpy()
    truth = y["true_middle_index_abduction"].to_numpy()
    error = angles["middle_index_abduction"].to_numpy()[zero_left] - truth[zero_left]
    row = table[(table["motion"] == "zero_left") & (table["pair"] == "index_middle")]
    assert row["rmse"].item() == pytest.approx(np.sqrt(np.mean(error ** 2)), rel=1e-12)


def test_progress_counts_the_results_of_each_fit_in_parallel_too(session):
    X, y = session
    calls = []
    compare({"flex": _flex(), "both": _flex_then_abduction()}, X, y, cv=RepetitionSplit(2), n_jobs=2,
            progress=calls.append)
    assert calls == [2, 2]  # one fit per fold, two results: "flex" is read off "both"
