"""
Why a regression line fails the abduction sensors (Fig. 8)
==========================================================

The linear-regression calibration (Chou et al.; Menon et al.) fits, per
sensor, a line of angle on reading through labelled angle/sensor pairs. The
paper's Fig. 8 shows the catch for an abduction sensor: the zero-abduction
trajectories put many samples on the reading axis at 0 degrees, spread over
the whole range that flexion stretches the sensor through. They are outliers
to any line, and they drag it flat.

For a flex sensor, which flexion of the other fingers barely moves (the
paper's Tables 1 and 2), the same regression is a good calibration.
"""

import os
from pathlib import Path

from glove_estimators import GloveSimulator, RegressionCalibrator
from glove_estimators.evaluation import RepetitionSplit
from glove_estimators.plotting import plot_regression_fit, save_figure

FIGURES = Path(os.environ.get("GLOVE_FIGURES_DIR", "figures"))

simulator = GloveSimulator("cyberglove_22", seed=0)
X, y = simulator.record_session(n_repetitions=2)
train, _ = next(RepetitionSplit(n_splits=2).split(X, y))
X_train, y_train = X.iloc[train], y.iloc[train]
regression = RegressionCalibrator().fit(X_train, y_train)

# %%
# An abduction sensor
# -------------------
# The ``flat``, ``fist`` and ``zero_*`` samples all say 0 degrees, at readings
# 80 counts apart; only the ``spread`` posture says anything else.

fig_abduction = plot_regression_fit(regression, X_train, y_train, "middle_index_abduction")
save_figure(fig_abduction, FIGURES / "regression_fit_middle_index_abduction.png")

# %%
# The line's slope against the sensor's true one, at zero flexion: the
# regression under-reads every spread by the ratio.

k = regression.sensors_.index("middle_index_abduction")
print(f"regression slope {regression.slope_[k]:.3f} deg/count; true slope at zero flexion "
      f"{-simulator.true_abduction_gain('index_middle'):.3f} deg/count")

# %%
# A flex sensor
# -------------
# The index MPJ sensor's labelled samples are the ``flat`` and ``fist``
# postures and the ``abduct_sweep`` and ``hold_still`` experiments, labelled
# 0 degrees. The last two spread a little along the reading axis, because a
# finger held at zero flexion drifts (the paper's section 4.1), but the fist
# decides the slope and the line serves.

fig_flex = plot_regression_fit(regression, X_train, y_train, "index_mpj")
save_figure(fig_flex, FIGURES / "regression_fit_index_mpj.png")
