"""The library's scorers and splitter where scikit-learn users put them, called as they call them."""

import numpy as np
import pytest
from sklearn.model_selection import GridSearchCV, cross_val_score, cross_validate
from sklearn.utils._param_validation import InvalidParameterError

from glove_estimators import comparison_pipelines
from glove_estimators.evaluation import RepetitionSplit, get_scorer, get_scorer_names, make_scorers


@pytest.fixture(scope="module")
def session(simulated_session):
    return simulated_session(seed=3, n_repetitions=2)


def _pipeline():
    return comparison_pipelines(lut_resolution=16)["isosurface"]


def test_every_scorer_scores_a_cross_validation_by_object(session):
    """All the names at once, as sklearn's multi-metric scoring dict: each gives a finite score per fold."""
    X, y = session
    names = get_scorer_names()
    scores = cross_validate(_pipeline(), X, y, cv=RepetitionSplit(2), scoring=make_scorers(*names),
                            error_score="raise")
    for name in names:
        assert scores[f"test_{name}"].shape == (2,), name
        assert np.all(np.isfinite(scores[f"test_{name}"])) and np.all(scores[f"test_{name}"] <= 0), name


def test_one_scorer_in_cross_val_score_and_grid_search(session):
    X, y = session
    scorer = get_scorer("neg_zero_abduction_rmse")
    scores = cross_val_score(_pipeline(), X, y, cv=RepetitionSplit(2), scoring=scorer)
    assert scores.shape == (2,) and np.all(scores < 0)
    search = GridSearchCV(_pipeline(), {"isosurfaceabductioncalibrator__lut_resolution": [8, 16]},
                          scoring=scorer, cv=RepetitionSplit(2)).fit(X, y)
    assert search.best_params_["isosurfaceabductioncalibrator__lut_resolution"] in (8, 16)
    # The same numbers whichever way sklearn is handed the scorer.
    np.testing.assert_allclose(search.cv_results_["mean_test_score"][1], scores.mean())


def test_sklearn_takes_only_its_own_names_as_strings(session):
    """Why the scorers are objects: sklearn checks a string against its fixed set of names, which has no
    public way to add one (its scoring parameter's constraint is built when sklearn is imported)."""
    X, y = session
    with pytest.raises(InvalidParameterError, match="scoring"):
        cross_val_score(_pipeline(), X, y, cv=RepetitionSplit(2), scoring="neg_zero_abduction_rmse")


def test_sklearn_s_cv_k_on_a_recording_is_told_to_split_by_repetition(simulated_session):
    X, y = simulated_session(seed=3, n_repetitions=1)
    with pytest.raises(Exception, match=r"split by repetition instead \(cv=RepetitionSplit\(\.\.\.\)"):
        cross_val_score(_pipeline(), X, y, cv=3, scoring=get_scorer("neg_zero_abduction_rmse"),
                        error_score="raise")
