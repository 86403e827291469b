"""
Visual fidelity of the virtual hand (Fig. 10)
=============================================

The paper's goal is a virtual hand that looks like the user's: if the thumb
touches the pinky, the virtual thumb should touch the virtual pinky. Its
Fig. 10 shows real postures beside the virtual hands driven by its
calibration and by the linear regression.

Here the postures come from a simulated session, so the true pose is known.
The hands are drawn by forward kinematics of the calibrated angles
(:meth:`~glove_estimators.HandModel.forward_kinematics`), and the
visual-fidelity scorers put numbers on what the figure shows: the mean
fingertip error, and the error in the thumb-to-fingertip gap during the
``contact`` postures.
"""

import os
from pathlib import Path

import pandas as pd
from sklearn.model_selection import cross_validate

from glove_estimators import comparison_pipelines, simulate_session
from glove_estimators.evaluation import RepetitionSplit, calibrated_frame, make_scorers
from glove_estimators.plotting import plot_hand_postures, save_figure

FIGURES = Path(os.environ.get("GLOVE_FIGURES_DIR", "figures"))

X, y = simulate_session(seed=0, n_repetitions=2)
cv = RepetitionSplit(n_splits=2)
pipelines = comparison_pipelines(lut_resolution=32)

# %%
# The visual-fidelity scores
# --------------------------
# sklearn's ``cross_validate`` with our scorers and our splitter. A scorer's
# value is minus the error, as sklearn expects; the table shows the errors.

scoring = make_scorers("neg_fingertip_error_mm", "neg_contact_error_mm", "neg_zero_abduction_rmse")
scores = {}
for name, pipeline in pipelines.items():
    result = cross_validate(pipeline, X, y, cv=cv, scoring=scoring)
    scores[name] = {metric.removeprefix("neg_"): -result[f"test_{metric}"].mean() for metric in scoring}
print(pd.DataFrame(scores).T.round(1).to_string())

# %%
# The postures
# ------------
# Fitted on the first fold's training repetition, applied to its held-out
# one. Each row is one sample: the spread hand, the index and middle fingers
# half-way into a fist (zero abduction while the sensor is stretched), the ring
# and pinky the same, and the thumb-pinky ``contact`` posture.

train, test = next(cv.split(X, y))
fitted = {name: pipelines[name].fit(X.iloc[train], y.iloc[train]) for name in ("regression", "isosurface")}
X_test, y_test = X.iloc[test], y.iloc[test]


def peak_flexion(motion, pair, finger):
    """The sample of a held-out trajectory where ``finger`` is flexed furthest."""
    mask = ((y_test["motion"] == motion) & (y_test["pair"] == pair)).to_numpy()
    return y_test.loc[mask, f"true_{finger}_mpj"].idxmax()


def middle_of(motion, finger=""):
    index = y_test.index[((y_test["motion"] == motion) & (y_test["finger"] == finger)).to_numpy()]
    return index[len(index) // 2]


samples = {
    "spread": middle_of("spread"),
    "index-middle fist": peak_flexion("zero_both", "index_middle", "index"),
    "ring-pinky fist": peak_flexion("zero_both", "ring_pinky", "ring"),
    "thumb-pinky contact": middle_of("contact", "pinky"),
}
rows = list(samples.values())
truth = y_test.loc[rows, [c for c in y_test.columns if c.startswith("true_")]].rename(columns=lambda c: c[5:])
poses = {"true pose": truth}
for name, pipeline in fitted.items():
    poses[name] = calibrated_frame(pipeline, X_test).loc[rows]
poses = {name: frame.set_axis(list(samples), axis=0) for name, frame in poses.items()}

fig_hands = plot_hand_postures(poses)
save_figure(fig_hands, FIGURES / "visual_fidelity_hands.png")

# %%
# The abduction angles behind the pictures, in degrees: the regression
# reports a spread where the fingers are together and too little where they
# are spread.
#
# The thumb-pinky gap is not closed even in the true pose: within its static
# constraints the library's hand model cannot bring the thumb tip onto the
# pinky tip, so the simulated ``contact`` posture is only the nearest it gets.

abductions = ["middle_index_abduction", "ring_middle_abduction", "pinky_ring_abduction"]
table = pd.concat({posture: pd.DataFrame({name: frame.loc[posture, abductions] for name, frame in poses.items()}).T
                   for posture in samples})
print((table.round(0) + 0.0).to_string())  # + 0.0 prints -0 as 0
