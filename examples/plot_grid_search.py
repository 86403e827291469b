"""
Tuning the look-up table size with GridSearchCV
===============================================

The isosurface S0 is tabulated on a ``lut_resolution`` x ``lut_resolution``
look-up table over the domain of the two flex readings (the paper's step 4).
A finer table follows the triangulated surface more closely, costs more
memory per sensor, and stops paying once its cells are smaller than the
noise of the readings.

The calibrator is an sklearn estimator, so ``GridSearchCV`` tunes it
directly, here with our zero-abduction scorer and our splitter. sklearn's
default ``cv=5`` would cut through the recorded motions and train on the
wedge trajectories; :class:`~glove_estimators.evaluation.RepetitionSplit`
tests on whole repetitions and keeps the wedges unlearned.
"""

import os
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from sklearn.model_selection import GridSearchCV

from glove_estimators import IsosurfaceAbductionCalibrator, LinearFlexCalibrator, make_calibration_pipeline
from glove_estimators import simulate_session
from glove_estimators.evaluation import RepetitionSplit, get_scorer
from glove_estimators.plotting import save_figure

FIGURES = Path(os.environ.get("GLOVE_FIGURES_DIR", "figures"))

X, y = simulate_session(seed=0, n_repetitions=3)
pipeline = make_calibration_pipeline(IsosurfaceAbductionCalibrator(), LinearFlexCalibrator())
resolutions = [4, 8, 16, 32, 64, 128]
search = GridSearchCV(
    pipeline,
    {"isosurfaceabductioncalibrator__lut_resolution": resolutions},
    scoring={"zero": get_scorer("neg_zero_abduction_rmse"), "wedge": get_scorer("neg_wedge_abduction_rmse")},
    refit="zero",
    cv=RepetitionSplit(n_splits=3),
    n_jobs=2,
)
search.fit(X, y)
print("best:", search.best_params_, f"zero-abduction RMSE {-search.best_score_:.2f} deg")

# %%
# Accuracy against table size
# ---------------------------
# One float64 table per abduction sensor: ``8 * R**2`` bytes.

results = pd.DataFrame(search.cv_results_)
kib = 8 * np.asarray(resolutions, dtype=float) ** 2 / 1024
fig = Figure(figsize=(7.0, 4.2), layout="constrained")
ax = fig.subplots()
for key, label, colour in (("zero", "zero trajectories (learned)", "tab:green"),
                           ("wedge", "25-degree wedge (unlearned)", "tab:gray")):
    ax.errorbar(kib, -results[f"mean_test_{key}"], yerr=results[f"std_test_{key}"], marker="o", capsize=3,
                color=colour, label=label)
for size, resolution, error in zip(kib, resolutions, -results["mean_test_zero"], strict=True):
    ax.annotate(f"R={resolution}", (size, error), textcoords="offset points", xytext=(0, 7), ha="center",
                fontsize=8)
ax.set_xscale("log", base=2)
ax.set_xlabel("look-up table size per sensor (KiB)")
ax.set_ylabel("abduction RMSE (deg), held-out repetitions")
ax.set_title("GridSearchCV over lut_resolution, RepetitionSplit(3)", fontsize=10)
ax.legend(fontsize=8)
save_figure(fig, FIGURES / "grid_search_lut_resolution.png")

# %%
# The table, as sklearn reports it.

columns = ["param_isosurfaceabductioncalibrator__lut_resolution", "mean_test_zero", "std_test_zero",
           "mean_test_wedge", "mean_fit_time"]
print(results[columns].round(3).to_string(index=False))
