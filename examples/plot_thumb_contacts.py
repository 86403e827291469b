"""
Closing the thumb-finger contacts (the paper's future work)
===========================================================

"If the user's pinky finger and thumb touch each other, the virtual hand
should do the same." The paper leaves the thumb as future work; a two-point
calibration of the thumb sensors cannot undo how they read each other's
joints, and the virtual thumb misses the fingertips by centimetres.

:class:`~glove_estimators.ThumbContactCalibrator` runs after the paper's
calibration and maps the thumb's angles affinely so that, in the virtual
hand, the thumb tip meets the fingertip on every ``contact`` and ``pinch``
frame of the protocol. Its score needs no ground truth: the *virtual contact
gap* (:func:`~glove_estimators.evaluation.contact_gaps`) is the distance
between the two tips in the virtual hand, so it works on a real recording
as well as on this simulated one.
"""

import os
from pathlib import Path

from glove_estimators import comparison_pipelines, simulate_session
from glove_estimators.evaluation import RepetitionSplit, compare, fitted_hand, pooled_mean_gap
from glove_estimators.plotting import plot_contact_gaps, plot_thumb_contacts, save_figure

FIGURES = Path(os.environ.get("GLOVE_FIGURES_DIR", "figures"))

X, y = simulate_session(seed=3, n_repetitions=2)
pipelines = comparison_pipelines(lut_resolution=32, include_thumb=True)
two_point = {"two-point thumb": pipelines["isosurface"], "thumb calibration": pipelines["thumb"]}

# %%
# The gap on held-out repetitions
# -------------------------------
# :func:`~glove_estimators.evaluation.compare` fits each pipeline on one
# repetition and measures the gap on the other, each in the hand it fitted.

_, gaps = compare(two_point, X, y, cv=RepetitionSplit(n_splits=2), return_contact_gaps=True)
table = pooled_mean_gap(gaps, by=["finger", "method"])
print("Mean contact gap on held-out contact and pinch frames, mm:")
print(table.unstack("method").round(1).to_string())
save_figure(plot_contact_gaps(gaps), FIGURES / "thumb_contact_gaps.png")

# %%
# The virtual hands at the contacts
# ---------------------------------
# Fitted on the first repetition and drawn on a contact of the second, in
# the style of the paper's Fig. 10: the two-point thumb on the left, the
# thumb calibration on the right.

train = (y["repetition"] == 0).to_numpy() & ~y["motion"].str.startswith("wedge").to_numpy()
test = (y["repetition"] == 1).to_numpy()
fitted = {name: pipe.fit(X[train], y[train]) for name, pipe in two_point.items()}
angles = {name: pipe.transform(X[test]) for name, pipe in fitted.items()}
# Each calibration drives the hand it fitted (:func:`~glove_estimators.evaluation.fitted_hand`).
hands = {name: fitted_hand(pipe, X.attrs["handedness"]) for name, pipe in fitted.items()}
save_figure(plot_thumb_contacts(angles, y[test], hand=hands), FIGURES / "thumb_contacts.png")
