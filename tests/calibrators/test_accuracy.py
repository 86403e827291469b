"""The paper's claims on the simulator (issue 3): fit on repetitions 0-1, judge on repetition 2.

The wedge trajectories are kept out of training: they are the unlearned case of the paper's section 6.
"""

import numpy as np
import pytest

from glove_estimators import comparison_pipelines
from glove_estimators.evaluation import abduction_errors, calibrated_frame
from glove_estimators.hand import PAIRS
from glove_estimators.recordings import WEDGE_MOTIONS, ZERO_MOTIONS

SEEDS = range(5)
#: The simulator physics these figures were measured on; a new physics gets its own measurement.
PHYSICS = "v2"


@pytest.fixture(scope="module", params=SEEDS, ids=lambda s: f"seed{s}")
def errors_by_method(simulated_session, request):
    X, y = simulated_session(seed=request.param, n_repetitions=3, physics=PHYSICS)
    assert X.attrs["simulator"]["physics"] == PHYSICS
    train = ((y["repetition"] <= 1) & ~y["motion"].isin(WEDGE_MOTIONS)).to_numpy()
    test = (y["repetition"] == 2).to_numpy()
    tables = {}
    for name, pipeline in comparison_pipelines().items():
        pipeline.fit(X[train], y[train])
        angles = calibrated_frame(pipeline, X[test])
        tables[name] = {kind: abduction_errors(angles, y[test], motions).set_index(["pair", "motion"])
                        for kind, motions in (("zero", ZERO_MOTIONS), ("wedge", WEDGE_MOTIONS))}
    return tables


def pooled_rmse(table, pair):
    rows = table.loc[pair]
    return float(np.sqrt(np.sum(rows["rmse"] ** 2 * rows["n"]) / rows["n"].sum()))


@pytest.mark.parametrize("pair", PAIRS)
def test_isosurface_beats_both_baselines_on_zero_abduction_trajectories(errors_by_method, pair):
    iso = pooled_rmse(errors_by_method["isosurface"]["zero"], pair)
    linear = pooled_rmse(errors_by_method["linear"]["zero"], pair)
    regression = pooled_rmse(errors_by_method["regression"]["zero"], pair)
    assert iso <= 2.5
    assert iso <= 0.35 * linear
    assert iso <= 0.5 * regression


@pytest.mark.parametrize("pair", PAIRS)
def test_isosurface_keeps_up_with_regression_on_unlearned_wedge_trajectories(errors_by_method, pair):
    iso = pooled_rmse(errors_by_method["isosurface"]["wedge"], pair)
    regression = pooled_rmse(errors_by_method["regression"]["wedge"], pair)
    assert iso <= 1.5 * regression + 1.0


def test_every_trajectory_was_scored(errors_by_method):
    for tables in errors_by_method.values():
        for kind, motions in (("zero", ZERO_MOTIONS), ("wedge", WEDGE_MOTIONS)):
            assert len(tables[kind]) == len(PAIRS) * len(motions)
            assert (tables[kind]["n"] > 100).all()
