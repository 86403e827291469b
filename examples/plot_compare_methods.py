"""
Comparing the three calibrations (Figs. 7 and 9)
================================================

The paper's section 6 compares its isosurface calibration of the abduction
sensors with the vendor's two-point linear calibration (Fig. 7) and with the
linear-regression calibration (Fig. 9), on two kinds of trajectory of one
finger pair:

* the *learned* zero-abduction trajectories (``zero_left``, ``zero_both``,
  ``zero_right``), where the abduction is 0 degrees throughout while the
  fingers flex and stretch the abduction sensor;
* the *unlearned* trajectories with a 25-degree wedge between the fingers.

Here the three calibrations are cross-validated on simulated sessions of
several users with :func:`~glove_estimators.evaluation.compare` and
:class:`~glove_estimators.evaluation.RepetitionSplit`: each fold tests on whole
repetitions of the protocol and never trains on a wedge.
"""

import os
from pathlib import Path

import numpy as np
import pandas as pd

from glove_estimators import comparison_pipelines, simulate_session
from glove_estimators.evaluation import RepetitionSplit, calibrated_frame, compare
from glove_estimators.plotting import plot_abduction_traces, save_figure

FIGURES = Path(os.environ.get("GLOVE_FIGURES_DIR", "figures"))
SEEDS = (0, 1)  # two simulated users, each with their own glove donning
N_REPETITIONS = 2  # a short session; RepetitionSplit needs one repetition per fold

# %%
# Cross-validated abduction errors
# --------------------------------
# :func:`~glove_estimators.evaluation.compare` fits every pipeline on each
# training fold and pools the signed errors of the held-out repetitions, per
# method, finger pair and motion. The errors are against the simulator's
# ground truth.

tables = []
for seed in SEEDS:
    X, y = simulate_session(seed=seed, n_repetitions=N_REPETITIONS)
    table = compare(comparison_pipelines(lut_resolution=32), X, y, cv=RepetitionSplit(n_splits=N_REPETITIONS))
    tables.append(table.assign(seed=seed))
results = pd.concat(tables, ignore_index=True)
results["trajectory"] = results["motion"].str.split("_").str[0]


def pooled_rmse(group):
    return np.sqrt(np.sum(group["rmse"] ** 2 * group["n"]) / group["n"].sum())


summary = (results.groupby(["method", "trajectory"])[["rmse", "n"]].apply(pooled_rmse)
           .unstack("trajectory").loc[["linear", "regression", "isosurface"], ["zero", "wedge"]])
print("Abduction RMSE in degrees, pooled over pairs, motions and users:")
print(summary.round(1).to_string())

# %%
# Per finger pair, the zero trajectories show the paper's Table 3 ordering:
# the index-middle sensor is the least coupled, so the linear calibration
# errs least there.

per_pair = (results[results["trajectory"] == "zero"].groupby(["method", "pair"])[["rmse", "n"]]
            .apply(pooled_rmse).unstack("pair").loc[summary.index])
print(per_pair.round(1).to_string())

# %%
# The traces of one held-out repetition
# -------------------------------------
# The calibrations are fitted on the first fold's training repetition and
# applied to its test repetition. Along the learned zero trajectories (Fig. 7a-c,
# Fig. 9a) the linear and regression calibrations report a spread that grows
# with flexion; the isosurface stays near zero.

train, test = next(RepetitionSplit(n_splits=N_REPETITIONS).split(X, y))
fitted = {name: pipe.fit(X.iloc[train], y.iloc[train]) for name, pipe in comparison_pipelines().items()}
angles = {name: calibrated_frame(pipe, X.iloc[test]) for name, pipe in fitted.items()}
fig_zero = plot_abduction_traces(angles, y.iloc[test], "index_middle")
save_figure(fig_zero, FIGURES / "compare_methods_zero.png")

# %%
# Along the unlearned 25-degree wedge (Fig. 7d, Fig. 9b) no calibration is
# exact: the abduction depends on more than the three readings the isosurface
# sees (Fig. 4b), and the regression line, pulled flat by the zero
# trajectories, under-reads every spread.

fig_wedge = plot_abduction_traces(angles, y.iloc[test], "index_middle",
                                  motions=("wedge_left", "wedge_both", "wedge_right"))
save_figure(fig_wedge, FIGURES / "compare_methods_wedge.png")

# %%
# Our protocol: the wedge learned, no protractor
# ----------------------------------------------
# Beyond the paper, ``compare(..., protocol="ours")`` learns the 25-degree
# wedge, leaves the spread angle unmeasured and tests on held-out repetitions
# at 0, 12.5, 25 and 30 degrees, the 12.5- and 30-degree wedges never trained
# on (physics ``"v3"``, which also records the ``zero_deep`` test motion). The
# isosurface then takes its gain from the wedge surface (``gain="auto"``), the
# linear baseline its second point from the wedge, and the regression fits the
# wedges too; it is shown with both of its weightings.

from glove_estimators import RegressionCalibrator, make_calibration_pipeline  # noqa: E402

ours = []
for seed in SEEDS:
    X3, y3 = simulate_session(seed=seed, n_repetitions=N_REPETITIONS, wedge_angles=(25.0, 12.5, 30.0),
                              physics="v3")
    pipes = comparison_pipelines(lut_resolution=32)
    pipes["regression (motion)"] = make_calibration_pipeline(RegressionCalibrator(weighting="motion"))
    ours.append(compare(pipes, X3, y3, protocol="ours").assign(seed=seed))
ours = pd.concat(ours, ignore_index=True)
ours = ours[ours["motion"] != "zero_deep"]
by_angle = (ours.groupby(["method", "angle"])[["rmse", "n"]].apply(pooled_rmse).unstack("angle")
            .loc[["linear", "regression", "regression (motion)", "isosurface"]])
print("Our protocol: abduction RMSE in degrees by nominal angle, pooled over pairs and users:")
print(by_angle.round(2).to_string())
