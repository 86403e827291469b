"""
The zero-abduction isosurface (Figs. 5 and 6)
=============================================

The abduction sensor between two fingers is stretched when either finger
flexes, so its reading at zero abduction is a surface
``S0(s_left, s_right)`` over the readings of the two flex sensors beside it.
The paper (section 5.2) builds S0 from three recorded zero-abduction
trajectories, in four steps:

1. project each trajectory onto its best vertical plane (Eq. 3);
2. fit three cubics sharing their constant term and sample them equidistantly
   in arc length;
3. through each triplet of samples fit a parabola whose extremum lies on the
   ``both`` curve (the spine);
4. triangulate all the points and tabulate S0 on a look-up table.

The abduction is then ``gain * (S0(s_left, s_right) - s_abd)`` (Eq. 2). This
example fits S0 on the training repetition of a simulated session and draws
the four steps for the index-middle sensor, as Fig. 6 does.
"""

import os
from pathlib import Path

import numpy as np

from glove_estimators import GloveSimulator, IsosurfaceAbductionCalibrator
from glove_estimators.evaluation import RepetitionSplit
from glove_estimators.maths import lut_lookup
from glove_estimators.plotting import plot_isosurface, save_figure

FIGURES = Path(os.environ.get("GLOVE_FIGURES_DIR", "figures"))

simulator = GloveSimulator("cyberglove_22", seed=0)
X, y = simulator.record_session(n_repetitions=2)
train, test = next(RepetitionSplit(n_splits=2).split(X, y))
calibrator = IsosurfaceAbductionCalibrator(lut_resolution=64).fit(X.iloc[train], y.iloc[train])

# %%
# The four steps
# --------------
# Panel 1 is Fig. 5c: the left finger flexing alone (red), both fingers
# clenching (purple) and the right finger alone (cyan), each close to its
# plane. Panels 2-4 are Fig. 6.

fig_steps = plot_isosurface(calibrator, "middle_index_abduction", X.iloc[train], y.iloc[train])
save_figure(fig_steps, FIGURES / "isosurface_middle_index.png")

# %%
# The ring-pinky sensor is coupled much more strongly (the paper's Table 3):
# its zero reading falls by far more of its workspace as the fingers close.

fig_ring_pinky = plot_isosurface(calibrator, "pinky_ring_abduction", X.iloc[train], y.iloc[train])
save_figure(fig_ring_pinky, FIGURES / "isosurface_pinky_ring.png")

# %%
# How close is the fitted S0 to the simulator's own?
# --------------------------------------------------
# The simulator knows the zero-abduction reading of its glove for any pair of
# flex readings. On the held-out repetition's zero trajectories the fitted
# look-up table stays within a few counts of it.

held_out = y.iloc[test]
for k, (sensor, surface) in enumerate(calibrator.surfaces_.items()):
    left, right = surface["neighbours"]
    pair = simulator.layout[sensor].pair
    mask = held_out["motion"].str.startswith("zero_").to_numpy() & (held_out["pair"] == pair).to_numpy()
    s_left, s_right = (X.iloc[test][name].to_numpy()[mask] for name in (left, right))
    fitted = lut_lookup(calibrator.luts_[k], calibrator.domains_[k], s_left, s_right)
    truth = simulator.true_zero_abduction_reading(pair, s_left, s_right)
    print(f"{sensor:24s} S0 error on held-out zero trajectories: "
          f"RMSE {np.sqrt(np.mean((fitted - truth) ** 2)):.2f} counts, gain {calibrator.gains_[k]:.3f} deg/count "
          f"(simulator: {simulator.true_abduction_gain(pair):.3f})")
